"""The live pipeline's safety against the simulated Baxter node over a real rosmaster: an
emergency stop while both arms are engaged reaches the node's /robot/set_super_stop within 50 ms
of the command, with no JointCommand after it; a disable the node reports on /robot/state ends the
engagement within three of its /robot/state periods. The simulated suit streams its operator (a
loaded calibration stands in for the live one, so the arms can be engaged at once)."""

from __future__ import annotations

import json
import os
import threading
import time

import pytest
from ros_harness import backend_for, ros, wait_until  # noqa: F401 - ros is a fixture

from hapsuit import _core
from hapsuit.robots.model import assets_dir, baxter_urdf_path, read_urdf
from hapsuit.ros import topics

SCENE = assets_dir() / "scenes" / "pick_place.toml"
SEGMENTS = ("torso", "left_upperarm", "left_forearm", "left_hand", "right_upperarm", "right_forearm", "right_hand")
ROBOT_STATE_PERIOD_S = 1.0 / 20.0  # the simulated node's /robot/state rate (the real robot's too)


def node_events(proc) -> dict[str, list[dict]]:
    """The node's ``event:`` lines (hapsuit.ros.sim_baxter), by name, once it has stopped."""
    out: dict[str, list[dict]] = {}
    for line in proc.stdout.read().splitlines():
        if line.startswith("event: "):
            e = json.loads(line[len("event: "):])
            out.setdefault(e["name"], []).append(e)
    return out


class Engaged:
    """A live pipeline on the Baxter back end, the simulated suit streaming to it, both arms
    engaged and commanded over ROS."""

    def __init__(self, ros):
        self.ros = ros
        self.sim = ros.start_sim()
        self.robot = backend_for(ros, speed_ratio=1.0)
        key = os.urandom(32)
        urdf = read_urdf(baxter_urdf_path())
        self.pipe = _core.LivePipeline(urdf, key, port=0, host="127.0.0.1", robot=self.robot,
                                       lengths_m=_core.sim_suit_subject_lengths(1))
        self.suit = threading.Thread(target=lambda: _core.sim_suit(
            host="127.0.0.1", port=self.pipe.port, key=key, scene_toml=SCENE.read_text(), urdf_text=urdf,
            seed=1, duration_s=12.0), daemon=True)
        self.pipe.start(None)
        self.suit.start()
        cal = {"format": "hapsuit-calibration/1", "heading_rad": 0.0,
               "mountings": {s: [1.0, 0.0, 0.0, 0.0] for s in SEGMENTS}}
        assert self.command("load_calibration", calibration=cal)["ok"]
        wait_until(lambda: self.hold() == {"left": "press the clutch to resume", "right": "press the clutch to resume"},
                   30, "fresh data from the simulated suit")
        for side in ("left", "right"):
            reply = self.command("engage", side=side)
            assert reply["ok"] and reply["changed"], reply
        wait_until(lambda: min(self.robot.raw_state()["published"].values()) > 20, 15,
                   "JointCommands of both engaged arms")

    def command(self, name: str, **kw) -> dict:
        return self.pipe.command({"type": "command", "name": name, **kw})

    def hold(self) -> dict:
        return self.pipe.snapshot()["teleop"]["hold"]

    def close(self) -> dict[str, list[dict]]:
        self.pipe.stop()
        self.robot.close()
        self.ros.stop(self.sim)
        return node_events(self.sim)


def test_an_estop_during_engagement_reaches_the_node_at_once_and_no_command_follows(ros):
    rig = Engaged(ros)
    try:
        t_command = time.time()
        reply = rig.command("estop")
        assert reply["ok"] and reply["changed"], reply
        s = rig.pipe.snapshot()
        assert s["teleop"]["engaged"] == {"left": False, "right": False}
        wait_until(lambda: not rig.robot.read_state().arms["left"].enabled, 10, "the robot to stop")
        time.sleep(1.0)  # time for any stray JointCommand to arrive
        s = rig.pipe.snapshot()
        assert s["teleop"]["hold"] == {"left": "emergency stop", "right": "emergency stop"}
        assert s["robot"]["enabled"] is False
        # a second estop changes nothing; re-engaging is refused until released
        assert rig.command("estop")["changed"] is False
        assert rig.command("engage", side="left")["ok"] is False
    finally:
        events = rig.close()
    stop = events["stop"]
    assert len(stop) == 1, events
    delay_s = stop[0]["t_unix_s"] - t_command
    print(f"estop command to the node's /robot/set_super_stop: {delay_s * 1e3:.1f} ms")
    assert delay_s < 0.05
    counts = events["commands"][0]
    assert min(counts["received"].values()) > 20, counts  # both arms were commanded before
    assert counts["after_stop"] == {"left": 0, "right": 0}, counts


def test_a_release_needs_the_operator_to_engage_again(ros):
    rig = Engaged(ros)
    try:
        rig.command("estop")
        wait_until(lambda: not rig.robot.read_state().arms["left"].enabled, 10, "the robot to stop")
        reply = rig.command("release_estop")
        assert reply["ok"] and reply["changed"], reply
        # the ROS side resets its stop and enables the robot again; the arms stay disengaged
        wait_until(lambda: rig.pipe.snapshot()["robot"]["enabled"], 10, "the robot enabled again")
        time.sleep(0.5)
        s = rig.pipe.snapshot()
        assert s["teleop"]["engaged"] == {"left": False, "right": False}
        assert s["teleop"]["hold"] == {"left": "press the clutch to resume", "right": "press the clutch to resume"}
        published = dict(rig.robot.raw_state()["published"])
        assert rig.command("engage", side="right")["ok"]
        wait_until(lambda: rig.robot.raw_state()["published"]["right"] > published["right"] + 20, 10,
                   "the right arm commanded again")
    finally:
        rig.close()


def test_a_disable_reported_by_the_node_ends_engagement_within_three_state_periods(ros):
    rig = Engaged(ros)
    try:
        other = ros.popen_rostopic("pub", "-1", topics.SET_SUPER_ENABLE, "std_msgs/Bool", "data: false")
        deadline = time.monotonic() + 15.0
        while True:  # poll fast: the moment the pipeline's engagement ends
            s = rig.pipe.snapshot()
            if not any(s["teleop"]["engaged"].values()):
                t_ended = time.time()
                break
            assert time.monotonic() < deadline, "the engagement did not end"
            time.sleep(0.002)
        other.wait(timeout=15)
        assert s["teleop"]["hold"] == {"left": "the robot is disabled (its e-stop, or another client)",
                                       "right": "the robot is disabled (its e-stop, or another client)"}
        assert s["robot"] == {"enabled": False, "error": None}
    finally:
        events = rig.close()
    disabled = events["disabled"]
    assert len(disabled) == 1, events
    delay_s = t_ended - disabled[0]["t_unix_s"]
    print(f"the node's disable to the end of engagement: {delay_s * 1e3:.1f} ms "
          f"({delay_s / ROBOT_STATE_PERIOD_S:.2f} /robot/state periods)")
    assert 0.0 < delay_s < 3 * ROBOT_STATE_PERIOD_S
