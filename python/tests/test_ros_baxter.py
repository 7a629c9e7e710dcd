"""BaxterBackend against the simulated Baxter node over a real rosmaster, with Debian's rostopic
as an independent client. (The full pipeline, sim suit -> pipeline -> back end, comes with the
live system; here a test loop stands in for the pipeline.)"""

import signal
import threading
import time

import numpy as np
import pytest
from ros_harness import backend_for, drive, drive_until_moved, echo_rate_hz, ros, wait_until  # noqa: F401 - ros is a fixture

from hapsuit import _core
from hapsuit.robots.model import BAXTER_NEUTRAL_Q_RAD
from hapsuit.ros import topics

TARGET = np.array([0.3, -0.4, 0.1, 1.0, 0.2, 1.0, 0.1])
NEUTRAL = BAXTER_NEUTRAL_Q_RAD.copy()  # where the node starts (the harness gives it the core's)
S0_LIMIT, E1_LOWER = 1.70167993878, -0.05
# The node's object: 40 % of its gripper's stroke wide, rigid as a glass (200 kN/m).
OBJECT = ("--object-pct", "40", "--object-stiffness", "200000")
OBJECT_STIFFNESS_N_PER_M = 200_000.0
# The simulated gripper reports its force in steps of 1 % of its largest (0.35 N).
FORCE_STEP_N = 0.01 * _core.SIM_GRIPPER_PARAMS["max_force_n"]


def test_arm_follows_commands_and_gripper_closes_on_object(ros):
    ros.start_sim(*OBJECT)
    with backend_for(ros, speed_ratio=1.0) as robot:
        assert robot.sides() == ["left", "right"]
        assert robot.joint_names("left") == [f"left_{j}" for j in topics.JOINTS]
        first = robot.read_state()
        assert np.allclose(first.arms["left"].q_rad, NEUTRAL) and first.arms["left"].enabled
        drive(robot, "left", TARGET, 1.5, opening_m=0.0)
        state = robot.read_state()
        np.testing.assert_allclose(state.arms["left"].q_rad, TARGET, atol=1e-6)
        np.testing.assert_allclose(state.arms["right"].q_rad, NEUTRAL, atol=1e-9)
        # The object is 40 % of the stroke wide: the fingers stop on it and squeeze it, pressing it
        # in by the force over its stiffness (in the node's stroke, then the back end's scale).
        left = state.arms["left"]
        node_stroke_m = _core.SIM_GRIPPER_PARAMS["max_opening_m"]
        pressed = left.gripper_force_n / OBJECT_STIFFNESS_N_PER_M / node_stroke_m
        assert left.gripper_opening_m == pytest.approx((0.4 - pressed) * robot.gripper_stroke_m, abs=1e-6)
        assert left.gripper_force_n > 0.5 * robot.gripper_max_force_n
        assert robot.raw_state()["published"]["right"] == 0  # an arm never commanded is left alone
        drive(robot, "left", TARGET, 1.0, opening_m=robot.gripper_stroke_m)  # 60 % at 100 %/s, then still
        opened = robot.read_state().arms["left"]
        assert opened.gripper_opening_m == pytest.approx(robot.gripper_stroke_m)
        assert opened.gripper_force_n == 0.0


def test_the_holding_force_configures_the_grippers_moving_and_holding_force(ros):
    """command_gripper_holding reaches the gripper as a "configure" of its moving and holding
    force (% of gripper_max_force_n) before the "go": the simulated gripper squeezes the object
    at 40 % with that force, not with its largest; a new holding force is configured anew."""
    ros.start_sim(*OBJECT)
    with backend_for(ros, speed_ratio=1.0) as robot:
        def squeeze(holding_n: float, seconds: float = 1.0) -> float:
            t_end = time.monotonic() + seconds
            while time.monotonic() < t_end:
                robot.command_joints("left", NEUTRAL)
                robot.command_gripper_holding("left", 0.0, holding_n)
                time.sleep(0.01)
            return robot.read_state().arms["left"].gripper_force_n

        assert squeeze(7.0, 1.5) == pytest.approx(7.0, abs=1e-9)  # 20 % of 35 N, 20 of its steps
        assert squeeze(12.0) == pytest.approx(12.0, abs=FORCE_STEP_N / 2 + 0.01)
        assert squeeze(float("inf")) == pytest.approx(robot.gripper_max_force_n)
        with pytest.raises(ValueError, match="holding force"):
            robot.command_gripper_holding("left", 0.0, float("nan"))


def test_endpoint_state_is_read_back(ros):
    ros.start_sim()
    with backend_for(ros) as robot:
        pub = ros.popen_rostopic("pub", "-r", "20", topics.endpoint_state("left"),
                                 "baxter_core_msgs/EndpointState",
                                 "{pose: {position: {x: 0.6, y: 0.8, z: 0.2}, orientation: {w: 1.0}}}")
        wait_until(lambda: robot.raw_state()["arms"]["left"]["endpoint"], 15, "an endpoint state")
        pub.send_signal(signal.SIGINT)
        endpoint = robot.raw_state()["arms"]["left"]["endpoint"]
        assert endpoint == {"p_base_m": [0.6, 0.8, 0.2], "q_base_wxyz": [1.0, 0.0, 0.0, 0.0]}


