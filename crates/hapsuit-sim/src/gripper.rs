//! A simulated 1-DOF position-controlled gripper: its drive moves toward the commanded opening at
//! a limited speed (as the paper notes of Baxter's), pulling the fingers with a stiff servo whose
//! force is capped; on an object the fingers stop where the servo's pull and the object's
//! resistance balance, and the drive stalls where the force reaches its cap.
//!
//! It reports force as Baxter's electric gripper does: not the contact force but an estimate from
//! its motor, the servo's effort (its stiffness times the position error between the fingers and
//! the drive, what the motor current carries), plus the drive's friction while it moves, through
//! the current sense's low-pass filter, in steps of 1 % of its largest force. The true contact
//! force is kept apart ([`SimGripper::contact_force_n`]): the simulator's truth, never the
//! controller's input.

/// The gripper's constants (serialised field for field: `hapsuit._core.SIM_GRIPPER_PARAMS`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GripperParams {
    /// Opening range [m] between the fingertips.
    pub min_opening_m: f64,
    pub max_opening_m: f64,
    /// Speed limit of the drive [m/s].
    pub speed_m_s: f64,
    /// Stiffness of the position servo on the fingers [N/m].
    pub servo_stiffness_n_per_m: f64,
    /// Largest squeezing force [N].
    pub max_force_n: f64,
    /// The drive's friction, in the motor's effort while it moves [N].
    pub friction_n: f64,
    /// Time constant of the force estimate's filter [s].
    pub estimate_tau_s: f64,
}

impl Default for GripperParams {
    /// Baxter's electric gripper with wide finger slots: 0–10 cm, 10 cm/s, 35 N; an assumed
    /// 0.5 N of drive friction and a 20 ms estimate filter.
    fn default() -> Self {
        Self {
            min_opening_m: 0.0,
            max_opening_m: 0.10,
            speed_m_s: 0.10,
            servo_stiffness_n_per_m: 3000.0,
            max_force_n: 35.0,
            friction_n: 0.5,
            estimate_tau_s: 0.02,
        }
    }
}

/// What the fingers hold between them: an object's width and stiffness across the grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub width_m: f64,
    pub stiffness_n_per_m: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SimGripper {
    pub params: GripperParams,
    pub command_m: f64,
    /// The holding force commanded [N] (capped by `max_force_n`): the squeeze at which the drive
    /// stalls, as Baxter's gripper takes one with its position.
    pub holding_force_n: f64,
    /// Where the drive is (the opening the fingers would have with nothing between them).
    pub drive_m: f64,
    pub opening_m: f64,
    pub opening_rate_m_s: f64,
    /// The force the gripper reports: its motor's estimate [N].
    pub force_n: f64,
    /// The object's true push on the fingers [N] (0: not touching): the simulator's truth.
    pub contact_force_n: f64,
    /// The estimate before its reporting resolution [N].
    effort_filtered_n: f64,
}

impl SimGripper {
    /// A gripper fully open, commanded to stay so.
    pub fn new(params: GripperParams) -> Self {
        let o = params.max_opening_m;
        Self { params, command_m: o, holding_force_n: params.max_force_n, drive_m: o, opening_m: o, opening_rate_m_s: 0.0, force_n: 0.0, contact_force_n: 0.0, effort_filtered_n: 0.0 }
    }

    /// An opening, at the gripper's largest force.
    pub fn command(&mut self, opening_m: f64) {
        self.command_holding(opening_m, f64::INFINITY);
    }

    /// An opening and a holding force [N] (at most `max_force_n`; not finite: that).
    pub fn command_holding(&mut self, opening_m: f64, holding_force_n: f64) {
        self.command_m = opening_m.clamp(self.params.min_opening_m, self.params.max_opening_m);
        let max = self.params.max_force_n;
        self.holding_force_n = if holding_force_n.is_nan() { max } else { holding_force_n.clamp(0.0, max) };
    }

