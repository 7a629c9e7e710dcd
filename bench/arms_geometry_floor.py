"""What the functional geometry leaves with the boards' TRUE orientations (issue 13's floor) on
MuJoCo sessions: the wrist error against the humerus' elevation, and a least-squares split of the
error into the parts a better calibration could remove and the rest.

    .venv/bin/python bench/arms_geometry_floor.py [--geometry functional] out/mujoco/reach-paper-s00 ...

Per session and arm, over the task phase, with the wrist error e(t) = ŵ(t) − w(t) (ŵ from
``hapsuit._core.arms_from_orientations`` on ``truth_sensors.csv``), e is regressed on
- ``torso``: a constant small rotation δ of the torso frame, e ≈ δ × w (3 unknowns);
- ``upperarm``, ``forearm``: a constant error of the segment's vector in its board's frame,
  e ≈ R_TS(t)·Δv (3 each; R_TS the board's true orientation in the estimate's torso frame);
- ``girdle``: an error of the rhythm's three gains (the shift's first-order parts, e ≈ Σ Δkᵢ pᵢ);
- ``offset``: a constant (3).
Printed per group: the wrist RMS left when that group alone is fitted away, and when all are (what
no constant geometry can remove: the straps' slip and wobble, the girdle's shape beyond the
rhythm, ...). Also the RMS in bins of humeral elevation (the true θ1..θ3), the fitted constants,
and ``stated_lengths_W_cm``: the wrist RMS had the solver's vectors been scaled a share W of the way
to the session's stated lengths (run with ``--off stated_lengths`` to see the fit's own).
Only tuning subjects (0-19) are accepted.
"""

from __future__ import annotations

import argparse
import json
import re
import tomllib
from pathlib import Path

import numpy as np

from hapsuit import _core
from hapsuit.arms import task_window
from hapsuit.mujoco_body.population import TUNING_SUBJECTS

from arms_decompose import at, truth_tracks  # bench/, beside this script

GROUPS = ("torso", "upperarm", "forearm", "girdle", "offset")
ELEVATION_BINS_DEG = (0, 30, 60, 90, 120, 180)
ARM_SENSORS = {"left": ("lua", "lfa"), "right": ("rua", "rfa")}
CLAVICLE_LEFT_M = np.array([-0.25, 0.96, 0.1]) / np.linalg.norm([-0.25, 0.96, 0.1]) * 0.16  # girdle.rs literature()


def read_csv(text: str) -> tuple[list[str], list[list[str]]]:
    lines = text.strip().splitlines()
    return lines[0].split(","), [ln.split(",") for ln in lines[1:]]


