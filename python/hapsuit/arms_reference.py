"""The evaluation's reference peer for arm motion capture: offline VQF 9D (PyPI ``vqf``, its
defaults) on each sensor, its magnetometer corrected by a sphere fit of the whole session's
readings (hard iron), then hapsuit's own calibration (three poses, and the arms' geometry) and body solver
(``hapsuit._core.arms_from_orientations``), so that only the orientation estimator differs from
``hapsuit process``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hapsuit import _core
from hapsuit.arms_io import write_text_atomic
from hapsuit.broad import enu_to_nwu

NAME = "VQF 9D offline + sphere fit"


def read_imu_csv(path: Path) -> dict[str, dict[str, np.ndarray]]:
    """Per sensor: t_us, gyr, acc, mag (N×3, NaN where a group is empty)."""
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    if not lines or lines[0].strip() != "t_us,sensor,gx,gy,gz,ax,ay,az,mx,my,mz":
        raise ValueError(f"{path} line 1: expected the header t_us,sensor,gx,gy,gz,ax,ay,az,mx,my,mz")
    rows: dict[str, list] = {}
    for line in lines[1:]:
        parts = line.split(",")
        rows.setdefault(parts[1], []).append([parts[0]] + [p if p else "nan" for p in parts[2:]])
    out = {}
    for name, r in rows.items():
        a = np.array(r, dtype=float)
        out[name] = {"t_us": a[:, 0].astype(np.int64), "gyr": a[:, 1:4], "acc": a[:, 4:7], "mag": a[:, 7:10]}
    return out


def sphere_fit(mag_ut: np.ndarray) -> tuple[np.ndarray, float]:
    """The centre (hard-iron offset) [µT] and radius of the sphere best fitting the readings:
    linear least squares of |m|² = 2 m·c + (r² − |c|²)."""
    m = mag_ut[np.isfinite(mag_ut).all(axis=1)]
    a = np.column_stack([2 * m, np.ones(len(m))])
    sol, *_ = np.linalg.lstsq(a, (m * m).sum(axis=1), rcond=None)
    c = sol[:3]
    return c, float(np.sqrt(sol[3] + c @ c))


def vqf_track(s: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(t_us, q_earth_sensor NWU) of one sensor on a uniform grid at its median rate: the
    readings interpolated across lost samples, the magnetometer's hard iron removed."""
    from vqf import offlineVQF

    t = s["t_us"]
    period_us = float(np.median(np.diff(t)))
    grid = np.arange(t[0], t[-1] + 1, period_us).round().astype(np.int64)

    def resample(v: np.ndarray) -> np.ndarray:
        ok = np.isfinite(v).all(axis=1)
        return np.ascontiguousarray(np.column_stack([np.interp(grid, t[ok], v[ok, k]) for k in range(3)]))

    centre, _ = sphere_fit(s["mag"])
    q_enu = offlineVQF(resample(s["gyr"]), resample(s["acc"]), resample(s["mag"] - centre), period_us * 1e-6)["quat9D"]
    return grid, np.ascontiguousarray(enu_to_nwu(np.asarray(q_enu)))


def process(session: Path, out: Path, rate_hz: float = 100.0, max_pose_misfit_deg: float | None = None,
            geometry: str | None = None, offline: dict[str, bool] | None = None) -> dict:
    """Writes ``out/arms.csv`` of the reference for ``session``; returns the calibration.
    ``geometry``, ``offline``: as for :func:`hapsuit.arms.process`."""
    session = Path(session)
    toml_text = (session / "session.toml").read_text(encoding="utf-8")
    tracks = {name: vqf_track(s) for name, s in read_imu_csv(session / "imu.csv").items()}
    r = _core.arms_from_orientations(toml_text, tracks, rate_hz, max_pose_misfit_deg,
                                     (session / "imu.csv").read_bytes(), geometry, offline)
    write_text_atomic(Path(out) / "arms.csv", r["arms_csv"])
    return r["calibration"]
