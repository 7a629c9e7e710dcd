"""`hapsuit demo` end to end for two operators (seeds: body, mountings, reaction, speed, precision)
on the ×1.5 clock (about 70 s each; a stall of a loaded machine that makes the data stale holds the
robot, and the operator then presses the clutch again): the simulated suit in its own process
streams to the live pipeline, which calibrates by prompting the operator through the warm-up and
the N/T/F poses (hard-iron offsets of 10–40 µT included; the pipeline is told nothing of the
operator's timing), engages through the clutch and teleoperates the simulated Baxter. The summary
(--json) must show the calibration done with small residuals, the wrist and finger estimates close
to the simulation's truth, and objects placed by the paper's criteria. `make soak-demo` runs 30
seeds."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

# Every object of the shipped scene.
PLACED = ("tennis_ball", "small_plastic_bottle", "glass")


@pytest.mark.parametrize("seed", [1, 7])
def test_the_demo_calibrates_tracks_the_truth_and_places_objects(tmp_path, seed):
    out = tmp_path / "demo"
    summary_path = tmp_path / "summary.json"
    cmd = [sys.executable, "-m", "hapsuit.cli", "demo", "--out", str(out), "--seed", str(seed), "--clock-scale", "1.5",
           "--json", str(summary_path)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=400)
    assert summary_path.exists(), f"no summary (rc {r.returncode}): {r.stdout[-2000:]} {r.stderr[-2000:]}"
    s = json.loads(summary_path.read_text())
    cal = s["calibration"]
    assert cal["stage"] == "done", (cal, r.stdout[-3000:])
    # The operator holds each pose a little off and sways (0.2–0.7° per joint): a few degrees of
    # residual, well inside the fit's 10° limit.
    assert all(rms < 6.0 for _, rms in cal["residual_rms_deg"]), cal["residual_rms_deg"]
    right = s["tracking"]["right"]
    # Measured: wrist median ~4 mm, p95 ~6 mm; finger distance p95 ~4 mm (one tick of motion).
    assert right["wrist"]["samples"] > 300, (right, r.stdout[-3000:])
    assert right["wrist"]["p95_mm"] < 20.0, right
    assert right["finger"]["p95_mm"] < 10.0, right
    objects = {o["name"]: o for o in s["objects"]}
    for name in PLACED:
        o = objects[name]
        assert o["success"], (o, s["not_placed"], r.stdout[-3000:])
        assert o["moved_m"] >= 0.5 and o["placement_error_m"] <= 0.05, o
    assert (out / "demo.mcap").exists()
    assert s["recording"].endswith("demo.mcap")
