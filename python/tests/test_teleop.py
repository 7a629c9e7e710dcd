"""`hapsuit teleop` on a circle-drawing session (the paper's Fig. 13) made from the SPEC arm model,
until the arm-capture part's processed sessions are available."""

import math

import numpy as np
import pytest

from hapsuit import _core
from hapsuit.cli import main
from hapsuit.robots.sim import SimRobot
from hapsuit.teleop import run_teleop
from hapsuit.processed_session import read_processed_session

LENGTHS = (0.30, 0.26, 0.18)
PERIOD_S = 4.0


def circle_q(t):
    """The left arm swings round a cone (abduction and flexion in quadrature, the abduction larger
    as it turns about the forward axis): the hand draws a circle in front of the shoulder."""
    w = 2 * math.pi * t / PERIOD_S
    return [0.35 * math.cos(w), 0.0, 1.0 + 0.15 * math.sin(w), 0.4, 0.0, 0.0, 0.0]


def write_circle_session(folder, seconds=8.0, rate_hz=50.0, pinch=True):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "session.toml").write_text(
        'format = "hapsuit-session/1"\n[subject]\nupperarm_length_m = 0.30\nforearm_length_m = 0.26\n'
        'hand_length_m = 0.18\nshoulder_width_m = 0.36\n[sensors]\ntorso = "torso"\nlua = "left_upperarm"\n'
        f'[[phase]]\nname = "task"\nstart_us = 0\nend_us = {int(seconds * 1e6)}\n'
    )
    lines = ["t_us,side,wx,wy,wz,q1,q2,q3,q4,q5,q6,q7"]
    pinch_lines = ["t_us,side,x_f"]
    for k in range(int(seconds * rate_hz) + 1):
        t = k / rate_hz
        t_us = int(round(t * 1e6))
        for side in ("left", "right"):
            # SPEC: both arms' frames 0 have the same axes; θ1 is abduction on the left and
            # adduction on the right, so the right arm's mirror image negates θ1.
            q = circle_q(t)
            if side == "right":
                q[0] = -q[0]
            wrist = np.array(_core.arm_forward_kinematics(q, side, *LENGTHS)[0])
            lines.append(f"{t_us},{side}," + ",".join(f"{v:.6f}" for v in list(wrist) + q))
        closing = 0.08 - 0.05 * min(1.0, max(0.0, (t - 2.0) / 2.0))
        pinch_lines.append(f"{t_us},left,{closing:.5f}")
    (folder / "arms.csv").write_text("\n".join(lines) + "\n")
    if pinch:
        (folder / "pinch.csv").write_text("\n".join(pinch_lines) + "\n")
    return folder


@pytest.fixture(scope="module")
def circle(tmp_path_factory):
    return write_circle_session(tmp_path_factory.mktemp("teleop") / "circle")


def test_the_robot_draws_the_circle_scaled(circle):
    session = read_processed_session(circle)
    result = run_teleop(session, SimRobot())
    left = result.arms["left"]
    target, tip = np.array(left.target_m), np.array(left.tip_m)
    # One period later the target is back where it was: a closed figure, scaled from the hand's.
    n_period = int(PERIOD_S * 100)
    assert np.linalg.norm(target[n_period] - target[0]) < 1e-3
    hand = np.array([_core.hand_pose_shoulder_torso(*LENGTHS, session.arms["left"].wrist_m[k].tolist(),
                                                    session.arms["left"].q_rad[k].tolist())[:3, 3] for k in range(200)])
    mapper = _core.ArmMapper(_core.RobotModel(open_urdf(), "base", "left_gripper", [0, 0, 0.1327]), *LENGTHS, -0.25)
    extent_hand = np.ptp(hand, axis=0).max()
    extent_target = np.ptp(target[:400], axis=0).max()
    assert extent_target == pytest.approx(mapper.scale * extent_hand, rel=0.05)
    # The end effector follows the target with a lag of the servo's order, not more.
    err = np.linalg.norm(tip - target, axis=1)
    assert np.sqrt(np.mean(err ** 2)) < 0.05 and err.max() < 0.1
    # Limits: only a few velocity-bound steps while the posture pull settles at the start.
    assert result.safety_shortened == 0 and left.limit_hits < 0.02 * len(left.t_s)
    # The operator closed their left fingers: the gripper closed on nothing, so little is felt.
    assert min(left.grip_force_n) == 0.0 and max(abs(f) for f in left.finger_force_n) < 2.0


def open_urdf():
    from hapsuit.robots.model import baxter_urdf_path
    return baxter_urdf_path().read_text()


def test_cli_prints_the_figures_and_plots_fig13(circle, tmp_path, capsys):
    plot = tmp_path / "fig13.png"
    assert main(["teleop", str(circle), "--robot", "sim", "--plot", str(plot), "--method", "paper",
                 "--objects", "glass@0.9,0.0"]) == 0
    out = capsys.readouterr().out
    assert "[mm]" in out and "left" in out and "object glass" in out
    assert plot.stat().st_size > 20_000 and plot.read_bytes()[:4] == b"\x89PNG"


def test_cli_refuses_unstable_haptic_gains(circle, capsys):
    assert main(["teleop", str(circle), "--k-h", "20000"]) == 2  # above 2(b − |B_h|)/T = 9400 N/m on spec/pinch_device.toml's device
    out = capsys.readouterr().out
    assert "not passive" in out and "K_h" in out


def test_bad_rows_are_named(tmp_path):
    folder = write_circle_session(tmp_path / "bad", seconds=0.2, pinch=False)
    rows = (folder / "arms.csv").read_text().splitlines()
    rows[3] = rows[3].replace(rows[3].split(",")[5], "abc", 1)
    (folder / "arms.csv").write_text("\n".join(rows) + "\n")
    with pytest.raises(ValueError, match=r"arms.csv.*line 4.*q1.*abc"):
        read_processed_session(folder)
    (folder / "arms.csv").write_text("t_us,side,wx\n")
    with pytest.raises(ValueError, match="wy.*missing from the header"):
        read_processed_session(folder)
    write_circle_session(folder, seconds=0.2)
    (folder / "pinch.csv").write_text("t_us,side,x_f\n0,left,-0.01\n")
    with pytest.raises(ValueError, match=r"pinch.csv, line 2, field x_f: a finger distance cannot be negative"):
        read_processed_session(folder)


def test_sim_backend_holds_and_clamps():
    robot = SimRobot()
    assert robot.sides() == ["left", "right"]
    robot.command_joints("left", [5.0, 0, 0, 0, 0, 0, 0])
    assert robot.clamped_commands == 1
    robot.advance(0.2)
    robot.hold("left")
    q_held = robot.read_state().arms["left"].q_rad
    robot.advance(0.5)
    np.testing.assert_allclose(robot.read_state().arms["left"].q_rad, q_held, atol=1e-12)
    assert robot.read_state().t_us == 700_000
    with pytest.raises(ValueError, match="unknown object 'anvil'"):
        robot.add_object("anvil", 0.5, 0.0)
