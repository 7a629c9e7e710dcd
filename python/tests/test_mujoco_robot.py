"""Baxter in MuJoCo (hapsuit.robots.mujoco): its kinematics are the URDF's as the core reads them,
a held object stays in the gripper with contact forces that carry its weight by friction, and the
back end moves as Baxter's position mode does (speed ratio, limits, e-stop)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hapsuit.robots.model import BAXTER_FINGERTIP_PAST_GRIPPER_M, RobotModel, baxter_urdf_path
from hapsuit.robots.mujoco import MujocoRobot
from hapsuit.robots.mujoco_model import GRIPPER, OBJECTS, SIDES

G_M_S2 = 9.81


@pytest.fixture(scope="module")
def robot() -> MujocoRobot:
    return MujocoRobot()


@pytest.mark.parametrize("side", SIDES)
def test_forward_kinematics_equal_the_cores_on_the_same_urdf(robot, side):
    """The gripper frame in MuJoCo and in the core's URDF chain, at random joints within the
    limits, within 1e-6 m and 1e-6 rad."""
    rng = np.random.default_rng(7)
    core = RobotModel.from_urdf(baxter_urdf_path(), "base", f"{side}_gripper")
    lo, hi = core.limits.lower, core.limits.upper
    m, d = robot.model, mujoco.MjData(robot.model)
    for _ in range(25):
        q = rng.uniform(lo, hi)
        d.qpos[robot._qadr[side]] = q
        mujoco.mj_kinematics(m, d)
        T = core.fk(q)
        body = d.body(f"{side}_gripper")
        assert np.max(np.abs(body.xpos - T[:3, 3])) < 1e-6
        assert np.max(np.abs(body.xmat.reshape(3, 3) - T[:3, :3])) < 1e-6


def test_the_left_gripper_at_zero_is_the_reference_pose(robot):
    """shared/robots/baxter/README.md: left_gripper at q = 0 is (0.815139, 1.010142, 0.320976)."""
    d = mujoco.MjData(robot.model)
    mujoco.mj_kinematics(robot.model, d)
    assert np.allclose(d.body("left_gripper").xpos, [0.815139, 1.010142, 0.320976], atol=1e-6)


def contact_forces_on(robot: MujocoRobot, body_name: str) -> tuple[float, np.ndarray]:
    """Sum of the normal forces on a body's contacts [N], and the net contact force on it [N, world]."""
    m, d = robot.model, robot.data
    bid = m.body(body_name).id
    normal, net = 0.0, np.zeros(3)
    for i in range(d.ncon):
        c = d.contact[i]
        b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
        if bid not in (b1, b2):
            continue
        f = np.zeros(6)
        mujoco.mj_contactForce(m, d, i, f)  # in the contact frame: normal first; on geom2 from geom1
        net += (1.0 if b2 == bid else -1.0) * (c.frame.reshape(3, 3).T @ f[:3])
        normal += f[0]
    return normal, net


def squeeze_held(name: str, holding_force_n: float, seconds: float = 1.5) -> tuple[MujocoRobot, float]:
    """``name`` squeezed between the right gripper's pads (gripper pointing down, off the table:
    only the pads can hold it) by a closing command with ``holding_force_n``, the fingers starting
    at the object so it does not fall while they close; the robot and how far the object slipped
    [m] in the gripper over the last second."""
    o = OBJECTS[name]
    robot = MujocoRobot(objects=[(name, 0.3, 0.0)])
    m, d = robot.model, robot.data
    grip = d.body("right_gripper")
    R = grip.xmat.reshape(3, 3).copy()
    tip = grip.xpos + R[:, 2] * BAXTER_FINGERTIP_PAST_GRIPPER_M
    adr = m.joint(f"{name}_free").qposadr[0]
    d.qpos[adr:adr + 3] = tip - 0.035 * R[:, 2]
    d.qpos[adr + 3:adr + 7] = [1, 0, 0, 0]
    touching = (2 * o.radius_m - GRIPPER.closed_opening_m) / 2
    d.qpos[robot._finger_q["right"]] = touching
    robot._finger_ctrl["right"] = touching
    robot.command_gripper_holding("right", 0.0, holding_force_n)
    robot.advance(seconds - 1.0)
    start = R.T @ (d.body(name).xpos - grip.xpos)
    robot.advance(1.0)
    return robot, float(np.linalg.norm(R.T @ (d.body(name).xpos - grip.xpos) - start))


@pytest.mark.parametrize("name", list(OBJECTS))
def test_a_held_object_stays_and_its_weight_is_carried_by_friction(name):
    """Each object squeezed between the right gripper's pads, gripper pointing down, gravity on: it
    stays put (< 5 mm over 1 s), the contacts carry exactly its weight, the normal force is what
    friction needs (μ·N ≥ m·g), and the gripper's motor estimate is the force on each pad."""
    o = OBJECTS[name]
    robot, slip_m = squeeze_held(name, float("inf"))  # the gripper's largest force
    assert slip_m < 0.005, f"{name} slipped {slip_m * 1000:.1f} mm in 1 s"
    normal_n, net_n = contact_forces_on(robot, name)
    weight_n = o.mass_kg * G_M_S2
    assert net_n[2] == pytest.approx(weight_n, rel=0.02)
    assert np.hypot(net_n[0], net_n[1]) < 0.02 * weight_n
    mu = min(o.friction, GRIPPER.friction[0])
    assert mu * normal_n >= weight_n
    assert robot.gripper_force_n("right") == pytest.approx(normal_n / 2, rel=0.05)
    assert robot.gripper_force_n("right") <= GRIPPER.max_force_n + 1e-9


