//! Joint position and velocity limits of a chain, in the chain's joint order.

/// Per-joint limits [rad or m, rad/s or m/s]. Continuous joints have infinite position limits;
/// a URDF velocity of 0 (unspecified) is read as unlimited.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimits {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub velocity: Vec<f64>,
}

impl JointLimits {
    /// Whether every joint of `q` lies within its position limits, with tolerance `tol`.
    pub fn contains(&self, q: &[f64], tol: f64) -> bool {
        q.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .all(|(&qi, (&lo, &hi))| qi >= lo - tol && qi <= hi + tol)
    }

    /// Clamps `q` into the position limits in place; returns whether anything was clamped.
    pub fn clamp(&self, q: &mut [f64]) -> bool {
        let mut hit = false;
        for ((qi, &lo), &hi) in q.iter_mut().zip(&self.lower).zip(&self.upper) {
            let c = qi.clamp(lo, hi);
            hit |= c != *qi;
            *qi = c;
        }
        hit
    }

    /// One step of joint `i` from `q_rad` towards `goal_rad` clamped into its position limits, by
    /// at most `speed` × its velocity limit × `dt_s` (Baxter's speed ratio, 0..1). The simulated
    /// arm's step and the ROS side's command stepping (`python/hapsuit/ros/limits.py`, tied to this
    /// by `spec/vectors/joint_limit_step.json`).
    pub fn step_towards(&self, i: usize, q_rad: f64, goal_rad: f64, dt_s: f64, speed: f64) -> f64 {
        let goal = goal_rad.clamp(self.lower[i], self.upper[i]);
        let step_max = speed * self.velocity[i] * dt_s;
        q_rad + (goal - q_rad).clamp(-step_max, step_max)
    }

    /// The middle of each joint's range (0 for unlimited joints).
    pub fn middle(&self) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(&lo, &hi)| if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { 0.0 })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamp_and_contains_agree() {
        let l = JointLimits { lower: vec![-1.0, 0.0], upper: vec![1.0, 2.0], velocity: vec![1.0, 1.0] };
        let mut q = [1.5, -0.5];
        assert!(!l.contains(&q, 0.0));
        assert!(l.clamp(&mut q));
        assert_eq!(q, [1.0, 0.0]);
        assert!(l.contains(&q, 0.0));
        assert!(!l.clamp(&mut q));
        assert_eq!(l.middle(), vec![0.0, 1.0]);
    }
}
