//! Baxter's electric gripper as its ROS interface shows it, in % of its stroke (0 closed, 100
//! open) and % of its largest force: the gripper of the simulated Baxter ROS node. That node runs
//! under Debian's Python, which cannot load the core, so `python/hapsuit/ros/gripper_percent.py` is
//! this model's stdlib copy, tied to it by `spec/vectors/gripper_percent_step.json`
//! (`tests/gripper_percent_vectors.rs` generates and checks it, `python/tests/test_ros_gripper.py`
//! checks the copy).
//!
//! A kinematic stand-in to test a client against, unlike [`crate::gripper::SimGripper`] (metres and
//! newtons, servo and object stiffness, the motor's force estimate): the fingers move at a fixed
//! speed towards the commanded position, an object at `object_pct` stops them there, and on it the
//! grip force grows with how far the command goes past the object, up to the holding force.

/// The fingers' speed [%/s].
pub const SPEED_PCT_S: f64 = 200.0;
/// Grip force [% of the largest] per % the fingers are commanded past the object.
pub const SQUEEZE_FORCE_PCT_PER_PCT: f64 = 5.0;
/// The fingers are on the object within this of it [%] (rounding of the last step).
pub const ON_OBJECT_TOLERANCE_PCT: f64 = 1e-6;
/// The gripper reports moving while this far or farther from where it can go [%].
pub const MOVING_TOLERANCE_PCT: f64 = 1e-3;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PercentGripper {
    pub position_pct: f64,
    /// The commanded position (`go`), in [0, 100].
    pub target_pct: f64,
    /// The largest grip force it squeezes with (`configure`'s `holding_force`), in [0, 100].
    pub holding_force_pct: f64,
    /// Where an object between the fingers stops them (none: nothing there).
    pub object_pct: Option<f64>,
    pub force_pct: f64,
}

impl PercentGripper {
    /// Fully open, commanded to stay so, holding at 100 % (as before any `configure`).
    pub fn new(object_pct: Option<f64>) -> Self {
        Self { position_pct: 100.0, target_pct: 100.0, holding_force_pct: 100.0, object_pct, force_pct: 0.0 }
    }

    /// A position command, clamped into [0, 100].
    pub fn go(&mut self, position_pct: f64) {
        self.target_pct = position_pct.clamp(0.0, 100.0);
    }

    /// A holding force, clamped into [0, 100].
    pub fn configure(&mut self, holding_force_pct: f64) {
        self.holding_force_pct = holding_force_pct.clamp(0.0, 100.0);
    }

    /// Where the fingers can go: the command, or the object if that is in the way.
    pub fn goal_pct(&self) -> f64 {
        self.target_pct.max(self.object_pct.unwrap_or(0.0))
    }

    /// Advances by `dt_s`: towards the goal by at most `SPEED_PCT_S` × dt; on the object the force
    /// is min(holding, `SQUEEZE_FORCE_PCT_PER_PCT` × max(0, object − target)), elsewhere 0.
    pub fn step(&mut self, dt_s: f64) {
        let max_step = SPEED_PCT_S * dt_s;
        self.position_pct += (self.goal_pct() - self.position_pct).clamp(-max_step, max_step);
        self.force_pct = match self.object_pct {
            Some(o) if self.position_pct <= o + ON_OBJECT_TOLERANCE_PCT => {
                (SQUEEZE_FORCE_PCT_PER_PCT * (o - self.target_pct).max(0.0)).min(self.holding_force_pct)
            }
            _ => 0.0,
        };
    }

    /// Whether the fingers are still on their way (EndEffectorState's `moving`).
    pub fn moving(&self) -> bool {
        (self.position_pct - self.goal_pct()).abs() > MOVING_TOLERANCE_PCT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closes_at_its_speed_and_squeezes_the_object_up_to_the_holding_force() {
        let mut g = PercentGripper::new(Some(40.0));
        g.go(38.0);
        g.configure(8.0);
        g.step(0.1);
        assert_eq!((g.position_pct, g.force_pct), (80.0, 0.0));
        assert!(g.moving());
        for _ in 0..30 {
            g.step(0.01);
        }
        // Stopped on the object, 2 % past it commanded: 10 % of force, capped at the 8 % held.
        assert_eq!((g.position_pct, g.force_pct), (40.0, 8.0));
        assert!(!g.moving());
    }
}