def test_limits_hold_whatever_is_commanded(ros):
    ros.start_sim()
    with backend_for(ros, speed_ratio=1.0) as robot:
        wild = NEUTRAL.copy()
        wild[0], wild[3], wild[4] = 2.5, -1.0, 2.0  # s0 past its limit, e1 below, a 2 rad jump on w0
        echo = ros.popen_rostopic("echo", "-p", "-n", "100", topics.joint_command("left"))
        connected = threading.Event()
        still = threading.Thread(target=lambda: [drive(robot, "left", NEUTRAL, 0.05)
                                                 for _ in iter(connected.is_set, True)])
        still.start()
        header = echo.stdout.readline()  # rostopic prints it with the first message it decodes
        connected.set()
        still.join()
        # drive until rostopic has its 100 messages (a loaded machine may drop some on the way)
        t_end = time.monotonic() + 10.0
        while echo.poll() is None and time.monotonic() < t_end:
            drive(robot, "left", wild, 0.1)
        if echo.poll() is None:
            echo.kill()
        # read on through the same buffered file: communicate() would skip what readline buffered
        out = header + echo.stdout.read()
        echo.wait(timeout=10)
        q = robot.read_state().arms["left"].q_rad
        assert q[0] == pytest.approx(S0_LIMIT) and q[3] == pytest.approx(E1_LOWER)
        rows = np.array([[float(x) for x in line.split(",")[:9]] for line in out.splitlines()[1:]])
        t_s, commands = rows[:, 0] * 1e-9, rows[:, 2:9]  # %time [ns], mode, command0..6
        assert len(commands) == 100
        # w0's 2 rad jump is ramped at its 4 rad/s limit: 0.04 rad per 10 ms tick. Received
        # messages may be dropped under load, so a step may span a few ticks, never a jump.
        w0 = commands[:, 4]
        assert np.max(np.abs(np.diff(w0))) <= 3 * 0.04 + 1e-9
        assert np.sum(np.isclose(np.diff(w0), 0.04)) >= 20
        ramp_s = t_s[np.argmax(w0 >= 2.0 - 1e-9)] - t_s[np.argmax(w0 > 0.0)]
        assert ramp_s >= 0.45  # 2 rad / 4 rad/s - one tick, less reception jitter
        s0 = commands[:, 0]
        assert np.max(np.abs(np.diff(s0))) <= 3 * 0.015 + 1e-9


def test_rostopic_decodes_joint_command_at_the_configured_rate(ros):
    ros.start_sim()
    with backend_for(ros, rate_hz=100.0) as robot:
        echo = ros.popen_rostopic("echo", "-p", "-n", "300", topics.joint_command("left"))
        t_end = time.monotonic() + 15.0
        while echo.poll() is None and time.monotonic() < t_end:
            drive(robot, "left", TARGET, 0.2)
        rate = echo_rate_hz(echo.communicate(timeout=10)[0])
        print(f"rostopic echo {topics.joint_command('left')}: {rate:.1f} Hz")
        assert 90.0 < rate < 110.0
        assert ros.rostopic("type", topics.joint_command("left")).strip() == "baxter_core_msgs/JointCommand"
        drive_and_echo = ros.popen_rostopic("echo", "-n", "1", topics.joint_command("left"))
        drive(robot, "left", TARGET, 1.5)
        msg = drive_and_echo.communicate(timeout=10)[0]
        assert "mode: 1" in msg and "left_s0" in msg


def test_commands_stop_and_the_arm_holds(ros):
    ros.start_sim()
    with backend_for(ros, speed_ratio=0.1) as robot:
        far = NEUTRAL.copy()
        far[0] = 1.0  # at 0.1 x 1.5 rad/s this takes ~7 s
        drive_until_moved(robot, "left", far, joint=0, past_rad=0.05)
        time.sleep(0.3)  # past stale_after_s: the ROS side holds the measured joints
        held = robot.read_state().arms["left"].q_rad.copy()
        time.sleep(1.0)
        later = robot.read_state().arms["left"].q_rad
        assert 0.05 < held[0] < 0.5, held  # it stopped on the way, far short of the target 1.0
        np.testing.assert_allclose(later, held, atol=2e-3)
        # an explicit hold while commands still flow in stops it as well
        drive(robot, "left", far, 0.3)
        robot.hold("left")
        time.sleep(0.2)
        a = robot.read_state().arms["left"].q_rad.copy()
        time.sleep(0.5)
        np.testing.assert_allclose(robot.read_state().arms["left"].q_rad, a, atol=1e-9)


def test_estop_disables_and_enable_needs_the_stop_reset(ros):
    ros.start_sim()
    with backend_for(ros, enable_timeout_s=0.5) as robot:
        robot.estop()
        wait_until(lambda: not robot.read_state().arms["left"].enabled, 10, "the robot to stop")
        robot.enable()
        wait_until(lambda: any(c == "not_enabled" for c, _ in robot.errors), 15, "not_enabled")
        message = [m for c, m in robot.errors if c == "not_enabled"][0]
        assert "e-stop" in message
        reset = ros.popen_rostopic("pub", "-r", "10", topics.SET_SUPER_RESET, "std_msgs/Empty", "{}")
        robot.enable()
        wait_until(lambda: robot.read_state().arms["left"].enabled, 20, "the robot to re-enable")
        reset.send_signal(signal.SIGINT)


def test_a_robot_disabled_by_someone_else_stays_disabled_until_enable(ros):
    ros.start_sim()
    with backend_for(ros) as robot:
        other = ros.popen_rostopic("pub", "-r", "10", topics.SET_SUPER_ENABLE, "std_msgs/Bool",
                                   "data: false")
        wait_until(lambda: any(c == "disabled" for c, _ in robot.errors), 10, "a 'disabled' error")
        ros.stop(other)
        time.sleep(0.5)
        assert not robot.read_state().arms["left"].enabled  # hapsuit did not override them
        robot.enable()
        wait_until(lambda: robot.read_state().arms["left"].enabled, 3, "the robot re-enabled")
