"""The study (hapsuit.study): operators drawn inside the stated ranges, and two trials through the
whole chain (operator → SteppedSuit's IMU and pinch packets → live pipeline → MujocoRobot) on the
stepped clock: each operator is calibrated by the live N/T/F protocol, engages, and the gripper
closes on the object with a force the gripper's specification bounds."""

from __future__ import annotations

import numpy as np
import pytest

from hapsuit.robots.mujoco_model import GRIPPER
from hapsuit.study.operators import draw_operator
from hapsuit.study.study import run_study, summary


def test_operators_are_drawn_inside_the_stated_ranges_and_differ():
    ops = [draw_operator(s) for s in range(1, 31)]
    for o in ops:
        assert 0.0 <= o.fitts_a_s <= 0.2 and 0.1 <= o.fitts_b_s_per_bit <= 0.2
        assert 0.10 <= o.visual_delay_s <= 0.20 and 0.18 <= o.reaction_s <= 0.35
        assert 2.0 <= o.sigma_depth_m / o.sigma_across_m <= 3.0
    assert len({o.reaction_s for o in ops}) == 30
    o = ops[0]
    # Fitts' law, Shannon form: one bit more (D/W + 1 doubled) costs b.
    assert o.movement_time_s(0.3, 0.1) - o.movement_time_s(0.1, 0.1) == pytest.approx(o.fitts_b_s_per_bit)


@pytest.fixture(scope="module")
def two_trials():
    return run_study(2, workers=2)


def test_two_trials_go_through_the_whole_chain(two_trials):
    for r in two_trials:
        assert r.calibrated, f"seed {r.seed}: the live calibration did not complete"
        assert 0.0 < r.peak_grip_force_n <= GRIPPER.max_force_n + 1e-9
        assert r.sim_time_s > 15.0  # calibration, engagement and a task, not an early exit
    assert [r.object for r in two_trials] == ["tennis_ball", "small_plastic_bottle"]


def test_the_summary_has_table_3s_columns(two_trials):
    s = summary(two_trials)
    assert s["engine"] == "mujoco" and s["trials"] == 2
    assert s["successes"] == sum(r.success for r in two_trials)
    assert len(s["completion_time_s"]) == s["successes"]
    assert set(s["per_object"]) == {"tennis_ball", "small_plastic_bottle"}
    assert np.isclose(s["paper"]["completion_time_mean_s"], 67.4)
