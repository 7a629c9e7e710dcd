"""Arm motion capture from recorded sessions: simulate one, process one, evaluate the result.

The algorithms live in the Rust core (``hapsuit._core``): the session reader, the orientation
of every sensor, the three-pose calibration, the joint angles and wrist positions, the metrics.
This module reads and writes the files (atomically) and names what is wrong.

- :func:`simulate`: a ``hapsuit-session/1`` folder from the simulated subject, with ``truth.csv``.
- :func:`process`: a session to ``arms.csv`` and ``calibration.json`` (spec/session.md).
- :func:`evaluate`: ``arms.csv`` against ``truth.csv`` over the task phase.
- :func:`load_calibration` / :func:`save_calibration`: a subject's calibration, to reuse.
- :func:`forward_kinematics`, :func:`joint_angles`: the arm model of SPEC.md.
"""

from __future__ import annotations

import json
from pathlib import Path

from hapsuit import _core
from hapsuit.arms_io import write_folder_atomic, write_json_atomic, write_text_atomic

SCENARIOS = ("reach", "circle", "mixed", "fast")
DEVICES = ("paper", "wide")
CALIBRATION_FORMAT: str = _core.CALIBRATION_FORMAT
#: The orientation method ``process`` uses unless told otherwise (the core's ``Method::OFFLINE_DEFAULT``).
DEFAULT_METHOD: str = _core.OFFLINE_DEFAULT_METHOD
#: How ``process`` finds the arms' segment vectors unless told otherwise (the core's
#: ``GeometryMethod::OFFLINE_DEFAULT``): ``functional`` (learnt from the warm-up) or ``poses`` (the paper's).
DEFAULT_GEOMETRY: str = _core.OFFLINE_DEFAULT_GEOMETRY
GEOMETRIES = ("functional", "poses")

forward_kinematics = _core.arm_forward_kinematics
joint_angles = _core.arm_joint_angles


def simulate(out: Path, scenario: str = "reach", seed: int = 0, task_s: float = 30.0,
             device: str = "paper") -> dict[str, int]:
    """Writes a simulated session to the folder ``out`` (session.toml, imu.csv, truth.csv);
    returns the number of clipped samples per sensor."""
    r = _core.simulate_session(scenario, int(seed), float(task_s), device)
    write_folder_atomic(Path(out), {"session.toml": r["session_toml"], "imu.csv": r["imu_csv"],
                                    "truth.csv": r["truth_csv"]})
    return dict(r["saturated"])


def _read_session(session: Path) -> tuple[str, bytes]:
    session = Path(session)
    toml_path, imu_path = session / "session.toml", session / "imu.csv"
    for p in (toml_path, imu_path):
        if not p.is_file():
            raise FileNotFoundError(f"{p}: missing (a hapsuit-session/1 folder holds session.toml and imu.csv)")
    return toml_path.read_text(encoding="utf-8"), imu_path.read_bytes()


def load_calibration(path: Path) -> dict:
    """A calibration saved by :func:`save_calibration` or ``hapsuit process``."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as e:
        raise ValueError(f"{path} line {e.lineno}: not JSON ({e.msg})") from None
    if not isinstance(data, dict) or data.get("format") != CALIBRATION_FORMAT:
        raise ValueError(f"{path}: field format: expected \"{CALIBRATION_FORMAT}\"")
    return data


def save_calibration(calibration: dict, path: Path) -> None:
    write_json_atomic(Path(path), calibration)


def process(session: Path, out: Path, method: str = DEFAULT_METHOD, settings: dict | None = None,
            rate_hz: float = 100.0, calibration: Path | None = None,
            recalibrate_n: bool = False, max_pose_misfit_deg: float | None = None,
            offline: dict[str, bool] | None = None, geometry: str | None = None) -> dict:
    """Processes a session folder into ``out/arms.csv`` and ``out/calibration.json``; returns the
    core's result (calibration, per-sensor diagnostics, rows). ``method``: an orientation method
    (:data:`DEFAULT_METHOD` unless given), ``settings`` its parameters over the core's offline
    settings for it. ``calibration``: a saved
    calibration to use as it is, or (``recalibrate_n``) to re-do from this session's N-pose.
    ``max_pose_misfit_deg``: the calibration's refusal limit (default 30°, the core's). ``offline``: the
    offline steps switched by name, for ablations (``mag_whole_session``, ``smooth``, and of the
    functional geometry ``girdle``, ``girdle_fit``, ``stated_lengths``; all on). ``geometry``: how the arms' segment vectors are found, ``functional`` (the joint centres
    learnt from the warm-up's accelerations, and the girdle's rhythm) or ``poses`` (the paper's: the
    stated lengths on the three-pose mountings); :data:`DEFAULT_GEOMETRY` unless given."""
    toml_text, imu = _read_session(Path(session))
    cal = load_calibration(calibration) if calibration is not None else None
    r = _core.process(toml_text, imu, method, settings or {}, float(rate_hz), cal, recalibrate_n,
                      max_pose_misfit_deg, offline, geometry)
    out = Path(out)
    write_text_atomic(out / "arms.csv", r["arms_csv"])
    report = dict(r["calibration"])
    report["sensors"] = r["sensors"]
    report["method"] = method
    report["geometry"] = r["geometry"]
    report["arm_vectors"] = r["arm_vectors"]
    write_json_atomic(out / "calibration.json", report)
    return r


def task_window(session: Path) -> tuple[int, int]:
    """The task phase's [start_us, end_us] (the whole session when it lists no task)."""
    phases = _core.session_phases(Path(session, "session.toml").read_text(encoding="utf-8"))
    task = [(a, b) for name, a, b in phases if name == "task"]
    if task:
        return task[0]
    return min(a for _, a, _ in phases), max(b for _, _, b in phases)


def evaluate(session: Path, processed: Path, truth: Path | None = None) -> list[dict]:
    """Per arm, over the task phase: wrist error RMS, p95, max [m], joint RMSE [rad] (instants
    with |θ2| > 80° left out), and the wrist traces."""
    truth = Path(truth) if truth is not None else Path(session, "truth.csv")
    est = Path(processed, "arms.csv")
    for p in (truth, est):
        if not p.is_file():
            raise FileNotFoundError(f"{p}: missing")
    start, end = task_window(Path(session))
    return _core.evaluate_arms(est.read_bytes(), truth.read_bytes(), start, end)
