"""The suit's data on ROS 1 topics: a snapshot of the live state, published by a ROS child.

The pipeline (or a replay) fills a :class:`SuitSnapshot` at its output rate and calls
:meth:`RosBridge.publish`; the snapshot goes, without blocking, to a supervised child process
under /usr/bin/python3 (``hapsuit.ros.bridge_side``) that publishes it in standard messages. Only
the newest snapshot is kept when the child is slower: topics never lag behind the suit.

Topics (``ns`` = ``/hapsuit`` by default) and frame ids (``prefix`` = ``hapsuit/``):

| topic | type | frame_id | content |
|---|---|---|---|
| ns/imu/<sensor> | sensor_msgs/Imu | prefix+<sensor> | orientation relative to ENU (REP-103; hapsuit's NWU turned by +90° about z), angular velocity [rad/s], linear acceleration [m/s²], with covariances; a covariance's element 0 = -1 for a part not given (no orientation estimate; the live pipeline's snapshots carry orientations only) |
| ns/mag/<sensor> | sensor_msgs/MagneticField | prefix+<sensor> | field [T] (the suit's µT × 1e-6) with covariance |
| ns/<side>_arm/joint_states | sensor_msgs/JointState | - | the arm model's θ1..θ7 [rad] (SPEC.md), names <side>_theta1..7 |
| ns/<side>_pinch/joint_states | sensor_msgs/JointState | - | the pinch device: position x_f [m], effort the haptic force [N] |
| /tf | tf2_msgs/TFMessage | prefix+torso -> prefix+<segment> | every segment's pose in the torso frame |
| ns/<side>/hand_target | geometry_msgs/PoseStamped | base | the target of the robot's fingertip frame, in the robot's base frame |
| ns/<side>/haptic_wrench | geometry_msgs/WrenchStamped | prefix+<side>_pinch | force.x = the haptic force [N], positive pushing the fingers apart |

Every message of one snapshot carries the same stamp: the ROS time when the child received it.
Rate: one message per topic per snapshot, at most ``max_rate_hz`` (default 100 Hz).
"""

from __future__ import annotations

import json
import os
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hapsuit.broad import nwu_to_enu
from hapsuit.ros import environment
from hapsuit.ros.supervisor import SupervisedChild

# Noise of the MPU-9250 (its datasheet: gyroscope 0.01 °/s/√Hz, accelerometer 300 µg/√Hz, over a
# ~92 Hz bandwidth; magnetometer ~0.6 µT, one LSB) and a nominal attitude accuracy. Variances [SI²].
DEFAULT_STD = {"orientation_rad": np.deg2rad(2.0), "gyr_rad_s": np.deg2rad(0.01) * np.sqrt(92.0),
               "acc_m_s2": 300e-6 * 9.81 * np.sqrt(92.0), "mag_t": 0.6e-6}


@dataclass
class ImuReading:
    """One sensor's newest sample (sensor frame) and, when known, its orientation."""

    gyr_rad_s: np.ndarray | None
    acc_m_s2: np.ndarray | None
    mag_ut: np.ndarray | None = None
    q_earth_sensor: np.ndarray | None = None  # [w, x, y, z], earth NWU (SPEC.md)


@dataclass
class Pose:
    p_m: np.ndarray  # (3,)
    q_wxyz: np.ndarray  # (4,) [w, x, y, z]


@dataclass
class SuitSnapshot:
    """The suit's state at one output instant of the pipeline. Every part is optional."""

    t_us: int
    imus: dict[str, ImuReading] = field(default_factory=dict)  # sensor name -> reading
    arm_q_rad: dict[str, np.ndarray] = field(default_factory=dict)  # side -> θ1..θ7
    segments_torso: dict[str, Pose] = field(default_factory=dict)  # segment -> pose in torso frame
    hand_targets_base: dict[str, Pose] = field(default_factory=dict)  # side -> pose in robot base
    pinch_x_f_m: dict[str, float] = field(default_factory=dict)  # side -> index-thumb distance
    haptic_force_n: dict[str, float] = field(default_factory=dict)  # side -> force on the fingers


def _vec(a, n: int, what: str) -> list[float]:
    v = np.asarray(a, dtype=float).reshape(-1)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{what}: expected {n} finite numbers, got {a!r}")
    return v.tolist()


