"""The simulated Baxter node's gripper in % (0 closed, 100 open; force in % of the largest). Stdlib only.

The simulated Baxter's own gripper, ``hapsuit_sim::gripper::SimGripper`` (a drive at a limited
speed pulling the fingers through a stiff servo, stalling where the squeeze reaches the holding
force, reporting its motor's force estimate), behind the interface's ``go`` and ``configure``
(``hapsuit_sim::gripper_percent::PercentGripper``). A copy of those two (see them for the model):
the node runs under Debian's Python, which cannot load the Rust core. Tied to them by the shared
vectors ``spec/vectors/gripper_percent_step.json`` (``python/tests/test_ros_gripper.py``). The
constants are not copied: the main process gives the core's (``hapsuit._core.SIM_GRIPPER_PARAMS``)
as JSON.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

MOVING_SPEED_M_S = 1e-6  # the core's gripper_percent::MOVING_SPEED_M_S


@dataclass(frozen=True)
class GripperParams:
    """The core's ``GripperParams``, field for field."""

    min_opening_m: float
    max_opening_m: float
    speed_m_s: float
    servo_stiffness_n_per_m: float
    max_force_n: float
    friction_n: float
    estimate_tau_s: float


@dataclass(frozen=True)
class Contact:
    width_m: float
    stiffness_n_per_m: float


def _round_half_away(x: float) -> float:
    """Rust's ``f64::round`` (Python's ``round`` goes to even)."""
    return math.copysign(math.floor(abs(x) + 0.5), x)


class SimGripper:
    """``hapsuit_sim::gripper::SimGripper``: fully open, commanded to stay so."""

    def __init__(self, params: GripperParams):
        self.params = params
        o = params.max_opening_m
        self.command_m, self.holding_force_n = o, params.max_force_n
        self.drive_m, self.opening_m, self.opening_rate_m_s = o, o, 0.0
        self.force_n, self.contact_force_n, self._effort_filtered_n = 0.0, 0.0, 0.0

    def command_holding(self, opening_m: float, holding_force_n: float) -> None:
        p = self.params
        self.command_m = min(max(opening_m, p.min_opening_m), p.max_opening_m)
        self.holding_force_n = p.max_force_n if math.isnan(holding_force_n) else min(max(holding_force_n, 0.0), p.max_force_n)

    def step(self, dt_s: float, contact: Contact | None) -> None:
        p = self.params
        max_step = p.speed_m_s * dt_s
        drive_before = self.drive_m
        self.drive_m += min(max(self.command_m - self.drive_m, -max_step), max_step)
        before = self.opening_m
        self.opening_m = self.drive_m
        self.contact_force_n = 0.0
        if contact is not None and self.drive_m < contact.width_m:
            # Servo pull k_s (o − drive) against object push k_o (w − o): the balance.
            ks, ko = p.servo_stiffness_n_per_m, contact.stiffness_n_per_m
            o = (ko * contact.width_m + ks * self.drive_m) / (ko + ks)
            f = ko * (contact.width_m - o)
            if f > self.holding_force_n:
                # The drive stalls where the force reaches the holding force.
                f = self.holding_force_n
                o = contact.width_m - f / ko
                self.drive_m = o - f / ks
            self.opening_m, self.contact_force_n = o, f
        self.opening_rate_m_s = (self.opening_m - before) / dt_s
        moving = abs(self.drive_m - drive_before) > 1e-9
        effort = p.servo_stiffness_n_per_m * (self.opening_m - self.drive_m) + (p.friction_n if moving else 0.0)
        self._effort_filtered_n += (dt_s / (dt_s + p.estimate_tau_s)) * (effort - self._effort_filtered_n)
        step_n = p.max_force_n / 100.0
        self.force_n = _round_half_away(self._effort_filtered_n / step_n) * step_n


class PercentGripper:
    """``hapsuit_sim::gripper_percent::PercentGripper``: the gripper in % of its stroke and force."""

    def __init__(self, params: GripperParams, contact: Contact | None):
        self.gripper = SimGripper(params)
        self.contact = contact

    def _stroke_m(self) -> float:
        return self.gripper.params.max_opening_m - self.gripper.params.min_opening_m

    def go(self, position_pct: float) -> None:
        opening_m = self.gripper.params.min_opening_m + min(max(position_pct, 0.0), 100.0) / 100.0 * self._stroke_m()
        self.gripper.command_holding(opening_m, self.gripper.holding_force_n)

    def configure(self, holding_force_pct: float) -> None:
        force_n = min(max(holding_force_pct, 0.0), 100.0) / 100.0 * self.gripper.params.max_force_n
        self.gripper.command_holding(self.gripper.command_m, force_n)

    def step(self, dt_s: float) -> None:
        self.gripper.step(dt_s, self.contact)

    def position_pct(self) -> float:
        return (self.gripper.opening_m - self.gripper.params.min_opening_m) / self._stroke_m() * 100.0

    def force_pct(self) -> float:
        return self.gripper.force_n / self.gripper.params.max_force_n * 100.0

    def moving(self) -> bool:
        return abs(self.gripper.opening_rate_m_s) > MOVING_SPEED_M_S
