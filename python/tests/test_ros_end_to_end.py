"""End to end over real ROS 1, nothing mocked: the simulated suit (the core's simulated operator,
streaming the wire protocol over UDP) → the live pipeline → BaxterBackend (its ROS child) → the
simulated Baxter node on the core's simulated world with the scene's objects; the suit's topics
from the pipeline's snapshots (LiveBridge); Debian's rostopic as the independent client."""

from __future__ import annotations

import json
import os
import re
import signal
import threading
import time

import numpy as np
from ros_harness import backend_for, fields, ros, wait_until  # noqa: F401 - ros is a fixture

from hapsuit import _core
from hapsuit.robots.model import assets_dir, baxter_urdf_path, read_urdf
from hapsuit.ros import topics
from hapsuit.ros.live import LiveBridge

SCENE = assets_dir() / "scenes" / "pick_place.toml"
SEED = 1
# The simulated operator's protocol (~40 s), the clutch at the neutral place, then the first
# object (the tennis ball): above it, down, pinch, lift, carry, put down, open (spec/sim-suit.md).
SUIT_S = 56.0
GRIPPER_STROKE_M = 0.1  # the simulated gripper's 0..100 %


def test_suit_drives_the_simulated_baxter_over_ros(ros, tmp_path):
    sim = ros.start_world_sim(SCENE, "--gripper-stroke-m", str(GRIPPER_STROKE_M))
    key = os.urandom(32)
    urdf = read_urdf(baxter_urdf_path())
    with backend_for(ros, speed_ratio=1.0, gripper_stroke_m=GRIPPER_STROKE_M) as robot:
        pipe = _core.LivePipeline(urdf, key, port=0, host="127.0.0.1", robot=robot,
                                  lengths_m=_core.sim_suit_subject_lengths(SEED))
        suit_report = {}
        suit = threading.Thread(target=lambda: suit_report.update(_core.sim_suit(
            host="127.0.0.1", port=pipe.port, key=key, scene_toml=SCENE.read_text(), urdf_text=urdf,
            seed=SEED, duration_s=SUIT_S)))
        samples = []  # (t_s, engaged, q_rad, q_cmd_rad, gripper opening, gripper force)
        with LiveBridge(pipe, master_uri=ros.uri, ros_ip="127.0.0.1", rate_hz=50.0, log_dir=ros.home,
                        env={"ROS_HOME": str(ros.home), "ROS_LOG_DIR": str(ros.home / "log")}):
            pipe.start(None)
            suit.start()
            hz = echo = None
            try:
                while suit.is_alive():
                    s = pipe.snapshot()
                    r = s["arms"]["right"]
                    samples.append((s["t_s"], r["engaged"], r["q_rad"], r["q_cmd_rad"],
                                    r["gripper_opening_m"], r["gripper_force_n"]))
                    if r["engaged"] and hz is None:
                        # Debian's rostopic, while the arm is teleoperated: the command rate, and
                        # the suit's topics as decoded by an independent client
                        hz = ros.popen_rostopic("hz", "-w", "1000", topics.joint_command("right"))
                        echo = {t: ros.popen_rostopic("echo", "-n", "1", t) for t in (
                            "/hapsuit/right_arm/joint_states", "/hapsuit/imu/right_hand", "/tf",
                            "/hapsuit/right/hand_target", "/hapsuit/right_pinch/joint_states")}
                    time.sleep(0.05)
                calibration = pipe.snapshot()["calibration"]
                assert calibration["stage"] == "done", calibration
                # the suit's data has stopped: the pipeline holds and the arm stays where it is
                wait_until(lambda: (pipe.snapshot()["hold"] or "").startswith("no fresh data"), 5,
                           "the pipeline to hold on stale data")
                time.sleep(0.3)
                q_held = np.array(robot.read_state().arms["right"].q_rad)
                time.sleep(1.0)
                q_later = np.array(robot.read_state().arms["right"].q_rad)
            finally:
                pipe.stop()
                if hz is not None:
                    hz.send_signal(signal.SIGINT)
        final = pipe.snapshot()
        ros.stop(sim)
        objects_line = [line for line in sim.stdout.read().splitlines() if line.startswith("objects: ")]
    assert suit_report["clutch_presses_s"], suit_report
    n, p50, p99, _ = final["latency_us"]["arrival_to_command"]
    print(f"datagram arrival to JointCommand handed to the ROS side: p50 {p50} µs, p99 {p99} µs ({n} commands)")

    # The arm follows: while engaged, the measured joints reach the commanded ones (the ROS
    # round trip and the servo lag in between), and the commands themselves moved far.
    engaged = [x for x in samples if x[1]]
    assert len(engaged) > 100, f"engaged in {len(engaged)} of {len(samples)} snapshots"
    q = np.array([x[2] for x in engaged])
    q_cmd = np.array([x[3] for x in engaged])
    err = np.max(np.abs(q - q_cmd), axis=1)
    travel = np.max(np.ptp(q_cmd, axis=0))
    print(f"engaged {len(engaged)} snapshots; commanded travel {travel:.2f} rad; |q - q_cmd| "
          f"p50 {np.median(err):.4f} rad, p95 {np.percentile(err, 95):.4f} rad")
    assert travel > 0.3
    assert np.median(err) < 0.03 and np.percentile(err, 95) < 0.15

    # The gripper closed on the ball: stopped open at about its width, squeezing it.
    gripping = [x for x in engaged if x[5] > 1.0]
    assert gripping, "the gripper never gripped"
    opening = np.median([x[4] for x in gripping])
    print(f"gripping in {len(gripping)} snapshots at {opening * 1000:.1f} mm, up to {max(x[5] for x in gripping):.1f} N")
    assert 0.05 < opening < 0.075  # the tennis ball is 67 mm wide

    # The ball was carried off its place on the simulated robot's table.
    assert objects_line, "the simulated Baxter printed no objects"
    ball = next(o for o in json.loads(objects_line[0][len("objects: "):]) if o["name"] == "tennis_ball")
    moved_m = float(np.hypot(ball["position_m"][0] - 0.70, ball["position_m"][1] + 0.70))
    print(f"tennis ball at {ball['position_m']}, moved {moved_m * 100:.0f} cm, held by {ball['held_by']}")
    assert moved_m > 0.3 and ball["held_by"] is None  # carried and put down

    # Debian's rostopic: JointCommand at the configured 100 Hz, and the suit's topics decoded.
    # (rostopic hz, not echo -p: printing every row does not keep up on a machine this busy)
    rates = [float(r) for r in re.findall(r"average rate: ([0-9.]+)", hz.communicate(timeout=10)[0])]
    assert rates, "rostopic hz printed no rate"
    print(f"rostopic hz {topics.joint_command('right')}: {rates[-1]:.1f} Hz")
    rate = rates[-1]
    assert 90.0 < rate < 110.0
    out = {topic: proc.communicate(timeout=10)[0] for topic, proc in echo.items()}
    assert "right_theta1" in out["/hapsuit/right_arm/joint_states"]
    imu = fields(out["/hapsuit/imu/right_hand"])
    assert imu["frame_id"] == "hapsuit/right_hand" and imu["angular_velocity_covariance"].startswith("[-1.0,")
    assert fields(out["/hapsuit/right/hand_target"])["frame_id"] == "base"
    assert fields(out["/tf"])["frame_id"] == "hapsuit/torso" and "hapsuit/right_forearm" in out["/tf"]
    assert "right_pinch" in out["/hapsuit/right_pinch/joint_states"]
    # Holding once the suit's data stopped.
    np.testing.assert_allclose(q_later, q_held, atol=1e-3)
