"""A skill played on a robot back end: the hand's path from the skill's movement primitives, in
the frames of the new object and target, to joints through the robot model's CLIK (damped least
squares within the joint position and velocity limits, hapsuit.RobotModel.clik), commanded each
control step to the back end, which applies its own limits as in teleoperation.

A simulated back end moves its world on by itself (``advance(dt_s)``: hapsuit.robots.sim.SimRobot,
hapsuit.robots.mujoco.MujocoRobot); on one without (the real Baxter) each step waits for the
wall clock's next tick, as a simulated one does with ``realtime`` (a dashboard watching). ``on_tick`` is called after every step (a recorder, a dashboard). A
``gate`` (hapsuit.pbd.gate.SkillGate) gives the operator the clutch and the e-stop over the run:
nothing is commanded while the arm holds or after an e-stop.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from hapsuit.pbd import PHASE_FRAME, PHASES
from hapsuit.pbd.gate import SkillGate, SkillStopped
from hapsuit.pbd.segment import HOLD_FRACTION, OPEN_MARGIN_M
from hapsuit.pbd.skill import MOVING_PHASES, Skill
from hapsuit.robots.model import BAXTER_NEUTRAL_Q_RAD, RobotModel
from hapsuit.robots.base import RobotBackend

#: Control step [s] (the live pipeline's 100 Hz).
CONTROL_DT_S = 0.01
#: How close the measured hand must come to a phase's end [m] before the next phase starts.
SETTLE_TOLERANCE_M = 0.002
#: How close CLIK's command must come to a path's point [m] before the path moves on, unless
#: it comes no closer (by less than TRACK_PROGRESS_M a step: the point is as near as the limits
#: and the orientation let the hand come).
TRACK_TOLERANCE_M = 0.001
TRACK_PROGRESS_M = 0.0002


@dataclass
class ArmDriver:
    """Drives one arm's hand (fingertip frame) along base-frame positions at the orientation
    ``R_base_hand``, one control step at a time.

    CLIK's velocity box is the back end's own: the URDF's velocity limits times the robot's speed
    ratio (``speed_ratio``: MuJoCo's and Baxter's ``set_speed_ratio``, 1 where the back end has
    none). A command the robot cannot follow within one step would be cut down per joint by the
    back end's rate limit, which bends the hand's path (joints arriving at different times) and
    lets the set-point fall centimetres behind; boxed here, CLIK's clamping loop re-solves the
    hand's task with the other joints instead. A path faster than that is slowed down, not cut
    short: :meth:`follow` moves on to the next point only once the command has reached this one
    (within ``TRACK_TOLERANCE_M``), so the hand keeps the path's shape (over the obstacle, down
    onto the object from above) at whatever speed the robot allows (``TRACK_*``)."""

    robot: RobotBackend
    side: str
    R_base_hand: np.ndarray
    dt_s: float = CONTROL_DT_S
    on_tick: Callable[[], None] | None = None
    gate: SkillGate | None = None
    #: The back end's speed ratio (default: its ``speed_ratio``, else 1).
    speed_ratio: float | None = None
    #: Keep to the wall clock even on a world that moves itself on (a dashboard watching).
    realtime: bool = False
    model: RobotModel = field(init=False)
    q_command_rad: np.ndarray = field(init=False)
    opening_command_m: float | None = None
    t_s: float = 0.0
    #: The newest command's distance from its target point [m] (CLIK's position error).
    command_error_m: float = 0.0
    #: The newest step's target point [m, base frame] (None before the first).
    target_m: np.ndarray | None = None

    def __post_init__(self):
        self.model = RobotModel.baxter_arm(self.side)
        if self.speed_ratio is None:
            self.speed_ratio = float(getattr(self.robot, "speed_ratio", 1.0))
        self.q_command_rad = self.robot.read_state().arms[self.side].q_rad.copy()
        self._t_wall_s = time.monotonic()

    def _advance(self) -> None:
        """One control step of time: the simulated world's, else the wall clock's."""
        advance = getattr(self.robot, "advance", None)
        if advance is not None:
            advance(self.dt_s)
        if advance is None or self.realtime:
            self._t_wall_s += self.dt_s
            time.sleep(max(0.0, self._t_wall_s - time.monotonic()))
        self.t_s += self.dt_s
        if self.on_tick:
            self.on_tick()

    def _wait_engaged(self) -> None:
        """Returns once the gate lets the skill command the arm (at once without a gate): while
        the arm holds, time passes and nothing is commanded; an engagement takes the measured
        joints as the next command's start, as the pipeline takes the operator's hand. Raises
        SkillStopped after an e-stop."""
        if self.gate is None:
            return
        while not self.gate.engaged():
            self._advance()
        if self.gate.resync:
            self.gate.resync = False
            self.q_command_rad = self.robot.read_state().arms[self.side].q_rad.copy()

    def hand_m(self) -> np.ndarray:
        return self.model.fk(self.robot.read_state().arms[self.side].q_rad)[:3, 3]

    def _send(self, command: Callable[[], None]) -> bool:
        """One robot command, through the gate if there is one (False: the arm holds now)."""
        if self.gate is None:
            command()
            return True
        return self.gate.send(command)

    def gripper(self, opening_m: float, holding_force_n: float = math.inf) -> None:
        """An opening with the force to squeeze with [N] (``math.inf``: the gripper's own
        limit), as the live pipeline commands it (``RobotBackend.command_gripper_holding``)."""
        self.opening_command_m = float(opening_m)
        while True:
            self._wait_engaged()
            if self._send(lambda: self.robot.command_gripper_holding(self.side, self.opening_command_m, holding_force_n)):
                return

    def step(self, p_base_m) -> None:
        T = np.eye(4)
        T[:3, :3] = self.R_base_hand
        T[:3, 3] = p_base_m
        self.target_m = np.asarray(p_base_m, dtype=float)
        while True:
            self._wait_engaged()
            # The velocity box is velocity limit × dt_s: dt_s × speed_ratio boxes at the robot's speed.
            q, report = self.model.clik(self.q_command_rad, T, method="damped", dt_s=self.dt_s * self.speed_ratio,
                                        iterations=5, posture=BAXTER_NEUTRAL_Q_RAD)
            if self._send(lambda: self.robot.command_joints(self.side, q)):
                break
        self.q_command_rad = q
        self.command_error_m = float(report["position_error_m"])
        self._advance()

    def follow(self, path_base_m: np.ndarray, timeout_s: float = 3.0) -> float:
        """Steps along the path (each point until the command reaches it or comes no closer),
        then holds its end until the hand is within SETTLE_TOLERANCE_M (or ``timeout_s``);
        returns the hand's distance from the end [m]."""
        for p in path_base_m:
            self.step(p)
            before = np.inf
            while self.command_error_m > TRACK_TOLERANCE_M and before - self.command_error_m >= TRACK_PROGRESS_M:
                before = self.command_error_m
                self.step(p)
        for _ in range(int(timeout_s / self.dt_s)):
            if np.linalg.norm(self.hand_m() - path_base_m[-1]) <= SETTLE_TOLERANCE_M:
                break
            self.step(path_base_m[-1])
        return float(np.linalg.norm(self.hand_m() - path_base_m[-1]))

    def hold_until(self, p_base_m, done: Callable[[], bool], timeout_s: float) -> bool:
        for _ in range(int(timeout_s / self.dt_s)):
            if done():
                return True
            self.step(p_base_m)
        return done()


