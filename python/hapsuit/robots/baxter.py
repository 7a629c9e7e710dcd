"""The real Baxter over ROS 1, behind the RobotBackend interface.

The ROS side runs in a supervised child process under Debian's /usr/bin/python3
(``hapsuit.ros.baxter_side``), so a master restart or a crash there never holds up or kills the
pipeline: the child is started again and the arms hold meanwhile (the robot's own command timeout).
This class only keeps the newest state the child reported and passes targets on without blocking.

    with BaxterBackend(master_uri="http://baxter.local:11311", ros_ip="192.168.0.10") as robot:
        robot.command_joints("left", q_rad)
        state = robot.read_state()

Safety, in the child's 100 Hz loop: the URDF's position and velocity limits on every command; an
arm whose targets are older than ``stale_after_s`` holds its measured joints (and its gripper
command stops); ``estop`` stops the robot through ``/robot/set_super_stop`` (no command is sent
after it) and ``release_estop`` resets that stop and enables the robot again.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from hapsuit.robots.model import RobotModel
from hapsuit.robots.base import ArmState, RobotBackend, RobotState
from hapsuit.ros import environment, topics
from hapsuit.ros.node import EXIT_MASTER_LOST, EXIT_NO_MASTER
from hapsuit.ros.supervisor import SupervisedChild

# Errors that make the start fail at once: a retry in the child will not change them soon.
FATAL_AT_START = ("no_master", "not_enabled", "message_mismatch")


class BaxterError(RuntimeError):
    """The robot cannot be used: no master, not enabled, mismatching messages, child crash."""

    def __init__(self, code: str, message: str):
        super().__init__(f"{code}: {message}")
        self.code = code


def joint_limits(sides=("left", "right"), urdf: Path | None = None) -> dict[str, list[float]]:
    """Each arm joint's [lower_rad, upper_rad, velocity_rad_s], from the URDF through the Rust
    core's robot model (the shipped URDF unless ``urdf`` is given)."""
    table = {}
    for side in sides:
        model = (RobotModel.baxter_arm(side) if urdf is None
                 else RobotModel.from_urdf(urdf, "base", f"{side}_gripper"))
        lim = model.limits
        for i, name in enumerate(model.joint_names):
            table[name] = [float(lim.lower[i]), float(lim.upper[i]), float(lim.velocity[i])]
    missing = [n for s in sides for n in topics.joint_names(s) if n not in table]
    if missing:
        raise ValueError(f"the URDF's arm chains lack the joints {missing}")
    return table


def _monotonic_us() -> int:
    return time.monotonic_ns() // 1000


