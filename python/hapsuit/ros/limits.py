"""Joint limits as the ROS side receives them, and the one step both of its loops take. Stdlib only.

The limits come from the URDF through the Rust core's robot model in the main process
(``hapsuit.robots.baxter.joint_limits``) and reach the ROS processes as JSON
``{joint: [lower_rad, upper_rad, velocity_rad_s]}``: Debian's Python cannot load the Rust core.
For the same reason the step is a copy of the core's ``JointLimits::step_towards`` (the simulated
arm's step), tied to it by the shared vectors ``spec/vectors/joint_limit_step.json``
(``python/tests/test_ros_limits.py``). The simulated Baxter node's arm is the core's simulated arm
(``hapsuit_sim::robot::SimArm``) without its servo lag (its ``lag_s`` 0: the step straight towards
the command) and at Baxter's speed ratio; the lag is the core's alone (``--world``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class JointLimit:
    lower_rad: float
    upper_rad: float
    velocity_rad_s: float

    def step_towards(self, q_rad: float, goal_rad: float, dt_s: float, speed: float = 1.0) -> float:
        """From q, towards the goal clamped to [lower, upper], by at most speed × velocity × dt
        (the core's ``JointLimits::step_towards``)."""
        goal = min(max(goal_rad, self.lower_rad), self.upper_rad)
        step_max = speed * self.velocity_rad_s * dt_s
        return q_rad + min(max(goal - q_rad, -step_max), step_max)


def parse_limits(table: dict, joints: list[str]) -> list[JointLimit]:
    """The limits of the named joints, in that order; a clear error names a missing joint."""
    missing = [j for j in joints if j not in table]
    if missing:
        raise ValueError(f"joint limits missing for {missing}")
    return [JointLimit(*(float(v) for v in table[j])) for j in joints]
