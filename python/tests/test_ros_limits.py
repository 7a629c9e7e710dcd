"""The ROS side's joint step (hapsuit.ros.limits, stdlib: it runs under Debian's Python without the
core) against the shared vectors the core's ``JointLimits::step_towards`` generates
(spec/vectors/joint_limit_step.json, crates/hapsuit-core/tests/joint_limit_vectors.rs). Under 0.1 s."""

import json
from pathlib import Path

import pytest

from hapsuit.ros.limits import JointLimit, parse_limits

VECTORS = Path(__file__).resolve().parents[2] / "spec" / "vectors" / "joint_limit_step.json"


def test_step_towards_computes_the_shared_vectors():
    cases = json.loads(VECTORS.read_text())["cases"]
    assert len(cases) >= 10
    for c in cases:
        limit = JointLimit(c["lower_rad"], c["upper_rad"], c["velocity_rad_s"])
        q = limit.step_towards(c["q_rad"], c["goal_rad"], c["dt_s"], c["speed"])
        assert q == pytest.approx(c["q_next_rad"], abs=1e-12), c["note"]


def test_a_missing_joint_is_named():
    with pytest.raises(ValueError, match=r"\['left_w2'\]"):
        parse_limits({"left_w1": [-1.0, 1.0, 2.0]}, ["left_w1", "left_w2"])
