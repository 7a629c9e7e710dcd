"""Hand-to-hand passing (``hapsuit study pass``) through the whole chain on the stepped clock: the
right arm picks the bottle and brings it to the middle, the operator engages the left arm with its
own clutch, turns that hand and takes the bottle from the side, the right lets go; judged on
MuJoCo's contacts (both grippers' pads on it at once, the left's alone at the end)."""

from __future__ import annotations

import numpy as np
import pytest

from hapsuit.robots.mujoco_model import GRIPPER
from hapsuit.study.operators import draw_operator
from hapsuit.study.study import summary
from hapsuit.study.trial import MAX_PLACEMENT_ERROR_M, pass_scene, run_pass_trial


@pytest.fixture(scope="module")
def trial():
    return run_pass_trial(draw_operator(1), pass_scene())


def test_the_object_goes_from_one_gripper_to_the_other(trial):
    scene = pass_scene()
    assert trial.calibrated, "the live calibration did not complete"
    # Without a handover neither holds: the giver's pads alone, or none, or both, at the end.
    assert trial.held_at_end_by == [scene.receiver], trial
    assert trial.both_held_s > 0.3, "both grippers held it at once"
    assert trial.success and trial.drops == 0, trial
    assert trial.placement_error_m <= MAX_PLACEMENT_ERROR_M and trial.moved_m >= 0.5
    assert 5.0 < trial.completion_time_s < trial.sim_time_s
    assert 0.0 < trial.peak_grip_force_n <= GRIPPER.max_force_n + 1e-9


def test_the_pass_summary_has_the_pick_place_keys_and_its_task(trial):
    s = summary([trial], "pass")
    assert s["engine"] == "mujoco" and s["task"] == "pass" and s["paper"] is None
    for key in ("trials", "successes", "success_rate", "completion_time_mean_s", "completion_time_sd_s",
                "completion_time_s", "drops", "retries", "peak_grip_force_n", "per_object", "results"):
        assert key in s, key
    assert s["successes"] == 1 and np.isclose(s["completion_time_s"][0], trial.completion_time_s)
