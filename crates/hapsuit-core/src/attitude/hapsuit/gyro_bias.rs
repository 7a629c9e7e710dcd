//! Gyroscope bias estimation, at rest and in motion.
//!
//! At rest the gyroscope reads its bias: the estimate follows the rest detector's low-passed rate
//! with time constant `tau_bias_rest_s`. With `gyr_bias_from_power_on` (the live pipeline: a suit
//! just switched on) its first rest samples are averaged instead (as the heading's first readings
//! are), so the still phase at power-on gives the bias at once rather than a fraction of it (an
//! unknown bias of 0.5 °/s would otherwise lag the heading by bias · `tau_mag_s`, several
//! degrees). Off, the default, for recordings: the slow follow is better on BROAD (mean total
//! RMSE 1.99° off against 2.02° on, 14 trials).
//!
//! In motion a bias error e (sensor frame) makes the integrated orientation turn by e·Δt per step,
//! which the inclination correction then undoes: a correction δθ (tilt frame) applied on the left
//! of q_tilt_sensor undoes a drift of −q_sensor_tilt·δθ on the right. So a correction that
//! persists is a bias; the estimate integrates −q_sensor_tilt·δθ/τ (`tau_bias_motion_s`). Only
//! the horizontal part of the bias is seen at any instant; every sensor axis is seen as the
//! sensor turns. The heading correction is not used, so that the magnetometer cannot reach the
//! inclination through the bias. While the sensor turns quickly, a sensor-frame bias largely
//! cancels itself in the integrated orientation, so the corrections see less of it and the
//! estimate converges more slowly than τ.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::lowpass::Smoothing;
use super::params::HapsuitParams;

/// [`GyroBias`]'s state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GyroBiasState {
    /// The estimate [rad/s], sensor frame.
    pub bias_rad_s: [f64; 3],
    /// Rest samples taken so far (the first ones are averaged).
    pub rest_samples: f64,
}

#[derive(Clone, Debug)]
pub struct GyroBias {
    bias_rad_s: Vector3<f64>,
    rest: Smoothing,
    /// Rest samples taken so far (the averaging at first, with `gyr_bias_from_power_on`).
    rest_samples: f64,
    average_first: bool,
    tau_motion_s: f64,
    max_motion_rad_s: f64,
}

impl GyroBias {
    pub fn new(p: &HapsuitParams) -> Self {
        Self {
            bias_rad_s: Vector3::zeros(),
            rest: Smoothing::new(p.tau_bias_rest_s),
            rest_samples: 0.0,
            average_first: p.gyr_bias_from_power_on,
            tau_motion_s: p.tau_bias_motion_s,
            max_motion_rad_s: p.bias_max_motion_rad_s,
        }
    }

    pub fn state(&self) -> GyroBiasState {
        GyroBiasState { bias_rad_s: self.bias_rad_s.into(), rest_samples: self.rest_samples }
    }

    pub fn set_state(&mut self, s: &GyroBiasState) {
        self.bias_rad_s = s.bias_rad_s.into();
        self.rest_samples = s.rest_samples;
    }

    /// The current estimate [rad/s], sensor frame.
    pub fn bias_rad_s(&self) -> &Vector3<f64> {
        &self.bias_rad_s
    }

    /// At rest: move towards the low-passed gyroscope rate.
    #[inline]
    pub fn update_at_rest(&mut self, gyr_lp_rad_s: &Vector3<f64>, dt_s: f64) {
        let mut a = self.rest.alpha(dt_s);
        if self.average_first {
            self.rest_samples += 1.0;
            a = a.max(1.0 / self.rest_samples);
        }
        self.bias_rad_s += (gyr_lp_rad_s - self.bias_rad_s) * a;
    }

    /// In motion: `correction_sensor_rad` is this step's correction turned into the sensor frame
    /// (q_sensor_earth·δθ). The estimate may not grow past `bias_max_motion_rad_s` this way.
    #[inline]
    pub fn update_from_correction(&mut self, correction_sensor_rad: &Vector3<f64>) {
        let next = self.bias_rad_s - correction_sensor_rad / self.tau_motion_s;
        let n2 = next.norm_squared();
        if n2 <= self.max_motion_rad_s * self.max_motion_rad_s || n2 <= self.bias_rad_s.norm_squared() {
            self.bias_rad_s = next;
        }
    }
}
