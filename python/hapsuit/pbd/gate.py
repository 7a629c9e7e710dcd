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
e-stop it commands nothing more and the run ends (:class:`SkillStopped`). The driver's check and
its command are one step under the gate's lock (:meth:`SkillGate.send`), so a hold or an e-stop
from another thread (a dashboard's) is never overtaken by a command decided before it. A signal
handler (Ctrl-C) must not take that lock (it runs in the thread it interrupts): it calls
:meth:`SkillGate.request`, carried out at the driver's next check, within one control step.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Callable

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
        self._requests: deque[dict] = deque()
        #: Set by an engagement: the driver takes the measured joints as its next command's start.
        self.resync = False
        #: Every command's reply, in order (for the printout and the dashboard).
        self.replies: list[dict] = []

    def command(self, cmd: dict) -> dict:
        """Carries out one operator command now; its reply (``ok``, ``changed``, ``message``)."""
        with self._lock:
            return self._apply(cmd)

    def request(self, cmd: dict) -> None:
        """A command to carry out at the driver's next check (safe in a signal handler)."""
        self._requests.append(cmd)

    def _apply(self, cmd: dict) -> dict:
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

    def _may_command(self) -> bool:
        while self._requests:
            self._apply(self._requests.popleft())
        if self._engagement.estop:
            raise SkillStopped("emergency stop")
        return self._engagement.engaged(self.side)

    def engaged(self) -> bool:
        """Whether the skill may command its arm now; raises SkillStopped after an e-stop."""
        with self._lock:
            return self._may_command()

    def send(self, command: Callable[[], None]) -> bool:
        """Calls ``command`` (one robot command) if the arm is engaged, under the lock: False,
        and nothing sent, if it holds; raises SkillStopped after an e-stop."""
        with self._lock:
            if not self._may_command() or self.resync:  # an engagement since: recompute from the arm
                return False
            command()
            return True

    def teleop(self) -> dict:
        """spec/dashboard.md's ``teleop``: each arm engaged, the e-stop, why each arm holds."""
        with self._lock:
            e = self._engagement
            sides = ("left", "right")
            return {"engaged": {s: e.engaged(s) for s in sides}, "estop": e.estop,
                    "hold": {s: e.hold_reason(s) for s in sides}}

    def hold_reason(self) -> str | None:
        """Why the arm holds (the dashboard's words), None while the skill drives it."""
        with self._lock:
            return self._engagement.hold_reason(self.side)
