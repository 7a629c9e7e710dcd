"""BVH export (Biovision hierarchy, as Blender, MotionBuilder and bvhio read it): a skeleton of the
torso and both arms with the operator's segment lengths, one frame per motion instant.

- Axes: Y up; the rest pose faces +Z with its left along +X (the torso frame's x forward, y left,
  z up become BVH's Z, X, Y; the earth's north, west, up become the BVH world's Z, X, Y).
- Units: centimetres, rotations in degrees, channels ``Zrotation Xrotation Yrotation`` (the
  rotation Rz·Rx·Ry applied to a joint's local vectors).
- Rest pose (all channels 0): the T-pose of SPEC.md (arms sideways, palms down), the root at the
  torso frame's origin, midway between the shoulders.
- Joints: ROOT ``torso`` (its orientation in the earth frame, the torso sensor's through the
  calibration; 0 for a processed folder, which has none; its position stays 0), then per side
  ``<side>_upperarm`` (at the shoulder centre), ``<side>_forearm`` (at the elbow), ``<side>_hand``
  (at the wrist centre) and an End Site a hand's length beyond the wrist.

A joint's rotation is its segment's rotation from the rest pose relative to its parent's:
M · W_parent⁻¹ · W_segment · M⁻¹, with W = q_torso_segment(θ) ⊗ q_torso_segment(T-pose)⁻¹ from the
core's forward kinematics of the arm model (W_torso = identity) and M the axes' permutation, so the
read skeleton's forward kinematics is the arm model's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from hapsuit import _core
from hapsuit.arms_io import write_text_atomic
from hapsuit.export.motion import Motion, hold, rotation_wxyz
from hapsuit.processed_session import Subject

#: BVH axes from the torso frame (x forward, y left, z up → Z, X, Y); the same from the earth's NWU.
M_BVH_TORSO = Rotation.from_matrix([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
CM_PER_M = 100.0
REST_POSE = "T"
LINKS = ("upperarm", "forearm", "hand")  # the order of arm_forward_kinematics's orientations
EULER_ORDER = "ZXY"  # intrinsic: Rz·Rx·Ry
ROTATION_CHANNELS = "Zrotation Xrotation Yrotation"
HEADER = ("# hapsuit BVH: Y up, facing +Z, left +X; centimetres, degrees; rest pose (all channels 0): "
          "T-pose, arms sideways, palms down; root: the torso, midway between the shoulders")


def _fk_segments(q_rad, side: str, s: Subject) -> Rotation:
    """The upper arm's, forearm's and hand's orientations in the torso frame (the core's FK)."""
    _, _, segs = _core.arm_forward_kinematics([float(v) for v in q_rad], side, s.upperarm_length_m,
                                              s.forearm_length_m, s.hand_length_m)
    return rotation_wxyz(segs)


def _points_torso_m(q_rad, side: str, s: Subject) -> list[np.ndarray]:
    """Elbow, wrist and hand end relative to the shoulder, torso frame [m], by the core's FK:
    the elbow l_ua along the upper arm's x (DH row 3), the hand end a hand's length along frame 7's x."""
    wrist, _, segs = _core.arm_forward_kinematics([float(v) for v in q_rad], side, s.upperarm_length_m,
                                                  s.forearm_length_m, s.hand_length_m)
    r = rotation_wxyz(segs)
    elbow = r[0].apply([s.upperarm_length_m, 0.0, 0.0])
    wrist = np.asarray(wrist)
    return [elbow, wrist, wrist + r[2].apply([s.hand_length_m, 0.0, 0.0])]


def _offsets_cm(side: str, s: Subject) -> list[np.ndarray]:
    """The side's shoulder (from the root), elbow, wrist and End Site offsets in BVH axes [cm]: the
    bones of the rest pose."""
    sign = 1.0 if side == "left" else -1.0
    rest = [np.zeros(3)] + _points_torso_m(_core.arm_pose_joint_angles(REST_POSE, side), side, s)
    bones = [np.array([0.0, sign * s.shoulder_width_m / 2, 0.0])] + [b - a for a, b in zip(rest[:-1], rest[1:])]
    return [M_BVH_TORSO.apply(b) * CM_PER_M for b in bones]


