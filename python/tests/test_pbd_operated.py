"""Demonstrations by a simulated operator through the whole chain (suit → live pipeline →
MuJoCo robot): one pick-and-place over the box is a success that never touches the box and
clears it, its recording's calibration is not in the demonstration, and a skill learned from it
alone carries the ball over the box to a new target."""

from __future__ import annotations

import numpy as np
import pytest

from hapsuit.pbd.evaluate import _trial, box_clearance_m, demonstrate
from hapsuit.pbd.extract import extract
from hapsuit.pbd.skill import learn
from hapsuit.recording import read_messages

OBJECT_XY, TARGET_XY = (0.75, -0.56), (0.67, 0.0)


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    path = tmp_path_factory.mktemp("operated") / "demo.mcap"
    info = demonstrate("operator", path, OBJECT_XY, TARGET_XY, 0.25, seed=0)  # a failure or a box contact raises
    return path, info, extract(path)


def test_an_operator_demonstration_goes_over_the_box_and_places_the_ball(demo):
    path, info, d = demo
    assert info["operator_seed"] == 1000 and info["movement_time_factor"] > 1.0
    assert info["operator_completion_time_s"] > 0
    assert box_clearance_m(d) > 0.0  # the held ball's bottom above the box's top wherever it was over it
    # the hand let go near the target and grasped near the object (where the operator saw them)
    assert np.hypot(*(d.p_object_base_m[:2] - OBJECT_XY)) < 0.03
    assert np.hypot(*(d.p_target_base_m[:2] - TARGET_XY)) < 0.05


def test_the_demonstration_begins_at_the_arm_s_first_command(demo):
    path, _, d = demo
    ticks: dict[str, set] = {"/robot/right/joint_states": set(), "/robot/right/command": set()}
    for m in read_messages(path, topics=list(ticks)):
        ticks[m.topic].add(m.t_us)
    joints, first_command = sorted(ticks["/robot/right/joint_states"]), min(ticks["/robot/right/command"])
    assert (first_command - joints[0]) / 1e6 > 20.0  # the live calibration came first
    kept = [t for t in joints if t >= first_command]
    assert len(d.t_s) == len(kept) and d.t_s[0] == 0.0


def test_a_skill_from_the_operator_s_demonstration_carries_the_ball_over_the_box(demo):
    skill = learn([demo[2]])
    r = _trial("skill", skill, (0.72, -0.58), (0.70, 0.02))
    assert r["success"] and not r["collision"] and r["clamped"] == 0
