"""``hapsuit study pick-place`` / ``hapsuit study pass``: the paper's user study (Table 3) in MuJoCo. ``--trials`` trials,
each with its own simulated operator (body size, sensor mounting, movement speed, visual delay,
reaction time, perception error: hapsuit.study.operators, every figure from the motor-control
literature) who watches the MuJoCo scene and teleoperates Baxter through the whole chain: the
operator's arm motion → the suit's IMU and pinch-board packets (hapsuit._core.SteppedSuit) → the
live pipeline (attitude filters, the live N/T/F calibration, body solver, mapping, CLIK, haptics)
on a stepped clock → MujocoRobot. Success: the object moved ≥ 50 cm, placed ≤ 5 cm from its
target, never dropped. Prints Table 3's columns beside the paper's; see docs/study.md.
``pass`` (or ``--task pass``): hand-to-hand passing (assets/scenes/pass.toml, no figures in the
paper): the right arm picks the bottle and brings it to the middle, the left hand (its own
clutch, turned 90°) takes it from the side, the right lets go, the left carries it on. Success:
both grippers held it at once, the left alone holds it at the end within 5 cm of where it was to
go, off the table, never dropped, moved ≥ 50 cm."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from hapsuit.study import TASKS


def register(subparsers) -> None:
    p = subparsers.add_parser("study", help="the paper's user study (Table 3) in MuJoCo", description=__doc__)
    p.add_argument("task", nargs="?", choices=TASKS, default=None,
                   help="pick-place (the paper's Table 3) or pass (hand-to-hand passing)")
    p.add_argument("--task", dest="task_option", choices=TASKS, default=None, help="the task, as the positional")
    p.add_argument("--trials", type=int, default=30, help="number of trials, one operator each (default 30)")
    p.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--json", type=Path, metavar="FILE", help="write the results as JSON here")
    p.add_argument("--plot", type=Path, metavar="FILE.png", help="draw the completion-time histogram")
    p.add_argument("--record", type=Path, metavar="DIR", help="record each trial as DIR/trial_NN.mcap")
    p.add_argument("--render", type=Path, metavar="FILE.png",
                   help="MuJoCo's offscreen pictures of the first trial (object lifted, the end; needs EGL)")
    p.set_defaults(func=run)


def _fmt(mean, sd) -> str:
    return "—" if mean is None else f"{mean:.1f} ± {sd:.1f}"


def run(args: argparse.Namespace) -> int:
    if args.render:
        # MuJoCo picks its OpenGL back end when first imported: headless, EGL (OSMesa is absent here).
        os.environ.setdefault("MUJOCO_GL", "egl")
    from hapsuit.commands import console
    from rich.table import Table

    from hapsuit.study.study import run_study, summary

    if args.trials < 1:
        print("hapsuit study: --trials must be at least 1", file=sys.stderr)
        return 2
    if args.task and args.task_option and args.task != args.task_option:
        print(f"hapsuit study: the task {args.task} and --task {args.task_option} disagree", file=sys.stderr)
        return 2
    task = args.task or args.task_option
    if task is None:
        print(f"hapsuit study: name the task ({' or '.join(TASKS)})", file=sys.stderr)
        return 2
    if args.record:
        args.record.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()

    def progress(r) -> None:
        state = "ok" if r.success else ("gave up" if r.gave_up else "failed")
        t = f"{r.completion_time_s:.1f} s" if r.completion_time_s else "—"
        console.print(f"trial seed {r.seed:2d} {r.object:22s} {state:8s} {t:>8s}  retries {r.retries} drops {r.drops} "
                      f"placed {r.placement_error_m * 100:.1f} cm off, moved {r.moved_m * 100:.0f} cm")

    results = run_study(args.trials, args.workers, args.record, progress, render=args.render, task=task)
    s = summary(results, task)
    s["wall_s"] = time.monotonic() - t0
    paper = s["paper"]
    title = (f"pick-and-place, {s['trials']} trials (MuJoCo) beside the paper's Table 3" if paper else
             f"hand-to-hand passing, {s['trials']} trials (MuJoCo; the paper gives no figures)")
    table = Table(title=title)
    for c in ("", "trials", "success", "completion time [s]", "drops", "retries", "peak grip force [N]"):
        table.add_column(c, justify="right")
    if paper:
        table.add_row("paper", str(paper["trials"]), "100 %", _fmt(paper["completion_time_mean_s"], paper["completion_time_sd_s"]), "—", "—", "—")
    rows = [("all", s)] + (list(s["per_object"].items()) if len(s["per_object"]) > 1 else [])
    for name, b in rows:
        table.add_row(name, str(b["trials"]), f"{b['successes']}/{b['trials']}",
                      _fmt(b["completion_time_mean_s"], b["completion_time_sd_s"]), str(b["drops"]), str(b["retries"]),
                      f"{b['peak_grip_force_n']:.1f}")
    console.print(table)
    console.print(f"wall time {s['wall_s']:.0f} s with {args.workers} workers")
    if args.json:
        args.json.write_text(json.dumps(s, indent=2))
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.hist(s["completion_time_s"], bins=12, color="#4a7")
        if paper:
            ax.axvline(paper["completion_time_mean_s"], color="k", ls="--", label=f"paper's mean ({paper['completion_time_mean_s']} s)")
            ax.legend()
        ax.set_xlabel("completion time [s]")
        ax.set_ylabel("trials")
        ax.set_title(f"{task}: {s['successes']}/{s['trials']} successful trials")
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
    return 0
