//! Baxter's electric gripper as its ROS interface shows it, in % of its stroke (0 closed, 100
//! open) and % of its largest force: the simulated Baxter's own gripper ([`SimGripper`]: its
//! drive, servo, stall at the holding force and motor force estimate) behind the interface's
//! `go` and `configure`. The simulated Baxter ROS node runs it under Debian's Python, which cannot
//! load the core, so `python/hapsuit/ros/gripper_percent.py` is its stdlib copy (of this file and
//! of `gripper.rs`'s step), tied to it by `spec/vectors/gripper_percent_step.json`
//! (`tests/gripper_percent_vectors.rs` generates and checks it, `python/tests/test_ros_gripper.py`
//! checks the copy); the node gets the gripper's constants from the core
//! (`hapsuit._core.SIM_GRIPPER_PARAMS`) on its command line.

use crate::gripper::{Contact, GripperParams, SimGripper};

/// The gripper reports moving while its fingers move faster than this [m/s].
pub const MOVING_SPEED_M_S: f64 = 1e-6;

#[derive(Debug, Clone, PartialEq)]
pub struct PercentGripper {
    pub gripper: SimGripper,
    /// What is between the fingers (none: nothing).
    pub object: Option<Contact>,
}

impl PercentGripper {
    /// Fully open, commanded to stay so, holding at 100 % (as before any `configure`).
    pub fn new(params: GripperParams, object: Option<Contact>) -> Self {
        Self { gripper: SimGripper::new(params), object }
    }

    fn stroke_m(&self) -> f64 {
        self.gripper.params.max_opening_m - self.gripper.params.min_opening_m
    }

    /// A position command [%], clamped into [0, 100]: that fraction of the stroke, at the
    /// holding force configured.
    pub fn go(&mut self, position_pct: f64) {
        let opening_m = self.gripper.params.min_opening_m + position_pct.clamp(0.0, 100.0) / 100.0 * self.stroke_m();
        self.gripper.command_holding(opening_m, self.gripper.holding_force_n);
    }

    /// A holding force [% of the largest], clamped into [0, 100].
    pub fn configure(&mut self, holding_force_pct: f64) {
        let force_n = holding_force_pct.clamp(0.0, 100.0) / 100.0 * self.gripper.params.max_force_n;
        self.gripper.command_holding(self.gripper.command_m, force_n);
    }

    /// Advances by `dt_s` ([`SimGripper::step`] on the object).
    pub fn step(&mut self, dt_s: f64) {
        self.gripper.step(dt_s, self.object);
    }

    /// Where the fingers are [% of the stroke].
    pub fn position_pct(&self) -> f64 {
        (self.gripper.opening_m - self.gripper.params.min_opening_m) / self.stroke_m() * 100.0
    }

    /// The force the gripper reports (its motor's estimate) [% of the largest].
    pub fn force_pct(&self) -> f64 {
        self.gripper.force_n / self.gripper.params.max_force_n * 100.0
    }

    /// Whether the fingers are on their way (EndEffectorState's `moving`).
    pub fn moving(&self) -> bool {
        self.gripper.opening_rate_m_s.abs() > MOVING_SPEED_M_S
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closes_at_the_grippers_speed_and_squeezes_the_object_with_the_holding_force() {
        let p = GripperParams::default();
        // An object 4 cm wide (40 % of the 10 cm stroke), rigid as a glass.
        let mut g = PercentGripper::new(p, Some(Contact { width_m: 0.04, stiffness_n_per_m: 2e5 }));
        g.go(0.0);
        g.configure(20.0);
        g.step(0.1);
        // 10 cm/s for 0.1 s: 1 cm of the 10 cm stroke.
        assert!((g.position_pct() - 90.0).abs() < 1e-9 && g.moving());
        for _ in 0..100 {
            g.step(0.01);
        }
        // Stopped on the object, pressed in by 7 N / 200 kN/m; the estimate shows the 20 % held.
        assert!((g.position_pct() - (0.04 - 7.0 / 2e5) / 0.1 * 100.0).abs() < 1e-9, "{}", g.position_pct());
        assert!((g.force_pct() - 20.0).abs() < 1e-9 && !g.moving(), "{}", g.force_pct());
    }
}
