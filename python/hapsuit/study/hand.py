"""Where the operator puts their hand: the joint angles (SPEC.md's arm model, θ1..θ7) that bring
the hand point to a place while the hand keeps its orientation in the torso frame, as a person
keeps their wrist turned the same way to keep the gripper pointing down. Damped least squares on
the core's own arm forward kinematics (``_core.arm_forward_kinematics``); only the simulated
operator's planning uses it (the pipeline never inverts the arm)."""

from __future__ import annotations

import numpy as np

from hapsuit import _core

#: θ1..θ7 ranges [rad] in the left arm's sense (the right arm's θ1, θ2 run the other way): an
#: adult's active ranges of motion, kept inside the usual clinical figures (AAOS, e.g. shoulder
#: flexion 0–180°, elbow 0–150°, wrist ±70°) with a margin.
RANGE_RAD = np.array([(-0.8, 1.5), (-1.2, 1.2), (-0.5, 2.5), (0.0, 2.4), (-1.2, 1.2), (-1.2, 1.2), (-1.2, 1.2)])


def _matrix(wxyz) -> np.ndarray:
    w, x, y, z = wxyz
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def rotation(rotvec: np.ndarray) -> np.ndarray:
    """The rotation matrix of a rotation vector [rad] (Rodrigues' formula)."""
    angle = float(np.linalg.norm(rotvec))
    if angle < 1e-12:
        return np.eye(3)
    kx, ky, kz = np.asarray(rotvec) / angle
    K = np.array([[0, -kz, ky], [kz, 0, -kx], [-ky, kx, 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def rotvec(R: np.ndarray) -> np.ndarray:
    angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return v * (0.5 if angle < 1e-6 else angle / (2 * np.sin(angle)))


class Hand:
    """One arm of the operator: ``side`` and its lengths [m]."""

    def __init__(self, side: str, upperarm_m: float, forearm_m: float, hand_m: float):
        self.side, self.lengths = side, (upperarm_m, forearm_m, hand_m)
        sign = np.array([-1, -1, 1, 1, 1, 1, 1]) if side == "right" else np.ones(7)
        lo, hi = RANGE_RAD[:, 0] * sign, RANGE_RAD[:, 1] * sign
        self.lower, self.upper = np.minimum(lo, hi), np.maximum(lo, hi)

    def pose(self, q_rad) -> tuple[np.ndarray, np.ndarray]:
        """The hand point (shoulder-relative, torso frame) [m] and the hand's rotation matrix."""
        _, hand, quats = _core.arm_forward_kinematics(list(map(float, q_rad)), self.side, *self.lengths)
        return np.array(hand), _matrix(quats[2])

    def reach(self, p_m: np.ndarray, R_hand: np.ndarray, guess_rad: np.ndarray, iterations: int = 60) -> tuple[np.ndarray, float]:
        """Joint angles for the hand point at ``p_m`` with the hand turned ``R_hand``, from
        ``guess_rad``; and the distance left [m]."""
        q = np.clip(np.asarray(guess_rad, float), self.lower, self.upper)
        for _ in range(iterations):
            p, R = self.pose(q)
            e = np.concatenate([p_m - p, 0.3 * rotvec(R_hand @ R.T)])  # 0.3 m per rad
            if np.linalg.norm(e) < 1e-5:
                break
            J = np.zeros((6, 7))
            for k in range(7):
                dq = np.zeros(7)
                dq[k] = 1e-6
                pa, Ra = self.pose(q + dq)
                J[:3, k] = (pa - p) / 1e-6
                J[3:, k] = 0.3 * rotvec(Ra @ R.T) / 1e-6
            step = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(6), e)
            q = np.clip(q + step, self.lower, self.upper)
        return q, float(np.linalg.norm(p_m - self.pose(q)[0]))


def min_jerk(u: float) -> float:
    """The minimum-jerk profile 10u³ − 15u⁴ + 6u⁵ over u ∈ [0, 1] (Flash & Hogan 1985)."""
    u = min(max(u, 0.0), 1.0)
    return u * u * u * (10 - 15 * u + 6 * u * u)
