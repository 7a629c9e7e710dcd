"""Foxglove live (``hapsuit run --foxglove [PORT]``): a WebSocket server of Foxglove's protocol
(PyPI ``foxglove-sdk``) carrying the recording's channels with the recording's schemas and bytes
(ROS 1 messages, ``ros1msg`` definitions, made by the same Rust serialiser as the MCAP file,
``_core.ros1_*``), so a Foxglove layout made for a recording shows the live suit and robot too:

- ``/robot_description`` (std_msgs/String): the URDF, sent again every second for new clients;
- ``/tf`` (tf2_msgs/TFMessage): ``earth`` → ``<segment>_sensor``, each sensor's orientation (as
  recorded), and, once calibrated, the human segments: ``earth`` → ``torso`` (the torso sensor's
  orientation through its mounting) and ``torso`` → ``<side>_upperarm``, ``_forearm``, ``_hand``
  (each at its proximal joint, oriented as its DH frame; the arm model's forward kinematics with
  the operator's lengths, as the ROS bridge publishes them), so the 3-D panel shows the skeleton;
  and ``base`` → every robot link a joint chain reaches (39 of Baxter's 48; the core's forward
  kinematics of the URDF at the measured joints, joints the snapshot lacks such as the head's at 0),
  so the URDF is drawn in its measured pose (links fixed to the base, e.g. the pedestal, are not
  sent);
- ``/human/<side>/joint_states`` (θ1..θ7 [rad]), ``/human/<side>/wrist`` (geometry_msgs/PointStamped,
  frame ``torso`` [m]), as recorded: at the ticks that solved the arms for teleoperation;
- ``/robot/<side>/joint_states`` (position only: the snapshot has no velocities),
  ``/robot/<side>/gripper`` (opening [m] as position, grip force [N] as effort);
- ``/haptic/<side>`` (hapsuit_msgs/HapticForce: force [N], x_f [m]; x_g is NaN: the snapshot
  does not carry the finger-mapped gripper opening).

Each message is stamped (header and log time) with the tick's time on the pipeline clock."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import foxglove
import numpy as np
from scipy.spatial.transform import Rotation

from hapsuit import _core
from hapsuit.export.motion import SIDES
from hapsuit.live_out import LiveOutputError
from hapsuit.robots.model import RobotModel, baxter_urdf_path, read_urdf
from hapsuit.ros.live import suit_snapshot
from hapsuit.processed_session import Subject

ROBOT_DESCRIPTION_EVERY_US = 1_000_000
GRIPPER_JOINT = "gripper"
HUMAN_JOINTS = [f"theta{i}" for i in range(1, 8)]
ZERO = [0.0, 0.0, 0.0]


def _wxyz(r: Rotation) -> list[float]:
    return [float(v) for v in r.as_quat(scalar_first=True)]


class RobotFrames:
    """``base`` → each URDF link that a chain of joints reaches, by the core's forward kinematics."""

    def __init__(self, urdf_path, urdf_text: str):
        self.models = {}
        for link in ET.fromstring(urdf_text).iter("link"):
            name = link.get("name")
            try:
                self.models[name] = RobotModel.from_urdf(urdf_path, base="base", tip=name)
            except ValueError:  # the base itself, or a link no joint moves relative to it
                pass

    def transforms(self, joints_rad: dict[str, float]) -> list[tuple[str, str, list, list]]:
        t = np.array([m.fk(np.array([joints_rad.get(j, 0.0) for j in m.joint_names])) for m in self.models.values()])
        q = Rotation.from_matrix(t[:, :3, :3]).as_quat(scalar_first=True)
        return [("base", name, t[k, :3, 3].tolist(), q[k].tolist()) for k, name in enumerate(self.models)]


def human_transforms(s: dict, subject: Subject) -> list[tuple[str, str, list, list]]:
    """``earth`` → ``torso`` and ``torso`` → each solved arm segment, from one snapshot."""
    torso = next((x for x in s["sensors"] if x["segment"] == "torso"), None)
    if torso is None or torso["q_earth_sensor"] is None or torso["q_torso_sensor"] is None:
        return []
    q_earth_torso = (Rotation.from_quat(torso["q_earth_sensor"], scalar_first=True)
                     * Rotation.from_quat(torso["q_torso_sensor"], scalar_first=True).inv())
    out = [("earth", "torso", ZERO, _wxyz(q_earth_torso))]
    for name, pose in suit_snapshot(s, subject).segments_torso.items():
        if name != "torso":
            out.append(("torso", name, [float(v) for v in pose.p_m], [float(v) for v in pose.q_wxyz]))
    return out


