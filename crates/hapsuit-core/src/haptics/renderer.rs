//! The 1 kHz haptic loop of one pinch device: eq. (17) with a gain ramp at start, the finger's
//! velocity by backward difference (the form the passivity condition assumes), and the gripper's
//! position reference from the same law.

use super::error::{require, HapticsError};
use super::{coupling_force, CouplingGains, FingerGripperMap};

/// Settings of one device's haptic loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HapticParams {
    /// Passivity-checked gains (see [`CouplingGains::new`]).
    pub gains: CouplingGains,
    /// The loop's period T [s]: the step the velocity difference divides by.
    pub period_s: f64,
    /// The gains rise linearly from 0 to full over this time after start [s], so that a finger
    /// far from the gripper's opening at engagement is not snapped there.
    pub ramp_time_s: f64,
    pub map: FingerGripperMap,
}

impl HapticParams {
    /// The default gain ramp at start [s].
    pub const DEFAULT_RAMP_TIME_S: f64 = 0.5;

    pub fn new(gains: CouplingGains, period_s: f64, ramp_time_s: f64, map: FingerGripperMap) -> Result<Self, HapticsError> {
        require(period_s > 0.0, "period_s", "> 0", period_s)?;
        require(ramp_time_s >= 0.0, "ramp_time_s", "≥ 0", ramp_time_s)?;
        Ok(Self { gains, period_s, ramp_time_s, map })
    }
}

/// What one tick of the loop gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HapticOutput {
    /// The force to render at the fingers [N], positive pushing them apart.
    pub force_n: f64,
    /// The gripper opening the same coupling asks for [m].
    pub gripper_reference_m: f64,
    pub gain_scale: f64,
    pub saturated: bool,
}

/// The state of one device's loop.
#[derive(Debug, Clone, PartialEq)]
pub struct HapticRenderer {
    pub params: HapticParams,
    pub ticks: u64,
    pub x_f_prev_m: Option<f64>,
}

impl HapticRenderer {
    pub fn new(params: HapticParams) -> Self {
        Self { params, ticks: 0, x_f_prev_m: None }
    }

    /// The gain scale s at the current tick: t/ramp_time, capped at 1.
    pub fn gain_scale(&self) -> f64 {
        if self.params.ramp_time_s == 0.0 {
            1.0
        } else {
            (self.ticks as f64 * self.params.period_s / self.params.ramp_time_s).min(1.0)
        }
    }

    /// One tick: `x_f_m` the measured finger distance, `opening_m` and `opening_rate_m_s` the
    /// gripper's measured opening and its rate.
    pub fn step(&mut self, x_f_m: f64, opening_m: f64, opening_rate_m_s: f64) -> HapticOutput {
        let p = &self.params;
        let v_f = self.x_f_prev_m.map_or(0.0, |prev| (x_f_m - prev) / p.period_s);
        let x_g = p.map.gripper_to_finger(opening_m);
        let v_g = opening_rate_m_s / p.map.ratio();
        let s = self.gain_scale();
        let unsaturated = -s * p.gains.k_h_n_per_m * (x_f_m - x_g) - s * p.gains.b_h_n_s_per_m * (v_f - v_g);
        let force_n = coupling_force(&p.gains, s, x_f_m, v_f, x_g, v_g);
        // "The same algorithm is used back": the coupling's force on the gripper,
        // F_g = −K_h(X_g − X_f) − B_h(Ẋ_g − Ẋ_f), turned into a reference for the position-controlled
        // gripper as X_g + F_g/K_h = X_f + (B_h/K_h)(Ẋ_f − Ẋ_g), at full gain from the start.
        let lead = if p.gains.k_h_n_per_m > 0.0 { p.gains.b_h_n_s_per_m / p.gains.k_h_n_per_m } else { 0.0 };
        let gripper_reference_m = p.map.finger_to_gripper(x_f_m + lead * (v_f - v_g));
        self.x_f_prev_m = Some(x_f_m);
        self.ticks += 1;
        HapticOutput { force_n, gripper_reference_m, gain_scale: s, saturated: unsaturated.abs() > p.gains.f_max_n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::haptics::DevicePort;

    fn renderer(ramp_time_s: f64) -> HapticRenderer {
        let port = DevicePort { damping_n_s_per_m: 2.0, period_s: 0.001 };
        let gains = CouplingGains::new(1000.0, 0.5, 5.0, port).unwrap();
        let map = FingerGripperMap::new(0.0, 0.1, 0.0, 0.1).unwrap();
        HapticRenderer::new(HapticParams::new(gains, 0.001, ramp_time_s, map).unwrap())
    }

    #[test]
    fn gains_ramp_in_linearly_then_stay_full() {
        let mut r = renderer(0.1);
        let forces: Vec<f64> = (0..200).map(|_| r.step(0.04, 0.05, 0.0).force_n).collect();
        assert_eq!(forces[0], 0.0);
        assert!((forces[50] - 5.0).abs() < 1e-9, "{}", forces[50]); // half the gain on a 10 N error, saturated at 5
        assert!((forces[20] - 2.0).abs() < 1e-9, "{}", forces[20]);
        assert!(forces[100..].iter().all(|&f| f == 5.0));
    }

    #[test]
    fn gripper_reference_follows_the_finger_with_a_damping_lead() {
        let mut r = renderer(0.0);
        assert!((r.step(0.03, 0.05, 0.0).gripper_reference_m - 0.03).abs() < 1e-12);
        // Closing at 0.1 m/s: the lead B/K · v = 0.5e-3 · (−0.1) = −5e-5 m.
        let out = r.step(0.0299, 0.05, 0.0);
        assert!((out.gripper_reference_m - (0.0299 - 5e-5)).abs() < 1e-12, "{out:?}");
    }
}
