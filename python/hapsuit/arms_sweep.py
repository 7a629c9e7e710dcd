"""Arm motion capture over the MuJoCo subjects: every session processed by each method, scored
against its truth over the task phase, and the distribution per scenario (median, p95, worst
subject).

Methods: ``paper`` and ``hapsuit`` (``hapsuit process --method``), ``vqf`` (the reference peer,
:mod:`hapsuit.arms_reference`) and ``ideal`` (the boards' true orientations through the same
calibration and solver: what SPEC's model and the three-pose calibration cannot do whatever the
estimator). A session a method cannot process is a row of its own (the error's first line), not
a crash. A session's figure is its worse arm's.
"""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hapsuit import _core, arms, arms_reference
from hapsuit.arms_io import write_text_atomic
from hapsuit.mujoco_body.session import SessionSpec

METHODS = ("paper", "hapsuit", "vqf", "ideal")
# The offline steps that belong to the arms' geometry, which every method takes (vqf and ideal
# have no orientation steps of hapsuit's).
GEOMETRY_STEPS = ("girdle", "girdle_fit", "stated_lengths")
# Issue 13's goal for a calm session: wrist RMS ≤ 1 cm.
GOAL_WRIST_RMS_M = 0.01
LABELS = {"paper": "hapsuit process --method paper", "hapsuit": "hapsuit process --method hapsuit",
          "vqf": "reference: " + arms_reference.NAME + " + the same poses", "ideal": "ideal orientations + the same poses"}


@dataclass
class Score:
    session: str
    subject: int
    variant: str          # scenario-device
    method: str
    wrist_rms_m: float = math.nan
    wrist_max_m: float = math.nan
    joint_rmse_rad: float = math.nan   # over all seven joints
    error: str = ""


def ideal_process(session: Path, out: Path, max_pose_misfit_deg: float | None = None, geometry: str | None = None,
                  offline: dict[str, bool] | None = None) -> None:
    """``out/arms.csv`` from the boards' true orientations (``truth_sensors.csv``)."""
    tracks: dict[str, list] = {}
    for line in Path(session, "truth_sensors.csv").read_text(encoding="utf-8").splitlines()[1:]:
        p = line.split(",")
        tracks.setdefault(p[1], []).append([float(x) for x in (p[0], *p[2:])])
    arrays = {}
    for name, rows in tracks.items():
        a = np.array(rows)
        arrays[name] = (a[:, 0].astype(np.int64), np.ascontiguousarray(a[:, 1:5]))
    toml_text = Path(session, "session.toml").read_text(encoding="utf-8")
    r = _core.arms_from_orientations(toml_text, arrays, 100.0, max_pose_misfit_deg,
                                     Path(session, "imu.csv").read_bytes(), geometry, offline)
    write_text_atomic(Path(out) / "arms.csv", r["arms_csv"])


def score_one(args) -> Score:
    session, spec, method, work, max_pose_misfit_deg, geometry, offline = args
    out = Path(work) / method / spec.name
    s = Score(session=spec.name, subject=spec.subject, variant=f"{spec.scenario}-{spec.device}", method=method)
    try:
        if method in ("paper", "hapsuit"):
            arms.process(session, out, method=method, max_pose_misfit_deg=max_pose_misfit_deg, geometry=geometry,
                         offline=offline)
        elif method == "vqf":
            arms_reference.process(session, out, max_pose_misfit_deg=max_pose_misfit_deg, geometry=geometry,
                                   offline={k: v for k, v in (offline or {}).items() if k in GEOMETRY_STEPS})
        else:
            ideal_process(session, out, max_pose_misfit_deg, geometry,
                          {k: v for k, v in (offline or {}).items() if k in GEOMETRY_STEPS})
        results = arms.evaluate(session, out)
    except Exception as e:  # noqa: BLE001 - any method's failure is a row of the table, not a crash
        s.error = (str(e).splitlines() or [type(e).__name__])[0]
        return s
    if not results:
        s.error = "no instant of the task phase in both files"
        return s
    s.wrist_rms_m = max(r["wrist_rms_m"] for r in results)
    s.wrist_max_m = max(r["wrist_max_m"] for r in results)
    s.joint_rmse_rad = max(math.sqrt(np.mean(np.square(r["joint_rmse_rad"]))) for r in results)
    return s


