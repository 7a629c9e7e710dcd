"""hapsuit pbd extract: a recording written with the pipeline's recorder, with a known grasp and
release, is cut into its phases at the right instants, and the hand's path is expressed in the
object's and the target's frames."""

from __future__ import annotations

import numpy as np
import pytest

from hapsuit import _core
from hapsuit.cli import main
from hapsuit.pbd import PHASES
from hapsuit.pbd.demos import Demo
from hapsuit.pbd.extract import extract
from hapsuit.robots.model import BAXTER_NEUTRAL_Q_RAD, RobotModel
from hapsuit.robots.mujoco_model import GRIPPER, TABLE

T0_US = 1_700_000_000_000_000
DT_S = 0.01
CLOSE_AT_S, CONTACT_AT_S, RELEASE_AT_S, END_S = 2.0, 2.17, 5.03, 7.0
BALL_M = 0.067


def gripper_at(t: float) -> tuple[float, float]:
    """(opening [m], force [N]) of a gripper that closes at CLOSE_AT_S, touches a 67 mm ball at
    CONTACT_AT_S, squeezes it at 20 N (the force rising over 30 ms) and lets go at RELEASE_AT_S."""
    open_m = GRIPPER.closed_opening_m + GRIPPER.stroke_m
    if t < CLOSE_AT_S:
        return open_m, 0.0
    if t < CONTACT_AT_S:
        return open_m - (open_m - BALL_M) * (t - CLOSE_AT_S) / (CONTACT_AT_S - CLOSE_AT_S), 3.0  # friction
    if t < RELEASE_AT_S:
        return BALL_M - 0.001, 20.0 * min(1.0, (t - CONTACT_AT_S) / 0.03)
    return min(open_m, BALL_M + GRIPPER.speed_m_s * (t - RELEASE_AT_S)), 0.0


