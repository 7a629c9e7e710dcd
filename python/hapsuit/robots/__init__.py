"""Robots: the kinematic model read from URDF (:mod:`hapsuit.robots.model`) and the back ends, the
simulated robot and real robots, all behind :class:`RobotBackend`."""

from hapsuit.robots.base import ArmState, RobotBackend, RobotState

__all__ = ["ArmState", "RobotBackend", "RobotState"]