def _pose(p: Pose, what: str) -> dict:
    return {"p": _vec(p.p_m, 3, f"{what} position"), "q": _vec(p.q_wxyz, 4, f"{what} quaternion")}


def snapshot_frame(s: SuitSnapshot) -> dict:
    """The channel frame of a snapshot (orientations turned into ENU here, in the main process)."""
    imus = {}
    for name, r in s.imus.items():
        q = None if r.q_earth_sensor is None else nwu_to_enu(
            np.asarray([_vec(r.q_earth_sensor, 4, f"{name} q_earth_sensor")]))[0].tolist()
        imus[name] = {"gyr": None if r.gyr_rad_s is None else _vec(r.gyr_rad_s, 3, f"{name} gyr_rad_s"),
                      "acc": None if r.acc_m_s2 is None else _vec(r.acc_m_s2, 3, f"{name} acc_m_s2"),
                      "mag": None if r.mag_ut is None else _vec(r.mag_ut, 3, f"{name} mag_ut"),
                      "q_enu": q}
    return {"type": "snapshot", "t_us": int(s.t_us), "imus": imus,
            "arms": {side: _vec(q, 7, f"{side} arm q_rad") for side, q in s.arm_q_rad.items()},
            "segments": {n: _pose(p, n) for n, p in s.segments_torso.items()},
            "hand_targets": {n: _pose(p, f"{n} hand target") for n, p in s.hand_targets_base.items()},
            "pinch": {side: {"x_f_m": float(x), "force_n": float(s.haptic_force_n.get(side, 0.0))}
                      for side, x in s.pinch_x_f_m.items()},
            "haptic": {side: float(f) for side, f in s.haptic_force_n.items()}}


class RosBridge:
    """Publishes snapshots on ROS topics through a supervised child (see the module's table)."""

    def __init__(self, *, master_uri: str | None = None, ros_ip: str | None = None,
                 ros_hostname: str | None = None, ns: str = "/hapsuit", prefix: str = "hapsuit/",
                 max_rate_hz: float = 100.0, std: dict | None = None, connect_timeout_s: float = 5.0,
                 log_dir: Path | None = None, env: dict | None = None):
        config = {"ns": ns.rstrip("/"), "prefix": prefix, "connect_timeout_s": connect_timeout_s,
                  "variance": {k: float(v) ** 2 for k, v in {**DEFAULT_STD, **(std or {})}.items()}}
        self._min_period_s = 1.0 / max_rate_hz
        self._t_next = -1e9
        self._lock = threading.Condition()
        self.published = 0
        self.errors: list[tuple[str, str]] = []
        self.exits: list[dict] = []
        log_dir = Path(log_dir or os.environ.get("ROS_LOG_DIR") or tempfile.gettempdir())
        self._child = SupervisedChild(
            "hapsuit_ros.bridge_side", ["--config", json.dumps(config)],
            environment.child_env(master_uri, ros_ip, ros_hostname, env), self._on_frame,
            log_dir / f"hapsuit-bridge-{os.getpid()}.log")
        self._child.start()

    def _on_frame(self, frame: dict) -> None:
        with self._lock:
            if frame["type"] == "published":
                self.published = frame["count"]
            elif frame["type"] == "error":
                self.errors.append((frame["code"], frame["message"]))
            elif frame["type"] == "exited":
                self.exits.append(frame)
            self._lock.notify_all()

    def publish(self, snapshot: SuitSnapshot) -> bool:
        """Hand a snapshot to the ROS side; False when dropped by the rate limit."""
        now, period = time.monotonic(), self._min_period_s
        if now < self._t_next:
            return False
        # on schedule, so that jitter in the caller's own rate does not drop snapshots; after a
        # stall at most one extra snapshot catches up
        self._t_next = max(self._t_next + period, now - period)
        self._child.send(snapshot_frame(snapshot), key="snapshot")
        return True

    def wait_published(self, count: int, timeout_s: float) -> bool:
        """Block until the child has published ``count`` snapshots in all (True) or time runs out."""
        deadline = time.monotonic() + timeout_s
        with self._lock:
            while self.published < count:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._lock.wait(left)
        return True

    @property
    def restarts(self) -> int:
        return self._child.restarts

    def close(self) -> None:
        self._child.close()

    def __enter__(self) -> RosBridge:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
