"""``hapsuit eval broad``: orientation accuracy on BROAD's trials with BROAD's own metric.

Per trial and per group, the RMSE of the total, heading and inclination error (degrees) of a
hapsuit method and, when installed (the ``eval`` extra), of the references in the same run:
vqf 2.1.2 (9D, defaults, the online filter run over the arrays) and a textbook Madgwick MARG
(the ``ahrs`` package's, β = 0.1). ``--plot`` draws one trial's errors over time.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from hapsuit.commands import print_error
from hapsuit import broad
from hapsuit.orientation import METHODS, estimate_orientation

# A filter under test: trial -> (N, 4) sensor-to-NWU quaternions.
Estimate = Callable[[broad.Trial], np.ndarray]


def vqf_9d(trial: broad.Trial) -> np.ndarray:
    """vqf's online filter with its defaults, 9D; its earth frame is ENU."""
    from vqf import VQF

    out = VQF(1.0 / trial.rate_hz).updateBatch(trial.gyr_rad_s, trial.acc_m_s2, trial.mag_ut)
    return broad.enu_to_nwu(np.ascontiguousarray(out["quat9D"]))


def madgwick_marg(trial: broad.Trial, beta: float = 0.1) -> np.ndarray:
    """The ``ahrs`` package's Madgwick MARG (Madgwick et al. 2011); its earth frame is NWU-like
    (gravity +z, field (b_x, 0, b_z)), as hapsuit's."""
    from ahrs.filters import Madgwick

    return Madgwick(gyr=trial.gyr_rad_s, acc=trial.acc_m_s2, mag=trial.mag_ut,
                    frequency=trial.rate_hz, gain=beta).Q


# Reference filters: (label, the module it needs, function).
REFERENCES: list[tuple[str, str, Estimate]] = [
    ("vqf 9D", "vqf", vqf_9d),
    ("Madgwick β=0.1", "ahrs", madgwick_marg),
]


def available_references() -> list[tuple[str, Estimate]]:
    return [(label, f) for label, module, f in REFERENCES if importlib.util.find_spec(module)]


def parse_setting(text: str) -> tuple[str, float | bool]:
    """``NAME=VALUE`` with VALUE a number or true/false."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    low = value.strip().lower()
    if low in ("true", "on", "yes"):
        return name, True
    if low in ("false", "off", "no"):
        return name, False
    try:
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name}: expected a number or true/false, got {value!r}") from None


def register(subparsers) -> None:
    p = subparsers.add_parser("broad", help="orientation accuracy on the BROAD trials",
                              description=__doc__.split("\n\n")[1])
    p.add_argument("--method", choices=METHODS, default="paper", help="hapsuit method (default: paper)")
    p.add_argument("--set", dest="settings", metavar="NAME=VALUE", action="append", type=parse_setting,
                   default=[], help="a method parameter (repeatable), e.g. --set mag_cal=false")
    p.add_argument("--data", type=Path, default=None,
                   help="folder with the BROAD trials (default: $HAPSUIT_SHARED/data/broad or ../shared/data/broad)")
    p.add_argument("--trials", nargs="+", metavar="N", default=None,
                   help="trials by number or name prefix (default: all in the folder)")
    p.add_argument("--no-references", action="store_true", help="leave out vqf and Madgwick")
    p.add_argument("--plot", type=Path, metavar="FILE.png", help="draw one trial's errors over time")
    p.add_argument("--plot-trial", metavar="N", help="the trial to plot (default: the first evaluated)")
    p.set_defaults(func=run)


def select_trials(paths: list[Path], wanted: list[str] | None) -> list[Path]:
    """The trial files whose names start with one of ``wanted`` (zero-padded numbers allowed)."""
    if not wanted:
        return paths
    out = []
    for w in wanted:
        prefix = w.zfill(2) if w.isdigit() else w
        hits = [p for p in paths if p.stem.startswith(prefix)]
        if not hits:
            raise ValueError(f"no trial matches {w!r}; trials: {', '.join(p.stem[:2] for p in paths)}")
        out += [h for h in hits if h not in out]
    return out


@dataclass
class Result:
    trial: str
    scores: dict[str, dict[str, float]]  # filter label -> error kind -> RMSE [deg]
    errors_deg: dict[str, dict[str, np.ndarray]]  # filter label -> kind -> per-sample error
    t_s: np.ndarray


def evaluate(paths: list[Path], filters: list[tuple[str, Estimate]], progress=None) -> list[Result]:
    results = []
    for path in paths:
        trial = broad.load_trial(path)
        scores, errors = {}, {}
        for label, estimate in filters:
            if progress is not None:
                progress(f"{trial.name}: {label}")
            q = estimate(trial)
            scores[label] = broad.score(q, trial)
            errors[label] = broad.error_angles_deg(broad.nwu_to_enu(q), trial.q_enu_imu_ref)
        t_s = np.arange(len(trial.gyr_rad_s)) / trial.rate_hz
        results.append(Result(trial.name, scores, errors, t_s))
    return results


def group_means(results: list[Result], groups: dict[str, list[str]]) -> dict[str, dict[str, dict[str, float]]]:
    """group -> filter -> kind -> mean RMSE over the group's evaluated trials, groups in order."""
    members: dict[str, list[Result]] = {}
    for r in results:
        for g in groups.get(r.trial, []):
            members.setdefault(g, []).append(r)
    labels = list(results[0].scores)
    return {g: {f: {k: float(np.mean([r.scores[f][k] for r in rs])) for k in broad.ERROR_KINDS}
                for f in labels} | {"_n": len(rs)} for g, rs in members.items()}


