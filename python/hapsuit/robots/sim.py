"""The simulated Baxter as a :class:`~hapsuit.robots.base.RobotBackend`.

Both arms follow joint position commands through a servo lag within Baxter's limits; the grippers
close at a limited speed and stop on objects (tennis ball, small plastic bottle, glass) that they
squeeze, carry, put down and pass to each other. The world lives in the Rust simulator
(``hapsuit._core.SimBaxter``); time is an input: :meth:`SimRobot.advance` moves it on.
"""

from __future__ import annotations

import numpy as np

from hapsuit import _core
from hapsuit.robots.model import read_urdf, baxter_urdf_path
from hapsuit.robots.base import ArmState, RobotBackend, RobotState

#: The objects the simulator knows.
OBJECTS = ("tennis_ball", "small_plastic_bottle", "glass")
#: The simulation's defaults (the core's ``SimBaxterParams::default()``): servo lag [s], table
#: height [m, base frame], gripper speed [m/s], force [N] and opening [m], internal step [s].
SIM_BAXTER_DEFAULTS = dict(_core.SIM_BAXTER_DEFAULTS)


class SimRobot(RobotBackend):
    """A simulated dual-arm Baxter, starting at the neutral pose with the grippers open."""

    def __init__(self, servo_lag_s: float = SIM_BAXTER_DEFAULTS["servo_lag_s"],
                 table_z_m: float = SIM_BAXTER_DEFAULTS["table_z_m"],
                 gripper_speed_m_s: float = SIM_BAXTER_DEFAULTS["gripper_speed_m_s"], urdf_path=None):
        text = read_urdf(urdf_path or baxter_urdf_path())
        self._sim = _core.SimBaxter(text, servo_lag_s=servo_lag_s, table_z_m=table_z_m,
                                    gripper_speed_m_s=gripper_speed_m_s)
        self._t_us = 0
        self.clamped_commands = 0

    # --- RobotBackend ---
    def sides(self) -> list[str]:
        return list(self._sim.sides())

    def joint_names(self, side: str) -> list[str]:
        return list(self._sim.joint_names(side))

    def read_state(self) -> RobotState:
        arms = {}
        for side in self.sides():
            q, dq, _, opening, _, force = self._sim.state(side)
            arms[side] = ArmState(q_rad=q, dq_rad_s=dq, gripper_opening_m=opening, gripper_force_n=force,
                                  enabled=not self._sim.stopped)
        return RobotState(t_us=self._t_us, arms=arms)

    def command_joints(self, side: str, q_rad: np.ndarray) -> None:
        q = np.ascontiguousarray(q_rad, dtype=np.float64)
        self.clamped_commands += bool(self._sim.command_joints(side, q))

    def command_gripper(self, side: str, opening_m: float) -> None:
        self._sim.command_gripper(side, float(opening_m))

    def command_gripper_holding(self, side: str, opening_m: float, holding_force_n: float) -> None:
        """An opening [m] and holding force [N]: the simulated gripper's drive stalls where its
        squeeze reaches that force (``math.inf``: its largest, 35 N)."""
        self._sim.command_gripper_holding(side, float(opening_m), float(holding_force_n))

    def hold(self, side: str | None = None) -> None:
        for s in [side] if side else self.sides():
            self._sim.hold(s)

    def estop(self) -> None:
        """The simulated robot's stop: the arms hold, the grippers keep their grip, and commands
        raise RuntimeError (the robot reads disabled) until :meth:`release_estop`."""
        self._sim.estop()

    def release_estop(self) -> None:
        self._sim.release_estop()

    # --- simulation only ---
    def advance(self, dt_s: float) -> None:
        """Moves the simulated world on by ``dt_s`` seconds."""
        self._sim.step(float(dt_s))
        self._t_us = int(round(self._sim.t_s * 1e6))

    @property
    def core(self):
        """The core's simulated Baxter (``_core.SimBaxter``) behind this, for the core's loops that
        step it (``_core.teleop_offline``)."""
        return self._sim

    @property
    def table_z_m(self) -> float:
        return self._sim.table_z_m

    def add_object(self, name: str, x_m: float, y_m: float) -> None:
        """Puts an object (one of :data:`OBJECTS`, or ``ball``/``bottle``) on the table at (x, y)."""
        self._sim.add_object(name, float(x_m), float(y_m))

    def objects(self) -> list[dict]:
        """name, position_m, width_m, stiffness_n_per_m, held_by of every object."""
        return self._sim.objects()

    def fingertip_pose(self, side: str) -> np.ndarray:
        """The gripper's fingertip frame at the measured joints, (4, 4) in the base frame."""
        return self._sim.fingertip(side)

    def commanded_joints(self, side: str) -> np.ndarray:
        return self._sim.state(side)[2]

    def gripper_rate_m_s(self, side: str) -> float:
        return self._sim.state(side)[4]


def pick_and_place_succeeded(start_m, end_m, target_m) -> bool:
    """The paper's count: moved at least 50 cm and placed within 5 cm of the target."""
    return _core.pick_and_place_succeeded(list(map(float, start_m)), list(map(float, end_m)), list(map(float, target_m)))
