"""The motion an exporter writes, on one clock of frame instants: the operator's lengths, both
arms' joint angles (SPEC.md's arm model), the torso's orientation in the earth frame (NWU) and, from a
recording, every sensor's orientation and its raw gyroscope and accelerometer samples.

Read from a recording of a live run (``NAME.mcap``; its frames are the pipeline's ticks, on
``/tf``) or from ``hapsuit process``'s output (a folder with ``arms.csv``; its frames are the rows'
instants, and it has no torso orientation: the torso stays upright, facing the calibration heading).
The recording's lengths, arms, calibration and raw samples come from ``_core.export_recording``
(the heavy part, in Rust: its session folder's files); the ticks' sensor orientations (``/tf``) are
read with the ``mcap`` package."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from hapsuit import _core
from hapsuit.recording import is_recording, read_messages
from hapsuit.processed_session import SIDES, Subject, read_arms_csv

#: SPEC.md's segments, in the order of the pipeline's sensors.
SEGMENTS = ("torso", "left_upperarm", "left_forearm", "left_hand", "right_upperarm", "right_forearm", "right_hand")
SENSOR_FRAME_SUFFIX = "_sensor"  # /tf's child frames: <segment>_sensor (spec/recording.md)


def rotation_wxyz(q_wxyz) -> Rotation:
    """scipy's Rotation from SPEC.md's scalar-first quaternions (one or an (N, 4) array)."""
    return Rotation.from_quat(np.asarray(q_wxyz, dtype=float), scalar_first=True)


@dataclass
class RawImu:
    """One sensor's samples as its filter took them: instants [µs], gyroscope [rad/s] and
    accelerometer [m/s²], in the sensor's frame."""

    t_us: np.ndarray
    gyr_rad_s: np.ndarray
    acc_m_s2: np.ndarray


@dataclass
class Motion:
    name: str
    subject: Subject
    #: The frame instants [µs, the pipeline's or the session's clock], increasing.
    t_us: np.ndarray
    #: side -> (N, 7) joint angles [rad]; NaN rows before the arm's first estimate, each later frame
    #: holds the newest estimate at or before it.
    q_arm_rad: dict[str, np.ndarray]
    #: (N, 4) q_earth_torso [w, x, y, z], or None when the source has no torso orientation.
    q_earth_torso: np.ndarray | None = None
    #: segment -> (N, 4) q_earth_sensor [w, x, y, z] at each frame (NaN before its first estimate).
    q_earth_sensor: dict[str, np.ndarray] = field(default_factory=dict)
    raw: dict[str, RawImu] = field(default_factory=dict)

    @property
    def frame_time_s(self) -> float:
        """The median interval between frames [s]."""
        return float(np.median(np.diff(self.t_us))) * 1e-6 if len(self.t_us) > 1 else 0.0


def hold(t_src: np.ndarray, values: np.ndarray, t_us: np.ndarray) -> np.ndarray:
    """``values`` (rows at ``t_src``, increasing) at each instant of ``t_us``: the newest row at or
    before it, NaN before the first."""
    i = np.searchsorted(t_src, t_us, side="right") - 1
    out = np.full((len(t_us),) + values.shape[1:], np.nan)
    ok = i >= 0
    out[ok] = values[i[ok]]
    return out


def _arms_at(tracks: dict, t_us: np.ndarray) -> dict[str, np.ndarray]:
    return {side: hold(tr.t_us, tr.q_rad, t_us) for side, tr in tracks.items()}


def from_processed(folder: Path, session: Path | None = None) -> Motion:
    """``hapsuit process``'s output ``folder`` (``arms.csv``) with the operator's lengths from the
    ``session.toml`` of ``session`` (default: the folder itself)."""
    folder = Path(folder)
    arms_path = folder / "arms.csv"
    if not arms_path.is_file():
        raise FileNotFoundError(f"{arms_path}: missing (a processed folder holds hapsuit process's arms.csv)")
    toml_path = Path(session if session is not None else folder) / "session.toml"
    if not toml_path.is_file():
        raise FileNotFoundError(f"{toml_path}: missing (the operator's lengths; give the session folder with --subject DIR)")
    subject, _ = _core.session_subject_and_task(toml_path.read_text(encoding="utf-8"))
    tracks = read_arms_csv(arms_path)
    t_us = np.unique(np.concatenate([tr.t_us for tr in tracks.values()]))
    return Motion(folder.name, Subject(**subject), t_us, _arms_at(tracks, t_us))


