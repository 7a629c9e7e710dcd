"""The study: N trials, each with its own operator (seeds 1..N), run in parallel worker processes:
pick-and-place with one of the scene's objects in turn, or hand-to-hand passing of the passing
scene's object; their results summarised in Table 3's columns beside the paper's figures (the
paper gives none for passing)."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from hapsuit.study import TASKS
from hapsuit.study.operators import draw_operator
from hapsuit.study.trial import TrialResult, pass_scene, run_pass_trial, run_trial, scene_placements

#: The paper's Table 3: 30 trials, all successful, completion time 67.4 ± 18.3 s (no per-object
#: times, drops, retries or forces reported).
PAPER = {"trials": 30, "successes": 30, "completion_time_mean_s": 67.4, "completion_time_sd_s": 18.3}




def _trial(args) -> TrialResult:
    task, seed, placement, record, render = args
    if task == "pass":
        return run_pass_trial(draw_operator(seed), placement, record=record, render=render)
    return run_trial(draw_operator(seed), placement, record=record, render=render)


def run_study(trials: int, workers: int = 2, record_dir: Path | None = None, on_result=None,
              render: Path | None = None, task: str = "pick-place") -> list[TrialResult]:
    """Trial k (0-based) has the operator of seed k + 1 and, picking and placing, the scene's
    object k mod 3 (passing: the passing scene's object); ``render``: MuJoCo's pictures of the
    first trial (a PNG)."""
    if task not in TASKS:
        raise ValueError(f"unknown task {task!r}: expected one of {', '.join(TASKS)}")
    placements = [pass_scene()] if task == "pass" else scene_placements()
    jobs = [(task, k + 1, placements[k % len(placements)], record_dir / f"trial_{k + 1:02d}.mcap" if record_dir else None,
             render if k == 0 else None) for k in range(trials)]
    results = []
    with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
        for r in pool.map(_trial, jobs):
            results.append(r)
            if on_result:
                on_result(r)
    return results


def _mean_sd(x: list[float]) -> tuple[float | None, float | None]:
    if not x:
        return None, None
    return float(np.mean(x)), float(np.std(x, ddof=1)) if len(x) > 1 else 0.0


def summary(results: list[TrialResult], task: str = "pick-place") -> dict:
    """Table 3's columns (and drops, retries, peak grip force), overall and per object; the
    paper's figures beside them for pick-and-place (none for passing: the paper gives none)."""
    def block(rs: list[TrialResult]) -> dict:
        times = [r.completion_time_s for r in rs if r.success]
        mean, sd = _mean_sd(times)
        return {"trials": len(rs), "successes": sum(r.success for r in rs),
                "success_rate": sum(r.success for r in rs) / len(rs) if rs else None,
                "completion_time_mean_s": mean, "completion_time_sd_s": sd,
                "drops": sum(r.drops for r in rs), "retries": sum(r.retries for r in rs),
                "peak_grip_force_n": max((r.peak_grip_force_n for r in rs), default=None)}
    names = list(dict.fromkeys(r.object for r in results))
    out = {"engine": "mujoco", "task": task, **block(results),
           "completion_time_s": [r.completion_time_s for r in results if r.success],
           "per_object": {n: block([r for r in results if r.object == n]) for n in names},
           "paper": PAPER if task == "pick-place" else None, "results": [r.as_dict() for r in results]}
    return out