def channel_types() -> dict[str, str]:
    """Every topic served and its message type (as in the recording, spec/recording.md)."""
    out = {"/robot_description": "std_msgs/String", "/tf": "tf2_msgs/TFMessage"}
    for side in SIDES:
        out |= {f"/human/{side}/joint_states": "sensor_msgs/JointState", f"/human/{side}/wrist": "geometry_msgs/PointStamped",
                f"/robot/{side}/joint_states": "sensor_msgs/JointState", f"/robot/{side}/gripper": "sensor_msgs/JointState",
                f"/haptic/{side}": "hapsuit_msgs/HapticForce"}
    return out


class FoxgloveLive:
    def __init__(self, lengths_m, *, host: str = "127.0.0.1", port: int = 8765):
        """``lengths_m``: the operator's upper arm, forearm, hand and shoulder width [m]
        (``LivePipeline.lengths_m``)."""
        self.subject = Subject(*lengths_m)
        self.urdf_text = read_urdf(baxter_urdf_path())
        self.robot_frames = RobotFrames(baxter_urdf_path(), self.urdf_text)
        self.robot_joints = {side: RobotModel.baxter_arm(side).joint_names for side in SIDES}
        self.context = foxglove.Context()
        definitions = dict(_core.ros1_schemas())
        self.channels = {
            topic: foxglove.Channel(topic, message_encoding="ros1", context=self.context,
                                    schema=foxglove.Schema(name=kind, encoding="ros1msg", data=definitions[kind].encode()))
            for topic, kind in channel_types().items()}
        try:
            self.server = foxglove.start_server(name="hapsuit", host=host, port=port, context=self.context)
        except RuntimeError as e:  # the SDK's error for an address in use or not ours
            raise LiveOutputError(f"--foxglove: cannot serve on {host}:{port}: {e}") from None
        self._description_sent_us: int | None = None

    @property
    def port(self) -> int:
        return self.server.port

    def _log(self, topic: str, data: bytes, t_us: int) -> None:
        self.channels[topic].log(data, log_time=max(t_us, 0) * 1000)

    def publish(self, s: dict) -> None:
        t = s["tick_t_us"]
        if self._description_sent_us is None or t - self._description_sent_us >= ROBOT_DESCRIPTION_EVERY_US:
            self._log("/robot_description", _core.ros1_string(self.urdf_text), t)
            self._description_sent_us = t
        tf = [("earth", f"{x['segment']}_sensor", ZERO, x["q_earth_sensor"])
              for x in s["sensors"] if x["q_earth_sensor"] is not None] + human_transforms(s, self.subject)
        joints = {n: q for side, a in s["arms"].items() if a.get("q_rad") is not None
                  for n, q in zip(self.robot_joints[side], a["q_rad"])}
        if joints:
            tf += self.robot_frames.transforms(joints)
        if tf:
            self._log("/tf", _core.ros1_transforms(t, tf), t)
        for side, a in s["arms"].items():
            if a["q_human_rad"] is not None:
                self._log(f"/human/{side}/joint_states", _core.ros1_joint_state(t, HUMAN_JOINTS, a["q_human_rad"], [], []), t)
            if a["wrist_torso_m"] is not None:
                self._log(f"/human/{side}/wrist", _core.ros1_point(t, "torso", list(a["wrist_torso_m"])), t)
            if a.get("q_rad") is not None:
                names = self.robot_joints[side][: len(a["q_rad"])]
                self._log(f"/robot/{side}/joint_states", _core.ros1_joint_state(t, names, a["q_rad"], [], []), t)
                self._log(f"/robot/{side}/gripper", _core.ros1_joint_state(
                    t, [GRIPPER_JOINT], [a["gripper_opening_m"]], [], [a["gripper_force_n"]]), t)
            if a["pinch_x_f_m"] is not None:
                self._log(f"/haptic/{side}", _core.ros1_haptic(t, side, a["pinch_force_n"], a["pinch_x_f_m"], math.nan), t)

    def close(self) -> None:
        self.server.stop()
