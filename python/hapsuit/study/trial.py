"""One trial of the study through the whole chain: the simulated operator (:mod:`.operator`)
moves their arms and squeezes the pinch devices; :class:`hapsuit._core.SteppedSuit` turns that
into the suit's IMU and pinch-board packets on the wire protocol and feeds them, tick by tick, to
the live pipeline (attitude filters, the live calibration, the body solver, the mapping, CLIK,
the haptic loop), which commands :class:`~hapsuit.robots.mujoco.MujocoRobot` and moves its
physics on. The operator sees the MuJoCo scene (the gripper's fingertip and the object where
MuJoCo has them); the trial is judged on MuJoCo's truth."""

from __future__ import annotations

import os
import tomllib
from collections import deque
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from hapsuit import _core
from hapsuit.dashboard.scene_state import scene_json
from hapsuit.robots.model import BAXTER_FINGERTIP_PAST_GRIPPER_M, assets_dir, baxter_urdf_path, read_urdf
from hapsuit.robots.mujoco import MujocoRobot
from hapsuit.robots.mujoco_model import OBJECTS, TABLE
from hapsuit.study.operator import Handover, OperatorModel, Seen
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
    task: str = "pick-place"
    #: How long both grippers' pads held the object at once [s] (the handover's; MuJoCo's contacts).
    both_held_s: float = 0.0
    #: The arms whose two pads touch the object at the end (MuJoCo's contacts).
    held_at_end_by: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return asdict(self)


def fingertip_m(robot: MujocoRobot, side: str) -> np.ndarray:
    grip = robot.data.body(f"{side}_gripper")
    return grip.xpos + grip.xmat.reshape(3, 3)[:, 2] * BAXTER_FINGERTIP_PAST_GRIPPER_M


def _frame(robot: MujocoRobot) -> np.ndarray:
    from hapsuit.study.render import frame

    return frame(robot.model, robot.data)


@dataclass
class _Run:
    """What one run of the operator through the chain left: the operator, the suit, and what was
    watched on MuJoCo's truth while it ran."""

    op: OperatorModel
    suit: object
    start_m: np.ndarray
    drops: int = 0
    peak_force_n: float = 0.0
    both_held_s: float = 0.0
    #: The arms whose two pads touch the object at the end (MuJoCo's contacts).
    held_at_end_by: list = field(default_factory=list)


def _run(operator: Operator, robot: MujocoRobot, make_op, name: str, record: Path | None,
         sensor_errors: str | None, render: Path | None, on_tick) -> _Run:
    """The operator (``make_op(lengths_m)``: their model, told their body's lengths) through the whole chain, tick by tick, until they finish, give up or the
    object leaves the table; drops (the object leaves the fingers of every arm the operator holds
    it with, not at a release), the peak grip force of either gripper, and how long both
    grippers' pads held it at once."""
    suit = _core.SteppedSuit(read_urdf(baxter_urdf_path()), os.urandom(32), operator.seed, robot,
                             sensor_errors=sensor_errors, heading_rad=operator.heading_rad)
    if record:
        suit.record(Path(record), scene_json=scene_json(robot))
    op = make_op(suit.lengths_m)
    run = _Run(op, suit, robot.object_position_m(name))
    delay_ticks = max(1, int(round(operator.visual_delay_s / TICK_S)))
    history: deque[Seen] = deque(maxlen=delay_ticks + 1)
    feedback = {"stage": "idle", "engaged": [False, False], "finger_force_n": [0.0, 0.0], "calibrated": False}
    was_near = False
    frames = []
    sides = robot.sides()
    max_steps = int((120.0 + GIVE_UP_S) / TICK_S)  # the calibration (a warm-up of 20 s of motion, three poses), then the task
    for _ in range(max_steps):
        tips = {s: fingertip_m(robot, s) for s in sides}
        obj = robot.object_position_m(name)
        openings = {s: robot.gripper_opening_m(s) for s in sides}
        rotations = {s: robot.data.body(f"{s}_gripper").xmat.reshape(3, 3).copy() for s in sides}
        history.append(Seen(tip_m=tips[op.side], object_m=obj, opening_m=openings[op.side], tips_m=tips,
                            openings_m=openings, grippers_R=rotations))
        command = op.step(history[0], feedback)
        if command is None:
            break
        feedback = suit.step(*command)
        if on_tick:
            on_tick()
        run.peak_force_n = max(run.peak_force_n, *(robot.gripper_force_n(s) for s in sides))
        if len(robot.holders(name)) == 2:
            run.both_held_s += TICK_S
            if render and len(frames) == 1:
                frames.append(_frame(robot))  # the handover
        # A drop: the object leaves the fingers while the operator holds it (not at the release).
        near = op.holding and min(np.linalg.norm(obj - tips[s]) for s in op.holding_sides) < DROP_DISTANCE_M
        if was_near and not near and op.holding:
            run.drops += 1
        was_near = bool(near)
        if render and not frames and op.holding and obj[2] > run.start_m[2] + 0.05:
            frames.append(_frame(robot))
        if op.task_started_s is not None and suit.t_s - op.task_started_s > GIVE_UP_S:
            break
        if obj[2] < TABLE.top_z_m - 0.1:
            break  # off the table: out of the robot's reach, the operator gives up
    run.held_at_end_by = robot.holders(name)
    if record:
        suit.finish_recording()
    if render:
        from hapsuit.study.render import save_frames

        save_frames(frames + [_frame(robot)], render)
    return run


