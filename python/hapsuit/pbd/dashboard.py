"""A skill run on the dashboard (``hapsuit pbd run --dashboard``): :class:`SkillSource` is the
dashboard's :class:`~hapsuit.dashboard.server.StateSource` for a run of
:func:`hapsuit.pbd.execute.run_skill`, as :class:`~hapsuit.dashboard.live_source.LiveSource` is
for the live pipeline.

Its state is spec/dashboard.md's, with what a skill run has: the robot (joints, links, the
skill's hand set-point as the arm's target, enabled, the world's table and objects), the
engagement (``teleop``, from the run's :class:`~hapsuit.pbd.gate.SkillGate`) and a ``skill``
object (the file, the phase, the run's time, the object and target places, how it ended); no
boards, no operator, no haptics, no recording, and the calibration ``idle`` with a message
saying a skill needs none. The skill's thread builds the state at its control steps
(:meth:`tick`, at most ``rate_hz`` times a second of wall time) and the server's thread takes the
newest (:meth:`snapshot`), so the robot is read only from the thread that commands it. The
page's ``engage``, ``disengage``, ``toggle``, ``estop`` and ``release_estop`` go to the gate, as
the pipeline's commands go to its engagement; the others are refused with a message.
"""

from __future__ import annotations

import copy
import threading
import time
from pathlib import Path

import numpy as np

from hapsuit.dashboard.scene_state import BaxterLinks, scene_objects
from hapsuit.pbd.gate import SkillGate
from hapsuit.robots.base import RobotBackend

#: The dashboard's commands a skill run carries out (the gate's); the others are refused.
SKILL_COMMANDS = ("engage", "disengage", "toggle", "estop", "release_estop")
#: The calibration panel's message during a skill run.
NO_CALIBRATION = "a skill run: no suit, nothing to calibrate"


def _objects(robot: RobotBackend) -> list[dict]:
    """The world's objects as the pipeline's snapshot has them (name, position_m, held_by); none
    for a robot without a world (Baxter)."""
    objects = getattr(robot, "objects", None)
    if objects is None:
        return []
    out = []
    for o in objects():
        if isinstance(o, dict):  # the kinematic simulator's
            out.append({"name": o["name"], "position_m": list(o["position_m"]), "held_by": o.get("held_by")})
        else:  # MuJoCo's (name, centre, held_by)
            name, p, held = o
            out.append({"name": name, "position_m": list(p), "held_by": held})
    return out


class SkillSource:
    """The dashboard's view of one skill run on ``robot`` under ``gate``."""

    def __init__(self, robot: RobotBackend, gate: SkillGate, skill_path: Path | str, object_xy_m, target_xy_m,
                 rate_hz: float = 30.0):
        self.robot, self.gate = robot, gate
        self.links = BaxterLinks()
        self.period_s = 1.0 / rate_hz
        self.t0_us = int(time.time() * 1e6)
        self.skill = {"file": str(skill_path), "side": gate.side, "phase": None, "t_s": 0.0,
                      "object_xy_m": [float(v) for v in object_xy_m], "target_xy_m": [float(v) for v in target_xy_m],
                      "done": False, "stopped": None}
        self.target_m: list[float] | None = None
        self._lock = threading.Lock()
        self._state: dict = {}
        self._built_at = float("-inf")
        self.tick(force=True)

    # --- the skill's thread ---
    def phase(self, name: str) -> None:
        """run_skill's ``on_phase``: the phase now begun."""
        self.skill["phase"] = name
        self.tick(force=True)

    def tick(self, t_s: float | None = None, target_m=None, force: bool = False) -> None:
        """After a control step (``t_s`` of the run, the hand's set-point ``target_m``): the
        state rebuilt if ``period_s`` of wall time has passed (or ``force``)."""
        if t_s is not None:
            self.skill["t_s"] = float(t_s)
        if target_m is not None:
            self.target_m = [float(v) for v in target_m]
        now = time.monotonic()
        if not force and now - self._built_at < self.period_s:
            return
        self._built_at = now
        state = self._build()
        with self._lock:
            self._state = state

    def finish(self, stopped: str | None) -> None:
        """The run is over (``stopped``: why it ended early, None when it ran to the end)."""
        self.skill.update(done=True, stopped=stopped, phase=None)
        self.tick(force=True)

    def _build(self) -> dict:
        state = self.robot.read_state()
        joints = {n: float(q) for side, arm in state.arms.items()
                  for n, q in zip(self.robot.joint_names(side), np.asarray(arm.q_rad))}
        enabled = all(arm.enabled for arm in state.arms.values())
        return {
            "t_us": self.t0_us + int(round(self.skill["t_s"] * 1e6)),
            "boards": [],
            "human": {"points_torso_m": {}, "sensors": []},
            "robot": {"joints": joints, "links_m": self.links.positions_m(joints),
                      "targets": {self.gate.side: self.target_m} if self.target_m is not None else {},
                      "enabled": enabled, "error": None, **scene_objects(_objects(self.robot))},
            "haptics": {},
            "teleop": self.gate.teleop(),
            "calibration": {"stage": "idle", "countdown_s": None, "progress": None, "magcal": {},
                            "residuals_deg": {}, "message": NO_CALIBRATION},
            "warnings": [],
            "recording": {"active": False, "path": None, "files": []},
            "skill": dict(self.skill),
        }

    # --- the server's thread ---
    def snapshot(self) -> dict:
        with self._lock:
            return copy.deepcopy(self._state)

    def command(self, cmd: dict) -> dict:
        name = cmd.get("name")
        if name not in SKILL_COMMANDS:
            return {"ok": False, "changed": False,
                    "message": f"{name}: not during a skill run (it takes {', '.join(SKILL_COMMANDS)})"}
        reply = self.gate.command(cmd)
        return {"ok": reply["ok"], "changed": reply["changed"], "message": reply["message"]}
