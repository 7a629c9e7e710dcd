"""The bridge's live source: the live pipeline's snapshots (``LivePipeline.snapshot()``) turned into
:class:`~hapsuit.ros.bridge.SuitSnapshot` and published on the suit's ROS topics while it runs
(``hapsuit run --ros-bridge``).

What a live snapshot carries: each sensor's orientation (``ns/imu/<segment>``, with the angular
velocity and acceleration marked "not given": the pipeline keeps only its estimates), both arms'
θ1..θ7, every segment's pose in the torso frame from the arm model's forward kinematics
(the operator's lengths), the hand targets in the robot's base frame while an arm is engaged, and
each pinch device's finger distance and haptic force.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from hapsuit import _core
from hapsuit.dashboard.scene_state import Subject, human_points_torso_m
from hapsuit.ros.bridge import ImuReading, Pose, RosBridge, SuitSnapshot

# The arm model's links in the order arm_forward_kinematics gives their orientations.
LINKS = ("upperarm", "forearm", "hand")
# Where each link's frame starts, as human_points_torso_m names the points.
LINK_ORIGIN = {"upperarm": "shoulder", "forearm": "elbow", "hand": "wrist"}
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def suit_snapshot(s: dict, subject: Subject) -> SuitSnapshot:
    """A pipeline snapshot (``LivePipeline.snapshot()``) as the bridge's :class:`SuitSnapshot`."""
    out = SuitSnapshot(t_us=int(round(s["t_s"] * 1e6)))
    for sensor in s["sensors"]:
        if sensor["q_earth_sensor"] is not None:
            out.imus[sensor["segment"]] = ImuReading(gyr_rad_s=None, acc_m_s2=None,
                                                     q_earth_sensor=np.asarray(sensor["q_earth_sensor"]))
    q_arms = {side: np.asarray(a["q_human_rad"]) for side, a in s["arms"].items() if a["q_human_rad"] is not None}
    out.arm_q_rad = q_arms
    if q_arms:
        points = human_points_torso_m(q_arms, subject)
        out.segments_torso["torso"] = Pose(np.zeros(3), IDENTITY)
        for side, q in q_arms.items():
            _, _, q_links = _core.arm_forward_kinematics(
                [float(v) for v in q], side, subject.upperarm_length_m, subject.forearm_length_m,
                subject.hand_length_m)
            for link, q_wxyz in zip(LINKS, q_links):
                out.segments_torso[f"{side}_{link}"] = Pose(np.asarray(points[f"{side}_{LINK_ORIGIN[link]}"]),
                                                           np.asarray(q_wxyz))
    for side, a in s["arms"].items():
        if a["target_base_m"] is not None and a.get("target_base_wxyz") is not None:
            out.hand_targets_base[side] = Pose(np.asarray(a["target_base_m"]), np.asarray(a["target_base_wxyz"]))
        if a["pinch_x_f_m"] is not None:
            out.pinch_x_f_m[side] = a["pinch_x_f_m"]
            out.haptic_force_n[side] = a["pinch_force_n"]
    return out


class LiveBridge:
    """Publishes the running pipeline's snapshots at ``rate_hz`` from a thread of its own, through
    a :class:`RosBridge` (never blocking the pipeline: the bridge only queues the newest). The
    segments' poses use the pipeline's operator lengths unless ``subject`` gives others."""

    def __init__(self, pipe, *, rate_hz: float = 100.0, subject: Subject | None = None, **bridge_args):
        if not 0.0 < rate_hz <= 1000.0:
            raise ValueError(f"the bridge's rate must be in (0, 1000] Hz, got {rate_hz}")
        self.pipe, self.period_s = pipe, 1.0 / rate_hz
        self.subject = subject or Subject(*pipe.lengths_m)
        self.bridge = RosBridge(max_rate_hz=rate_hz, **bridge_args)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="hapsuit-live-bridge", daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        t_next = time.monotonic()
        while not self._stop.is_set():
            self.bridge.publish(suit_snapshot(self.pipe.snapshot(), self.subject))
            t_next += self.period_s
            self._stop.wait(max(0.0, t_next - time.monotonic()))

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.bridge.close()

    def __enter__(self) -> LiveBridge:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

