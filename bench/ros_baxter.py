"""The Baxter back end against the simulated Baxter node, on loopback (`make bench-ros`).

Latency, in two paths through the same master, in one run:
- hapsuit: BaxterBackend.command_joints -> channel -> ROS child (100 Hz loop) -> JointCommand
  -> sim_baxter (100 Hz) -> /robot/joint_states -> child -> channel -> read_state;
- rospy alone (the peer): a plain rospy node under /usr/bin/python3 that publishes a
  JointCommand the moment it sees the previous step in /robot/joint_states.
Each measures, over many small steps of left_w2, the time from the command to the first state
showing it, and prints p50/p99 and the ratio. Both are bounded below by the sim's 100 Hz tick;
hapsuit's fixed-rate JointCommand loop adds 0 or 1 tick, depending on its phase against the sim's
(hence several sessions).

The publisher's period, measured apart (issue 18: the pipeline hands the robot back end a new
target; the ROS side's JointCommand loop sends the newest target at its own 100 Hz): a plain rospy
subscriber on /robot/limb/left/joint_command stamps each JointCommand as it receives it
(``time.monotonic``, the same clock as the bench's), and for each step the delay is from
``command_joints`` to the first JointCommand carrying the new target: the wait for the loop's next
tick (uniform over its 10 ms period if the loop keeps its rate) plus the channel to the ROS child
and the loopback TCP hop to the subscriber (so an upper bound of command → publish).

Recovery (no peer: plain rospy does not recover at all): the time from the start of the back end,
from a killed ROS side, and from a restarted master (with the robot's node) until the robot is
ready again.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python" / "tests"))
from ros_harness import Ros, backend_for  # noqa: E402

from hapsuit.robots.model import BAXTER_NEUTRAL_Q_RAD  # noqa: E402

STEPS = 150
SESSIONS = 5  # each a new back end, so a new phase between its 100 Hz loop and the sim's
NEUTRAL = BAXTER_NEUTRAL_Q_RAD.copy()

PEER = r"""
import json, sys, time, threading, rospy
from baxter_core_msgs.msg import JointCommand
from sensor_msgs.msg import JointState
rospy.init_node("peer", disable_signals=True)
pub = rospy.Publisher("/robot/limb/left/joint_command", JointCommand, queue_size=1, tcp_nodelay=True)
rospy.Publisher("/robot/set_super_enable", __import__("std_msgs.msg").msg.Bool, queue_size=1, latch=True).publish(True)
names = ["left_" + j for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]
q = json.loads(sys.argv[2])  # the core's neutral pose, from the bench
seen = threading.Event(); want = [None]
def cb(m):
    if want[0] is not None and abs(dict(zip(m.name, m.position))["left_w2"] - want[0]) < 1e-9:
        seen.set()
rospy.Subscriber("/robot/joint_states", JointState, cb, tcp_nodelay=True)
time.sleep(1.5)
out = []
for i in range(int(sys.argv[1])):
    want[0] = q[6] = 0.001 * (i % 20 + 1) * (1 if i % 2 else -1)
    seen.clear(); t0 = time.perf_counter()
    deadline = t0 + 1.0
    while not seen.is_set() and time.perf_counter() < deadline:
        pub.publish(JointCommand(mode=1, command=q, names=names)); seen.wait(0.01)
    out.append(time.perf_counter() - t0)
print(" ".join("%.6f" % x for x in out))
"""


WATCH = r"""
import sys, time, rospy
from baxter_core_msgs.msg import JointCommand
rospy.init_node("watch", disable_signals=True)
def cb(m):
    w2 = dict(zip(m.names, m.command)).get("left_w2")
    if w2 is not None:
        print("%.6f %.12f" % (time.monotonic(), w2), flush=True)
rospy.Subscriber("/robot/limb/left/joint_command", JointCommand, cb, tcp_nodelay=True)
print("ready", flush=True)
while sys.stdin.readline():
    pass
