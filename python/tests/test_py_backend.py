"""The live pipeline driving a Python robot back end (``LivePipeline(robot=...)``, the PyO3 adapter
crates/hapsuit-py/src/py_backend.rs): calls reach the object, its exceptions put the robot in error
(both arms hold, the snapshot says why), a back end whose joints are not the URDF's is refused."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from hapsuit import _core
from hapsuit.robots.model import BAXTER_NEUTRAL_Q_RAD, baxter_urdf_path, read_urdf
from hapsuit.robots.base import ArmState, RobotBackend, RobotState
from hapsuit.robots.sim import SimRobot

NEUTRAL = BAXTER_NEUTRAL_Q_RAD.tolist()


class Recorder(RobotBackend):
    """A one-arm back end that counts what the pipeline asks of it."""

    def __init__(self, joints=None, fail_after_reads: int | None = None):
        self.joints = joints or [f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]
        self.reads = 0
        self.holds: list = []
        self.stops = self.releases = 0
        self.fail_after_reads = fail_after_reads

    def sides(self):
        return ["left"]

    def joint_names(self, side):
        return list(self.joints)

    def read_state(self):
        self.reads += 1
        if self.fail_after_reads is not None and self.reads > self.fail_after_reads:
            raise ConnectionError("the robot went away")
        return RobotState(t_us=self.reads, arms={"left": ArmState(
            q_rad=np.array(NEUTRAL), dq_rad_s=np.zeros(7), gripper_opening_m=0.08, gripper_force_n=0.0)})

    def command_joints(self, side, q_rad):
        raise AssertionError("never engaged without a calibration")

    def command_gripper(self, side, opening_m):
        raise AssertionError("never commanded while holding")

    def hold(self, side=None):
        self.holds.append(side)

    def estop(self):
        self.stops += 1

    def release_estop(self):
        self.releases += 1


def _pipe(robot, **kw):
    return _core.LivePipeline(read_urdf(baxter_urdf_path()), os.urandom(32), port=0, clock_scale=10.0,
                              host="127.0.0.1", robot=robot, **kw)


def _run(pipe, seconds: float):
    pipe.start(seconds)
    while pipe.running():
        time.sleep(0.02)


def test_the_pipeline_reads_and_holds_a_python_back_end_arm_by_arm():
    robot = Recorder()
    pipe = _pipe(robot)
    _run(pipe, 1.0)
    pipe.stop()
    s = pipe.snapshot()
    assert s["ticks"] >= 90 and s["hold"] == "no calibration yet"
    # one read per tick for the one arm in use (none for the right arm), plus the snapshot's
    assert robot.reads == s["ticks"] + 1
    assert robot.holds == []  # never engaged: never commanded, nothing to hold
    reply = pipe.command({"type": "command", "name": "estop"})
    assert reply["ok"] and reply["changed"]
    assert robot.holds == ["left"] and robot.stops == 1  # the arm in use held, then the robot's stop
    assert pipe.command({"type": "command", "name": "release_estop"})["ok"] and robot.releases == 1
    assert s["arms"]["left"]["q_rad"] == NEUTRAL and s["arms"]["left"]["gripper_opening_m"] == 0.08
    assert "q_rad" not in s["arms"]["right"]


def test_a_python_exception_puts_the_robot_in_error_with_its_message():
    pipe = _pipe(Recorder(fail_after_reads=20))
    _run(pipe, 1.0)
    pipe.stop()  # the run went on: the error is the robot's state, not the pipeline's end
    s = pipe.snapshot()
    assert s["ticks"] >= 90
    assert s["robot"]["error"] == "robot back end failed: ConnectionError: the robot went away"
    assert s["robot"]["enabled"] is False
    assert s["teleop"]["hold"]["left"] == "the robot back end reports an error"
    assert "q_rad" not in s["arms"]["left"]


def test_a_back_end_must_match_the_urdf_and_have_the_methods():
    with pytest.raises(ValueError, match="the back end's left joints are"):
        _pipe(Recorder(joints=[f"j{i}" for i in range(7)]))
    with pytest.raises(TypeError, match="lacks sides, joint_names, read_state"):
        _pipe(object())
    with pytest.raises(ValueError, match="objects are for the simulated robot's table"):
        _pipe(Recorder(), objects=[("glass", 0.7, 0.0, None)])


def test_a_simulated_python_world_is_moved_on_by_the_pipeline_clock():
    robot = SimRobot()
    pipe = _pipe(robot)
    _run(pipe, 1.0)
    pipe.stop()
    ticks = pipe.snapshot()["ticks"]
    assert robot.read_state().t_us == pytest.approx(ticks * 10_000, abs=1)  # advance(dt) once a tick


def test_the_estop_reaches_a_simulated_python_robot_which_refuses_commands_until_released():
    robot = SimRobot()
    pipe = _pipe(robot)
    assert pipe.command({"type": "command", "name": "estop"})["changed"]
    assert not robot.read_state().arms["left"].enabled
    with pytest.raises(RuntimeError, match="emergency-stopped"):
        robot.command_joints("left", np.array(NEUTRAL))
    with pytest.raises(RuntimeError, match="emergency-stopped"):
        robot.command_gripper("right", 0.02)
    assert pipe.command({"type": "command", "name": "release_estop"})["changed"]
    assert robot.read_state().arms["left"].enabled
    robot.command_joints("left", np.array(NEUTRAL))