def short_name(trial: str) -> str:
    """``12_undisturbed_slow_translation_C`` -> ``12 slow_translation_C`` (the group is in the table)."""
    num, _, rest = trial.partition("_")
    for kind in ("undisturbed_", "disturbed_"):
        rest = rest.removeprefix(kind)
    return f"{num} {rest}"


def table(title: str, rows: list[tuple[str, dict[str, dict[str, float]]]], labels: list[str]):
    """One column per filter, each cell "total heading inclination" so the table fits 80 columns."""
    from rich.table import Table

    t = Table(title=title, padding=(0, 1))
    t.add_column("", no_wrap=True, overflow="ellipsis", max_width=22)
    for f in labels:
        t.add_column(f"{f}\ntotal  head  incl", justify="right", no_wrap=True, min_width=17)
    for name, scores in rows:
        t.add_row(name, *(" ".join(f"{scores[f][k]:5.2f}" for k in broad.ERROR_KINDS) for f in labels))
    return t


def plot(result: Result, path: Path) -> None:
    """The trial's total, heading and inclination error of every filter over time, to a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for ax, kind in zip(axes, broad.ERROR_KINDS):
        for label, errs in result.errors_deg.items():
            ax.plot(result.t_s, errs[kind], lw=0.8, label=f"{label} (RMSE {result.scores[label][kind]:.2f}°)")
        ax.set_ylabel(f"{kind} error [°]")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].set_title(f"BROAD {result.trial}")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's file is private; the plot is not
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)


def run(args: argparse.Namespace) -> int:
    from hapsuit.commands import console, error_console

    try:
        return evaluate_and_print(args, console)
    except ValueError as e:
        print_error(error_console, f"hapsuit eval broad: {e}")
        return 2


def evaluate_and_print(args: argparse.Namespace, console) -> int:
    from rich.progress import Progress

    paths = select_trials(broad.trial_paths(args.data), args.trials)
    settings = dict(args.settings)
    label = args.method if not settings else f"{args.method}*"

    def ours(trial: broad.Trial) -> np.ndarray:
        return estimate_orientation(trial.gyr_rad_s, trial.acc_m_s2, trial.mag_ut, trial.rate_hz,
                                    method=args.method, **settings)

    filters = [(label, ours)] + ([] if args.no_references else available_references())
    with Progress(console=console, transient=True) as bar:
        task = bar.add_task("BROAD", total=len(paths) * len(filters))

        def step(text: str) -> None:
            bar.update(task, advance=1, description=text)

        results = evaluate(paths, filters, step)
    labels = [f for f, _ in filters]
    console.print(table("BROAD, per trial: RMSE [°]", [(short_name(r.trial), r.scores) for r in results], labels))
    groups = group_means(results, broad.trial_groups(args.data))
    console.print(table("BROAD, per group: mean RMSE [°] over its trials",
                        [(f"{g} ({s.pop('_n')})", s) for g, s in groups.items()], labels))
    if settings:
        console.print(f"{label}: {args.method} with " + ", ".join(f"{k}={v}" for k, v in settings.items()))
    if args.plot:
        which = select_trials(paths, [args.plot_trial])[0].stem if args.plot_trial else results[0].trial
        plot(next(r for r in results if r.trial == which), args.plot)
        console.print(f"plot of {which}: {args.plot}")
    return 0
