"""``hapsuit eval arms``: a processed session against its ``truth.csv`` over the task phase: per
arm the wrist error's RMS, 95th percentile and maximum, and each joint angle's RMSE (instants with
|θ2| > 80° left out, SPEC.md); ``--plot`` draws the estimated and true wrist x, y, z over time and
the error, as the paper's Figs. 9–12.

``hapsuit eval arms --sweep DIR``: the MuJoCo subjects (made into DIR first when missing, as
``hapsuit simulate-mujoco`` does; report subjects 20–29 by default) processed by each method
(``hapsuit process`` with ``--method paper`` and ``--method hapsuit``; the reference peer: offline
VQF 9D with a sphere fit of the whole session's magnetometer and hapsuit's own three-pose
calibration; and the boards' true orientations through that calibration, the model's floor),
printed per scenario as the distribution over subjects (median, p95, worst subject) of the wrist
error's RMS and maximum and the joint RMSE (each session's worse arm). A session a method cannot
process is counted and named, not fatal. ``--plot`` draws each subject's wrist RMS."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

from hapsuit.commands import print_error
from hapsuit import arms


def register(subparsers) -> None:
    p = subparsers.add_parser("arms", help="arm motion capture against a session's truth, or over the MuJoCo subjects",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("session", type=Path, nargs="?", metavar="SESSION", help="the session folder (with truth.csv)")
    p.add_argument("processed", type=Path, nargs="?", metavar="DIR", help="the folder hapsuit process wrote (arms.csv)")
    p.add_argument("--truth", type=Path, metavar="FILE", help="the reference (default: SESSION/truth.csv)")
    p.add_argument("--plot", type=Path, metavar="FILE.png", help="draw the wrist traces and errors (with --sweep: each subject's wrist RMS)")
    sweep = p.add_argument_group("sweep over the MuJoCo subjects")
    sweep.add_argument("--sweep", type=Path, metavar="DIR", help="the folder of the MuJoCo sessions (made when missing)")
    sweep.add_argument("--subjects", default="report", metavar="LIST",
                       help="report (20-29, the default), tuning (0-19), all, or numbers and ranges: 0,3,20-22")
    sweep.add_argument("--methods", default=",".join(arms_sweep_methods()), metavar="LIST",
                       help="comma-separated, of: " + ", ".join(arms_sweep_methods()))
    sweep.add_argument("--task-s", type=float, metavar="S", help="sessions with a task this long (default: each scenario's)")
    sweep.add_argument("--max-pose-misfit-deg", type=float, metavar="DEG",
                       help="the calibration's refusal limit for every method (default: hapsuit process's)")
    sweep.add_argument("--geometry", choices=arms.GEOMETRIES, metavar="NAME",
                       help="how every method finds the arms' segment vectors: functional or poses "
                            f"(default: hapsuit process's, {arms.DEFAULT_GEOMETRY})")
    sweep.add_argument("--off", action="append", default=[], choices=("mag_whole_session", "smooth", "girdle", "girdle_fit", "stated_lengths"),
                       help="switch an offline step off for every method (repeatable), for ablations")
    sweep.add_argument("--scenario", action="append", choices=arms.SCENARIOS,
                       help="only this scenario (repeatable; default: all five variants)")
    sweep.add_argument("--without", action="append", default=[], metavar="FEATURE",
                       help="sessions of bodies without this feature (repeatable): girdle, carrying, axis_offset, tissue, pose_errors")
    sweep.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), metavar="N", help="parallel workers")
    p.set_defaults(func=run)


def arms_sweep_methods() -> tuple[str, ...]:
    from hapsuit.arms_sweep import METHODS

    return METHODS


def plot(results: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from hapsuit.arms_io import write_bytes_atomic

    fig, axes = plt.subplots(4, len(results), figsize=(7 * len(results), 9), sharex=True, squeeze=False)
    for col, r in enumerate(results):
        t = (np.asarray(r["t_us"]) - r["t_us"][0]) * 1e-6
        ref = np.asarray(r["wrist_reference_m"]) * 100
        est = np.asarray(r["wrist_estimate_m"]) * 100
        for k, axis in enumerate("xyz"):
            ax = axes[k][col]
            ax.plot(t, ref[:, k], "k-", lw=1.0, label="truth")
            ax.plot(t, est[:, k], "r--", lw=1.0, label="estimate")
            ax.set_ylabel(f"wrist {axis} [cm]")
            ax.grid(alpha=0.3)
        axes[0][col].set_title(f"{r['side']} arm: RMS {r['wrist_rms_m'] * 100:.2f} cm, max {r['wrist_max_m'] * 100:.2f} cm")
        axes[0][col].legend(loc="upper right", fontsize=8)
        err = np.linalg.norm(est - ref, axis=1)
        axes[3][col].plot(t, err, "b-", lw=0.8)
        axes[3][col].set_ylabel("error [cm]")
        axes[3][col].set_xlabel("time in the task [s]")
        axes[3][col].grid(alpha=0.3)
    fig.tight_layout()
    import io
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    write_bytes_atomic(path, buf.getvalue())


def _cm(d: dict) -> str:
    return "—" if math.isnan(d["median"]) else f"{d['median'] * 100:.2f} / {d['p95'] * 100:.2f} / {d['worst'] * 100:.2f} (s{d['worst_subject']})"


def _deg(d: dict) -> str:
    return "—" if math.isnan(d["median"]) else f"{math.degrees(d['median']):.1f} / {math.degrees(d['p95']):.1f} / {math.degrees(d['worst']):.1f} (s{d['worst_subject']})"


def run_sweep(args: argparse.Namespace, console) -> int:
    import time

    from rich.table import Table

    from hapsuit import arms_sweep
    from hapsuit.mujoco_body.sweep import generate, parse_subjects, selected_variants, specs

    try:
        subjects = parse_subjects(args.subjects)
    except ValueError as e:
        print_error(console, f"hapsuit eval arms: {e}")
        return 2
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    unknown = [m for m in methods if m not in arms_sweep.METHODS]
    if unknown:
        print_error(console, f"hapsuit eval arms: unknown methods {unknown} (expected {', '.join(arms_sweep.METHODS)})")
        return 2
    t0 = time.monotonic()
    from hapsuit.mujoco_body.body import FEATURES

    unknown_features = sorted(set(args.without) - set(FEATURES))
    if unknown_features:
        print_error(console, f"hapsuit eval arms: unknown features {unknown_features} (expected {', '.join(FEATURES)})")
        return 2
    todo = specs(subjects, selected_variants(args.scenario), task_s=args.task_s, without=tuple(args.without))
    with console.status(f"simulating {len(todo)} MuJoCo sessions (cached ones are kept)"):
        folders = generate(todo, args.sweep, max(1, args.jobs))
    t1 = time.monotonic()
    with console.status(f"processing {len(todo)} sessions × {len(methods)} methods"):
        scores = arms_sweep.run(list(zip(folders, todo)), methods, Path(args.sweep) / "_processed", max(1, args.jobs),
                                args.max_pose_misfit_deg, args.geometry, {k: False for k in args.off} or None)
    t2 = time.monotonic()
    table = Table(title=f"MuJoCo subjects {args.subjects} ({len(subjects)}): median / p95 / worst (subject), "
                        "each session's worse arm, over the task")
    for col in ("scenario", "method", "ok", "wrist RMS [cm]", "wrist max [cm]", "joint RMSE [°]"):
        table.add_column(col, justify="right" if col not in ("scenario", "method") else "left")
    rows = arms_sweep.summarise(scores)
    for r in rows:
        ok = r["sessions"] - len(r["failed"])
        table.add_row(r["variant"], r["method"], f"{ok}/{r['sessions']}", _cm(r["wrist_rms_m"]), _cm(r["wrist_max_m"]),
                      _deg(r["joint_rmse_rad"]))
    console.print(table)
    for m in methods:
        console.print(f"  {m}: {arms_sweep.LABELS[m]}")
    for r in rows:
        by_error: dict[str, list[int]] = {}
        for subject, error in r["failed"]:
            by_error.setdefault(error, []).append(subject)
        for error, subjects_failed in by_error.items():
            short = error if len(error) <= 200 else error[:197] + "..."
            who = "subject" + ("s " if len(subjects_failed) > 1 else " ") + ", ".join(map(str, subjects_failed))
            console.print(f"  [yellow]{r['variant']} {r['method']} {who}: {short}[/yellow]")
    console.print(f"simulated in {t1 - t0:.0f} s, processed and scored in {t2 - t1:.0f} s")
    if args.plot:
        arms_sweep.plot(scores, args.plot)
        console.print(f"wrote {args.plot}")
    return 0


def run(args: argparse.Namespace) -> int:
    from hapsuit.commands import console
    from rich.table import Table

    if args.sweep is not None:
        return run_sweep(args, console)
    if args.session is None or args.processed is None:
        console.print("[red]hapsuit eval arms: give SESSION and DIR, or --sweep DIR[/red]")
        return 2
    try:
        results = arms.evaluate(args.session, args.processed, args.truth)
    except (ValueError, FileNotFoundError) as e:
        print_error(console, f"hapsuit eval arms: {e}")
        return 1
    if not results:
        console.print("[red]hapsuit eval arms: no instant of the task phase in both files[/red]")
        return 1
    table = Table(title=f"wrist error and joint-angle RMSE over the task of {args.session}")
    for col in ("arm", "instants", "RMS [cm]", "p95 [cm]", "max [cm]") + tuple(f"θ{i} [°]" for i in range(1, 8)):
        table.add_column(col, justify="right")
    for r in results:
        table.add_row(r["side"], str(r["samples"]), f"{r['wrist_rms_m'] * 100:.2f}", f"{r['wrist_p95_m'] * 100:.2f}",
                      f"{r['wrist_max_m'] * 100:.2f}", *(f"{math.degrees(v):.2f}" for v in r["joint_rmse_rad"]))
    console.print(table)
    if args.plot:
        plot(results, args.plot)
        console.print(f"wrote {args.plot}")
    return 0
