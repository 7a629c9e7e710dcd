//! A simulated position-controlled arm: joints follow their position command through a servo lag
//! (first order, the paper blames its tracking error on the robot's position control) within the
//! joints' velocity and position limits.

use hapsuit_core::robot::JointLimits;

/// One arm's joints: state and command, with the limits they obey.
#[derive(Debug, Clone, PartialEq)]
pub struct SimArm {
    pub limits: JointLimits,
    /// Time constant of the servo's first-order lag [s]; 0 follows at the velocity limit.
    pub lag_s: f64,
    pub q_rad: Vec<f64>,
    pub dq_rad_s: Vec<f64>,
    pub q_cmd_rad: Vec<f64>,
}

impl SimArm {
    /// An arm at rest at `q0_rad` (clamped into the limits), commanded to stay there.
    pub fn new(limits: JointLimits, lag_s: f64, q0_rad: &[f64]) -> Self {
        let mut q = q0_rad.to_vec();
        limits.clamp(&mut q);
        Self { limits, lag_s, dq_rad_s: vec![0.0; q.len()], q_cmd_rad: q.clone(), q_rad: q }
    }

    /// A joint position command; clamped into the position limits, as the real robot does.
    /// Returns whether it had to be clamped.
    pub fn command(&mut self, q_rad: &[f64]) -> bool {
        self.q_cmd_rad.copy_from_slice(q_rad);
        self.limits.clamp(&mut self.q_cmd_rad)
    }

    /// Hold: command the measured joints (a position-controlled arm otherwise keeps going toward its
    /// last command).
    pub fn hold(&mut self) {
        self.q_cmd_rad.copy_from_slice(&self.q_rad);
    }

    /// Advances by `dt_s`: each joint moves along the exact solution of the first-order lag toward
    /// its command, its speed capped at the velocity limit (the core's joint step: the lagged
    /// point lies between the joint and its clamped command, so within the limits).
    pub fn step(&mut self, dt_s: f64) {
        let decay = if self.lag_s > 0.0 { (-dt_s / self.lag_s).exp() } else { 0.0 };
        for i in 0..self.q_rad.len() {
            let (q, cmd) = (self.q_rad[i], self.q_cmd_rad[i]);
            let lagged = cmd + (q - cmd) * decay;
            self.q_rad[i] = self.limits.step_towards(i, q, lagged, dt_s, 1.0);
            self.dq_rad_s[i] = (self.q_rad[i] - q) / dt_s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm(lag_s: f64) -> SimArm {
        let limits = JointLimits { lower: vec![-1.0, -2.0], upper: vec![1.0, 2.0], velocity: vec![1.5, 4.0] };
        SimArm::new(limits, lag_s, &[0.0, 0.0])
    }

    #[test]
    fn follows_with_a_first_order_lag() {
        let mut a = arm(0.1);
        a.command(&[0.01, 0.0]); // small: never at the velocity limit
        for _ in 0..10 {
            a.step(0.01);
        }
        // After one time constant, 1 − 1/e of the way.
        assert!((a.q_rad[0] - 0.01 * (1.0 - (-1f64).exp())).abs() < 1e-12, "{}", a.q_rad[0]);
    }

    #[test]
    fn velocity_and_position_limits_hold_whatever_is_commanded() {
        let mut a = arm(0.0);
        assert!(a.command(&[5.0, -0.5]));
        a.step(0.1);
        assert!((a.q_rad[0] - 0.15).abs() < 1e-12 && (a.q_rad[1] + 0.4).abs() < 1e-12);
        for _ in 0..100 {
            a.step(0.01);
        }
        assert_eq!(a.q_rad[0], 1.0);
        assert!(a.dq_rad_s.iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn hold_stops_where_the_arm_is() {
        let mut a = arm(0.05);
        a.command(&[1.0, 1.0]);
        a.step(0.05);
        a.hold();
        let here = a.q_rad.clone();
        a.step(0.05);
        assert_eq!(a.q_rad, here);
    }
}