@dataclass
class RunReport:
    completion_time_s: float
    settle_error_m: dict[str, float]
    grasped: bool
    grip_force_n: float  # measured at the end of the grasp phase
    clamped_commands: int
    #: Where the object sat off the hand's centre line when the grip closed [m, base x, y]: the
    #: target frame is moved back by it, so the object, not the hand, lands on the target.
    grasp_offset_m: list[float] = field(default_factory=lambda: [0.0, 0.0])
    #: Why the run ended early ("emergency stop"), None when it ran to the end.
    stopped: str | None = None


def grasp_offset_m(object_m: np.ndarray, hand_m: np.ndarray, R_base_hand: np.ndarray) -> np.ndarray:
    """The object's place off the hand when the fingers closed on it, in the base frame's x, y,
    without the part along the fingers' closing axis (the hand's y): closing centres the object
    on that axis, so only the offset across it stays with the object while it is carried."""
    d = np.array([object_m[0] - hand_m[0], object_m[1] - hand_m[1], 0.0])
    closing = R_base_hand[:, 1]
    d -= closing * (d @ closing)
    return d[:2]


def run_skill(skill: Skill, robot: RobotBackend, object_xy_m, target_xy_m, table_z_m: float,
              dt_s: float = CONTROL_DT_S, on_tick: Callable[[], None] | None = None,
              gate: SkillGate | None = None, speed_ratio: float | None = None, monitor=None,
              realtime: bool = False) -> RunReport:
    """Plays ``skill`` for an object at ``object_xy_m`` and a target at ``target_xy_m`` on the
    table (top at ``table_z_m``), on the skill's arm; with ``gate``, only while the operator has
    it engaged (an e-stop ends the run: ``RunReport.stopped``); ``speed_ratio``: the robot's, for
    a back end that does not say (ArmDriver). ``monitor`` (the dashboard's
    hapsuit.pbd.dashboard.SkillSource) is told each phase as it begins (``phase(name)``), each
    control step (``tick(t_s, target_m)``) and the end (``finish(stopped)``); ``realtime``: keep
    a simulated world to the wall clock (ArmDriver)."""
    side = skill.side
    tick = on_tick
    if monitor is not None:
        def tick():
            if on_tick:
                on_tick()
            monitor.tick(drv.t_s, drv.target_m)
    drv = ArmDriver(robot, side, skill.R_base_hand, dt_s, tick, gate, speed_ratio, realtime=realtime)
    origin = {"object": np.array([*object_xy_m, table_z_m], dtype=float),
              "target": np.array([*target_xy_m, table_z_m], dtype=float)}
    report = RunReport(0.0, {}, False, 0.0, 0)
    try:
        drv.gripper(skill.open_command_m)
        for phase in PHASES:
            if monitor is not None:
                monitor.phase(phase)
            p_here = drv.model.fk(drv.q_command_rad)[:3, 3]
            if phase in MOVING_PHASES:
                o = origin[PHASE_FRAME[phase]]
                _, path = skill.primitives[phase].path_m(p_here - o, dt_s=dt_s)
                report.settle_error_m[phase] = drv.follow(path + o)
            elif phase == "grasp":
                drv.gripper(skill.close_command_m, skill.holding_force_n)  # the demonstrations' grip

                def holding() -> bool:
                    a = robot.read_state().arms[side]
                    return a.gripper_force_n >= HOLD_FRACTION * skill.holding_force_n and \
                        abs(a.gripper_opening_m - skill.held_opening_m) < 0.01

                report.grasped = drv.hold_until(p_here, holding, 3 * skill.grasp_duration_s + 1.0)
                offset = grasp_offset_m(origin["object"], drv.hand_m(), skill.R_base_hand)
                origin["target"][:2] -= offset
                report.grasp_offset_m = offset.tolist()
                drv.hold_until(p_here, lambda: False, 0.2)  # let the grip settle before lifting
                report.grip_force_n = robot.read_state().arms[side].gripper_force_n
            else:  # release
                drv.gripper(skill.open_command_m)
                drv.hold_until(p_here, lambda: robot.read_state().arms[side].gripper_opening_m
                               >= skill.open_command_m - OPEN_MARGIN_M, 3 * skill.release_duration_s + 1.0)
    except SkillStopped as e:
        report.stopped = str(e)
    report.completion_time_s = drv.t_s
    report.clamped_commands = int(getattr(robot, "clamped_commands", 0))
    if monitor is not None:
        monitor.finish(report.stopped)
    return report