"""


def hapsuit_latencies(world: Ros, steps: int, commanded: list | None = None) -> list[float]:
    """Command -> first measured state showing it, per step; `commanded` gets (time.monotonic()
    at the command, the target of left_w2) per step."""
    out = []
    with backend_for(world, speed_ratio=1.0) as robot:
        q = NEUTRAL.copy()
        for i in range(steps):
            q[6] = 0.001 * (i % 20 + 1) * (1 if i % 2 else -1)
            t0 = time.perf_counter()
            if commanded is not None:
                commanded.append((time.monotonic(), q[6]))
            robot.command_joints("left", q)
            while abs(robot.read_state().arms["left"].q_rad[6] - q[6]) > 1e-9:
                time.sleep(0.0002)
                if time.perf_counter() - t0 > 1.0:
                    break
            out.append(time.perf_counter() - t0)
            robot.command_joints("left", q)
    return out


def publish_delays(commanded: list, published: list) -> tuple[np.ndarray, int]:
    """Per command (t, target), the delay to the first JointCommand at or after t carrying that
    target; and the number of commands never seen published."""
    delays, missed, j = [], 0, 0
    for t0, want in commanded:
        while j < len(published) and published[j][0] < t0:
            j += 1
        k = next((k for k in range(j, len(published)) if abs(published[k][1] - want) < 1e-9), None)
        if k is None:
            missed += 1
        else:
            delays.append(published[k][0] - t0)
    return np.array(delays), missed


def recovery_times(world: Ros) -> dict[str, float]:
    out = {}
    t0 = time.perf_counter()
    with backend_for(world) as robot:
        out["start (enable, first state)"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        first = robot.ros_pid
        os.kill(first, signal.SIGKILL)
        while robot.ros_pid == first:
            time.sleep(0.001)
        robot.wait_ready(15)
        out["ROS side killed -> ready"] = time.perf_counter() - t0
        sim = world.procs[-1]
        t0 = time.perf_counter()
        world.stop_master()
        world.stop(sim)
        world.start_master()
        world.start_sim()
        t_up = time.perf_counter()
        robot.wait_ready(15)
        out["master + robot restarted -> ready"] = time.perf_counter() - t_up
        out["  (of which restarting them)"] = t_up - t0
    return out


def main() -> int:
    world = Ros(Path(tempfile.mkdtemp(prefix="hapsuit-bench-ros-")))
    world.start_master()
    world.start_sim()
    try:
        watch = subprocess.Popen(["/usr/bin/python3", "-c", WATCH], env=world.env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                 text=True)
        assert watch.stdout.readline().strip() == "ready", "the JointCommand watcher did not start"
        lines: list[str] = []  # read as they come, so the watcher never waits on a full pipe
        reader = threading.Thread(target=lambda: lines.extend(watch.stdout), daemon=True)
        reader.start()
        time.sleep(1.0)  # its subscription connected
        commanded: list = []
        ours = np.array([x for _ in range(SESSIONS) for x in hapsuit_latencies(world, STEPS // SESSIONS, commanded)])
        time.sleep(0.2)  # the last JointCommands delivered
        watch.stdin.close()
        watch.terminate()
        reader.join(timeout=5.0)
        published = [(float(t), float(v)) for t, v in (line.split() for line in lines)]
        delays, missed = publish_delays(commanded, published)
        peer_out = subprocess.run(["/usr/bin/python3", "-c", PEER, str(STEPS), json.dumps(NEUTRAL.tolist())], env=world.env,
                                  capture_output=True, text=True, timeout=120, check=True).stdout
        peer = np.array([float(x) for x in peer_out.split()])
        recovery = recovery_times(world)
    finally:
        world.close()
    print(f"command -> measured state, {STEPS} steps, loopback, sim at 100 Hz")
    for name, lat in (("hapsuit BaxterBackend", ours), ("rospy alone (peer)", peer)):
        p50, p99 = np.percentile(lat, [50, 99]) * 1e3
        print(f"  {name:24s} p50 {p50:6.2f} ms   p99 {p99:6.2f} ms")
    print(f"  ratio hapsuit/peer: p50 {np.median(ours) / np.median(peer):.2f}")
    if len(delays):
        p50, p99 = np.percentile(delays, [50, 99]) * 1e3
        print(f"command_joints -> its JointCommand received by a subscriber (the 100 Hz publisher's wait included), "
              f"{len(delays)} steps: p50 {p50:.2f} ms, p99 {p99:.2f} ms, max {delays.max() * 1e3:.2f} ms, "
              f"min {delays.min() * 1e3:.2f} ms" + (f"; {missed} never seen" if missed else ""))
    print("recovery")
    for name, seconds in recovery.items():
        print(f"  {name:36s} {seconds:5.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