def run(sessions: list[tuple[Path, SessionSpec]], methods, work: Path, jobs: int = 2,
        max_pose_misfit_deg: float | None = None, geometry: str | None = None,
        offline: dict[str, bool] | None = None) -> list[Score]:
    """Every session by every method; ``geometry`` and ``offline`` (the steps switched off by
    name) as for :func:`hapsuit.arms.process`, for every method (``vqf`` and ``ideal`` take only
    :data:`GEOMETRY_STEPS`)."""
    todo = [(folder, spec, m, work, max_pose_misfit_deg, geometry, offline) for folder, spec in sessions for m in methods]
    if jobs <= 1:
        return [score_one(t) for t in todo]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(score_one, todo))


def distribution(values: list[float], subjects: list[int]) -> dict:
    """Median, 95th percentile and the worst value with its subject (NaN-free values)."""
    if not values:
        return {"median": math.nan, "p95": math.nan, "worst": math.nan, "worst_subject": None}
    v = np.asarray(values)
    k = int(np.argmax(v))
    return {"median": float(np.median(v)), "p95": float(np.percentile(v, 95)), "worst": float(v[k]),
            "worst_subject": subjects[k]}


def summarise(scores: list[Score]) -> list[dict]:
    """One row per (variant, method): the distributions and the failures."""
    rows = []
    keys = sorted({(s.variant, s.method) for s in scores}, key=lambda k: (k[0], METHODS.index(k[1])))
    for variant, method in keys:
        group = [s for s in scores if s.variant == variant and s.method == method]
        ok = [s for s in group if not s.error]
        subjects = [s.subject for s in ok]
        rows.append({"variant": variant, "method": method, "sessions": len(group),
                     "failed": [(s.subject, s.error) for s in group if s.error],
                     "wrist_rms_m": distribution([s.wrist_rms_m for s in ok], subjects),
                     "wrist_max_m": distribution([s.wrist_max_m for s in ok], subjects),
                     "joint_rmse_rad": distribution([s.joint_rmse_rad for s in ok], subjects)})
    return rows


def plot(scores: list[Score], path: Path) -> None:
    """Per variant, each method's wrist RMS per subject (points) and median (bar)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hapsuit.arms_io import write_bytes_atomic

    variants = sorted({s.variant for s in scores})
    methods = [m for m in METHODS if any(s.method == m for s in scores)]
    fig, axes = plt.subplots(1, len(variants), figsize=(3.2 * len(variants), 4.2), sharey=True, squeeze=False)
    colours = {"paper": "tab:red", "hapsuit": "tab:orange", "vqf": "tab:blue", "ideal": "tab:gray"}
    for ax, variant in zip(axes[0], variants):
        for k, m in enumerate(methods):
            v = [s.wrist_rms_m * 100 for s in scores if s.variant == variant and s.method == m and not s.error]
            failed = sum(1 for s in scores if s.variant == variant and s.method == m and s.error)
            if v:
                ax.scatter(np.full(len(v), k) + np.linspace(-0.15, 0.15, len(v)), v, s=12, color=colours[m])
                ax.hlines(np.median(v), k - 0.3, k + 0.3, color="k", lw=1.5)
            if failed:
                ax.annotate(f"{failed} failed", (k, 0.0), xycoords=("data", "axes fraction"), ha="center",
                            va="bottom", fontsize=7, color=colours[m])
        ax.axhline(GOAL_WRIST_RMS_M * 100, ls="--", color="tab:green", lw=0.8)
        ax.set_xticks(range(len(methods)), methods, rotation=30)
        ax.set_title(variant, fontsize=9)
        ax.set_yscale("log")
        ax.grid(alpha=0.3, which="both")
    axes[0][0].set_ylabel("wrist RMS over the task, worse arm [cm] (dashed: the goal)")
    fig.suptitle("MuJoCo subjects: " + ", ".join(f"{m} = {LABELS[m]}" for m in methods), fontsize=7)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    write_bytes_atomic(path, buf.getvalue())
