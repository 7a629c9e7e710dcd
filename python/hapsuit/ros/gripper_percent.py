"""The simulated Baxter node's gripper in % (0 closed, 100 open; force in % of the largest). Stdlib only.

A copy of the core's ``hapsuit_sim::gripper_percent::PercentGripper`` (see it for the model): the
node runs under Debian's Python, which cannot load the Rust core. Tied to it by the shared vectors
``spec/vectors/gripper_percent_step.json`` (``python/tests/test_ros_gripper.py``).
"""

from __future__ import annotations

SPEED_PCT_S = 200.0
SQUEEZE_FORCE_PCT_PER_PCT = 5.0  # force % per % the fingers are commanded past the object
ON_OBJECT_TOLERANCE_PCT = 1e-6
MOVING_TOLERANCE_PCT = 1e-3


class PercentGripper:
    def __init__(self, object_pct: float | None):
        self.position_pct = 100.0
        self.target_pct = 100.0
        self.holding_force_pct = 100.0  # until configured
        self.object_pct = object_pct
        self.force_pct = 0.0

    def go(self, position_pct: float) -> None:
        self.target_pct = min(max(position_pct, 0.0), 100.0)

    def configure(self, holding_force_pct: float) -> None:
        self.holding_force_pct = min(max(holding_force_pct, 0.0), 100.0)

    def goal_pct(self) -> float:
        """The command, or the object if that is in the way."""
        return max(self.target_pct, self.object_pct if self.object_pct is not None else 0.0)

    def step(self, dt_s: float) -> None:
        max_step = SPEED_PCT_S * dt_s
        self.position_pct += min(max(self.goal_pct() - self.position_pct, -max_step), max_step)
        o = self.object_pct
        if o is not None and self.position_pct <= o + ON_OBJECT_TOLERANCE_PCT:
            self.force_pct = min(SQUEEZE_FORCE_PCT_PER_PCT * max(0.0, o - self.target_pct), self.holding_force_pct)
        else:
            self.force_pct = 0.0

    def moving(self) -> bool:
        return abs(self.position_pct - self.goal_pct()) > MOVING_TOLERANCE_PCT
