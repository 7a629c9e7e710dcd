//! Inclination from the accelerometer, low-passed in the gyroscope's inertial frame.
//!
//! In the inertial frame I of the strapdown integration, gravity is a constant vector (it turns
//! only as slowly as the gyroscope's residual bias), while the linear acceleration of a body that
//! stays in a room is the derivative of a bounded velocity, so its average over a few seconds is
//! small. The accelerometer is turned into I and low-passed there (`tau_acc_s`); the inclination
//! rotation q_tilt_inertial (I → the tilt frame T, whose z is vertical) is then corrected by the
//! smallest rotation that makes the low-passed vector vertical. That rotation has no vertical
//! component, so the accelerometer never changes the heading, and the magnetometer never enters
//! here, so it never changes the inclination.
//!
//! A saturated sample (an axis at the range limit) has the wrong direction. It still enters the
//! low-pass as it is (the clipped reading keeps the sign and part of the size of the acceleration,
//! so the burst still roughly averages out; replacing it by the gravity estimate was measured to
//! be worse, docs/orientation-hapsuit.md), but no correction is applied while the accelerometer
//! is saturated: the gyroscope alone carries the inclination through the burst.
//!
//! After a rotation that is not known (a clipped rate), the low-pass holds gravity in a frame the
//! gyroscope has lost: while the filter recovers, it forgets with `tau_acc_recovery_s` instead,
//! and with `tau_acc_quiet_s` in a quiet sample (the sensor hardly turning, the specific force as
//! strong as gravity: a pause between fast moves), which measures gravity alone.
//!
//! The low-pass runs at every sample; the correction, which acts over seconds, is made by the
//! caller at a lower rate (`filter` per sample, `correct` per correction step).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::lowpass::{Lowpass2, Lowpass2State, Smoothing};
use crate::frames::{quat_from_wxyz_exact, quat_to_wxyz_exact};
use super::params::HapsuitParams;

/// An axis at this share of the full scale is saturated (`HapsuitParams::acc_range_m_s2`).
const SATURATION_SHARE: f64 = 0.99;

/// [`Inclination`]'s state (its time constant follows the filter's `recovering`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InclinationState {
    /// The accelerometer low-passed in the inertial frame [m/s²].
    pub acc_lp_inertial_m_s2: Lowpass2State,
    /// I → T [w, x, y, z].
    pub q_tilt_inertial: [f64; 4],
    /// The first correction has been made.
    pub started: bool,
    pub saturated_since_correction: bool,
}

#[derive(Clone, Debug)]
pub struct Inclination {
    acc_lp_inertial: Lowpass2,
    q_tilt_inertial: UnitQuaternion<f64>,
    started: bool,
    saturated_since_correction: bool,
    saturation_limit_m_s2: f64,
    saturation_enabled: bool,
    tau_acc_s: f64,
    tau_acc_recovery_s: f64,
    quiet: Smoothing,
}

impl Inclination {
    pub fn new(p: &HapsuitParams) -> Self {
        Self {
            acc_lp_inertial: Lowpass2::new(p.tau_acc_s),
            q_tilt_inertial: UnitQuaternion::identity(),
            started: false,
            saturated_since_correction: false,
            saturation_limit_m_s2: SATURATION_SHARE * p.acc_range_m_s2,
            saturation_enabled: p.acc_saturation_enabled,
            tau_acc_s: p.tau_acc_s,
            tau_acc_recovery_s: p.tau_acc_recovery_s,
            quiet: Smoothing::new(p.tau_acc_quiet_s),
        }
    }

    pub fn state(&self) -> InclinationState {
        InclinationState {
            acc_lp_inertial_m_s2: self.acc_lp_inertial.state(),
            q_tilt_inertial: quat_to_wxyz_exact(&self.q_tilt_inertial),
            started: self.started,
            saturated_since_correction: self.saturated_since_correction,
        }
    }

    /// Takes `s`, low-passing with the recovery time constant when `recovering`.
    pub fn set_state(&mut self, s: &InclinationState, recovering: bool) {
        let tau_s = if recovering { self.tau_acc_recovery_s } else { self.tau_acc_s };
        self.acc_lp_inertial.set_state(&s.acc_lp_inertial_m_s2, tau_s);
        self.q_tilt_inertial = quat_from_wxyz_exact(&s.q_tilt_inertial);
        self.started = s.started;
        self.saturated_since_correction = s.saturated_since_correction;
    }

