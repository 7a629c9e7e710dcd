"""The operator's clutch and emergency stop over a skill that drives a robot back end, by the
live pipeline's own rules: its safety state machine (``hapsuit._core.Engagement``, the Rust
``hapsuit_runtime::pipeline::engagement``) takes the commands of spec/dashboard.md (``engage``,
``disengage``, ``toggle`` of one named arm, ``estop``, ``release_estop``) and says what to do;
this carries it out on the back end as the pipeline does (an arm that stops being engaged holds
at its measured joints, ``RobotBackend.hold``; the e-stop holds both arms and then calls the
robot's own stop, ``RobotBackend.estop``, Baxter's ``/robot/set_super_stop``).

A skill needs no suit calibration, so its arm is ready as soon as it is in use; ``hapsuit pbd run``
engages it (the operator's start). The skill's driver (:class:`hapsuit.pbd.execute.ArmDriver`)
asks :meth:`SkillGate.engaged` before each command: while the arm holds it commands nothing and
waits, and once the operator engages it again it goes on from the measured joints; after an
e-stop it commands nothing more and the run ends (:class:`SkillStopped`).
"""

from __future__ import annotations

import threading

from hapsuit import _core
from hapsuit.robots.base import RobotBackend


class SkillStopped(RuntimeError):
    """The skill was stopped (the emergency stop): nothing more is commanded."""


class SkillGate:
    """Engagement of one skill's arm on ``robot``. :meth:`command` may be called from any thread
    (a dashboard's); what it asks of the robot (holds, the stop) reaches it before it returns."""

    def __init__(self, robot: RobotBackend, side: str):
        self.robot, self.side = robot, side
        self._engagement = _core.Engagement((side == "left", side == "right"))
        self._engagement.set_calibrated(side, True)
        self._lock = threading.Lock()
        #: Set by an engagement: the driver takes the measured joints as its next command's start.
        self.resync = False
        #: Every command's reply, in order (for the printout and the dashboard).
        self.replies: list[dict] = []

    def command(self, cmd: dict) -> dict:
        with self._lock:
            reply = dict(self._engagement.command(cmd))
            for kind, side in reply.pop("actions"):
                if kind == "hold":
                    self.robot.hold(side)
                elif kind == "estop":
                    self.robot.estop()
                elif kind == "release_estop":
                    self.robot.release_estop()
                elif kind == "engage":
                    self.resync = True
            reply["name"] = cmd.get("name")
            self.replies.append(reply)
            return reply

    def engaged(self) -> bool:
        """Whether the skill may command its arm now; raises SkillStopped after an e-stop."""
        with self._lock:
            if self._engagement.estop:
                raise SkillStopped("emergency stop")
            return self._engagement.engaged(self.side)

    def hold_reason(self) -> str | None:
        """Why the arm holds (the dashboard's words), None while the skill drives it."""
        with self._lock:
            return self._engagement.hold_reason(self.side)