def rotmat(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


def skew(v: np.ndarray) -> np.ndarray:
    z = np.zeros(len(v))
    return np.stack([np.stack([z, -v[:, 2], v[:, 1]], -1), np.stack([v[:, 2], z, -v[:, 0]], -1),
                     np.stack([-v[:, 1], v[:, 0], z], -1)], -2)


def girdle_parts(side: str, u: np.ndarray) -> np.ndarray:
    """girdle.rs's shift_parts_torso_m for unit humerus directions u (N, 3): (N, 3, 3), column i
    the part of gain i."""
    s = 1.0 if side == "left" else -1.0
    lever = CLAVICLE_LEFT_M * np.array([1, s, 1])
    elev = np.arccos(np.clip(-u[:, 2], -1, 1))
    hor = np.maximum(np.hypot(u[:, 0], u[:, 1]), 1e-9)
    fwd, sdw = np.clip(u[:, 0], 0, None) / hor, np.abs(u[:, 1]) / hor
    up = np.cross(np.array([s, 0, 0]), lever)[None] * elev[:, None]
    ahead = np.cross(np.array([0, 0, -s]), lever)[None] * elev[:, None]
    return np.stack([up, ahead * fwd[:, None], -ahead * sdw[:, None]], -1)


def humerus_dir(q: np.ndarray) -> np.ndarray:
    """The humerus' unit direction in the torso frame from θ1..θ3 (mujoco_body/motion.py)."""
    q1, q2, q3 = q[:, 0], q[:, 1], q[:, 2]
    s3 = np.sin(q3)
    return np.column_stack([s3 * np.cos(q2), -s3 * np.sin(q2) * np.cos(q1) + np.cos(q3) * np.sin(q1),
                            -s3 * np.sin(q2) * np.sin(q1) - np.cos(q3) * np.cos(q1)])


def analyse(session: Path, geometry: str, offline: dict | None) -> list[dict]:
    m = re.search(r"-s(\d+)$", session.name)
    if not m or int(m.group(1)) not in TUNING_SUBJECTS:
        raise SystemExit(f"{session}: not a tuning subject (0-19); the report subjects are run once, by hapsuit eval arms")
    tracks = truth_tracks(session)
    r = _core.arms_from_orientations(Path(session, "session.toml").read_text(), tracks, 100.0, 180.0,
                                     Path(session, "imu.csv").read_bytes(), geometry, offline)
    x_torso = np.array(dict(r["calibration"]["mountings"])["torso"])
    a, b = task_window(session)
    eh, est = read_csv(r["arms_csv"])
    th, tru = read_csv(Path(session, "truth.csv").read_text())
    out = []
    for side, (ua, fa) in ARM_SENSORS.items():
        E = {int(p[0]): np.array(p[2:5], float) for p in est if p[1] == side and a <= int(p[0]) <= b}
        T = {int(p[0]): np.array(p[2:12], float) for p in tru if p[1] == side and a <= int(p[0]) <= b}
        t = np.array(sorted(set(E) & set(T)), dtype=np.int64)
        w_est, truth = np.array([E[k] for k in t]), np.array([T[k] for k in t])
        w, q = truth[:, :3], truth[:, 3:]
        e = w_est - w
        # The estimate's torso frame: q_ET = q_E,torso-board ⊗ x_torso⁻¹ (mounting q_segment_sensor).
        xt = rotmat(x_torso[None])[0]
        r_et = rotmat(at(tracks["torso"], t)) @ xt.T
        r_tua = np.transpose(r_et, (0, 2, 1)) @ rotmat(at(tracks[ua], t))
        r_tfa = np.transpose(r_et, (0, 2, 1)) @ rotmat(at(tracks[fa], t))
        u = humerus_dir(q)
        cols = {"torso": -skew(w), "upperarm": r_tua, "forearm": r_tfa, "girdle": girdle_parts(side, u),
                "offset": np.broadcast_to(np.eye(3), (len(t), 3, 3))}
        rms = lambda v: float(np.sqrt(np.mean(np.sum(v ** 2, 1))))  # noqa: E731

        def left_after(groups):
            A = np.concatenate([cols[g] for g in groups], -1).reshape(-1, 3 * len(groups))
            x, *_ = np.linalg.lstsq(A, e.reshape(-1), rcond=None)
            return rms(e - (A @ x).reshape(-1, 3)), x
        row = {"session": session.name, "side": side, "rms_cm": 100 * rms(e)}
        for g in GROUPS:
            row[f"only_{g}_cm"] = 100 * left_after([g])[0]
        row["all_cm"], x = left_after(list(GROUPS))
        row["all_cm"] *= 100
        row["fit_torso_deg"] = list(np.degrees(x[0:3]).round(2))
        row["fit_du_cm"] = list((100 * x[3:6]).round(2))
        row["fit_df_cm"] = list((100 * x[6:9]).round(2))
        row["fit_dgain"] = list(x[9:12].round(3))
        elev = np.degrees(np.arccos(np.clip(-u[:, 2], -1, 1)))
        for lo, hi in zip(ELEVATION_BINS_DEG[:-1], ELEVATION_BINS_DEG[1:]):
            k = (elev >= lo) & (elev < hi)
            row[f"elev_{lo}_{hi}_cm"] = 100 * rms(e[k]) if k.sum() > 10 else float("nan")
            row[f"elev_{lo}_{hi}_share"] = float(k.mean())
        row["vectors"] = r["arm_vectors"].get(side, {})
        # What-if: the fitted vectors scaled to the session's stated lengths (a share `w` of the
        # way), directions kept; the wrist is linear in them, so this is exact for the solver.
        subject = tomllib.loads(Path(session, "session.toml").read_text())["subject"]
        u_fit, f_fit = (np.array(row["vectors"][k]) for k in ("upperarm_sensor_m", "forearm_sensor_m"))
        for w in (0.5, 1.0):
            du = u_fit * (w * (subject["upperarm_length_m"] / np.linalg.norm(u_fit) - 1))
            df = f_fit * (w * (subject["forearm_length_m"] / np.linalg.norm(f_fit) - 1))
            row[f"stated_lengths_{w}_cm"] = 100 * rms(e + r_tua @ du + r_tfa @ df)
        out.append(row)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--geometry", default="functional")
    ap.add_argument("--off", action="append", default=[], help="a geometry step switched off (repeatable)")
    ap.add_argument("sessions", nargs="+")
    args = ap.parse_args()
    rows = []
    for s in args.sessions:
        for row in analyse(Path(s), args.geometry, {k: False for k in args.off}):
            rows.append(row)
            print(json.dumps(row), flush=True)
    keys = [k for k in rows[0] if k.endswith("_cm") and not k.startswith("fit_")]
    print(f"medians over {len(rows)} arms ({len(args.sessions)} sessions), geometry {args.geometry}")
    for k in keys:
        print(f"  {k:22s} {np.nanmedian([r[k] for r in rows]):.2f}")


if __name__ == "__main__":
    main()