@pytest.mark.parametrize("holding_n", [4.0, 12.0])
def test_the_holding_force_is_the_grips_force(holding_n):
    """Closing on the bottle with a holding force: the squeeze on each pad, and the motor's
    estimate, are that force (not the gripper's 35 N), and the bottle is held by it."""
    robot, slip_m = squeeze_held("small_plastic_bottle", holding_n)
    normal_n, _ = contact_forces_on(robot, "small_plastic_bottle")
    assert normal_n / 2 == pytest.approx(holding_n, rel=0.03)
    assert robot.gripper_force_n("right") == pytest.approx(holding_n, rel=0.03)
    assert robot.holding_force_n("right") == holding_n
    assert slip_m < 0.005, f"slipped {slip_m * 1000:.1f} mm in 1 s"
    # The contact truth (for the haptic evaluation): the push on each pad; none on the other side.
    assert robot.gripper_contact_truth_n("right") == pytest.approx(normal_n / 2, rel=1e-9)
    assert robot.gripper_contact_truth_n("left") == 0.0


def test_a_holding_force_too_light_for_friction_lets_the_object_slip():
    """The bottle weighs 2.45 N; at 1 N on each pad the friction (MuJoCo takes the larger of the
    two coefficients, the pads' μ = 1) carries at most 2 N, and it slides out of the fingers (it
    holds from 2 N). Past the gripper's largest force the limit is that force."""
    robot, slip_m = squeeze_held("small_plastic_bottle", 1.0)
    assert slip_m > 0.02, f"held at 1 N: slipped only {slip_m * 1000:.1f} mm"
    robot.command_gripper_holding("right", 0.0, float("inf"))
    assert robot.holding_force_n("right") == GRIPPER.max_force_n
    with pytest.raises(ValueError, match="holding force"):
        robot.command_gripper_holding("right", 0.0, float("nan"))


def test_joints_move_at_the_speed_ratio_and_stop_at_the_target():
    robot = MujocoRobot(speed_ratio=0.3)
    q0 = robot.read_state().arms["right"].q_rad
    target = q0 + np.array([0.5, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0])
    robot.command_joints("right", target)
    robot.advance(0.5)
    vmax = RobotModel.baxter_arm("right").limits.velocity
    dq = robot.read_state().arms["right"].dq_rad_s  # on its way: at the speed ratio's limit
    assert dq[0] == pytest.approx(0.3 * vmax[0], rel=0.03)
    assert dq[3] == pytest.approx(0.3 * vmax[3], rel=0.03)
    robot.advance(1.5)
    assert np.max(np.abs(robot.read_state().arms["right"].q_rad - target)) < 1e-3
    left = robot.read_state().arms["left"].q_rad
    assert np.max(np.abs(left - q0)) < 1e-3  # the other arm held


def test_limits_hold_whatever_is_commanded():
    robot = MujocoRobot(speed_ratio=1.0)
    lim = RobotModel.baxter_arm("left").limits
    robot.command_joints("left", lim.upper + 1.0)
    robot.advance(4.0)
    q = robot.read_state().arms["left"].q_rad
    assert np.all(q <= lim.upper + 0.01) and robot.clamped_commands == 1
    with pytest.raises(ValueError, match="7 finite"):
        robot.command_joints("left", np.full(7, np.nan))
    with pytest.raises(ValueError, match="'left' or 'right'"):
        robot.command_joints("middle", np.zeros(7))


def test_the_estop_holds_both_arms_and_refuses_commands_until_enabled():
    robot = MujocoRobot(speed_ratio=1.0)
    q0 = robot.read_state().arms["right"].q_rad
    robot.command_joints("right", q0 + 0.5)
    robot.advance(0.1)
    robot.estop()
    stopped_at = robot.read_state().arms["right"].q_rad
    robot.command_joints("right", q0 - 0.5)
    robot.advance(1.0)
    assert np.max(np.abs(robot.read_state().arms["right"].q_rad - stopped_at)) < 0.02
    assert robot.refused_commands == 1 and not robot.read_state().arms["right"].enabled
    robot.enable()
    robot.command_joints("right", q0)
    robot.advance(2.0)
    assert np.max(np.abs(robot.read_state().arms["right"].q_rad - q0)) < 1e-3


def test_the_live_pipeline_drives_the_mujoco_world():
    """Through the PyO3 adapter as any Python back end: the pipeline moves the physics on by its
    own clock (``advance``) and, with no calibration, holds both arms where they are."""
    import os
    import time

    from hapsuit import _core
    from hapsuit.robots.model import read_urdf

    robot = MujocoRobot(objects=[("tennis_ball", 0.70, -0.70)])
    q0 = {s: robot.read_state().arms[s].q_rad for s in SIDES}
    ball0 = robot.object_position_m("tennis_ball")
    pipe = _core.LivePipeline(read_urdf(baxter_urdf_path()), os.urandom(32), port=0, clock_scale=2.0,
                              host="127.0.0.1", robot=robot)
    pipe.start(1.0)
    deadline = time.monotonic() + 60
    while pipe.running() and time.monotonic() < deadline:
        time.sleep(0.02)
    pipe.stop()
    s = pipe.snapshot()
    assert s["ticks"] >= 90 and s["hold"] == "no calibration yet"
    assert robot.data.time >= 0.9  # the world moved on with the pipeline's clock
    for side in SIDES:
        assert np.max(np.abs(robot.read_state().arms[side].q_rad - q0[side])) < 1e-3
        assert s["arms"][side]["gripper_opening_m"] == pytest.approx(robot.gripper_opening_m(side))
    assert np.allclose(robot.object_position_m("tennis_ball"), ball0, atol=1e-3)  # resting on the table