def _local_rotations(q_rad: np.ndarray, side: str, s: Subject) -> list[Rotation]:
    """Per frame, the upper arm's, forearm's and hand's BVH rotations relative to their parents."""
    rest = _fk_segments(_core.arm_pose_joint_angles(REST_POSE, side), side, s)
    segs = np.array([_core.arm_forward_kinematics([float(v) for v in q], side, s.upperarm_length_m, s.forearm_length_m,
                                                  s.hand_length_m)[2] for q in q_rad])  # (N, 3 segments, wxyz)
    w = [rotation_wxyz(segs[:, k]) * rest[k].inv() for k in range(3)]
    parents = [Rotation.identity(len(q_rad))] + w[:2]
    return [M_BVH_TORSO * p.inv() * c * M_BVH_TORSO.inv() for p, c in zip(parents, w)]


def _joint(lines: list[str], depth: int, kind: str, name: str, offset, channels: str) -> None:
    pad = "  " * depth
    lines += [f"{pad}{kind} {name}", f"{pad}{{", f"{pad}  OFFSET {' '.join(f'{round(v, 4) + 0.0:.4f}' for v in offset)}"]
    if channels:
        lines.append(f"{pad}  CHANNELS {channels}")


def bvh_text(motion: Motion) -> tuple[str, int]:
    """The BVH file of ``motion`` on a uniform grid at its frame time (each frame the newest
    instant at or before it), from the first instant every arm (and the torso) has an estimate;
    returns the text and the frame count."""
    sides = [side for side in ("left", "right") if side in motion.q_arm_rad]
    if not sides:
        raise ValueError(f"{motion.name}: no arm estimates to export")
    dt_s = motion.frame_time_s
    if dt_s <= 0.0:
        raise ValueError(f"{motion.name}: fewer than two instants, no frame rate")
    known = np.all([~np.isnan(motion.q_arm_rad[side][:, 0]) for side in sides], axis=0)
    if motion.q_earth_torso is not None:
        known &= ~np.isnan(motion.q_earth_torso[:, 0])
    if not known.any():
        raise ValueError(f"{motion.name}: no instant with every arm estimated")
    t0 = motion.t_us[np.argmax(known)]
    n = int(round((motion.t_us[-1] - t0) * 1e-6 / dt_s)) + 1
    grid = t0 + np.round(np.arange(n) * dt_s * 1e6).astype(np.int64)
    if motion.q_earth_torso is None:
        root = Rotation.identity(n)
    else:
        root = M_BVH_TORSO * rotation_wxyz(hold(motion.t_us, motion.q_earth_torso, grid)) * M_BVH_TORSO.inv()
    columns = [np.zeros((n, 3)), root.as_euler(EULER_ORDER, degrees=True)]
    lines = ["HIERARCHY  " + HEADER]
    _joint(lines, 0, "ROOT", "torso", (0.0, 0.0, 0.0), "6 Xposition Yposition Zposition " + ROTATION_CHANNELS)
    for side in sides:
        offsets = _offsets_cm(side, motion.subject)
        local = _local_rotations(hold(motion.t_us, motion.q_arm_rad[side], grid), side, motion.subject)
        for depth, (link, offset, r) in enumerate(zip(LINKS, offsets, local), start=1):
            _joint(lines, depth, "JOINT", f"{side}_{link}", offset, "3 " + ROTATION_CHANNELS)
            columns.append(r.as_euler(EULER_ORDER, degrees=True))
        _joint(lines, 4, "End", "Site", offsets[3], "")
        lines += ["  " * d + "}" for d in (4, 3, 2, 1)]
    lines += ["}", "MOTION", f"Frames: {n}", f"Frame Time: {dt_s:.6f}"]
    data = np.hstack(columns)
    lines += [" ".join(f"{v:.5f}" for v in row) for row in data]
    return "\n".join(lines) + "\n", n


def write_bvh(motion: Motion, path: Path) -> int:
    """Writes ``path`` (atomically); returns the number of frames."""
    text, n = bvh_text(motion)
    write_text_atomic(Path(path), text)
    return n
