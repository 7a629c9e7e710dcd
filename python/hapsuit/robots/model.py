"""Robot kinematics from URDF: forward kinematics, the geometric Jacobian and CLIK.

The algorithms live in the Rust core (``hapsuit._core``); this module reads the URDF file and
names what is wrong. Poses are 4×4 homogeneous transforms of the chain's tip in its base frame;
Jacobians are 6×N with rows (vx, vy, vz, ωx, ωy, ωz) in the base frame. Units: m, rad, rad/s.

    model = RobotModel.from_urdf(baxter_urdf_path(), base="base", tip="left_gripper")
    T = model.fk(q)                       # (4, 4)
    J = model.jacobian(q)                 # (6, 7)
    q, report = model.clik(q, T_target, method="paper")   # eq. (18), 3 iterations
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hapsuit import _core

#: Baxter's neutral pose (s0, s1, e0, e1, w0, w1, w2) [rad], both arms.
BAXTER_NEUTRAL_Q_RAD = np.array(_core.BAXTER_NEUTRAL_Q_RAD)
#: The electric gripper's fingertip frame lies this far past ``<side>_gripper`` along its z [m].
BAXTER_FINGERTIP_PAST_GRIPPER_M = float(_core.BAXTER_FINGERTIP_PAST_GRIPPER_M)
#: The CLIK methods by name.
CLIK_METHODS = ("paper", "damped")


def assets_dir() -> Path:
    """The product's assets folder (``$HAPSUIT_ASSETS``, else ``assets/`` of the source tree)."""
    env = os.environ.get("HAPSUIT_ASSETS")
    return Path(env) if env else Path(__file__).resolve().parents[3] / "assets"


def baxter_urdf_path() -> Path:
    """The Baxter URDF hapsuit ships (``assets/robots/baxter/baxter.urdf``)."""
    path = assets_dir() / "robots" / "baxter" / "baxter.urdf"
    if not path.is_file():
        raise FileNotFoundError(f"Baxter's URDF is not at {path} (set HAPSUIT_ASSETS to the assets folder)")
    return path


def read_urdf(path: str | os.PathLike) -> str:
    """The text of a URDF file, with an error naming the file if it cannot be read."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except OSError as e:
        raise FileNotFoundError(f"cannot read URDF {path}: {e.strerror}") from e


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits in the chain's joint order: positions [rad or m], velocities [per s]."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray


class RobotModel:
    """A serial chain of a URDF between two links (``base`` → ``tip``), optionally extended by a
    tool offset ``tool_xyz`` [m] in the tip's frame."""

    def __init__(self, core_model: _core.RobotModel):
        self._m = core_model

    @classmethod
    def from_urdf(cls, path: str | os.PathLike, base: str = "base", tip: str = "left_gripper",
                  tool_xyz=(0.0, 0.0, 0.0)) -> "RobotModel":
        text = read_urdf(path)
        try:
            return cls(_core.RobotModel(text, base, tip, [float(v) for v in tool_xyz]))
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None

    @classmethod
    def baxter_arm(cls, side: str, fingertip: bool = True) -> "RobotModel":
        """Baxter's ``side`` arm from the shipped URDF, to the electric gripper's fingertip frame
        (``fingertip=True``) or to ``<side>_gripper``."""
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        tool = (0.0, 0.0, BAXTER_FINGERTIP_PAST_GRIPPER_M if fingertip else 0.0)
        return cls.from_urdf(baxter_urdf_path(), "base", f"{side}_gripper", tool)

    @property
    def core(self) -> _core.RobotModel:
        return self._m

    @property
    def joint_names(self) -> list[str]:
        return list(self._m.joint_names)

    @property
    def dof(self) -> int:
        return len(self._m.joint_names)

    @property
    def limits(self) -> JointLimits:
        lower, upper, velocity = self._m.limits()
        return JointLimits(lower, upper, velocity)

    def _q(self, q, name: str = "q") -> np.ndarray:
        q = np.ascontiguousarray(q, dtype=np.float64)
        if q.shape != (self.dof,):
            raise ValueError(f"{name} must have shape ({self.dof},) for joints {self.joint_names}, got {q.shape}")
        return q

    def fk(self, q) -> np.ndarray:
        """The tip's pose in the base frame, (4, 4)."""
        return self._m.fk(self._q(q))

    def jacobian(self, q) -> np.ndarray:
        """The geometric Jacobian, (6, N), rows (vx, vy, vz, ωx, ωy, ωz) in the base frame."""
        return self._m.jacobian(self._q(q))

    def clik(self, q, target, method: str = "damped", dt_s: float = 0.01, iterations: int = 3,
             posture=None, posture_gain: float | None = None) -> tuple[np.ndarray, dict]:
        """One CLIK step from ``q`` toward the (4, 4) ``target``; returns ``(q_new, report)``.

        ``method="paper"``: eq. (18), q ← q + J⁺(x_H − x_R(q)), ``iterations`` times, no limits.
        ``method="damped"`` (default): damped least squares within the joint position limits and
        the velocity limits over ``dt_s``, with a null-space pull toward ``posture``.
        ``report``: position_error_m, rotation_error_rad, limits_hit, damping, sigma_min.
        """
        if method not in CLIK_METHODS:
            raise ValueError(f"unknown CLIK method {method!r}: expected one of {CLIK_METHODS}")
        target = np.ascontiguousarray(target, dtype=np.float64)
        posture = None if posture is None else self._q(posture, "posture")
        return self._m.clik(self._q(q), target, method, float(dt_s), int(iterations), posture, posture_gain)