class BaxterBackend(RobotBackend):
    """Baxter's arms and electric grippers through its SDK 1.x topics.

    master_uri / ros_ip / ros_hostname: as ROS_MASTER_URI, ROS_IP, ROS_HOSTNAME (default: the
    environment's). sides: the arms used. rate_hz: JointCommand rate (the SDK wants >= 5 Hz).
    speed_ratio (0..1) and command_timeout_s are sent to the robot. stale_after_s: targets older
    than this make the arm hold. gripper_closed_m, gripper_stroke_m, gripper_max_force_n: the
    fingertip distance at 0 %, the travel to 100 %, and 100 % force [N] (the fingers' mounting
    slot sets the first; the defaults are assumptions to be measured on the robot). ready_timeout_s: how long the constructor waits for the
    robot to be enabled and its joints known before raising BaxterError.
    """

    def __init__(self, *, master_uri: str | None = None, ros_ip: str | None = None,
                 ros_hostname: str | None = None, sides=("left", "right"), rate_hz: float = 100.0,
                 speed_ratio: float = 0.3, command_timeout_s: float = 0.2,
                 stale_after_s: float = 0.1, grippers: bool = True,
                 gripper_stroke_m: float = topics.GRIPPER_STROKE_M,
                 gripper_max_force_n: float = topics.GRIPPER_MAX_FORCE_N,
                 gripper_closed_m: float = 0.0,
                 gripper_period_s: float = 0.05, urdf: Path | None = None,
                 connect_timeout_s: float = 5.0, enable_timeout_s: float = 3.0,
                 robot_silent_s: float = 0.5, ready_timeout_s: float = 15.0,
                 clock_us=_monotonic_us, log_dir: Path | None = None, env: dict | None = None):
        self._sides = [s for s in sides]
        for s in self._sides:
            topics.joint_names(s)  # validates the side
        if not 5.0 <= rate_hz <= 1000.0:
            raise ValueError(f"rate_hz must be in 5..1000 (Baxter drops below 5 Hz), got {rate_hz}")
        if not 0.0 < speed_ratio <= 1.0:
            raise ValueError(f"speed_ratio must be in (0, 1], got {speed_ratio}")
        self.gripper_stroke_m, self.gripper_max_force_n = gripper_stroke_m, gripper_max_force_n
        self.gripper_closed_m = gripper_closed_m
        self._clock_us = clock_us
        config = {
            "sides": self._sides, "rate_hz": rate_hz, "speed_ratio": speed_ratio,
            "command_timeout_s": command_timeout_s, "stale_after_s": stale_after_s,
            "grippers": grippers, "gripper_period_s": gripper_period_s,
            "limits": joint_limits(self._sides, urdf), "connect_timeout_s": connect_timeout_s,
            "enable_timeout_s": enable_timeout_s, "robot_silent_s": robot_silent_s,
        }
        self._lock = threading.Condition()
        self._state: dict | None = None
        self._state_count = 0
        self._last_q: dict[str, np.ndarray] = {}
        self.status: dict = {"robot": "starting"}
        self.errors: list[tuple[str, str]] = []  # (code, message), oldest first
        self.exits: list[dict] = []
        log_dir = Path(log_dir or os.environ.get("ROS_LOG_DIR") or tempfile.gettempdir())
        self._child = SupervisedChild(
            "hapsuit_ros.baxter_side", ["--config", json.dumps(config)],
            environment.child_env(master_uri, ros_ip, ros_hostname, env), self._on_frame,
            log_dir / f"hapsuit-baxter-{os.getpid()}.log")
        self._child.start()
        try:
            self._wait_ready(ready_timeout_s)
        except BaseException:
            self._child.close()
            raise

    # --- the child's frames -------------------------------------------------------------------
    def _on_frame(self, frame: dict) -> None:
        kind = frame["type"]
        with self._lock:
            if kind == "state":
                self._state = frame
                self._state_count += 1
                self.status["connected"] = True
            elif kind == "status":
                self.status.update({k: v for k, v in frame.items() if k != "type"})
            elif kind == "error":
                self.errors.append((frame["code"], frame["message"]))
                if frame["code"] == "master_lost" and self._state is not None:
                    # the robot's state is unknown from here on, not what it was last seen as
                    self._state = {**self._state, "robot_live": False}
            elif kind == "exited":
                self.exits.append(frame)
                self.status.update(connected=False, robot="reconnecting")
                if self._state is not None:
                    self._state = {**self._state, "robot_live": False}
            self._lock.notify_all()

    def _ready(self) -> bool:
        """Enabled, its joints known, and the robot linked to our JointCommands (so a message
        mismatch, found in that handshake, always comes before ready)."""
        st = self._state
        return bool(st and st["robot_live"] and st["robot"] and st["robot"]["enabled"]
                    and st.get("commands_linked")
                    and all(st["arms"][s]["q_rad"] is not None for s in self._sides))

    def _wait_ready(self, timeout_s: float, after: int = 0) -> None:
        deadline = time.monotonic() + timeout_s
        with self._lock:
            while not (self._state_count > after and self._ready()):
                for code, message in self.errors:
                    if code in FATAL_AT_START:
                        raise BaxterError(code, message)
                for ex in self.exits:
                    if ex["code"] not in (EXIT_NO_MASTER, EXIT_MASTER_LOST):  # a crash
                        raise BaxterError("child_crashed", f"the ROS side exited with code "
                                          f"{ex['code']}:\n{ex['log_tail']}")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise BaxterError("not_ready", f"the robot did not become ready in "
                                      f"{timeout_s} s (status {self.status})")
                self._lock.wait(min(left, 0.1))

    def wait_ready(self, timeout_s: float) -> None:
        """Block until a state reported after this call shows the robot enabled and its joints
        known (after a restart); errors and exits seen so far are cleared first."""
        with self._lock:
            self.errors.clear()
            self.exits.clear()
            after = self._state_count
        self._wait_ready(timeout_s, after)

    # --- RobotBackend ---------------------------------------------------------------------------
    def sides(self) -> list[str]:
        return list(self._sides)

    def joint_names(self, side: str) -> list[str]:
        self._check_side(side)
        return topics.joint_names(side)

    def _check_side(self, side: str) -> None:
        if side not in self._sides:
            raise ValueError(f"side {side!r} is not in use; this back end drives {self._sides}")

    def read_state(self) -> RobotState:
        with self._lock:
            st = self._state
        state = RobotState(t_us=self._clock_us())
        live = bool(st and st["robot_live"] and st["robot"] and st["robot"]["enabled"])
        for side in self._sides:
            arm = st["arms"][side] if st else {}
            if arm.get("q_rad") is not None:
                self._last_q[side] = np.array(arm["q_rad"], dtype=float)
            q = self._last_q.get(side, np.full(7, np.nan))
            dq = (np.array(arm["dq_rad_s"], dtype=float) if live and arm.get("dq_rad_s")
                  else np.zeros(7))
            grip = arm.get("gripper") or {}
            state.arms[side] = ArmState(
                q_rad=q, dq_rad_s=dq,
                gripper_opening_m=self.gripper_closed_m
                + grip.get("position_pct", math.nan) / 100.0 * self.gripper_stroke_m,
                gripper_force_n=grip.get("force_pct", math.nan) / 100.0 * self.gripper_max_force_n,
                enabled=live)
        return state

    def raw_state(self) -> dict | None:
        """The child's newest state frame as sent: endpoint poses, gripper flags, counters."""
        with self._lock:
            return self._state

    def command_joints(self, side: str, q_rad: np.ndarray) -> None:
        self._check_side(side)
        q = np.asarray(q_rad, dtype=float)
        if q.shape != (7,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q_rad for {side} must be 7 finite joint angles, got {q!r}")
        self._child.send({"type": "joints", "side": side, "q_rad": q.tolist()}, key=("arm", side))

    def command_gripper(self, side: str, opening_m: float) -> None:
        """An opening target, the gripper's force settings left as they are."""
        self._send_gripper(side, opening_m, None)

    def command_gripper_holding(self, side: str, opening_m: float, holding_force_n: float) -> None:
        """An opening target and the holding force [N] (``math.inf``: the gripper's largest): the
        ROS side configures the electric gripper's moving and holding force to it, in % of
        ``gripper_max_force_n`` (``topics.gripper_force_args``), before the ``go``, and again
        whenever it changes by more than 1 %."""
        if math.isnan(holding_force_n):
            raise ValueError(f"gripper holding force for {side} must be a number, got {holding_force_n}")
        pct = min(max(holding_force_n / self.gripper_max_force_n * 100.0, 0.0), 100.0)
        self._send_gripper(side, opening_m, pct)

    def _send_gripper(self, side: str, opening_m: float, force_pct: float | None) -> None:
        self._check_side(side)
        if not math.isfinite(opening_m):
            raise ValueError(f"gripper opening for {side} must be finite, got {opening_m}")
        pct = min(max((opening_m - self.gripper_closed_m) / self.gripper_stroke_m * 100.0, 0.0), 100.0)
        frame = {"type": "gripper", "side": side, "position_pct": pct}
        if force_pct is not None:
            frame["force_pct"] = force_pct
        self._child.send(frame, key=("grip", side))

    def hold(self, side: str | None = None) -> None:
        for s in self._sides if side is None else [side]:
            self._check_side(s)
            self._child.send({"type": "hold", "side": s}, key=("arm", s))

    def enable(self) -> None:
        self._child.send({"type": "enable", "on": True}, key="enable")

    def estop(self) -> None:
        """Baxter's software stop, /robot/set_super_stop (the arms are disabled), published by
        the ROS side at once; it sends no command from then on until :meth:`release_estop` (or
        :meth:`enable`). Never coalesced with another frame: a stop is never dropped."""
        self._child.send({"type": "estop"})

    def release_estop(self) -> None:
        """Resets our stop (/robot/set_super_reset) and enables the robot again; the arms hold
        where they are until commanded. A pressed e-stop button keeps the robot stopped (the
        ROS side then reports ``not_enabled``)."""
        self._child.send({"type": "release_estop"})

    @property
    def ros_pid(self) -> int | None:
        """The process id of the ROS side now running (for diagnostics)."""
        return self._child.pid

    @property
    def restarts(self) -> int:
        """How often the ROS side was started again (master restarts, crashes)."""
        return self._child.restarts

    def close(self) -> None:
        """Hold every arm, give the child a few ticks to publish that, then end it."""
        self.hold()
        time.sleep(0.05)
        self._child.close()
