"""The simulated Baxter node's gripper (hapsuit.ros.gripper_percent, stdlib: the node runs under
Debian's Python without the core) against the shared vectors the simulated Baxter's own gripper
generates (``hapsuit_sim::gripper::SimGripper`` behind ``gripper_percent::PercentGripper``:
spec/vectors/gripper_percent_step.json, crates/hapsuit-sim/tests/gripper_percent_vectors.rs), and
the constants the node is given against the core's. Under 0.1 s."""

import json
from pathlib import Path

import pytest

from hapsuit import _core
from hapsuit.ros.gripper_percent import Contact, GripperParams, PercentGripper

VECTORS = Path(__file__).resolve().parents[2] / "spec" / "vectors" / "gripper_percent_step.json"


def test_steps_compute_the_shared_vectors():
    doc = json.loads(VECTORS.read_text())
    params = GripperParams(**doc["params"])
    steps = 0
    for c in doc["cases"]:
        g = PercentGripper(params, Contact(**c["object"]) if c["object"] else None)
        for k, s in enumerate(c["steps"]):
            g.go(s["go_pct"])
            if s["holding_force_pct"] is not None:
                g.configure(s["holding_force_pct"])
            g.step(s["dt_s"])
            where = f"{c['note']}, step {k}"
            assert g.position_pct() == pytest.approx(s["position_pct"], abs=1e-9), where
            assert g.force_pct() == pytest.approx(s["force_pct"], abs=1e-9), where
            assert g.moving() == s["moving"], where
            steps += 1
    assert steps >= 150


def test_the_vectors_are_of_the_simulated_baxters_gripper():
    """The vectors' constants are the simulated Baxter's (what the harness gives the node)."""
    assert json.loads(VECTORS.read_text())["params"] == _core.SIM_GRIPPER_PARAMS
