"""A processed session folder, as the offline teleoperation, the exports and the dashboard read
it: the subject's lengths and task phase (``session.toml``) and the arm poses (``arms.csv``), both
by the core's session readers, and the finger distances (``pinch.csv``). Errors name the file, the
line and the field."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hapsuit import _core

PINCH_COLUMNS = ("t_us", "side", "x_f")
SIDES = ("left", "right")


@dataclass
class Subject:
    upperarm_length_m: float
    forearm_length_m: float
    hand_length_m: float
    shoulder_width_m: float


@dataclass
class ArmTrack:
    """One arm's rows of arms.csv, in time order."""

    t_us: np.ndarray  # (N,) int64
    wrist_m: np.ndarray  # (N, 3) wrist centre relative to the shoulder, torso frame
    q_rad: np.ndarray  # (N, 7)


@dataclass
class ProcessedSession:
    folder: Path
    subject: Subject
    arms: dict[str, ArmTrack]
    pinch: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)  # side -> (t_us, x_f_m)
    task_us: tuple[int, int] | None = None


def read_arms_csv(path: Path) -> dict[str, ArmTrack]:
    tracks = {side: ArmTrack(t, w, q) for side, (t, w, q) in _core.arms_csv_tracks(path.read_bytes(), str(path)).items()}
    if not tracks:
        raise ValueError(f"{path}: no rows")
    for side, tr in tracks.items():
        bad = np.flatnonzero(np.diff(tr.t_us) <= 0)
        if bad.size:
            raise ValueError(f"{path}: {side} rows are not in time order (t_us {tr.t_us[bad[0] + 1]} after {tr.t_us[bad[0]]})")
    return tracks


def _number(path: Path, lineno: int, column: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ValueError(f"{path}, line {lineno}, field {column}: expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{path}, line {lineno}, field {column}: expected a finite number, got {text!r}")
    return v


def read_pinch_csv(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``pinch.csv`` (``t_us,side,x_f``, SPEC) as ``{side: (t_us, x_f_m)}``."""
    cols: dict[str, list] = {s: [] for s in SIDES}
    with path.open(newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = [h.strip() for h in next(reader, [])]
        missing = [c for c in PINCH_COLUMNS if c not in header]
        if missing:
            raise ValueError(f"{path}, line 1: header lacks column(s) {', '.join(missing)} (expected {','.join(PINCH_COLUMNS)})")
        it, iside, ix = (header.index(c) for c in PINCH_COLUMNS)
        for lineno, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) != len(header):
                raise ValueError(f"{path}, line {lineno}: {len(row)} fields, the header has {len(header)}")
            side = row[iside].strip()
            if side not in SIDES:
                raise ValueError(f"{path}, line {lineno}, field side: expected left or right, got {side!r}")
            x = _number(path, lineno, "x_f", row[ix])
            if x < 0:
                raise ValueError(f"{path}, line {lineno}, field x_f: a finger distance cannot be negative, got {x}")
            cols[side].append((_number(path, lineno, "t_us", row[it]), x))
    out = {}
    for side, rows in cols.items():
        if rows:
            a = np.array(rows, dtype=np.float64)
            if np.any(np.diff(a[:, 0]) <= 0):
                raise ValueError(f"{path}: {side} rows are not in time order")
            out[side] = (a[:, 0].astype(np.int64), a[:, 1])
    return out


def read_processed_session(folder: str | Path, arms_path: str | Path | None = None) -> ProcessedSession:
    """The session ``folder`` (session.toml, optional pinch.csv) with the arm poses of
    ``arms_path`` (default ``folder/arms.csv``; `hapsuit process`'s output or a simulator's
    truth.csv, which has the same columns)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: not a session folder")
    toml_path = folder / "session.toml"
    if not toml_path.is_file():
        raise FileNotFoundError(f"{toml_path}: missing")
    subject, task = _core.session_subject_and_task(toml_path.read_text(encoding="utf-8"))
    arms_path = Path(arms_path) if arms_path else folder / "arms.csv"
    if not arms_path.is_file():
        raise FileNotFoundError(f"{arms_path}: missing (run `hapsuit process` on the session first, or pass --arms)")
    pinch_path = folder / "pinch.csv"
    pinch = read_pinch_csv(pinch_path) if pinch_path.is_file() else {}
    return ProcessedSession(folder, Subject(**subject), read_arms_csv(arms_path), pinch, task)