def write_recording(path, side="right", lead_s=0.0):
    """The task from 0 to END_S; with ``lead_s``, that long before it as a live recording has
    (the calibration: the robot at rest, the arm not engaged) and the arm's command
    (``/robot/<side>/command``) on every tick of the task."""
    model = RobotModel.baxter_arm(side)
    names = [f"{side}_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]
    rec = _core.Recorder(path)
    qs = []
    lead = int(round(lead_s / DT_S))
    for k in range(-lead, int(END_S / DT_S)):
        t = k * DT_S
        q = BAXTER_NEUTRAL_Q_RAD + np.array([0.3, 0.2, 0.0, -0.2, 0.0, 0.1, 0.0]) * np.sin(0.4 * t)
        opening, force = gripper_at(t)
        t_us = T0_US + (k + lead) * 10_000
        if k < 0:  # not engaged: at rest, open, nothing commanded
            rec.joint_state(f"/robot/{side}/joint_states", t_us, names, BAXTER_NEUTRAL_Q_RAD.tolist(), [0.0] * 7, [])
            rec.joint_state(f"/robot/{side}/gripper", t_us, ["gripper"], [opening], [], [0.0])
            continue
        if lead:
            rec.joint_state(f"/robot/{side}/command", t_us, names, q.tolist(), [], [])
        rec.joint_state(f"/robot/{side}/joint_states", t_us, names, q.tolist(), [0.0] * 7, [])
        rec.joint_state(f"/robot/{side}/gripper", t_us, ["gripper"], [opening], [], [force])
        if abs(t - CLOSE_AT_S) < DT_S / 2 or abs(t - RELEASE_AT_S) < DT_S / 2:
            cmd = GRIPPER.closed_opening_m if t < RELEASE_AT_S else GRIPPER.closed_opening_m + GRIPPER.stroke_m
            rec.joint_state(f"/robot/{side}/gripper_command", t_us, ["gripper"], [cmd], [], [])
        # the other arm idles with its gripper open
        rec.joint_state("/robot/left/joint_states", t_us, names, BAXTER_NEUTRAL_Q_RAD.tolist(), [0.0] * 7, [])
        rec.joint_state("/robot/left/gripper", t_us, ["gripper"], [0.084], [], [0.0])
        qs.append(q)
    return rec.finish(), model, np.array(qs)


def test_grasp_and_release_are_found_within_50_ms(tmp_path):
    path, model, qs = write_recording(tmp_path / "teleop.mcap")
    demo = extract(path)
    assert demo.side == "right"  # the arm that held the force
    assert abs(demo.grasp_t_s - CONTACT_AT_S) < 0.05
    assert abs(demo.release_t_s - RELEASE_AT_S) < 0.05
    t = demo.t_s
    # the grasp phase begins where the fingers start closing, the retreat once they are open again
    assert abs(t[demo.bounds[1]] - CLOSE_AT_S) < 0.05
    open_again_s = RELEASE_AT_S + (GRIPPER.closed_opening_m + GRIPPER.stroke_m - BALL_M) / GRIPPER.speed_m_s
    assert abs(t[demo.bounds[4]] - open_again_s) < 0.05
    assert demo.holding_force_n == pytest.approx(20.0)
    # the hand: forward kinematics of the recorded joints; the object where it was grasped
    i = demo.bounds[2]
    assert np.allclose(demo.p_hand_base_m[i], model.fk(qs[i])[:3, 3], atol=1e-12)
    assert np.allclose(demo.p_object_base_m, [*demo.p_hand_base_m[i, :2], TABLE.top_z_m])
    approach = demo.phase_path_m("approach")
    assert np.allclose(approach[-1] + demo.p_object_base_m, demo.p_hand_base_m[demo.bounds[1] - 1])
    transport = demo.phase_path_m("transport")
    assert np.allclose(transport[-1][:2], 0.0, atol=1e-12)  # ends over the target
    assert demo.gripper_command_m[0] == pytest.approx(demo.gripper_opening_m[0])  # no command yet: as measured
    assert demo.gripper_command_m[demo.bounds[2]] == pytest.approx(GRIPPER.closed_opening_m)


def test_a_live_recording_s_calibration_before_the_first_arm_command_is_not_in_the_demo(tmp_path):
    path, model, qs = write_recording(tmp_path / "live.mcap", lead_s=3.0)
    demo = extract(path)
    assert len(demo.t_s) == len(qs) and demo.t_s[0] == 0.0  # from the first command on
    assert np.allclose(demo.p_hand_base_m[0], model.fk(qs[0])[:3, 3], atol=1e-12)
    assert abs(demo.grasp_t_s - CONTACT_AT_S) < 0.05 and abs(demo.release_t_s - RELEASE_AT_S) < 0.05
    assert abs(demo.t_s[demo.bounds[1]] - CLOSE_AT_S) < 0.05  # the approach is the task's, not 3 s at rest


def test_the_demo_file_round_trips_and_the_command_writes_one_per_recording(tmp_path):
    path, _, _ = write_recording(tmp_path / "teleop.mcap")
    assert main(["pbd", "extract", str(path), "--out", str(tmp_path / "demos")]) == 0
    demo = Demo.load(tmp_path / "demos" / "teleop.npz")
    again = extract(path)
    assert demo.bounds == again.bounds and demo.side == "right"
    for name in PHASES:
        assert np.array_equal(demo.phase_path_m(name), again.phase_path_m(name))
    assert np.array_equal(demo.gripper_force_n, again.gripper_force_n)


def test_a_recording_without_a_grasp_is_refused_with_its_name(tmp_path):
    rec = _core.Recorder(tmp_path / "idle.mcap")
    for k in range(50):
        rec.joint_state("/robot/right/joint_states", T0_US + k * 10_000, ["right_s0"] * 7,
                        BAXTER_NEUTRAL_Q_RAD.tolist(), [], [])
        rec.joint_state("/robot/right/gripper", T0_US + k * 10_000, ["gripper"], [0.084], [], [0.0])
    path = rec.finish()
    with pytest.raises(ValueError, match="idle.mcap: the gripper never holds"):
        extract(path, side="right")
    assert main(["pbd", "extract", str(path), "--out", str(tmp_path / "d"), "--side", "right"]) == 2
