"""The skill's arm driver on MuJoCo's Baxter: commands within the robot's own speed (the URDF's
velocity limits × its speed ratio), a path too fast for it slowed but not bent, and a grasped ball
carried without creeping out of the grip (the causes of the skill's misplaced balls)."""

from __future__ import annotations

import numpy as np

from hapsuit.pbd.execute import ArmDriver
from hapsuit.pbd.scripted import GRASP_HEIGHT_M, R_DOWN
from hapsuit.robots.mujoco import MujocoRobot
from hapsuit.robots.mujoco_model import GRIPPER, TABLE


class CommandLog(MujocoRobot):
    def __init__(self, **kw):
        super().__init__(**kw)
        self.q_commands = []

    def command_joints(self, side, q_rad):
        self.q_commands.append(np.array(q_rad))
        super().command_joints(side, q_rad)


def test_a_path_too_fast_for_the_robot_is_slowed_within_its_speed_and_keeps_its_shape():
    robot = CommandLog()
    drv = ArmDriver(robot, "right", R_DOWN)
    a, b = np.array([0.70, -0.45, 0.0]), np.array([0.70, -0.15, 0.0])
    drv.follow(np.array([a]))  # to the start
    robot.q_commands.clear()
    t0, hand = drv.t_s, []
    drv.on_tick = lambda: hand.append(drv.hand_m())
    path = a + np.linspace(0, 1, 31)[:, None] * (b - a)  # 30 cm in 0.3 s: 1 m/s asked
    end_error_m = drv.follow(path)
    step = np.abs(np.diff(np.array(robot.q_commands), axis=0)).max(axis=0)
    assert np.all(step <= drv.model.limits.velocity * robot.speed_ratio * drv.dt_s * (1 + 1e-9))
    assert drv.t_s - t0 > 0.6  # slowed to what the robot can do
    assert end_error_m < 0.005
    # along the line, not across it: off the straight line by less than 1 cm all the way
    h = np.array(hand)
    u = (b - a) / np.linalg.norm(b - a)
    off = (h - a) - ((h - a) @ u)[:, None] * u
    assert np.linalg.norm(off, axis=1).max() < 0.01


def test_a_gripped_ball_stays_in_the_grip_while_carried():
    xy = (0.75, -0.40)
    robot = MujocoRobot(objects=[("tennis_ball", *xy)])
    drv = ArmDriver(robot, "right", R_DOWN)
    o, up = np.array([*xy, TABLE.top_z_m]), np.array([0, 0, 1.0])
    drv.follow(np.array([o + 0.15 * up]))
    drv.follow(o + np.linspace(0.15, GRASP_HEIGHT_M, 60)[:, None] * up)
    drv.gripper(GRIPPER.closed_opening_m)
    drv.hold_until(o + GRASP_HEIGHT_M * up, lambda: False, 1.0)
    drv.follow(o + np.linspace(GRASP_HEIGHT_M, 0.20, 60)[:, None] * up)
    z0 = (robot.object_position_m("tennis_ball") - drv.hand_m())[2]
    drv.hold_until(o + 0.20 * up, lambda: False, 8.0)  # carried 8 s
    z1 = (robot.object_position_m("tennis_ball") - drv.hand_m())[2]
    assert abs(z1 - z0) < 0.002  # it dropped out after ~5 s when MuJoCo's soft friction let it creep
    assert robot.object_position_m("tennis_ball")[2] > TABLE.top_z_m + 0.15
