"""hapsuit pbd evaluate on a small case: the skill learned from demonstrations over the box
carries the ball over it to new targets, where the plain reach-and-place runs into it. Scripted
demonstrations here (seconds each); the default, simulated operators through the whole chain
(20–50 s each), is tested on one demonstration in test_pbd_operated.py."""

from __future__ import annotations

import json

from hapsuit.cli import main


def test_the_skill_goes_over_the_box_and_the_baseline_does_not(tmp_path):
    out = tmp_path / "eval.json"
    assert main(["pbd", "evaluate", "--demos", "3", "--trials", "2", "--outside", "1", "--source", "scripted",
                 "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["source"] == "scripted" and len(r["demo_runs"]) == 3
    assert all(d["box_clearance_m"] > 0 for d in r["demo_runs"])  # the demonstrations went over the box
    assert set(r) >= {"engine", "demos", "trials", "successes", "outside", "completion_time_s"}
    assert r["engine"].startswith("mujoco ") and r["demos"] == 3 and r["trials"] == 2
    assert r["successes"] == 2 and r["collisions"] == 0 and r["clamped_commands"] == 0
    assert r["baseline"]["collisions"] == 2 and r["baseline"]["successes"] == 0
    assert r["outside"]["trials"] == 1 and r["outside"]["baseline"]["trials"] == 1
    assert r["completion_time_s"]["demos_mean"] > 0 and r["completion_time_s"]["skill_mean"] > 0


def test_the_default_demonstrators_are_simulated_operators():
    from hapsuit.cli import build_parser

    args = build_parser().parse_args(["pbd", "evaluate", "--json", "x.json"])
    assert args.source == "operator" and args.demos == 5 and args.trials == 30