    /// Advances by `dt_s` with `contact` between the fingers (or none).
    pub fn step(&mut self, dt_s: f64, contact: Option<Contact>) {
        let p = self.params;
        let max_step = p.speed_m_s * dt_s;
        let drive_before = self.drive_m;
        self.drive_m += (self.command_m - self.drive_m).clamp(-max_step, max_step);
        let before = self.opening_m;
        self.opening_m = self.drive_m;
        self.contact_force_n = 0.0;
        if let Some(c) = contact {
            if self.drive_m < c.width_m {
                // Servo pull k_s (o − drive) against object push k_o (w − o): the balance.
                let (ks, ko) = (p.servo_stiffness_n_per_m, c.stiffness_n_per_m);
                let mut o = (ko * c.width_m + ks * self.drive_m) / (ko + ks);
                let mut f = ko * (c.width_m - o);
                if f > self.holding_force_n {
                    // The drive stalls where the force reaches the holding force.
                    f = self.holding_force_n;
                    o = c.width_m - f / ko;
                    self.drive_m = o - f / ks;
                }
                self.opening_m = o;
                self.contact_force_n = f;
            }
        }
        self.opening_rate_m_s = (self.opening_m - before) / dt_s;
        // The motor's effort: the servo's pull on the fingers, and friction while the drive moves.
        let moving = (self.drive_m - drive_before).abs() > 1e-9;
        let effort = p.servo_stiffness_n_per_m * (self.opening_m - self.drive_m) + if moving { p.friction_n } else { 0.0 };
        self.effort_filtered_n += (dt_s / (dt_s + p.estimate_tau_s)) * (effort - self.effort_filtered_n);
        let step_n = p.max_force_n / 100.0;
        self.force_n = (self.effort_filtered_n / step_n).round() * step_n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settle(g: &mut SimGripper, contact: Option<Contact>) {
        for _ in 0..100 {
            g.step(0.01, contact);
        }
    }

    #[test]
    fn closes_at_its_speed_limit_and_stops_on_an_object() {
        let mut g = SimGripper::new(GripperParams::default());
        g.command(0.0);
        g.step(0.1, None);
        assert!((g.opening_m - 0.09).abs() < 1e-12);
        let glass = Contact { width_m: 0.07, stiffness_n_per_m: 2e5 };
        settle(&mut g, Some(glass));
        assert!((g.contact_force_n - 35.0).abs() < 1e-9, "{}", g.contact_force_n);
        assert!((g.opening_m - (0.07 - 35.0 / 2e5)).abs() < 1e-12);
        assert!(g.opening_rate_m_s.abs() < 1e-12);
    }

    #[test]
    fn a_holding_force_stops_the_squeeze_there() {
        let mut g = SimGripper::new(GripperParams::default());
        let glass = Contact { width_m: 0.07, stiffness_n_per_m: 2e5 };
        g.command_holding(0.0, 6.0);
        settle(&mut g, Some(glass));
        assert!((g.contact_force_n - 6.0).abs() < 1e-9, "{}", g.contact_force_n);
        assert!((g.force_n - 6.0).abs() <= 35.0 / 200.0 + 1e-9, "the estimate sees it: {}", g.force_n);
        // Lowered: the drive backs off at once; raised past the cap: the cap.
        g.command_holding(0.0, 2.0);
        g.step(0.01, Some(glass));
        assert!((g.contact_force_n - 2.0).abs() < 1e-9);
        g.command_holding(0.0, 100.0);
        settle(&mut g, Some(glass));
        assert!((g.contact_force_n - 35.0).abs() < 1e-9);
    }

    #[test]
    fn force_below_the_cap_balances_servo_and_object() {
        let mut g = SimGripper::new(GripperParams::default());
        g.command(0.060);
        let bottle = Contact { width_m: 0.065, stiffness_n_per_m: 600.0 };
        settle(&mut g, Some(bottle));
        let o = (600.0 * 0.065 + 3000.0 * 0.060) / 3600.0;
        assert!((g.opening_m - o).abs() < 1e-12 && (g.contact_force_n - 600.0 * (0.065 - o)).abs() < 1e-9);
    }

    #[test]
    fn the_reported_force_is_the_motors_estimate_not_the_contact_force() {
        let p = GripperParams::default();
        let mut g = SimGripper::new(p);
        // Closing in free air: no contact, but the estimate carries the drive's friction.
        g.command(0.05);
        for _ in 0..20 {
            g.step(0.01, None);
        }
        assert_eq!(g.contact_force_n, 0.0);
        assert!((g.force_n - p.friction_n).abs() <= p.max_force_n / 200.0 + 0.05, "{}", g.force_n);
        // On an object, at rest: the estimate settles on the contact force, to its 1 % steps ...
        let bottle = Contact { width_m: 0.065, stiffness_n_per_m: 600.0 };
        g.command(0.060);
        settle(&mut g, Some(bottle));
        assert!((g.force_n - g.contact_force_n).abs() <= p.max_force_n / 200.0 + 1e-9, "{} vs {}", g.force_n, g.contact_force_n);
        // ... and lags a sudden change by its filter.
        let f0 = g.force_n;
        g.command(0.055);
        for _ in 0..3 {
            g.step(0.01, Some(bottle));
        }
        assert!(g.contact_force_n > f0 + 1.0 && g.force_n < g.contact_force_n - 0.3, "{} {}", g.force_n, g.contact_force_n);
    }
}
