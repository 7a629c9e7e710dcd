"""A skill under the operator's clutch and e-stop (hapsuit.pbd.gate, the live pipeline's rules
through hapsuit._core.Engagement): an e-stop mid-skill stops the robot and nothing is commanded
after it; a disengaged arm holds, gets no command, and goes on when engaged again."""

from __future__ import annotations

import numpy as np
import pytest

from hapsuit.pbd.execute import run_skill
from hapsuit.pbd.gate import SkillGate
from hapsuit.pbd.scripted import R_DOWN
from hapsuit.pbd.skill import Primitive, Skill, learn_primitive
from hapsuit.robots.sim import SimRobot

OBJECT_XY, TARGET_XY = (0.75, -0.45), (0.70, -0.15)


def line(a, b, duration_s=1.0, dt_s=0.01) -> Primitive:
    t = np.arange(0.0, duration_s + dt_s / 2, dt_s)
    return t, np.asarray(a) + (t / duration_s)[:, None] * (np.asarray(b) - np.asarray(a))


def small_skill(transport_s: float = 1.0) -> Skill:
    prims = {"approach": learn_primitive("object", [line([0, 0, 0.15], [0, 0, 0.02])]),
             "transport": learn_primitive("target", [line([0.05, -0.3, 0.02], [0, 0, 0.02], transport_s)]),
             "retreat": learn_primitive("target", [line([0, 0, 0.02], [0, 0, 0.15])])}
    return Skill(side="right", R_base_hand=R_DOWN, primitives=prims, close_command_m=0.040, open_command_m=0.084,
                 holding_force_n=10.0, held_opening_m=0.067, grasp_duration_s=0.5, release_duration_s=0.3,
                 force_profile_n=np.zeros(21))


class CountingRobot(SimRobot):
    """The simulated Baxter with the ball on the table, counting each command with the tick it
    came at."""

    def __init__(self):
        super().__init__()
        self.ticks, self.commands, self.holding_forces_n = 0, [], []
        self.add_object("tennis_ball", *OBJECT_XY)

    def advance(self, dt_s):
        super().advance(dt_s)
        self.ticks += 1

    def command_joints(self, side, q_rad):
        self.commands.append((self.ticks, side, "joints"))
        super().command_joints(side, q_rad)

    def command_gripper_holding(self, side, opening_m, holding_force_n):
        self.commands.append((self.ticks, side, "gripper"))
        self.holding_forces_n.append(holding_force_n)
        super().command_gripper_holding(side, opening_m, holding_force_n)


@pytest.mark.parametrize("how", ["command", "request"])  # from a thread / from a signal handler
def test_an_estop_mid_skill_stops_the_robot_and_nothing_is_commanded_after_it(how):
    robot = CountingRobot()
    gate = SkillGate(robot, "right")
    assert gate.command({"name": "engage", "side": "right"})["ok"]
    at = 150

    def tick():
        if robot.ticks == at:
            getattr(gate, how)({"name": "estop"})

    report = run_skill(small_skill(), robot, OBJECT_XY, TARGET_XY, robot.table_z_m, on_tick=tick, gate=gate)
    assert report.stopped == "emergency stop" and gate.replies[-1]["changed"]
    assert any(t < at for t, _, _ in robot.commands)
    assert [c for c in robot.commands if c[0] >= at] == []
    assert not robot.read_state().arms["right"].enabled  # the robot's own stop
    q = robot.read_state().arms["right"].q_rad
    robot.advance(0.5)
    assert np.allclose(robot.read_state().arms["right"].q_rad, q, atol=1e-6)  # it holds


def test_a_disengaged_arm_holds_without_commands_and_goes_on_when_engaged_again():
    robot = CountingRobot()
    gate = SkillGate(robot, "right")
    assert not gate.command({"name": "engage", "side": "left"})["ok"]  # not the skill's arm: not in use
    gate.command({"name": "engage", "side": "right"})
    off, on, held_q = 100, 300, []

    def tick():
        if robot.ticks == off:
            assert gate.command({"name": "disengage", "side": "right"})["changed"]
            assert not gate.command({"name": "disengage", "side": "right"})["changed"]  # a second one: no-op
            assert gate.hold_reason() == "press the clutch to resume"
        elif off < robot.ticks < on:
            held_q.append(robot.read_state().arms["right"].q_rad)
        elif robot.ticks == on:
            assert gate.command({"name": "engage", "side": "right"})["changed"]

    free = run_skill(small_skill(), CountingRobot(), OBJECT_XY, TARGET_XY, robot.table_z_m)
    report = run_skill(small_skill(), robot, OBJECT_XY, TARGET_XY, robot.table_z_m, on_tick=tick, gate=gate)
    assert report.stopped is None and report.grasped and free.grasped and gate.hold_reason() is None
    assert [c for c in robot.commands if off <= c[0] < on] == []
    assert np.ptp(np.array(held_q), axis=0).max() < 1e-3  # held still
    # the whole skill ran, the hold's time on top
    assert report.completion_time_s >= free.completion_time_s + 0.9 * (on - off) * 0.01


def test_the_grasp_squeezes_with_the_demonstrations_holding_force():
    """The skill closes the gripper with its holding force (Baxter's holding force setting, the
    simulated grippers' stall force) and opens it with the gripper's own limit; the simulated
    gripper then holds the ball at that force, not at its 35 N maximum."""
    robot = CountingRobot()
    report = run_skill(small_skill(), robot, OBJECT_XY, TARGET_XY, robot.table_z_m)
    assert report.grasped, report
    assert robot.holding_forces_n[0] == float("inf") and 10.0 in robot.holding_forces_n, robot.holding_forces_n
    assert 5.0 <= report.grip_force_n <= 10.5, report.grip_force_n