def _sensor_frames(path: Path) -> list[tuple[int, dict]]:
    """The ticks' sensor orientations ``[(t_us, {segment: q_wxyz})]`` from ``/tf``."""
    ticks = []
    for m in read_messages(path, topics=["/tf"], decode=True):
        qs = {}
        for t in m.decoded.transforms:
            r = t.transform.rotation
            qs[t.child_frame_id.removesuffix(SENSOR_FRAME_SUFFIX)] = (r.w, r.x, r.y, r.z)
        ticks.append((m.t_us, qs))
    return ticks


def _raw_samples(imu_csv: str) -> dict[str, RawImu]:
    """Each sensor's gyroscope and accelerometer samples from an exported ``imu.csv`` (SPEC.md;
    its sensors are named after their segments; rows without those readings are left out)."""
    lines = imu_csv.splitlines()
    header = lines[0].split(",")
    cols = [header.index(c) for c in ("t_us", "gx", "gy", "gz", "ax", "ay", "az")]
    i_sensor = header.index("sensor")
    rows: dict[str, list] = {}
    for line in lines[1:]:
        f = line.split(",")
        if f[cols[1]] and f[cols[4]]:
            rows.setdefault(f[i_sensor], []).append([f[c] for c in cols])
    out = {}
    for sensor, r in rows.items():
        a = np.array(r, dtype=float)
        out[sensor] = RawImu(a[:, 0].astype(np.int64), a[:, 1:4], a[:, 4:7])
    return out


def from_recording(path: Path) -> Motion:
    """A live run's recording: frames at its ticks (``/tf``), the live arm estimates, the torso's
    orientation q_earth_torso = q_earth_sensor ⊗ X⁻¹ (X the torso sensor's mounting
    q_segment_sensor from the live calibration)."""
    path = Path(path)
    r = _core.export_recording(path)
    files = r["files"]
    subject, _ = _core.session_subject_and_task(files["session.toml"])
    ticks = _sensor_frames(path)
    if not ticks:
        raise ValueError(f"{path}: no /tf messages (no tick had a sensor estimate)")
    t_us = np.array([t for t, _ in ticks], dtype=np.int64)
    q_sensor = {s: np.array([qs.get(s, (np.nan,) * 4) for _, qs in ticks]) for s in SEGMENTS
                if any(s in qs for _, qs in ticks)}
    tracks = _core.arms_csv_tracks(files["arms.csv"].encode(), f"{path}: arms")
    q_arm = {side: hold(t, q, t_us) for side, (t, _, q) in tracks.items()}
    q_earth_torso = None
    if "calibration.json" in files and "torso" in q_sensor:
        x_torso = json.loads(files["calibration.json"])["mountings"].get("torso")
        if x_torso is not None:
            q = q_sensor["torso"]
            ok = ~np.isnan(q[:, 0])
            q_earth_torso = np.full_like(q, np.nan)
            q_earth_torso[ok] = (rotation_wxyz(q[ok]) * rotation_wxyz(x_torso).inv()).as_quat(scalar_first=True)
    samples = _raw_samples(files["imu.csv"])
    name = path.name.removesuffix(".part").removesuffix(".mcap")
    return Motion(name, Subject(**subject), t_us, q_arm, q_earth_torso, q_sensor, samples)


def read_motion(source: Path, session: Path | None = None) -> Motion:
    """A recording (``NAME.mcap``, ``NAME.mcap.part``) or a processed folder."""
    source = Path(source)
    if source.is_dir():
        return from_processed(source, session)
    if is_recording(source) or not source.exists():
        return from_recording(source)
    raise ValueError(f"{source}: expected a recording (NAME.mcap) or a processed folder (with arms.csv)")
