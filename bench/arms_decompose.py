"""Where the functional geometry's wrist error comes from on MuJoCo sessions (issue 13): each
board's orientation error per phase for hapsuit's offline track and the VQF reference's, and the
wrist with true and estimated orientations mixed (true in the warm-up only, which the joint-centre
fit uses, or for one segment only), through the same calibration and solver
(``hapsuit._core.arms_from_orientations``, ``--geometry functional``).

    .venv/bin/python bench/arms_decompose.py out/mujoco/reach-paper-s01 out/mujoco/circle-paper-s01 ...

Prints one JSON line per session, then the medians over the sessions. Tracks: ``ideal`` the boards'
truth (``truth_sensors.csv``), ``hapsuit`` ``hapsuit process --method hapsuit``'s, ``vqf`` the
reference's (:mod:`hapsuit.arms_reference`). Hybrids: ``fitX_restY`` X's orientations in the
warm-up and Y's elsewhere; ``H_segI`` hapsuit's but for that segment's true ones.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from hapsuit import _core, arms_reference
from hapsuit.arms import task_window
from hapsuit.orientation import error_deg

PHASES = ("warmup", "N", "task")
SEGMENTS = {"torso": ("torso",), "ua": ("lua", "rua"), "fa": ("lfa", "rfa"), "ha": ("lha", "rha")}


def truth_tracks(session: Path) -> dict:
    rows: dict[str, list] = {}
    for line in Path(session, "truth_sensors.csv").read_text().splitlines()[1:]:
        p = line.split(",")
        rows.setdefault(p[1], []).append([float(x) for x in (p[0], *p[2:])])
    return {n: (np.array(r)[:, 0].astype(np.int64), np.ascontiguousarray(np.array(r)[:, 1:5])) for n, r in rows.items()}


def hapsuit_tracks(session: Path) -> dict:
    r = _core.process(Path(session, "session.toml").read_text(), Path(session, "imu.csv").read_bytes(), "hapsuit", {},
                      100.0, None, False, 180.0, None, "poses")
    return {k: (np.asarray(t), np.ascontiguousarray(np.asarray(q))) for k, (t, q) in r["tracks"].items()}


def vqf_tracks(session: Path) -> dict:
    return {n: arms_reference.vqf_track(s) for n, s in arms_reference.read_imu_csv(Path(session, "imu.csv")).items()}


def at(track, t_us: np.ndarray) -> np.ndarray:
    """The track's orientation at t_us (normalised linear interpolation of neighbours)."""
    t, q = track
    i = np.clip(np.searchsorted(t, t_us) - 1, 0, len(t) - 2)
    f = np.clip((t_us - t[i]) / np.maximum(t[i + 1] - t[i], 1), 0, 1)[:, None]
    a, b = q[i], q[i + 1].copy()
    b[(a * b).sum(1) < 0] *= -1
    r = a * (1 - f) + b * f
    return r / np.linalg.norm(r, axis=1, keepdims=True)


def tilt_deg(q_a: np.ndarray, q_b: np.ndarray) -> np.ndarray:
    """The angle between the vertical seen in the two orientations' sensor frames [°]."""
    def up(q):
        w, x, y, z = q.T
        return np.column_stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])
    return np.degrees(np.arccos(np.clip((up(q_a) * up(q_b)).sum(1), -1, 1)))


def conj(q):
    return q * np.array([1, -1, -1, -1])


def mul(a, b):
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.column_stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def orientation_errors(session: Path, est: dict, truth: dict) -> dict:
    """Per board and phase: RMS of the total error, of the tilt error, and of the error of the
    orientation relative to the torso board [°]."""
    phases = {n: (a, b) for n, a, b in _core.session_phases(Path(session, "session.toml").read_text())}
    out = {}
    for name, (t, q_true) in truth.items():
        q_est, torso_est, torso_true = at(est[name], t), at(est["torso"], t), at(truth["torso"], t)
        total, tilt = error_deg(q_est, q_true), tilt_deg(q_est, q_true)
        rel = error_deg(mul(conj(torso_est), q_est), mul(conj(torso_true), q_true))
        rms = lambda v, k: float(np.sqrt(np.mean(v[k] ** 2)))  # noqa: E731
        out[name] = {p: {"total": rms(total, k), "tilt": rms(tilt, k), "rel": rms(rel, k)}
                     for p in PHASES for k in [(t >= phases[p][0]) & (t <= phases[p][1])]}
    return out


def splice(warmup: dict, rest: dict, lo: int, hi: int) -> dict:
    out = {}
    for name in warmup:
        (ti, qi), (to, qo) = warmup[name], rest[name]
        a, b = (ti >= lo) & (ti <= hi), (to < lo) | (to > hi)
        t, q = np.concatenate([ti[a], to[b]]), np.concatenate([qi[a], qo[b]])
        o = np.argsort(t, kind="stable")
        out[name] = (np.ascontiguousarray(t[o]), np.ascontiguousarray(q[o]))
    return out


def wrist_rms_cm(session: Path, tracks: dict, geometry: str = "functional") -> float:
    r = _core.arms_from_orientations(Path(session, "session.toml").read_text(), tracks, 100.0, 180.0,
                                     Path(session, "imu.csv").read_bytes(), geometry, None)
    a, b = task_window(Path(session))
    ev = _core.evaluate_arms(r["arms_csv"].encode(), Path(session, "truth.csv").read_bytes(), a, b)
    return max(e["wrist_rms_m"] for e in ev) * 100


def decompose(session: Path) -> dict:
    truth, hap, vq = truth_tracks(session), hapsuit_tracks(session), vqf_tracks(session)
    lo, hi = next((a, b) for n, a, b in _core.session_phases(Path(session, "session.toml").read_text()) if n == "warmup")
    row: dict = {"session": Path(session).name}
    for label, est in (("hapsuit", hap), ("vqf", vq)):
        e = orientation_errors(session, est, truth)
        for seg, names in SEGMENTS.items():
            for p in PHASES:
                for k in ("total", "tilt", "rel"):
                    row[f"{label}.{seg}.{p}.{k}"] = float(np.mean([e[n][p][k] for n in names]))
    runs = {"ideal": truth, "hapsuit": hap, "vqf": vq,
            "fitI_restH": splice(truth, hap, lo, hi), "fitH_restI": splice(hap, truth, lo, hi),
            "fitI_restV": splice(truth, vq, lo, hi), "fitV_restI": splice(vq, truth, lo, hi)}
    for seg, names in SEGMENTS.items():
        runs[f"H_{seg}I"] = {k: (truth[k] if k in names else hap[k]) for k in truth}
    for label, tracks in runs.items():
        row["wrist." + label] = wrist_rms_cm(session, tracks)
    return row


def main(sessions: list[str]) -> None:
    rows = []
    for s in sessions:
        rows.append(decompose(Path(s)))
        print(json.dumps(rows[-1]), flush=True)
    med = {k: float(np.median([r[k] for r in rows])) for k in rows[0] if k != "session"}
    print(f"medians over {len(rows)} sessions")
    for label in ("hapsuit", "vqf"):
        for seg in SEGMENTS:
            print(f"  {label:8s} {seg:6s}", "  ".join(
                f"{p}: {med[f'{label}.{seg}.{p}.total']:.1f} tilt {med[f'{label}.{seg}.{p}.tilt']:.1f} rel {med[f'{label}.{seg}.{p}.rel']:.1f}"
                for p in PHASES))
    for k, v in med.items():
        if k.startswith("wrist."):
            print(f"  {k:18s} {v:.2f} cm")


if __name__ == "__main__":
    main(sys.argv[1:])
