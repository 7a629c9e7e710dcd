"""``hapsuit export --bvh`` and ``--opensim``, each file read back by the other tool's own library:
BVH by ``bvhio`` (its hierarchy, frame count, frame time, and its forward kinematics of the read
skeleton against the arm model's forward kinematics of the recorded joint angles, within 1 mm; a
known elbow flexion read back as the joint rotation and the limb directions it must give); the
OpenSense tables by ``opensim`` (``TimeSeriesTableQuaternion`` / ``TimeSeriesTableVec3``: the IMU
names, every orientation against the recorded one turned into OpenSim's ground, and gravity read
along +Y from the still phase's accelerometer turned by those orientations)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import bvhio
from pyglm import glm
import numpy as np
import opensim
import pytest

from quaternion_check import quat_mul, rotate

from hapsuit import _core
from hapsuit.cli import main
from hapsuit.recording import read_messages
from hapsuit.robots.model import baxter_urdf_path, read_urdf

opensim.Logger.removeFileSink()  # no opensim.log in the working folder
KEY = bytes(range(32))
SIDES = ("left", "right")
IMU_NAMES = {"torso": "torso_imu", "left_upperarm": "humerus_l_imu", "left_forearm": "radius_l_imu",
             "left_hand": "hand_l_imu", "right_upperarm": "humerus_r_imu", "right_forearm": "radius_r_imu",
             "right_hand": "hand_r_imu"}


def nwu_to_bvh(v) -> np.ndarray:
    """The documented axes: BVH X = west (the torso's left), Y = up, Z = north (forward)."""
    v = np.asarray(v, dtype=float)
    return np.array([v[1], v[2], v[0]])


def nwu_to_opensim(v) -> np.ndarray:
    """OpenSim's ground: X = north, Y = up, Z = east."""
    v = np.asarray(v, dtype=float)
    return np.array([v[0], v[2], -v[1]])


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("export_formats")
    r = _core.record_stepped_run(d / "run.mcap", KEY, read_urdf(baxter_urdf_path()), seed=3, task_s=4.0)
    assert r["calibrated_at_s"] is not None, r
    return r["recording"]


@pytest.fixture(scope="module")
def recorded(recording) -> dict:
    """What the recording holds, read with the mcap package: per tick the sensors' orientations,
    each arm's joint angles, the operator's lengths and the torso sensor's mounting."""
    ticks: dict[int, dict] = {}
    arms: dict[str, dict[int, list]] = {side: {} for side in SIDES}
    calibration = params = n_pose = None
    for m in read_messages(recording, decode=True, topics=["/tf", "/human/left/joint_states", "/human/right/joint_states",
                                                           "/hapsuit/calibration", "/hapsuit/params"]):
        if m.topic == "/tf":
            ticks[m.t_us] = {t.child_frame_id: (t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y,
                                                t.transform.rotation.z) for t in m.decoded.transforms}
        elif m.topic == "/hapsuit/calibration":
            e = json.loads(m.decoded.data)
            if e["event"] == "done":
                calibration = e["calibration"]
            elif e["event"] == "pose" and e["pose"] == "N":
                n_pose = (e["start_us"], e["end_us"])
        elif m.topic == "/hapsuit/params":
            params = json.loads(m.decoded.data)
        else:
            arms[m.topic.split("/")[2]][m.t_us] = list(m.decoded.position)
    task = _core.session_phases(_core.export_recording(recording)["files"]["session.toml"])
    return {"ticks": ticks, "arms": arms, "calibration": calibration, "lengths": next(h for h in params["human"] if h["side"] == "left"),
            "n_pose_us": n_pose, "task_us": next((a, b) for name, a, b in task if name == "task")}


def _world_positions_cm(joint: bvhio.Joint) -> dict[str, np.ndarray]:
    return {j.Name: np.array(j.PositionWorld) for j, _, _ in joint.layout()}


def test_bvh_of_a_recording_reproduces_the_arm_model_in_bvhio(recording, recorded, tmp_path):
    out = tmp_path / "run.bvh"
    assert main(["export", str(recording), "--bvh", str(out)]) == 0
    container = bvhio.readAsBvh(str(out))
    names = [j.Name for j, _, _ in container.Root.layout()]
    assert names == ["torso", "left_upperarm", "left_forearm", "left_hand", "right_upperarm", "right_forearm", "right_hand"]
    assert container.Root.Channels == ["Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"]
    assert container.FrameTime == pytest.approx(0.01, abs=1e-9)  # the pipeline's 100 Hz ticks
    ticks = sorted(recorded["ticks"])
    dt_us = 10_000
    solved = [t for t in ticks if all(t in recorded["arms"][s] for s in SIDES) and "torso_sensor" in recorded["ticks"][t]]
    first = solved[0]
    assert container.FrameCount == (ticks[-1] - first) // dt_us + 1
    lengths, cal = recorded["lengths"], recorded["calibration"]
    x_torso = cal["mountings"]["torso"]
    x_inv = [x_torso[0], -x_torso[1], -x_torso[2], -x_torso[3]]
    skeleton = bvhio.readAsHierarchy(str(out))
    worst_m, checked = 0.0, 0
    for t in solved[:: max(1, len(solved) // 60)]:
        frame = (t - first) // dt_us
        skeleton.loadPose(frame)
        got = _world_positions_cm(skeleton)
        q_earth_torso = quat_mul(recorded["ticks"][t]["torso_sensor"], x_inv)
        for side in SIDES:
            sign = 1.0 if side == "left" else -1.0
            shoulder_t = np.array([0.0, sign * lengths["shoulder_width_m"] / 2, 0.0])
            wrist, hand, segs = _core.arm_forward_kinematics(recorded["arms"][side][t], side, lengths["upperarm_length_m"],
                                                             lengths["forearm_length_m"], lengths["hand_length_m"])
            elbow = rotate(segs[0], [lengths["upperarm_length_m"], 0.0, 0.0])
            for joint, p_torso in ((f"{side}_upperarm", shoulder_t), (f"{side}_forearm", shoulder_t + elbow),
                                   (f"{side}_hand", shoulder_t + np.asarray(wrist))):
                expected_cm = nwu_to_bvh(rotate(q_earth_torso, p_torso)) * 100.0
                worst_m = max(worst_m, float(np.linalg.norm(got[joint] - expected_cm)) / 100.0)
        checked += 1
    print(f"BVH read by bvhio: {container.FrameCount} frames, worst joint position error {worst_m * 1000:.3f} mm over {checked} frames")
    assert checked > 30 and worst_m < 1e-3


SESSION_TOML = """format = "hapsuit-session/1"
[subject]
upperarm_length_m = 0.30
forearm_length_m = 0.25
hand_length_m = 0.20
shoulder_width_m = 0.40
[sensors]
torso = "torso"
"""


def test_a_known_elbow_flexion_reads_back_from_bvh(tmp_path):
    """θ4 = 90° from the N-pose: the upper arm hangs down (−Y), the forearm points forward (+Z),
    and the elbow joint turns by 90° about the vertical of the T-pose rest (−Y on the left, +Y on
    the right: the arm lies along +X on the left, −X on the right)."""
    folder = tmp_path / "processed"
    folder.mkdir()
    (folder / "session.toml").write_text(SESSION_TOML)
    q = [0.0, 0.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0]
    rows = [f"{t},{side},0.25,0,-0.30,{','.join(map(str, q))}" for t in (0, 20_000, 40_000) for side in SIDES]
    (folder / "arms.csv").write_text("t_us,side,wx,wy,wz,q1,q2,q3,q4,q5,q6,q7\n" + "\n".join(rows) + "\n")
    out = tmp_path / "elbow.bvh"
    assert main(["export", str(folder), "--bvh", str(out)]) == 0
    container = bvhio.readAsBvh(str(out))
    assert (container.FrameCount, container.FrameTime) == (3, pytest.approx(0.02))
    skeleton = bvhio.readAsHierarchy(str(out)).loadPose(1)
    p = _world_positions_cm(skeleton)
    for side, sign in (("left", 1.0), ("right", -1.0)):
        assert p[f"{side}_upperarm"] == pytest.approx([sign * 20.0, 0.0, 0.0], abs=1e-3)  # shoulder
        assert p[f"{side}_forearm"] - p[f"{side}_upperarm"] == pytest.approx([0.0, -30.0, 0.0], abs=1e-3)
        assert p[f"{side}_hand"] - p[f"{side}_forearm"] == pytest.approx([0.0, 0.0, 25.0], abs=1e-3)
        elbow = next(j for j, _, _ in container.Root.layout() if j.Name == f"{side}_forearm")
        r = elbow.Keyframes[1].Rotation
        assert math.degrees(glm.angle(r)) == pytest.approx(90.0, abs=1e-3)
        assert np.array(glm.axis(r)) == pytest.approx([0.0, -sign, 0.0], abs=1e-6)


def _sto_rows(table) -> tuple[list[str], np.ndarray, list]:
    labels = list(table.getColumnLabels())
    times = np.array([table.getIndependentColumn()[i] for i in range(table.getNumRows())])
    return labels, times, [table.getRowAtIndex(i) for i in range(table.getNumRows())]


def test_opensense_tables_read_by_opensim(recording, recorded, tmp_path):
    assert main(["export", str(recording), "--opensim", str(tmp_path)]) == 0
    q_table = opensim.TimeSeriesTableQuaternion(str(tmp_path / "run_orientations.sto"))
    labels, times, rows = _sto_rows(q_table)
    assert sorted(labels) == sorted(IMU_NAMES.values())
    assert q_table.getTableMetaDataAsString("DataRate") == "100.000000"
    ticks = sorted(recorded["ticks"])
    full = [t for t in ticks if len(recorded["ticks"][t]) == 7]
    assert len(rows) == len(ticks) - ticks.index(full[0])
    assert times == pytest.approx((np.array(ticks[ticks.index(full[0]):]) - full[0]) * 1e-6, abs=1e-9)
    worst = 0.0
    for i in range(0, len(rows), 25):
        t = ticks[ticks.index(full[0]) + i]
        for k, label in enumerate(labels):
            segment = next(s for s, n in IMU_NAMES.items() if n == label)
            q = rows[i].getElt(0, k)
            q_ground = [q.get(0), q.get(1), q.get(2), q.get(3)]
            for axis in np.eye(3):
                expected = nwu_to_opensim(rotate(recorded["ticks"][t][f"{segment}_sensor"], axis))
                worst = max(worst, float(np.linalg.norm(rotate(q_ground, axis) - expected)))
    assert worst < 1e-6, worst
    # Gravity: a still accelerometer reads +g along up; turned into OpenSim's ground it is +Y.
    acc = opensim.TimeSeriesTableVec3(str(tmp_path / "run_accelerometers.sto"))
    gyr = opensim.TimeSeriesTableVec3(str(tmp_path / "run_gyroscopes.sto"))
    assert list(acc.getColumnLabels()) == labels == list(gyr.getColumnLabels())
    assert acc.getNumRows() == gyr.getNumRows() == len(rows)
    still = [i for i, t in enumerate(times) if 0.5 <= t <= 1.5]  # the protocol's still phase (≥ 2 s)
    assert still
    for i in still:
        for k in range(len(labels)):
            a = acc.getRowAtIndex(i).getElt(0, k)
            q = rows[i].getElt(0, k)
            g = rotate([q.get(0), q.get(1), q.get(2), q.get(3)], [a.get(0), a.get(1), a.get(2)])
            assert g[1] == pytest.approx(9.81, abs=0.3) and abs(g[0]) < 0.6 and abs(g[2]) < 0.6, (labels[k], times[i], g)


def _upper_body_model(lengths: dict, heading_rad: float) -> opensim.Model:
    """An upper-body model of the recorded operator in OpenSim's conventions (X forward, Y up, Z
    right; its default pose: standing, arms hanging, the N-pose, facing ``heading_rad`` from
    north), its bodies named as OpenSense names IMUs (torso, humerus_r, radius_r, hand_r, ...):
    torso free in ground, ball shoulders, elbow flexion a pin about Z (positive: the forearm
    swings forward), forearm rotation a pin about the forearm's Y, ball wrists."""
    m = opensim.Model()
    m.setName("hapsuit_upper_body")
    zero = opensim.Vec3(0.0)

    def body(name: str) -> opensim.Body:
        b = opensim.Body(name, 1.0, zero, opensim.Inertia(0.01, 0.01, 0.01))
        m.addBody(b)
        return b

    def joint(kind, name: str, parent, p_parent, child, orient=zero, coords=()):
        j = kind(name, parent, p_parent, orient, child, zero, orient)
        for k, c in enumerate(coords):
            j.upd_coordinates(k).setName(c)
        m.addJoint(j)

    torso = body("torso")
    joint(opensim.FreeJoint, "ground_torso", m.getGround(), zero, torso)
    # The heading about OpenSim's Y (up) is the heading about NWU's z: both turn north to west.
    m.getJointSet().get("ground_torso").upd_coordinates(1).setDefaultValue(heading_rad)
    for side, sign in (("r", 1.0), ("l", -1.0)):
        humerus, ulna, radius, hand = (body(f"{n}_{side}") for n in ("humerus", "ulna", "radius", "hand"))
        joint(opensim.BallJoint, f"shoulder_{side}", torso, opensim.Vec3(0.0, 0.0, sign * lengths["shoulder_width_m"] / 2), humerus)
        joint(opensim.PinJoint, f"elbow_{side}", humerus, opensim.Vec3(0.0, -lengths["upperarm_length_m"], 0.0), ulna,
              coords=[f"elbow_flex_{side}"])
        joint(opensim.PinJoint, f"radioulnar_{side}", ulna, zero, radius, orient=opensim.Vec3(-math.pi / 2, 0.0, 0.0),
              coords=[f"pro_sup_{side}"])
        joint(opensim.BallJoint, f"wrist_{side}", radius, opensim.Vec3(0.0, -lengths["forearm_length_m"], 0.0), hand)
    m.finalizeConnections()
    return m


def test_opensense_imu_inverse_kinematics_gives_our_elbow_flexion(recording, recorded, tmp_path):
    """OpenSense on our tables: IMUPlacer over the live calibration's N-pose (the model's default
    pose, facing the operator's heading then: the placer takes the model's default pose as the
    bodies' orientations, and an operator facing elsewhere would turn every sensor's placement
    about the vertical, the elbow's axis with it), then IMUInverseKinematicsTool over the task;
    its elbow flexion against our θ4. The heading is the calibration's ψ: OpenSense's own
    heading correction (``base_imu_label``) needs a torso sensor axis pointing forward, and ours
    is mounted at any angle."""
    assert main(["export", str(recording), "--opensim", str(tmp_path)]) == 0
    opensim.Logger.setLevelString("warn")  # not a line per solved frame
    orientations = tmp_path / "run_orientations.sto"
    table = opensim.TimeSeriesTableQuaternion(str(orientations))
    t0_us = sorted(t for t in recorded["ticks"] if len(recorded["ticks"][t]) == 7)[0]
    n_pose = recorded["n_pose_us"]
    table.trim((n_pose[0] - t0_us) * 1e-6, (n_pose[1] - t0_us) * 1e-6)
    calibration = tmp_path / "n_pose_orientations.sto"
    opensim.STOFileAdapterQuaternion.write(table, str(calibration))
    model = tmp_path / "upper_body.osim"
    _upper_body_model(recorded["lengths"], recorded["calibration"]["heading_rad"]).printToXML(str(model))
    placer = opensim.IMUPlacer()
    placer.set_model_file(str(model))
    placer.set_orientation_file_for_calibration(str(calibration))
    placer.set_sensor_to_opensim_rotations(opensim.Vec3(0.0))  # our tables are in OpenSim's ground already
    placer.run(False)
    placed = tmp_path / "upper_body_placed.osim"
    placer.getCalibratedModel().printToXML(str(placed))
    task_us = recorded["task_us"]
    ik = opensim.IMUInverseKinematicsTool()
    ik.set_model_file(str(placed))
    ik.set_orientations_file(str(orientations))
    ik.set_sensor_to_opensim_rotations(opensim.Vec3(0.0))
    ik.set_time_range(0, (task_us[0] - t0_us) * 1e-6)
    ik.set_time_range(1, (task_us[1] - t0_us) * 1e-6)
    ik.set_results_directory(str(tmp_path / "ik"))
    ik.run(False)
    motion = opensim.TimeSeriesTable(str(tmp_path / "ik" / "ik_run_orientations.mot"))
    times = np.array(motion.getIndependentColumn())
    report = []
    for side in ("r", "l"):
        ik_deg = motion.getDependentColumn(f"elbow_flex_{side}").to_numpy()
        ours = recorded["arms"]["right" if side == "r" else "left"]
        pairs = [(ik_deg[i], math.degrees(ours[t][3])) for i, t in enumerate(np.round(times * 1e6).astype(int) + t0_us) if t in ours]
        d = np.array([a - b for a, b in pairs])
        rms = float(np.sqrt(np.mean(d ** 2)))
        span = float(np.ptp([b for _, b in pairs]))
        report.append(f"elbow_flex_{side}: {len(pairs)} instants, θ4 spans {span:.0f}°, OpenSense − ours RMS {rms:.1f}°, max {np.abs(d).max():.1f}°")
        assert len(pairs) > 100 and span > 20.0 and rms < 5.0, report[-1]
    print("OpenSense IMU IK: " + "; ".join(report))


def test_export_names_what_is_missing(tmp_path, capsys):
    def error(*args: str) -> str:
        rc = main(["export", *args])
        return f"{rc} " + capsys.readouterr().out.replace("\n", "")

    # A name long enough that an 80-column wrap would fall inside the message: errors are not wrapped.
    folder = tmp_path / ("processed_" + "x" * 70)
    folder.mkdir()
    assert error(str(folder)).startswith("2 ") and "give at least one format" in error(str(folder))
    assert "arms.csv: missing" in error(str(folder), "--bvh", str(tmp_path / "x.bvh"))
    (folder / "arms.csv").write_text("t_us,side,wx,wy,wz,q1,q2,q3,q4,q5,q6,q7\n0,left,0,0,0,0,0,0,0,0,0,0\n")
    assert "session.toml: missing" in error(str(folder), "--bvh", str(tmp_path / "x.bvh"))
    (folder / "session.toml").write_text(SESSION_TOML)
    assert "no sensor orientations" in error(str(folder), "--opensim", str(tmp_path / "os"))
    assert "--session needs a recording" in error(str(folder), "--session", str(tmp_path / "s"))
    assert "fewer than two instants" in error(str(folder), "--bvh", str(tmp_path / "x.bvh"))
    assert not (tmp_path / "x.bvh").exists()
