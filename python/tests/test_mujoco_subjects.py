"""The MuJoCo subjects (python/hapsuit/mujoco_body): the body's joints are SPEC's θ, MuJoCo's
sensors read what physics says, the truth is the body's, the MPU-9250 model clips and times its
readings, the split keeps the report subjects out of tuning, and the sweep runs with the
reference peer in its band. Sessions are short (an 8 s task) to keep this under a minute."""

from __future__ import annotations

import copy

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from hapsuit import _core  # noqa: E402
from hapsuit.mujoco_body import motion, session  # noqa: E402
from hapsuit.mujoco_body.body import FEATURES, draw_body  # noqa: E402
from hapsuit.mujoco_body.mjcf import TIMESTEP_S, build_mjcf  # noqa: E402
from hapsuit.mujoco_body.population import REPORT_SUBJECTS, TUNING_SUBJECTS, Draw, check_tuning, load, subject_rng  # noqa: E402

FIELD_UT = np.array([20.0, 0.0, -45.0])


def quat_mat(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_the_split_is_fixed_disjoint_and_guarded():
    assert set(TUNING_SUBJECTS) | set(REPORT_SUBJECTS) == set(range(30))
    assert not set(TUNING_SUBJECTS) & set(REPORT_SUBJECTS)
    check_tuning(TUNING_SUBJECTS)
    with pytest.raises(ValueError, match="report subjects"):
        check_tuning([3, 25])


def test_a_subject_is_drawn_from_its_number_alone():
    pop = load()
    a, b = draw_body(pop, 7), draw_body(pop, 7)
    assert a.upperarm_length_m == b.upperarm_length_m and a.arms["left"].carrying_angle_rad == b.arms["left"].carrying_angle_rad
    assert draw_body(pop, 8).upperarm_length_m != a.upperarm_length_m


def test_the_joints_are_spec_theta_when_the_extras_are_off():
    """Girdle, carrying angle and axis offset at zero: MuJoCo's kinematics of random joint values
    give the wrist and the segments' orientations of SPEC's DH chain (the core's)."""
    pop = copy.deepcopy(load())
    pop["elbow"]["carrying_angle_deg"] = 0.0
    pop["forearm"]["wrist_axis_offset_m"] = 0.0
    body = draw_body(pop, 4)
    model = mujoco.MjModel.from_xml_string(build_mjcf(body, pop, 0.7, FIELD_UT))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    home = {}
    for side in ("left", "right"):
        _, _, segs0 = _core.arm_forward_kinematics([0.0] * 7, side, body.upperarm_length_m, body.forearm_length_m)
        home[side] = [quat_mat(q) for q in segs0]
    for _ in range(20):
        for side in ("left", "right"):
            q = rng.uniform(-1.2, 1.2, 7)
            data.qpos[:] = 0
            for i, v in enumerate(q):
                data.qpos[model.joint(f"{side}_q{i + 1}").qposadr[0]] = v
            mujoco.mj_kinematics(model, data)
            p = side[0]
            wrist = data.site(f"{p}_wrist").xpos - data.site(f"{p}_shoulder").xpos
            r_torso = data.body("torso").xmat.reshape(3, 3)
            w_spec, _, segs = _core.arm_forward_kinematics(list(q), side, body.upperarm_length_m, body.forearm_length_m)
            assert np.allclose(r_torso.T @ wrist, w_spec, atol=1e-6)
            for name, spec_q, r_home in zip(("upperarm", "radius", "hand"), segs, home[side]):
                r_body = r_torso.T @ data.body(f"{side}_{name}").xmat.reshape(3, 3)
                assert np.allclose(r_body @ r_home, quat_mat(spec_q), atol=1e-6), (side, name)


def test_at_rest_the_accelerometer_reads_gravity_and_the_magnetometer_the_field():
    pop = load()
    body = draw_body(pop, 2)
    model = mujoco.MjModel.from_xml_string(build_mjcf(body, pop, 1.1, FIELD_UT))
    d = Draw(subject_rng(pop, 2, 1))
    prog = motion.program(body, pop, "reach", d, TIMESTEP_S, task_s=1.0)
    n = int(2.0 / TIMESTEP_S)   # the still phase
    prog.t_s = prog.t_s[:n]
    prog.q = {k: v[:n] for k, v in prog.q.items()}
    sd = session._run(model, prog, session._controls(model, body, prog, d))
    for s in body.straps:
        acc = session._sensor(model, sd, f"{s.name}_acc")[n // 2:]
        mag = session._sensor(model, sd, f"{s.name}_mag")[n // 2:]
        q = session._sensor(model, sd, f"{s.name}_q_world")[n // 2:]
        assert abs(np.linalg.norm(acc, axis=1).mean() - 9.81) < 0.05, s.name
        r = quat_mat(q[-1])
        assert np.allclose(acc[-1], r.T @ [0, 0, 9.81], atol=0.15), s.name
        assert np.allclose(mag[-1], r.T @ FIELD_UT, atol=1e-6), s.name


def test_the_mpu9250_model_clips_quantises_and_times_the_magnetometer():
    mpu = _core.Mpu9250(5, "paper", hard_iron_ut_min=10.0, hard_iron_ut_max=60.0, loss_rate=0.0, loss_bursts_per_min=0.0)
    assert 10.0 <= np.linalg.norm(mpu.hard_iron_ut) <= 60.0
    t = mpu.sample_instants(2.0)
    ak = mpu.ak8963_instants(2.0)
    assert 195 <= len(t) <= 200 and 195 <= len(ak) <= 200
    n = len(t)
    gyr = np.tile([10.0, 0.0, 0.0], (n, 1))      # far beyond ±250 °/s
    acc = np.tile([0.0, 0.0, 9.81], (n, 1))
    g, a, m = mpu.readings(t, gyr, acc, ak, np.tile(FIELD_UT, (len(ak), 1)))
    assert np.allclose(g[:, 0], mpu.device["gyro_range_rad_s"], rtol=1e-3)
    lsb = mpu.device["accel_range_m_s2"] / 32768
    assert np.allclose(a / lsb, np.round(a / lsb))
    fresh = np.isfinite(m).all(axis=1)
    # A reading is there when the AK8963 finished one within the sample period before it.
    expected = np.array([((ak <= ti) & (ak > ti - 10_000)).any() for ti in t])
    assert (fresh == expected).all() and fresh.mean() > 0.9
    assert np.allclose(m[fresh], m[fresh] / 0.6 // 1 * 0.6, atol=0.6)


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    root = tmp_path_factory.mktemp("mujoco")
    specs = [session.SessionSpec(0, "reach", "paper", 8.0), session.SessionSpec(0, "fast", "paper", 8.0),
             session.SessionSpec(0, "fast", "wide", 8.0), session.SessionSpec(0, "reach", "paper", 8.0, FEATURES)]
    return root, {s.name: (s, session.write(s, root)) for s in specs}


def _truth(folder):
    return np.genfromtxt(folder / "truth.csv", delimiter=",", names=True, dtype=None, encoding=None)


def _phase(folder, name):
    import tomllib

    for p in tomllib.loads((folder / "session.toml").read_text())["phase"]:
        if p["name"] == name:
            return p["start_us"], p["end_us"]
    raise KeyError(name)


def test_the_truth_is_the_bodys_wrist_from_its_n_pose_shoulder(sessions):
    """In the N-pose the truth wrist is MuJoCo's kinematics of the true joint values (the girdle
    near rest); in the T- and F-poses the true joints are the poses' within a few degrees."""
    root, made = sessions
    spec, folder = made["reach-paper-s00-task8s"]
    pop = load()
    body = draw_body(pop, 0)
    model = mujoco.MjModel.from_xml_string((folder / "model.xml").read_text())
    data = mujoco.MjData(model)
    tr = _truth(folder)
    a, b = _phase(folder, "N")
    for side in ("left", "right"):
        rows = tr[(tr["t_us"] >= a) & (tr["t_us"] <= b) & (tr["side"] == side)]
        row = rows[len(rows) // 2]
        data.qpos[:] = 0
        for i in range(7):
            data.qpos[model.joint(f"{side}_q{i + 1}").qposadr[0]] = row[f"q{i + 1}"]
        mujoco.mj_kinematics(model, data)
        p = side[0]
        r_torso = data.body("torso").xmat.reshape(3, 3)
        fk = r_torso.T @ (data.site(f"{p}_wrist").xpos - data.site(f"{p}_shoulder").xpos)
        w = np.array([row["wx"], row["wy"], row["wz"]])
        assert np.linalg.norm(w - fk) < 0.01, (side, w, fk)
        # Straight down but for the carrying angle's lateral offset and the pose's errors.
        l = body.upperarm_length_m + body.forearm_length_m
        assert abs(w[2] + l) < 0.03 and abs(w[0]) < 0.08, w
    for pose, joint, value in (("T", "q1", np.pi / 2), ("F", "q3", np.pi / 2)):
        a, b = _phase(folder, pose)
        for side, sign in (("left", 1.0), ("right", -1.0 if pose == "T" else 1.0)):
            q = tr[(tr["t_us"] >= a) & (tr["t_us"] <= b) & (tr["side"] == side)][joint]
            assert abs(q.mean() - sign * value) < np.radians(12), (pose, side, np.degrees(q.mean()))


def test_fast_sessions_saturate_with_the_papers_ranges_and_not_the_wide_ones(sessions):
    import json

    root, made = sessions
    sat = {name: json.loads((folder / "generator.json").read_text())["saturated"] for name, (_, folder) in made.items()}
    arm = ("lfa", "lha", "rfa", "rha")
    assert np.mean([sat["fast-paper-s00-task8s"][k] for k in arm]) > 0.03
    assert max(sat["fast-wide-s00-task8s"][k] for k in arm) < 0.01
    assert max(sat["reach-paper-s00-task8s"].values()) < 0.01


def test_a_session_is_kept_when_its_hash_is_unchanged(sessions):
    root, made = sessions
    spec, folder = made["reach-paper-s00-task8s"]
    before = (folder / "imu.csv").stat().st_mtime_ns
    assert session.write(spec, root) == folder
    assert (folder / "imu.csv").stat().st_mtime_ns == before


def test_the_sweep_scores_the_reference_within_its_band(sessions):
    """The reference (VQF 9D + sphere fit + the same poses) is within a few centimetres of the
    ideal-orientation floor on a calm session, and a failing method is a row, not a crash."""
    from hapsuit import arms_sweep

    root, made = sessions
    spec, folder = made["reach-paper-s00-task8s"]
    scores = arms_sweep.run([(folder, spec)], ("vqf", "ideal", "hapsuit"), root / "_processed", jobs=1,
                            max_pose_misfit_deg=40.0)
    by = {s.method: s for s in scores}
    assert not by["ideal"].error and not by["vqf"].error, (by["ideal"].error, by["vqf"].error)
    assert by["vqf"].wrist_rms_m < by["ideal"].wrist_rms_m + 0.03
    assert by["ideal"].wrist_rms_m < 0.15
    rows = arms_sweep.summarise(scores)
    assert {r["method"] for r in rows} == {"vqf", "ideal", "hapsuit"}
    assert all(r["sessions"] == 1 for r in rows)


def test_without_what_specs_model_lacks_the_ideal_orientations_give_the_truth(sessions):
    """The body with every extra taken away is SPEC's model: the boards' true orientations
    through the core's calibration and solver then give the truth's wrist and joints."""
    from hapsuit import arms_sweep

    root, made = sessions
    spec, folder = made["reach-paper-s00-task8s-without-" + "+".join(sorted(FEATURES))]
    s = arms_sweep.run([(folder, spec)], ("ideal",), root / "_processed", jobs=1)[0]
    assert not s.error, s.error
    assert s.wrist_rms_m < 0.01 and np.degrees(s.joint_rmse_rad) < 1.5, (s.wrist_rms_m, np.degrees(s.joint_rmse_rad))


def test_the_functional_geometry_lowers_the_floor_of_the_ideal_orientations(sessions):
    """With the boards' true orientations, the segment vectors learnt from the warm-up (and the
    girdle's rhythm) put the wrist within a few centimetres of the truth where SPEC's straight
    segments on the three-pose mountings leave 6-10 cm (docs/mujoco-subjects.md), and the
    upper arm's fitted length is the body's within 3 cm."""
    import tomllib

    from hapsuit import arms_sweep

    root, made = sessions
    spec, folder = made["reach-paper-s00-task8s"]
    score = {g: arms_sweep.run([(folder, spec)], ("ideal",), root / f"_processed_{g}", jobs=1, geometry=g)[0]
             for g in ("poses", "functional")}
    assert not score["poses"].error and not score["functional"].error
    assert score["functional"].wrist_rms_m < 0.03, score["functional"].wrist_rms_m
    assert score["functional"].wrist_rms_m < 0.5 * score["poses"].wrist_rms_m, (score["functional"], score["poses"])
    tracks = {}
    for line in (folder / "truth_sensors.csv").read_text().splitlines()[1:]:
        p = line.split(",")
        tracks.setdefault(p[1], []).append([float(x) for x in (p[0], *p[2:])])
    arrays = {n: (np.array(r)[:, 0].astype(np.int64), np.ascontiguousarray(np.array(r)[:, 1:5])) for n, r in tracks.items()}
    r = _core.arms_from_orientations((folder / "session.toml").read_text(), arrays, 100.0, None,
                                     (folder / "imu.csv").read_bytes(), "functional")
    length = tomllib.loads((folder / "session.toml").read_text())["subject"]["upperarm_length_m"]
    for side in ("left", "right"):
        v = r["arm_vectors"][side]
        assert abs(np.linalg.norm(v["upperarm_sensor_m"]) - length) < 0.03, (side, v)
        assert len(v["girdle_gains"]) == 3


def test_the_torso_heading_is_right_through_the_poses_though_it_only_turned_round(sessions):
    """The torso turns round in the warm-up and faces forward otherwise: its whole-session
    hard-iron fit is trusted by the readings' coverage (or, untrusted, still gives the online
    calibration its start), so its orientation in the poses is within a few degrees of the
    truth (it was 30-57° off when the fit was judged by its time-weighted scatter and dropped)."""
    root, made = sessions
    spec, folder = made["reach-paper-s00-task8s"]
    r = _core.process((folder / "session.toml").read_text(), (folder / "imu.csv").read_bytes(), "hapsuit", {}, 100.0,
                      None, False, 180.0, None, "poses")
    t_est, q_est = (np.asarray(a) for a in r["tracks"]["torso"])
    truth = [line.split(",") for line in (folder / "truth_sensors.csv").read_text().splitlines()[1:]]
    truth = np.array([[float(x) for x in (p[0], *p[2:])] for p in truth if p[1] == "torso"])
    for pose in ("N", "T", "F"):
        a, b = _phase(folder, pose)
        inside = (truth[:, 0] >= a) & (truth[:, 0] <= b)
        k = np.clip(np.searchsorted(t_est, truth[inside, 0]), 0, len(t_est) - 1)
        dot = np.abs((q_est[k] * truth[inside, 1:5]).sum(axis=1))
        err_deg = np.degrees(2 * np.arccos(np.clip(dot, 0, 1)))
        assert np.median(err_deg) < 4.0, (pose, np.median(err_deg))
