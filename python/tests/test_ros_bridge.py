"""`RosBridge` publishes a suit snapshot on standard topics; Debian's rostopic (an independent
client) decodes each one. The snapshots come from a test loop (the live pipeline that will fill
them is issue 5's)."""

import re
import threading
import time

import numpy as np
import pytest
from ros_harness import echo_rate_hz, fields, ros  # noqa: F401 - fixture

from hapsuit.ros.bridge import ImuReading, Pose, RosBridge, SuitSnapshot

H = np.sqrt(0.5)


def snapshot(t_us: int) -> SuitSnapshot:
    return SuitSnapshot(
        t_us=t_us,
        imus={"lua": ImuReading(gyr_rad_s=[0.1, 0.2, 0.3], acc_m_s2=[0.0, 0.0, 9.81],
                                mag_ut=[20.0, 0.0, -40.0], q_earth_sensor=[1.0, 0.0, 0.0, 0.0]),
              "torso": ImuReading(gyr_rad_s=[0.0, 0.0, 0.0], acc_m_s2=[0.0, 0.0, 9.81])},
        arm_q_rad={"left": np.arange(1, 8) * 0.1},
        segments_torso={"left_upperarm": Pose([0.0, 0.18, 0.0], [H, 0.0, H, 0.0])},
        hand_targets_base={"left": Pose([0.6, 0.3, 0.1], [0.0, 1.0, 0.0, 0.0])},
        pinch_x_f_m={"left": 0.035}, haptic_force_n={"left": 1.5})


def test_rostopic_decodes_every_topic_at_the_snapshot_rate(ros):
    topics = {"/hapsuit/imu/lua": "sensor_msgs/Imu", "/hapsuit/imu/torso": "sensor_msgs/Imu",
              "/hapsuit/mag/lua": "sensor_msgs/MagneticField",
              "/hapsuit/left_arm/joint_states": "sensor_msgs/JointState",
              "/hapsuit/left_pinch/joint_states": "sensor_msgs/JointState",
              "/tf": "tf2_msgs/TFMessage", "/hapsuit/left/hand_target": "geometry_msgs/PoseStamped",
              "/hapsuit/left/haptic_wrench": "geometry_msgs/WrenchStamped"}
    with RosBridge(master_uri=ros.uri, ros_ip="127.0.0.1", log_dir=ros.home,
                   env={"ROS_HOME": str(ros.home)}) as bridge:
        stop = threading.Event()

        def pipeline():  # 100 Hz on schedule, as the pipeline's output clock
            t0 = t_next = time.monotonic()
            while not stop.is_set():
                bridge.publish(snapshot(int((time.monotonic() - t0) * 1e6)))
                t_next += 0.01
                time.sleep(max(0.0, t_next - time.monotonic()))

        feeder = threading.Thread(target=pipeline)
        feeder.start()
        try:
            assert bridge.wait_published(20, 10), bridge.exits
            echoes = {t: ros.popen_rostopic("echo", "-n", "1", t) for t in topics}
            out = {t: p.communicate(timeout=30)[0] for t, p in echoes.items()}
            rate_out = ros.popen_rostopic("echo", "-p", "-n", "300", "/hapsuit/imu/lua").communicate(timeout=30)[0]
            listing = ros.rostopic("list", "-v")
        finally:
            stop.set()
            feeder.join()
    published = dict(re.findall(r"^ \* (\S+) \[(\S+)\] \d+ publisher", listing, re.M))
    assert {t: published.get(t) for t in topics} == topics
    imu = fields(out["/hapsuit/imu/lua"])
    assert imu["frame_id"] == "hapsuit/lua"
    # NWU identity is ENU +90° about z (REP-103 orientation)
    assert float(imu["z"]) == pytest.approx(H, abs=1e-6) and float(imu["w"]) == pytest.approx(H, abs=1e-6)
    assert "orientation_covariance: [0.0012" in out["/hapsuit/imu/lua"]  # (2°)² on the diagonal
    assert "orientation_covariance: [-1.0," in out["/hapsuit/imu/torso"]  # no estimate
    assert re.search(r"z: 9\.81", out["/hapsuit/imu/lua"])
    mag = fields(out["/hapsuit/mag/lua"])
    assert float(mag["x"]) == pytest.approx(2e-5) and float(mag["z"]) == pytest.approx(-4e-5)
    arm = out["/hapsuit/left_arm/joint_states"]
    assert "left_theta1" in arm and "left_theta7" in arm and re.search(r"0\.7\d*\]", arm)
    pinch = out["/hapsuit/left_pinch/joint_states"]
    assert "position: [0.035]" in pinch and "effort: [1.5]" in pinch
    tf = fields(out["/tf"])
    assert tf["frame_id"] == "hapsuit/torso" and tf["child_frame_id"] == "hapsuit/left_upperarm"
    assert float(tf["y"]) == pytest.approx(0.18)
    target = fields(out["/hapsuit/left/hand_target"])
    assert target["frame_id"] == "base" and float(target["x"]) == pytest.approx(0.6)
    wrench = fields(out["/hapsuit/left/haptic_wrench"])
    assert wrench["frame_id"] == "hapsuit/left_pinch" and float(wrench["x"]) == pytest.approx(1.5)
    rate = echo_rate_hz(rate_out)
    print(f"rostopic echo /hapsuit/imu/lua: {rate:.1f} Hz")
    assert 90.0 < rate < 110.0


def test_bad_snapshot_is_refused_with_its_field_named():
    with pytest.raises(ValueError, match="left arm q_rad: expected 7 finite numbers"):
        from hapsuit.ros.bridge import snapshot_frame

        snapshot_frame(SuitSnapshot(t_us=0, arm_q_rad={"left": [0.0] * 6}))
