"""One trial of the study through the whole chain: the simulated operator (:mod:`.operator`)
moves their arms and squeezes the pinch devices; :class:`hapsuit._core.SteppedSuit` turns that
into the suit's IMU and pinch-board packets on the wire protocol and feeds them, tick by tick, to
the live pipeline (attitude filters, the live calibration, the body solver, the mapping, CLIK,
the haptic loop), which commands :class:`~hapsuit.robots.mujoco.MujocoRobot` and moves its
physics on. The operator sees the MuJoCo scene (the gripper's fingertip and the object where
MuJoCo has them); the trial is judged on MuJoCo's truth."""

from __future__ import annotations

import json
import os
import tomllib
from collections import deque
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from hapsuit import _core
from hapsuit.dashboard.scene_state import scene_objects
from hapsuit.robots.model import BAXTER_FINGERTIP_PAST_GRIPPER_M, assets_dir, baxter_urdf_path, read_urdf
from hapsuit.robots.mujoco import MujocoRobot
from hapsuit.robots.mujoco_model import OBJECTS, TABLE
from hapsuit.study.operator import OperatorModel, Seen
from hapsuit.study.operators import GIVE_UP_S, Operator

TICK_S = 0.01
#: Success (the paper's): moved at least this far, placed within this of the target, never dropped.
MIN_MOVED_M = 0.50
MAX_PLACEMENT_ERROR_M = 0.05
#: An object farther than this from the fingertip while it should be held has been dropped [m].
DROP_DISTANCE_M = 0.06


@dataclass(frozen=True)
class Placement:
    name: str
    start_xy_m: tuple[float, float]
    target_xy_m: tuple[float, float]


def scene_placements(path: Path | None = None) -> list[Placement]:
    """The pick-and-place scene's objects (assets/scenes/pick_place.toml)."""
    path = path or assets_dir() / "scenes" / "pick_place.toml"
    scene = tomllib.loads(Path(path).read_text())["scene"]
    return [Placement(o["name"], (o["x_m"], o["y_m"]), (o["target_x_m"], o["target_y_m"])) for o in scene["objects"]]


@dataclass
class TrialResult:
    seed: int
    object: str
    success: bool
    completion_time_s: float | None
    moved_m: float
    placement_error_m: float
    drops: int
    retries: int
    peak_grip_force_n: float
    gave_up: bool
    calibrated: bool
    sim_time_s: float
    operator: dict = field(default_factory=dict)
    lengths_m: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return asdict(self)


def fingertip_m(robot: MujocoRobot, side: str) -> np.ndarray:
    grip = robot.data.body(f"{side}_gripper")
    return grip.xpos + grip.xmat.reshape(3, 3)[:, 2] * BAXTER_FINGERTIP_PAST_GRIPPER_M


def _frame(robot: MujocoRobot) -> np.ndarray:
    from hapsuit.study.render import frame

    return frame(robot.model, robot.data)


def run_trial(operator: Operator, placement: Placement, side: str = "right", record: Path | None = None,
              sensor_errors: str | None = None, render: Path | None = None, robot: MujocoRobot | None = None,
              on_tick=None, via_m=()) -> TrialResult:
    """Runs one trial to success, give-up or ``GIVE_UP_S`` after the task began; ``render``: a
    PNG of MuJoCo's pictures of the object first lifted and of the end; ``robot``: the world
    (default: a MujocoRobot with the placement's object; one given, e.g. with obstacles, must
    have it at its start), ``on_tick``: called after every tick, ``via_m``: places the operator
    carries the object through (OperatorModel's)."""
    if robot is None:
        robot = MujocoRobot(objects=[(placement.name, *placement.start_xy_m)])
    suit = _core.SteppedSuit(read_urdf(baxter_urdf_path()), os.urandom(32), operator.seed, robot,
                             sensor_errors=sensor_errors, heading_rad=operator.heading_rad)
    if record:
        # The table and the objects as markers beside the robot (Foxglove's 3-D panel).
        shapes = scene_objects([{"name": n, "position_m": p, "held_by": h} for n, p, h in robot.objects()])
        suit.record(Path(record), scene_json=json.dumps(shapes))
    spec = OBJECTS[placement.name]
    op = OperatorModel(operator, suit.lengths_m, side, spec, TABLE.top_z_m, placement.target_xy_m, via_m)
    start = robot.object_position_m(placement.name)
    delay_ticks = max(1, int(round(operator.visual_delay_s / TICK_S)))
    history: deque[Seen] = deque(maxlen=delay_ticks + 1)
    feedback = {"stage": "idle", "engaged": [False, False], "finger_force_n": [0.0, 0.0], "calibrated": False}
    drops, peak_force, was_near = 0, 0.0, False
    frames = []
    max_steps = int((120.0 + GIVE_UP_S) / TICK_S)  # the calibration (a warm-up of 20 s of motion, three poses), then the task
    for _ in range(max_steps):
        tip = fingertip_m(robot, side)
        obj = robot.object_position_m(placement.name)
        history.append(Seen(tip_m=tip, object_m=obj, opening_m=robot.gripper_opening_m(side)))
        command = op.step(history[0], feedback)
        if command is None:
            break
        feedback = suit.step(*command)
        if on_tick:
            on_tick()
        peak_force = max(peak_force, robot.gripper_force_n(side))
        # A drop: the object leaves the fingers while the operator holds it (not at the release).
        near = bool(np.linalg.norm(obj - tip) < DROP_DISTANCE_M)
        if was_near and not near and op.holding:
            drops += 1
        was_near = near and op.holding
        if render and not frames and op.holding and obj[2] > start[2] + 0.05:
            frames.append(_frame(robot))
        if op.task_started_s is not None and suit.t_s - op.task_started_s > GIVE_UP_S:
            break
        if obj[2] < TABLE.top_z_m - 0.1:
            break  # off the table: out of the robot's reach, the operator gives up
    if record:
        suit.finish_recording()
    if render:
        from hapsuit.study.render import save_frames

        save_frames(frames + [_frame(robot)], render)
    end = robot.object_position_m(placement.name)
    target = np.array(placement.target_xy_m)
    moved = float(np.linalg.norm(end[:2] - start[:2]))
    error = float(np.linalg.norm(end[:2] - target))
    resting = end[2] < start[2] + 0.01 and np.linalg.norm(fingertip_m(robot, side) - end) > 0.03
    success = bool(op.done and resting and drops == 0 and moved >= MIN_MOVED_M and error <= MAX_PLACEMENT_ERROR_M)
    completion = op.done_s - op.task_started_s if (op.done and op.task_started_s is not None) else None
    return TrialResult(seed=operator.seed, object=placement.name, success=success,
                       completion_time_s=completion if success else None, moved_m=moved, placement_error_m=error,
                       drops=drops, retries=op.retries, peak_grip_force_n=peak_force, gave_up=not op.done,
                       calibrated=bool(feedback.get("calibrated")), sim_time_s=suit.t_s,
                       operator=operator.as_dict(), lengths_m=list(suit.lengths_m))
