"""The one interface every robot back end implements: commands in, joint and gripper state out.

The live pipeline talks only to this interface, so the simulated Baxter and the real one (over
ROS 1) are interchangeable. Units are SI: joint positions [rad], velocities [rad/s], the gripper's
opening [m] between the fingertips and its grip force [N]. Sides are ``"left"`` and ``"right"``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np


@dataclass
class ArmState:
    """One arm's measured state."""

    q_rad: np.ndarray  # (n_joints,) in the order of RobotBackend.joint_names(side)
    dq_rad_s: np.ndarray  # (n_joints,)
    gripper_opening_m: float
    gripper_force_n: float
    enabled: bool = True


@dataclass
class RobotState:
    """The robot's measured state at one instant ``t_us`` of the pipeline's clock."""

    t_us: int
    arms: dict[str, ArmState] = field(default_factory=dict)


class RobotBackend(ABC):
    """A robot the pipeline can command. Implementations must be safe when misused: joint
    position and velocity limits hold whatever is commanded, and :meth:`hold` keeps an arm where
    it is (by commanding its measured joints)."""

    @abstractmethod
    def sides(self) -> list[str]:
        """The arms this robot has (or that are in use), e.g. ``["left", "right"]``."""

    @abstractmethod
    def joint_names(self, side: str) -> list[str]:
        """The joints of one arm, in the order of every q array."""

    @abstractmethod
    def read_state(self) -> RobotState:
        """The newest measured state of every arm."""

    @abstractmethod
    def command_joints(self, side: str, q_rad: np.ndarray) -> None:
        """A joint position target for one arm (clamped to the limits by the back end)."""

    @abstractmethod
    def command_gripper(self, side: str, opening_m: float) -> None:
        """A gripper opening target [m] for one arm."""

    def command_gripper_holding(self, side: str, opening_m: float, holding_force_n: float) -> None:
        """A gripper opening target [m] with the holding force to squeeze an object with [N]
        (``math.inf``: the gripper's own limit), what the live pipeline's haptic coupling commands
        (spec/haptics.md, "Force reflection"). Baxter's electric gripper takes both; the default,
        for a gripper without a force setting, commands the opening alone."""
        self.command_gripper(side, opening_m)

    @abstractmethod
    def hold(self, side: str | None = None) -> None:
        """Hold one arm (or all, for None) still at its measured joints."""

    def enable(self) -> None:  # noqa: B027 - optional for robots that are always powered
        """Power the arms, for robots that must be enabled first (Baxter: /robot/set_super_enable)."""

    def estop(self) -> None:
        """Stop at once (the live pipeline calls it on an emergency stop, after holding every
        arm). Robots with a stop of their own (Baxter: /robot/set_super_stop) disable the arms and
        take no commands until :meth:`release_estop`; the default holds every arm, as
        :meth:`hold` does."""
        self.hold()

    def release_estop(self) -> None:
        """Release the stop of :meth:`estop` (Baxter: reset the stop, then enable); the arms then
        hold where they are until commanded. The default enables (:meth:`enable`)."""
        self.enable()

    def close(self) -> None:  # noqa: B027 - optional for back ends with nothing to release
        """Leave the robot holding position and release the connection."""

    def __enter__(self) -> "RobotBackend":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
