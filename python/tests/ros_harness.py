"""Real ROS 1 for the tests: a rosmaster on a free loopback port, the simulated Baxter node and
Debian's rostopic, each a subprocess under /usr/bin/python3 (rospy.init_node runs once per
process). Nothing here is mocked."""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hapsuit import _core
from hapsuit.robots.model import BAXTER_NEUTRAL_Q_RAD
from hapsuit.robots.baxter import joint_limits
from hapsuit.ros import environment

ROS_PY = "/usr/bin/python3"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def fields(text: str) -> dict[str, str]:
    """`key: value` lines of rostopic's YAML, later keys of the same name kept as key#2, ..."""
    out: dict[str, str] = {}
    for m in re.finditer(r"^[ \t]*(-?[ \t]*[A-Za-z_]+):[ \t]*(.*)$", text, re.M):
        key = m.group(1).lstrip("- ").strip()
        while key in out:
            key += "#"
        out[key] = m.group(2).strip().strip('"')
    return out


def echo_rate_hz(out: str) -> float:
    """The rate [Hz] of the rows `rostopic echo -p` printed: their count over the time from the
    first to the last reception (`%time`, ns); messages delayed by a stall of rostopic are still
    counted, since they are queued, not lost."""
    lines = [line for line in out.splitlines() if line]
    assert len(lines) > 20, f"rostopic echo -p printed too little: {out[:500]}"
    k = lines[0].split(",").index("%time")
    t_s = np.array([int(line.split(",")[k]) for line in lines[1:]]) * 1e-9
    return (len(t_s) - 1) / float(t_s[-1] - t_s[0])


def wait_until(predicate, timeout_s: float, what: str, period_s: float = 0.02):
    deadline = time.monotonic() + timeout_s
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(period_s)


class Ros:
    """One test's ROS world: its master's URI and the environment every process gets."""

    def __init__(self, tmp: Path):
        self.port = free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        self.home = tmp / "ros_home"
        self.home.mkdir(parents=True, exist_ok=True)
        self.env = environment.child_env(self.uri, "127.0.0.1", extra={
            "ROS_HOME": str(self.home), "ROS_LOG_DIR": str(self.home / "log")})
        self.env.pop("ROS_HOSTNAME", None)
        self.master: subprocess.Popen | None = None
        self.procs: list[subprocess.Popen] = []

    def master_online(self) -> bool:
        try:
            with socket.create_connection(("127.0.0.1", self.port), timeout=0.2):
                return True
        except OSError:
            return False

    def start_master(self) -> None:
        self.master = subprocess.Popen(["rosmaster", "--core", "-p", str(self.port)], env=self.env,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wait_until(self.master_online, 10, f"rosmaster on port {self.port}")

    def stop_master(self) -> None:
        self.master.send_signal(signal.SIGTERM)  # a background rosmaster ignores SIGINT
        self.master.wait(timeout=10)
        wait_until(lambda: not self.master_online(), 5, "the master's port to close")

    def start_sim(self, *args: str) -> subprocess.Popen:
        proc = subprocess.Popen(
            [ROS_PY, "-m", "hapsuit_ros.sim_baxter", "--limits", json.dumps(joint_limits()),
             "--neutral-q-rad", json.dumps(BAXTER_NEUTRAL_Q_RAD.tolist()), "--gripper", json.dumps(_core.SIM_GRIPPER_PARAMS),
             *args], env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        line = proc.stdout.readline()
        assert line.startswith("sim_baxter: up"), f"the simulated Baxter did not start: {line}"
        self.procs.append(proc)
        return proc

    def start_world_sim(self, scene: Path, *args: str) -> subprocess.Popen:
        """The simulated Baxter node on the core's simulated world with the scene's objects: the
        project's interpreter (its Rust extension) with Debian's ROS packages on the path."""
        env = {**self.env, "PYTHONPATH": f"{self.env['PYTHONPATH']}:/usr/lib/python3/dist-packages"}
        proc = subprocess.Popen(
            [sys.executable, "-m", "hapsuit_ros.sim_baxter", "--limits", json.dumps(joint_limits()),
             "--world", str(scene), *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        line = proc.stdout.readline()
        assert line.startswith("sim_baxter: up"), f"the simulated Baxter did not start: {line}{proc.stdout.read()}"
        self.procs.append(proc)
        return proc

    def stop(self, proc: subprocess.Popen) -> None:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    def rostopic(self, *args: str, timeout_s: float = 20) -> str:
        """Debian's rostopic, an independent client; returns its stdout."""
        out = subprocess.run(["rostopic", *args], env=self.env, capture_output=True, text=True,
                             timeout=timeout_s)
        assert out.returncode == 0, f"rostopic {' '.join(args)} failed: {out.stderr}"
        return out.stdout

    def popen_rostopic(self, *args: str) -> subprocess.Popen:
        proc = subprocess.Popen(["rostopic", *args], env=self.env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        self.procs.append(proc)
        return proc

    def close(self) -> None:
        for proc in self.procs:
            self.stop(proc)
        if self.master is not None and self.master.poll() is None:
            self.stop_master()


@pytest.fixture
def ros(tmp_path):
    """A fresh master for one test (its own port, ROS_HOME in the test's folder)."""
    if not Path(ROS_PY).exists() or not any(
            (Path(p) / "rosmaster").exists() for p in os.environ.get("PATH", "").split(":")):
        pytest.fail("Debian's ROS 1 is not installed: run `make ros`")
    world = Ros(tmp_path)
    world.start_master()
    yield world
    world.close()


def drive(backend, side: str, q_rad, seconds: float, rate_hz: float = 100.0,
          opening_m: float | None = None) -> None:
    """Stand in for the live pipeline: send one target at rate_hz for a while."""
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end:
        backend.command_joints(side, q_rad)
        if opening_m is not None:
            backend.command_gripper(side, opening_m)
        time.sleep(1.0 / rate_hz)


def drive_until_moved(backend, side: str, q_rad, joint: int, past_rad: float, timeout_s: float = 10.0,
                      rate_hz: float = 100.0) -> None:
    """Send one target at rate_hz until the measured joint has passed `past_rad` (a loaded
    machine may start the arm late, so the test waits for motion rather than for a fixed time)."""
    t_end = time.monotonic() + timeout_s
    while backend.read_state().arms[side].q_rad[joint] < past_rad:
        assert time.monotonic() < t_end, f"{side} joint {joint} did not pass {past_rad} rad in {timeout_s} s"
        backend.command_joints(side, q_rad)
        time.sleep(1.0 / rate_hz)


def backend_for(ros: Ros, **kw):
    from hapsuit.robots.baxter import BaxterBackend

    return BaxterBackend(master_uri=ros.uri, ros_ip="127.0.0.1", log_dir=ros.home,
                         env={"ROS_HOME": str(ros.home), "ROS_LOG_DIR": str(ros.home / "log")}, **kw)
