"""The ROS side of ``hapsuit ros-bridge``: a child under /usr/bin/python3 publishing snapshots.

Started and supervised by ``hapsuit.ros.bridge.RosBridge`` (see its module for the topics and
frame ids)::

    python3 -m hapsuit_ros.bridge_side --fd N --config JSON

Each ``snapshot`` frame is published at once, every message stamped with the same ROS time;
publishers are made on first use of a sensor or side. After every snapshot it reports
``{"type": "published", "count": n}``.
"""

from __future__ import annotations

import queue
import sys

import rospy
from geometry_msgs.msg import PoseStamped, TransformStamped, WrenchStamped
from sensor_msgs.msg import Imu, JointState, MagneticField
from tf2_msgs.msg import TFMessage

from . import node


def _diag3(variance: float) -> list[float]:
    return [variance, 0.0, 0.0, 0.0, variance, 0.0, 0.0, 0.0, variance]


def _set_quat(msg_q, q_wxyz) -> None:
    msg_q.w, msg_q.x, msg_q.y, msg_q.z = q_wxyz


def _set_vec(msg_v, v) -> None:
    msg_v.x, msg_v.y, msg_v.z = v


class BridgeSide:
    def __init__(self, parent: node.Parent, cfg: dict):
        self.parent, self.ns, self.prefix = parent, cfg["ns"], cfg["prefix"]
        self.var = cfg["variance"]
        self.pubs: dict[str, rospy.Publisher] = {}
        self.tf = rospy.Publisher("/tf", TFMessage, queue_size=10, tcp_nodelay=True)
        self.count = 0
        self.inbox: queue.Queue = queue.Queue(maxsize=1)

    def _pub(self, topic: str, cls) -> rospy.Publisher:
        if topic not in self.pubs:
            self.pubs[topic] = rospy.Publisher(topic, cls, queue_size=10, tcp_nodelay=True)
        return self.pubs[topic]

    def on_frame(self, frame: dict) -> None:
        if frame["type"] != "snapshot":
            return
        try:
            self.inbox.get_nowait()  # drop an unpublished older snapshot: only the newest counts
        except queue.Empty:
            pass
        self.inbox.put(frame)

    def _imu(self, name: str, r: dict, stamp) -> None:
        m = Imu()
        m.header.stamp, m.header.frame_id = stamp, self.prefix + name
        if r["q_enu"] is None:
            m.orientation_covariance[0] = -1.0  # sensor_msgs/Imu: "no orientation estimate"
        else:
            _set_quat(m.orientation, r["q_enu"])
            m.orientation_covariance = _diag3(self.var["orientation_rad"])
        if r["gyr"] is None:
            m.angular_velocity_covariance[0] = -1.0  # sensor_msgs/Imu: element 0 = -1, "not given"
        else:
            _set_vec(m.angular_velocity, r["gyr"])
            m.angular_velocity_covariance = _diag3(self.var["gyr_rad_s"])
        if r["acc"] is None:
            m.linear_acceleration_covariance[0] = -1.0
        else:
            _set_vec(m.linear_acceleration, r["acc"])
            m.linear_acceleration_covariance = _diag3(self.var["acc_m_s2"])
        self._pub(f"{self.ns}/imu/{name}", Imu).publish(m)
        if r["mag"] is not None:
            f = MagneticField()
            f.header = m.header
            _set_vec(f.magnetic_field, [b * 1e-6 for b in r["mag"]])  # µT -> T
            f.magnetic_field_covariance = _diag3(self.var["mag_t"])
            self._pub(f"{self.ns}/mag/{name}", MagneticField).publish(f)

    def publish(self, s: dict) -> None:
        stamp = rospy.Time.now()
        for name, r in s["imus"].items():
            self._imu(name, r, stamp)
        for side, q in s["arms"].items():
            js = JointState(name=[f"{side}_theta{i}" for i in range(1, 8)], position=q)
            js.header.stamp = stamp
            self._pub(f"{self.ns}/{side}_arm/joint_states", JointState).publish(js)
        for side, p in s["pinch"].items():
            js = JointState(name=[f"{side}_pinch"], position=[p["x_f_m"]], effort=[p["force_n"]])
            js.header.stamp = stamp
            self._pub(f"{self.ns}/{side}_pinch/joint_states", JointState).publish(js)
        if s["segments"]:
            transforms = []
            for name, pose in s["segments"].items():
                t = TransformStamped()
                t.header.stamp, t.header.frame_id = stamp, self.prefix + "torso"
                t.child_frame_id = self.prefix + name
                _set_vec(t.transform.translation, pose["p"])
                _set_quat(t.transform.rotation, pose["q"])
                transforms.append(t)
            self.tf.publish(TFMessage(transforms=transforms))
        for side, pose in s["hand_targets"].items():
            ps = PoseStamped()
            ps.header.stamp, ps.header.frame_id = stamp, "base"
            _set_vec(ps.pose.position, pose["p"])
            _set_quat(ps.pose.orientation, pose["q"])
            self._pub(f"{self.ns}/{side}/hand_target", PoseStamped).publish(ps)
        for side, force in s["haptic"].items():
            w = WrenchStamped()
            w.header.stamp, w.header.frame_id = stamp, f"{self.prefix}{side}_pinch"
            w.wrench.force.x = force
            self._pub(f"{self.ns}/{side}/haptic_wrench", WrenchStamped).publish(w)
        self.count += 1
        self.parent.send({"type": "published", "count": self.count})

    def run(self) -> None:
        while not rospy.is_shutdown():
            try:
                frame = self.inbox.get(timeout=0.5)
            except queue.Empty:
                continue
            self.publish(frame)


def main(argv: list[str] | None = None) -> int:
    return node.run_child(argv, "hapsuit_ros.bridge_side", "hapsuit_bridge", BridgeSide)


if __name__ == "__main__":
    sys.exit(main())
