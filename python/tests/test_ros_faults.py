"""Faults with real ROS: no master, a robot that will not enable, mismatching message definitions,
the robot's node gone and back, the master restarting."""

import os
import re
import signal
import time

import numpy as np
import pytest
from ros_harness import Ros, backend_for, drive, ros, wait_until  # noqa: F401 - ros is a fixture

from hapsuit.robots.baxter import BaxterError
from hapsuit.ros import topics

TARGET = np.array([0.3, -0.4, 0.1, 1.0, 0.2, 1.0, 0.1])


def test_no_master_is_a_clear_error(tmp_path):
    world = Ros(tmp_path)  # nothing listens on its port
    with pytest.raises(BaxterError, match="no ROS master answers at ROS_MASTER_URI="
                       + world.uri.replace(".", r"\.")) as err:
        backend_for(world, connect_timeout_s=0.5)
    assert err.value.code == "no_master"


def test_a_stopped_robot_is_not_enabled_clearly(ros):
    ros.start_sim("--estop")
    with pytest.raises(BaxterError, match=r"not enabled .* stopped \(e-stop button state 1, source 1\): release the e-stop") as err:
        backend_for(ros, enable_timeout_s=0.5)
    assert err.value.code == "not_enabled"


@pytest.mark.parametrize("mismatch, topic", [
    ("JointCommand", "/robot/limb/(left|right)/joint_command"),  # we publish, the robot refuses us (either arm's first)
    ("AssemblyState", topics.ROBOT_STATE)])  # the robot publishes, we refuse it
def test_a_robot_with_other_message_definitions_is_refused_clearly(ros, mismatch, topic):
    ros.start_sim("--mismatch", mismatch)
    with pytest.raises(BaxterError) as err:
        backend_for(ros)
    assert err.value.code == "message_mismatch"
    message = str(err.value)
    print(message)
    assert re.search(f"topic {topic}: the robot's side uses baxter_core_msgs/{mismatch}/{'0' * 32}", message)
    assert f"hapsuit's generated messages are baxter_core_msgs/{mismatch}/" in message


def test_robot_node_gone_and_back(ros):
    sim = ros.start_sim()
    with backend_for(ros, speed_ratio=1.0) as robot:
        drive(robot, "left", TARGET, 1.0)
        sim.send_signal(signal.SIGKILL)
        sim.wait()
        wait_until(lambda: not robot.read_state().arms["left"].enabled, 3, "the arm reported lost")
        ros.start_sim()  # back at neutral and disabled, as after a reboot
        other = TARGET + 0.1
        drive(robot, "left", other, 2.0)  # the back end re-enables it and commands resume
        state = robot.read_state().arms["left"]
        assert state.enabled
        np.testing.assert_allclose(state.q_rad, other, atol=1e-6)
        assert robot.restarts == 0  # the ROS side itself stayed up


def test_master_restart_restarts_the_ros_side(ros):
    sim = ros.start_sim()
    with backend_for(ros, speed_ratio=1.0) as robot:
        drive(robot, "left", TARGET, 1.0)
        ros.stop_master()
        ros.stop(sim)
        wait_until(lambda: any(c == "master_lost" for c, _ in robot.errors), 10, "master_lost")
        assert not robot.read_state().arms["left"].enabled
        ros.start_master()
        ros.start_sim()
        robot.wait_ready(10)
        assert robot.restarts >= 1
        other = TARGET - 0.1
        # follow until there (bounded): at 1.5 rad/s a 0.1 rad step takes 0.1 s unloaded
        t_end = time.monotonic() + 15.0
        while (np.max(np.abs(robot.read_state().arms["left"].q_rad - other)) > 1e-6
               and time.monotonic() < t_end):
            drive(robot, "left", other, 0.2)
        np.testing.assert_allclose(robot.read_state().arms["left"].q_rad, other, atol=1e-6)


def test_a_crashed_ros_side_is_restarted_and_the_arm_holds_meanwhile(ros):
    ros.start_sim()
    with backend_for(ros, speed_ratio=0.1) as robot:
        far = TARGET.copy()
        far[0] = 1.2  # 0.15 rad/s: still on its way when the ROS side dies
        drive(robot, "left", far, 0.5)
        first = robot.ros_pid
        os.kill(first, signal.SIGKILL)
        wait_until(lambda: robot.exits, 3, "the supervisor to see the exit")
        assert robot.exits[0]["code"] == -signal.SIGKILL
        time.sleep(0.4)  # past the robot's 0.2 s command timeout
        wait_until(lambda: robot.ros_pid != first, 5, "a new ROS side")
        robot.wait_ready(10)
        held = robot.read_state().arms["left"].q_rad.copy()
        time.sleep(0.5)
        np.testing.assert_allclose(robot.read_state().arms["left"].q_rad, held, atol=1e-9)
        assert held[0] < 1.0 and robot.restarts == 1
        drive(robot, "left", held + 0.02, 1.0)  # and it follows again
        np.testing.assert_allclose(robot.read_state().arms["left"].q_rad, held + 0.02, atol=1e-6)
