"""The simulated Baxter node's gripper (hapsuit.ros.gripper_percent, stdlib: the node runs under
Debian's Python without the core) against the shared vectors the core's
``hapsuit_sim::gripper_percent::PercentGripper`` generates (spec/vectors/gripper_percent_step.json,
crates/hapsuit-sim/tests/gripper_percent_vectors.rs). Under 0.1 s."""

import json
from pathlib import Path

import pytest

from hapsuit.ros.gripper_percent import PercentGripper

VECTORS = Path(__file__).resolve().parents[2] / "spec" / "vectors" / "gripper_percent_step.json"


def test_step_computes_the_shared_vectors():
    cases = json.loads(VECTORS.read_text())["cases"]
    assert len(cases) >= 15
    for c in cases:
        g = PercentGripper(c["object_pct"])
        g.position_pct = c["position_pct"]
        g.go(c["go_pct"])
        g.configure(c["holding_force_pct"])
        g.step(c["dt_s"])
        assert g.position_pct == pytest.approx(c["position_next_pct"], abs=1e-12), c["note"]
        assert g.force_pct == pytest.approx(c["force_pct"], abs=1e-12), c["note"]
        assert g.moving() == c["moving"], c["note"]