def _result(operator: Operator, name: str, run: _Run, success: bool, moved_m: float, error_m: float,
            task: str) -> TrialResult:
    op = run.op
    completion = op.done_s - op.task_started_s if (op.done and op.task_started_s is not None) else None
    return TrialResult(seed=operator.seed, object=name, success=success,
                       completion_time_s=completion if success else None, moved_m=moved_m, placement_error_m=error_m,
                       drops=run.drops, retries=op.retries, peak_grip_force_n=run.peak_force_n, gave_up=not op.done,
                       calibrated=bool(op.feedback.get("calibrated")), sim_time_s=run.suit.t_s,
                       operator=operator.as_dict(), lengths_m=list(run.suit.lengths_m), task=task,
                       both_held_s=run.both_held_s, held_at_end_by=run.held_at_end_by)


def run_trial(operator: Operator, placement: Placement, side: str = "right", record: Path | None = None,
              sensor_errors: str | None = None, render: Path | None = None, robot: MujocoRobot | None = None,
              on_tick=None, via_m=()) -> TrialResult:
    """Runs one pick-and-place trial to success, give-up or ``GIVE_UP_S`` after the task began;
    ``render``: a PNG of MuJoCo's pictures of the object first lifted and of the end; ``robot``:
    the world (default: a MujocoRobot with the placement's object; one given, e.g. with
    obstacles, must have it at its start), ``on_tick``: called after every tick, ``via_m``:
    places the operator carries the object through (OperatorModel's)."""
    if robot is None:
        robot = MujocoRobot(objects=[(placement.name, *placement.start_xy_m)])
    name = placement.name
    def make_op(lengths_m):
        return OperatorModel(operator, lengths_m, side, OBJECTS[name], TABLE.top_z_m, placement.target_xy_m, via_m)

    run = _run(operator, robot, make_op, name, record, sensor_errors, render, on_tick)
    end = robot.object_position_m(name)
    moved = float(np.linalg.norm(end[:2] - run.start_m[:2]))
    error = float(np.linalg.norm(end[:2] - np.array(placement.target_xy_m)))
    resting = end[2] < run.start_m[2] + 0.01 and np.linalg.norm(fingertip_m(robot, side) - end) > 0.03
    success = bool(run.op.done and resting and run.drops == 0 and moved >= MIN_MOVED_M and error <= MAX_PLACEMENT_ERROR_M)
    return _result(operator, name, run, success, moved, error, "pick-place")


@dataclass(frozen=True)
class PassScene:
    """Hand-to-hand passing's scene (assets/scenes/pass.toml): the object's start [m, base frame],
    the giving and receiving arms, the handover place and where the receiver takes it (centres)."""

    name: str
    start_xy_m: tuple[float, float]
    giver: str
    receiver: str
    handover_m: tuple[float, float, float]
    to_m: tuple[float, float, float]


def pass_scene(path: Path | None = None) -> PassScene:
    """The passing scene (assets/scenes/pass.toml)."""
    path = path or assets_dir() / "scenes" / "pass.toml"
    p = tomllib.loads(Path(path).read_text())["pass"]
    return PassScene(p["object"], (p["x_m"], p["y_m"]), p["giver"], p["receiver"], tuple(p["handover_m"]), tuple(p["to_m"]))


def run_pass_trial(operator: Operator, scene: PassScene, record: Path | None = None, sensor_errors: str | None = None,
                   render: Path | None = None, on_tick=None) -> TrialResult:
    """One hand-to-hand passing trial (OperatorModel's ``pass_object``) to success, give-up or
    ``GIVE_UP_S`` after the task began; ``render``: MuJoCo's pictures of the object first lifted,
    first held by both grippers, and of the end. Success: both grippers held the object at once (both
    pads of each on it, MuJoCo's contacts), at the end the receiver alone holds it (its two pads,
    none of the giver's) off the table within ``MAX_PLACEMENT_ERROR_M`` of ``to_m``, never
    dropped, moved at least ``MIN_MOVED_M``. ``placement_error_m``: the distance to ``to_m``."""
    robot = MujocoRobot(objects=[(scene.name, *scene.start_xy_m)])
    handover = Handover(scene.receiver, scene.handover_m, scene.to_m)

    def make_op(lengths_m):
        return OperatorModel(operator, lengths_m, scene.giver, OBJECTS[scene.name], TABLE.top_z_m, scene.to_m[:2],
                             handover=handover)

    run = _run(operator, robot, make_op, scene.name, record, sensor_errors, render, on_tick)
    end = robot.object_position_m(scene.name)
    moved = float(np.linalg.norm(end[:2] - run.start_m[:2]))
    error = float(np.linalg.norm(end - np.array(scene.to_m)))
    received = run.held_at_end_by == [scene.receiver]
    off_table = end[2] > run.start_m[2] + 0.05
    success = bool(run.op.done and received and off_table and run.both_held_s > 0 and run.drops == 0
                   and moved >= MIN_MOVED_M and error <= MAX_PLACEMENT_ERROR_M)
    return _result(operator, scene.name, run, success, moved, error, "pass")
