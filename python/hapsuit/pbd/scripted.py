"""Scripted demonstrations in the MuJoCo world: a pick-and-place of the tennis ball over a box
between the object and the target, driven through the robot model's CLIK (hapsuit.pbd.execute's
ArmDriver) and recorded with the pipeline's recorder in the topics of a teleoperation recording
(spec/recording.md: ``/robot/<side>/joint_states``, ``gripper``, ``command``,
``gripper_command``), so ``hapsuit pbd extract`` reads them as it reads a teleoperation.

These are NOT simulated operators through the whole chain (suit → pipeline → robot): the hand's
path is a minimum-jerk interpolation through waypoints, not a person's motion.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hapsuit import _core
from hapsuit.pbd.execute import ArmDriver
from hapsuit.robots.mujoco import MujocoRobot
from hapsuit.robots.mujoco_model import GRIPPER, OBJECTS, TABLE

#: The hand pointing down, fingers closing along the base's y (fingertip frame in the base frame).
R_DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
#: The fingertips' height above the table at the grasp and the place [m]: below the ball's
#: centre (0.0335 m up), so the pads close around it.
GRASP_HEIGHT_M = 0.02
#: Heights above the table [m]: before descending to the object and after letting go.
ABOVE_M = 0.15
#: How high the hand carries the object over the obstacle [m above the table].
CLEARANCE_M = 0.28
#: Fixed recording start [µs, Unix]: recordings of the same demonstration are the same file.
T0_US = 1_700_000_000_000_000


def min_jerk(points: list[np.ndarray], speed_m_s: float, dt_s: float) -> np.ndarray:
    """Minimum-jerk segments through ``points`` at about ``speed_m_s``, sampled at ``dt_s``."""
    out = []
    for a, b in zip(points[:-1], points[1:]):
        n = max(2, int(np.linalg.norm(b - a) / speed_m_s / dt_s))
        s = np.linspace(0.0, 1.0, n)
        s = 10 * s**3 - 15 * s**4 + 6 * s**5
        out.append(a + s[:, None] * (b - a))
    return np.concatenate(out)


class _TickRecorder:
    def __init__(self, rec, robot: MujocoRobot, driver_ref: list, side: str):
        self.rec, self.robot, self.ref, self.side = rec, robot, driver_ref, side

    def __call__(self) -> None:
        s, r = self.side, self.robot
        a = r.read_state().arms[s]
        t = T0_US + int(round(r.data.time * 1e6))
        names = r.joint_names(s)
        self.rec.joint_state(f"/robot/{s}/joint_states", t, names, a.q_rad.tolist(), a.dq_rad_s.tolist(), [])
        self.rec.joint_state(f"/robot/{s}/gripper", t, ["gripper"], [a.gripper_opening_m], [], [a.gripper_force_n])
        drv = self.ref[0]
        self.rec.joint_state(f"/robot/{s}/command", t, names, drv.q_command_rad.tolist(), [], [])
        if drv.opening_command_m is not None:
            self.rec.joint_state(f"/robot/{s}/gripper_command", t, ["gripper"], [drv.opening_command_m], [], [])


def demonstrate(path: Path, object_xy_m, target_xy_m, speed_m_s: float = 0.25, side: str = "right",
                boxes=()) -> tuple[Path, MujocoRobot]:
    """Records one scripted pick-and-place of the tennis ball from ``object_xy_m`` to
    ``target_xy_m`` into ``path`` (``NAME.mcap``), with obstacle ``boxes`` (MujocoRobot's) on the
    table; returns the file and the world at the end."""
    ball = OBJECTS["tennis_ball"]
    robot = MujocoRobot(objects=[("tennis_ball", *object_xy_m)], boxes=boxes)
    z = TABLE.top_z_m
    o = np.array([*object_xy_m, z])
    g = np.array([*target_xy_m, z])
    up = np.array([0, 0, 1.0])
    rec = _core.Recorder(Path(path))
    ref: list = []
    drv = ArmDriver(robot, side, R_DOWN, on_tick=_TickRecorder(rec, robot, ref, side))
    ref.append(drv)
    drv.gripper(GRIPPER.closed_opening_m + GRIPPER.stroke_m)
    dt = drv.dt_s
    start = drv.model.fk(drv.q_command_rad)[:3, 3]
    drv.follow(min_jerk([start, o + ABOVE_M * up, o + GRASP_HEIGHT_M * up], speed_m_s, dt))
    drv.gripper(GRIPPER.closed_opening_m)
    drv.hold_until(o + GRASP_HEIGHT_M * up, lambda: False, 2 * ball.radius_m / GRIPPER.speed_m_s + 0.5)
    mid = (o + g) / 2
    drv.follow(min_jerk([o + GRASP_HEIGHT_M * up, o + CLEARANCE_M * up, mid + (CLEARANCE_M + 0.05) * up,
                         g + CLEARANCE_M * up, g + GRASP_HEIGHT_M * up], speed_m_s, dt))
    drv.gripper(GRIPPER.closed_opening_m + GRIPPER.stroke_m)
    drv.hold_until(g + GRASP_HEIGHT_M * up, lambda: False, 0.8)
    drv.follow(min_jerk([g + GRASP_HEIGHT_M * up, g + ABOVE_M * up], speed_m_s, dt))
    return rec.finish(), robot
