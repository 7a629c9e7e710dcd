//! Heading from the calibrated magnetometer: a rotation about the vertical only.
//!
//! The calibrated field, turned into the tilt frame T (z vertical), has a horizontal part that
//! points to magnetic north (NWU x). The heading rotation q_earth_tilt (about z) follows the
//! angle between them with time constant `tau_mag_s`; its first readings are averaged instead,
//! so the start needs no convergence time. While the filter recovers from a rotation that is not
//! known, it follows with `tau_mag_recovery_s`. Only the horizontal part is used, so the
//! magnetometer never tilts the estimate.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::frames::{quat_from_wxyz_exact, quat_to_wxyz_exact};

use super::lowpass::Smoothing;
use super::params::HapsuitParams;

/// [`Heading`]'s state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingState {
    /// T → E, about z [w, x, y, z].
    pub q_earth_tilt: [f64; 4],
    /// Readings so far (the first ones are averaged).
    pub mag_readings: f64,
}

#[derive(Clone, Debug)]
pub struct Heading {
    q_earth_tilt: UnitQuaternion<f64>,
    smoothing: Smoothing,
    recovery: Smoothing,
    readings: f64,
}

impl Heading {
    pub fn new(p: &HapsuitParams) -> Self {
        Self {
            q_earth_tilt: UnitQuaternion::identity(),
            smoothing: Smoothing::new(p.tau_mag_s),
            recovery: Smoothing::new(p.tau_mag_recovery_s),
            readings: 0.0,
        }
    }

    pub fn state(&self) -> HeadingState {
        HeadingState { q_earth_tilt: quat_to_wxyz_exact(&self.q_earth_tilt), mag_readings: self.readings }
    }

    pub fn set_state(&mut self, s: &HeadingState) {
        self.q_earth_tilt = quat_from_wxyz_exact(&s.q_earth_tilt);
        self.readings = s.mag_readings;
    }

    /// T → E: the heading rotation, about z.
    pub fn q_earth_tilt(&self) -> &UnitQuaternion<f64> {
        &self.q_earth_tilt
    }

    /// Averages the next readings afresh, as at the start: the magnetometer's calibration has
    /// just been learned, so the heading found before it (from uncalibrated readings) is dropped
    /// at once instead of decaying over `tau_mag_s`.
    pub fn restart(&mut self) {
        self.readings = 0.0;
    }

    /// Starts with no turn, as if one reading had pointed north (`HapsuitFilter::set_orientation`):
    /// the next readings are averaged with it.
    pub fn start_north(&mut self) {
        self.q_earth_tilt = UnitQuaternion::identity();
        self.readings = 1.0;
    }

    /// Feeds the calibrated field in T, with the recovery time constant when `recovering`;
    /// returns the heading error it corrected [rad] (before the correction).
    #[inline]
    pub fn update(&mut self, mag_tilt_ut: &Vector3<f64>, dt_s: f64, recovering: bool) -> f64 {
        let m = self.q_earth_tilt * mag_tilt_ut;
        if m.x == 0.0 && m.y == 0.0 {
            return 0.0;
        }
        // The turn about z that takes the horizontal field onto +x (north). Once converged it is
        // small, and a short series replaces atan2 (error below 1e-9 rad for |y/x| < 0.05).
        let ratio = m.y / m.x;
        let error_rad = if m.x > 0.0 && ratio.abs() < 0.05 {
            let r2 = ratio * ratio;
            -ratio * (1.0 - r2 * (1.0 / 3.0 - r2 / 5.0))
        } else {
            -m.y.atan2(m.x)
        };
        self.readings += 1.0;
        let alpha = if recovering { self.recovery.alpha(dt_s) } else { self.smoothing.alpha(dt_s) };
        let averaging = 1.0 / self.readings > alpha;
        let correction_rad = if averaging { error_rad / self.readings } else { alpha * error_rad };
        // The turn by `correction_rad` about z, [cos(c/2), 0, 0, sin(c/2)], applied on the left.
        let half = 0.5 * correction_rad;
        let turn = if half.abs() < 0.01 {
            let h2 = half * half;
            Quaternion::new(1.0 - h2 / 2.0 * (1.0 - h2 / 12.0), 0.0, 0.0, half * (1.0 - h2 / 6.0 * (1.0 - h2 / 20.0)))
        } else {
            Quaternion::new(half.cos(), 0.0, 0.0, half.sin())
        };
        self.q_earth_tilt = UnitQuaternion::new_unchecked(turn) * self.q_earth_tilt;
        self.q_earth_tilt.renormalize_fast();
        error_rad
    }
}