    /// Takes the accelerometer's full scale from `p.acc_range_m_s2`.
    pub fn set_range(&mut self, p: &HapsuitParams) {
        self.saturation_limit_m_s2 = SATURATION_SHARE * p.acc_range_m_s2;
    }

    /// Low-passes with the recovery time constant (`recovering`) or the normal one.
    pub fn set_recovering(&mut self, recovering: bool) {
        self.acc_lp_inertial.set_tau(if recovering { self.tau_acc_recovery_s } else { self.tau_acc_s });
    }

    /// A quiet sample while recovering (it measures gravity alone): pulls the low-pass to it with
    /// time constant `tau_acc_quiet_s`.
    #[inline]
    pub fn pull_quiet(&mut self, q_inertial_sensor: &UnitQuaternion<f64>, acc_m_s2: &Vector3<f64>, dt_s: f64) {
        let share = self.quiet.alpha(dt_s);
        self.acc_lp_inertial.pull(&(q_inertial_sensor * acc_m_s2), share, dt_s);
    }

    /// I → T: the inclination correction of the strapdown frame.
    pub fn q_tilt_inertial(&self) -> &UnitQuaternion<f64> {
        &self.q_tilt_inertial
    }

    /// Whether a sample is saturated (and saturation handling is on).
    #[inline]
    pub fn is_saturated(&self, acc_m_s2: &Vector3<f64>) -> bool {
        self.saturation_enabled && acc_m_s2.amax() >= self.saturation_limit_m_s2
    }

    /// Starts as a correction that has seen gravity vertical for ever (the strapdown frame set
    /// level, `HapsuitFilter::set_orientation`), the low-pass's state that of steps of `dt_s`.
    pub fn start_level(&mut self, dt_s: f64) {
        self.q_tilt_inertial = UnitQuaternion::identity();
        self.acc_lp_inertial.start_at(&Vector3::new(0.0, 0.0, crate::frames::GRAVITY_M_S2), dt_s);
        self.saturated_since_correction = false;
        self.started = true;
    }

    /// Whether the first correction (which sets the inclination) has been made.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Feeds one sample with the current strapdown orientation `q_inertial_sensor` to the
    /// low-pass; returns whether it was saturated.
    #[inline]
    pub fn filter(&mut self, q_inertial_sensor: &UnitQuaternion<f64>, acc_m_s2: &Vector3<f64>, dt_s: f64) -> bool {
        let saturated = self.is_saturated(acc_m_s2);
        self.saturated_since_correction |= saturated;
        self.acc_lp_inertial.update(&(q_inertial_sensor * acc_m_s2), dt_s);
        saturated
    }

    /// Makes the low-passed vector vertical; returns the correction as a small rotation vector in
    /// T [rad] (horizontal): zero for the first one, which sets the inclination, and when a
    /// sample since the last correction was saturated.
    #[inline]
    pub fn correct(&mut self) -> Vector3<f64> {
        let skip = self.saturated_since_correction && self.started;
        self.saturated_since_correction = false;
        if skip {
            return Vector3::zeros();
        }
        let Some(up_tilt) = (self.q_tilt_inertial * self.acc_lp_inertial.value()).try_normalize(1e-9) else {
            return Vector3::zeros();
        };
        // Shortest rotation from `up_tilt` to z: [1 + u·z, u × z] normalised.
        let w = 1.0 + up_tilt.z;
        let correction = if w > 1e-9 {
            UnitQuaternion::from_quaternion(Quaternion::new(w, up_tilt.y, -up_tilt.x, 0.0))
        } else {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        };
        self.q_tilt_inertial = correction * self.q_tilt_inertial;
        self.q_tilt_inertial.renormalize_fast();
        if !self.started {
            self.started = true;
            return Vector3::zeros();
        }
        // Twice the vector part: the rotation vector, to first order (the angle is small).
        2.0 * correction.imag()
    }
}
