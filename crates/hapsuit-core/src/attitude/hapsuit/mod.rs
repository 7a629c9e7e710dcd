//! hapsuit's own attitude filter (`method = "hapsuit"`): online, one parameter set, physical
//! time constants, every feature switchable by name (see docs/orientation-hapsuit.md).
//!
//! The estimate is a product of three rotations, each owned by one part:
//!
//!   q_earth_sensor = q_earth_tilt ⊗ q_tilt_inertial ⊗ q_inertial_sensor
//!
//! - [`strapdown`]: q_inertial_sensor integrates the bias-corrected gyroscope, nothing else.
//! - [`inclination`]: q_tilt_inertial makes the accelerometer, low-passed in the inertial frame,
//!   vertical; no correction while the accelerometer is saturated.
//! - [`heading`]: q_earth_tilt, a turn about the vertical, points the calibrated field north.
//! - [`hard_iron`]: the online hard-iron calibration and the field model the magnetometer is tested
//!   against (rejection), following a magnet attached to the sensor and its removal.
//! - [`gyro_bias`] with [`rest`]: the gyroscope bias, at rest and from the corrections in motion.
//! - Recovery: after a rotation that is not known (a clipped rate, or lost samples the caller
//!   reports), the inertial frame no longer holds; the field model starts again and inclination
//!   and heading follow the accelerometer and magnetometer fast until they agree again.
//! - [`lowpass`], [`params`]: rate-independent filters; the parameters.

pub mod gyro_bias;
pub mod hard_iron;
pub mod heading;
pub mod inclination;
pub mod lowpass;
pub mod params;
pub mod rest;
pub mod state;
pub mod strapdown;

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

pub use params::HapsuitParams;
pub use state::HapsuitState;

use crate::orientation::{Diagnostics, OrientationEstimator};
use crate::frames::GRAVITY_M_S2;
use crate::session::device::DeviceSettings;

/// The corrections (inclination, heading, hard-iron fit, motion bias) act over seconds, so they
/// are made at most every 10 ms [s]: at higher sample rates this loses nothing and saves time,
/// while the gyroscope integration and the accelerometer low-pass run at every sample. At most
/// one magnetometer reading per period is used (the MPU-9250's magnetometer gives 100 Hz).
const CORRECTION_PERIOD_S: f64 = 0.01;

/// What the filter did with its inputs (counts since it was built, and the last sample), and the
/// state of its estimates: the diagnostics that show when each input was rejected.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HapsuitDiagnostics {
    /// Samples detected at rest.
    pub rest_samples: u64,
    /// Accelerometer samples that were saturated (no inclination correction in their period).
    pub acc_saturated: u64,
    /// Samples whose rotation was not known (a clipped rate, detected or reported), after which
    /// the filter recovered.
    pub rotation_unknown: u64,
    /// Samples spent recovering.
    pub recovering_samples: u64,
    /// Magnetometer readings used (at most one per correction period, 10 ms) that were rejected
    /// as disturbed (not fitting the field model).
    pub mag_disturbed: u64,
    /// Magnetometer readings that corrected the heading.
    pub mag_used: u64,
    /// Times a lasting disturbance started relearning the hard-iron offset.
    pub hard_iron_relearnings: u64,
    /// The last sample: at rest / accelerometer saturated / magnetometer disturbed (as
    /// `mag_disturbed` counts; `Diagnostics::mag_rejected` counts readings without a direction).
    pub last_at_rest: bool,
    pub last_acc_saturated: bool,
    pub last_mag_disturbed: bool,
    /// Recovering after a rotation that was not known (`HapsuitParams::recovery_enabled`).
    pub recovering: bool,
    /// The hard-iron calibration is relearning (a change was detected and is being learned).
    pub hard_iron_relearning: bool,
    /// The first learning (`hard_iron_from_power_on`) has accepted an offset.
    pub hard_iron_learned: bool,
    /// The accepted hard-iron offset [µT], sensor frame; None when the calibration is off.
    pub hard_iron_offset_ut: Option<[f64; 3]>,
    /// The strength of the accepted field model [µT].
    pub field_strength_ut: f64,
    /// How much the sensor has turned within the calibration's memory (0..1).
    pub hard_iron_excitation: f64,
    /// The gyroscope bias estimate [rad/s], sensor frame.
    pub gyr_bias_rad_s: [f64; 3],
}

/// The filter: parameters (fixed) and state (everything that changes per sample).
#[derive(Clone, Debug)]
pub struct HapsuitFilter {
    params: HapsuitParams,
    q_inertial_sensor: UnitQuaternion<f64>,
    /// The corrections' product, kept so that `orientation` is one multiplication.
    q_earth_inertial: UnitQuaternion<f64>,
    /// Time since the last inclination correction and the last magnetometer reading used [s].
    since_tilt_s: f64,
    since_mag_s: f64,
    /// Time since the last rotation that was not known [s], and whether the filter is recovering.
    since_unknown_s: f64,
    recovering: bool,
    /// The previous sample's rate was at full scale.
    gyr_clipped_before: bool,
    /// The rotation may have been lost (`rotation_uncertain`): the next magnetometer reading tells.
    check_rotation: bool,
    rest: rest::RestDetector,
    bias: gyro_bias::GyroBias,
    inclination: inclination::Inclination,
    heading: heading::Heading,
    hard_iron: hard_iron::HardIron,
    diag: Diagnostics,
    counts: HapsuitDiagnostics,
}

impl HapsuitFilter {
    /// A filter with these parameters (`HapsuitParams::from_params` checks named settings).
    pub fn new(params: HapsuitParams) -> Self {
        Self {
            q_inertial_sensor: UnitQuaternion::identity(),
            q_earth_inertial: UnitQuaternion::identity(),
            since_tilt_s: 0.0,
            since_mag_s: 0.0,
            since_unknown_s: f64::INFINITY,
            recovering: false,
            gyr_clipped_before: false,
            check_rotation: false,
            rest: rest::RestDetector::new(&params.rest()),
            bias: gyro_bias::GyroBias::new(&params),
            inclination: inclination::Inclination::new(&params),
            heading: heading::Heading::new(&params),
            hard_iron: hard_iron::HardIron::new(&params),
            diag: Diagnostics::default(),
            counts: HapsuitDiagnostics::default(),
            params,
        }
    }

    pub fn params(&self) -> &HapsuitParams {
        &self.params
    }

    /// The hard-iron calibration's state (accepted field model, fit residual).
    pub fn hard_iron(&self) -> &hard_iron::HardIron {
        &self.hard_iron
    }

    /// The gyroscope bias estimate [rad/s], sensor frame.
    pub fn gyr_bias_rad_s(&self) -> &Vector3<f64> {
        self.bias.bias_rad_s()
    }

    /// Enters or leaves the recovery.
    fn set_recovering(&mut self, recovering: bool) {
        if recovering != self.recovering {
            self.recovering = recovering;
            self.inclination.set_recovering(recovering);
        }
    }

    /// q_earth_inertial = q_earth_tilt ⊗ q_tilt_inertial, after either changed.
    fn update_q_earth_inertial(&mut self) {
        self.q_earth_inertial = self.heading.q_earth_tilt() * self.inclination.q_tilt_inertial();
    }
}

impl Default for HapsuitFilter {
    fn default() -> Self {
        Self::new(HapsuitParams::DEFAULT)
    }
}

impl OrientationEstimator for HapsuitFilter {
    fn update(&mut self, gyr_rad_s: &Vector3<f64>, acc_m_s2: &Vector3<f64>, mag_ut: Option<&Vector3<f64>>, dt_s: f64) {
        if !(dt_s > 0.0 && dt_s.is_finite()) {
            return;
        }
        self.diag.samples += 1;
        let p = self.params;
        // A device's rate sticks at full scale while it clips; a single sample there is as likely
        // a wider device's rate passing through that value.
        let clipped = p.recovery_enabled && DeviceSettings::clipped_at(&(*gyr_rad_s).into(), p.gyr_range_rad_s);
        if clipped && self.gyr_clipped_before {
            self.rotation_unknown();
        }
        self.gyr_clipped_before = clipped;
        self.since_unknown_s += dt_s;
        if self.recovering && self.since_unknown_s >= p.recovery_max_s {
            // The references did not agree (a disturbed field): back to the normal filter.
            self.set_recovering(false);
        }
        let usable = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite()) && v.norm_squared() > 0.0;
        let acc_usable = usable(acc_m_s2);
        self.diag.acc_rejected += u64::from(!acc_usable);
        let mag_ut = match mag_ut {
            Some(m) if !usable(m) => {
                self.diag.mag_rejected += 1;
                None
            }
            m => m,
        };
        // Rest needs an accelerometer reading (a missing one would poison its low-pass).
        let at_rest = acc_usable && self.rest.update(gyr_rad_s, acc_m_s2, dt_s);
        if at_rest && p.rest_bias_enabled {
            self.bias.update_at_rest(self.rest.gyr_lp_rad_s(), dt_s);
        }

        let omega_rad_s = gyr_rad_s - self.bias.bias_rad_s();
        self.q_inertial_sensor *= strapdown::rotation_over_step(&omega_rad_s, dt_s);
        self.q_inertial_sensor.renormalize_fast();

        let acc_saturated = acc_usable && self.inclination.filter(&self.q_inertial_sensor, acc_m_s2, dt_s);
        if self.recovering && acc_usable && omega_rad_s.norm() < p.quiet_gyr_rad_s && (acc_m_s2.norm() - GRAVITY_M_S2).abs() < p.quiet_acc_m_s2 {
            self.inclination.pull_quiet(&self.q_inertial_sensor, acc_m_s2, dt_s);
        }
        self.since_tilt_s += dt_s;
        if acc_usable && (self.since_tilt_s >= CORRECTION_PERIOD_S || !self.inclination.started()) {
            self.since_tilt_s = 0.0;
            let tilt_correction_rad = self.inclination.correct();
            // Corrections while recovering are the lost rotation's, not a bias.
            if p.motion_bias_enabled && !self.recovering {
                // The inclination correction in the sensor frame: what a bias error would have
                // made it (gyro_bias docs). Heading corrections are left out, so the magnetometer
                // cannot reach the inclination through the bias either.
                let q_tilt_sensor = self.inclination.q_tilt_inertial() * self.q_inertial_sensor;
                self.bias.update_from_correction(&q_tilt_sensor.inverse_transform_vector(&tilt_correction_rad));
            }
            self.update_q_earth_inertial();
        }

        let (mut mag_used, mut mag_disturbed) = (false, false);
        self.since_mag_s += dt_s;
        if let (Some(mag_ut), true) = (mag_ut, p.mag_enabled) {
            if self.since_mag_s >= CORRECTION_PERIOD_S || self.counts.mag_used + self.counts.mag_disturbed == 0 {
                let dt_mag_s = self.since_mag_s;
                self.since_mag_s = 0.0;
                let r_inertial_sensor = self.q_inertial_sensor.to_rotation_matrix().into_inner();
                let was_learned = self.hard_iron.learned();
                let (mag_inertial_ut, disturbed) = self.hard_iron.update(&r_inertial_sensor, mag_ut, dt_mag_s);
                if std::mem::take(&mut self.check_rotation) && disturbed {
                    // The field no longer fits its model: the inertial frame was lost.
                    self.rotation_unknown();
                }
                if !was_learned && self.hard_iron.learned() {
                    self.heading.restart();
                }
                mag_disturbed = disturbed && p.mag_rejection_enabled;
                if !mag_disturbed {
                    let mag_tilt_ut = self.inclination.q_tilt_inertial() * mag_inertial_ut;
                    let error_rad = self.heading.update(&mag_tilt_ut, dt_mag_s, self.recovering);
                    self.update_q_earth_inertial();
                    mag_used = true;
                    // Recovered once the magnetometer agrees with the estimate again.
                    if self.recovering && self.since_unknown_s >= p.recovery_min_s && error_rad.abs() <= p.recovery_agree_rad {
                        self.set_recovering(false);
                    }
                }
            }
        }

        let c = &mut self.counts;
        c.rest_samples += u64::from(at_rest);
        c.acc_saturated += u64::from(acc_saturated);
        c.mag_disturbed += u64::from(mag_disturbed);
        c.mag_used += u64::from(mag_used);
        c.hard_iron_relearnings += u64::from(self.hard_iron.relearning() && !c.hard_iron_relearning);
        c.last_at_rest = at_rest;
        c.last_acc_saturated = acc_saturated;
        c.last_mag_disturbed = mag_disturbed;
        c.recovering = self.recovering;
        c.recovering_samples += u64::from(self.recovering);
        c.hard_iron_relearning = self.hard_iron.relearning();
    }

    fn orientation(&self) -> UnitQuaternion<f64> {
        self.q_earth_inertial * self.q_inertial_sensor
    }

    /// The strapdown frame is set to `q_earth_sensor` and the corrections to none, with
    /// inclination and heading started as if they had averaged readings that agree with it
    /// (gravity vertical, one reading's weight of the field pointing north).
    fn set_orientation(&mut self, q_earth_sensor: &UnitQuaternion<f64>) {
        self.q_inertial_sensor = *q_earth_sensor;
        self.inclination.start_level(CORRECTION_PERIOD_S);
        self.heading.start_north();
        self.update_q_earth_inertial();
    }

    /// Back to a new filter of its parameters (the full scales it was told among them): VQF's
    /// `resetState`.
    fn reset(&mut self) {
        *self = Self::new(self.params);
    }

    /// The rotation over the next sample is not known: the field model starts again from the
    /// next reading, and the filter recovers (`HapsuitParams::recovery_enabled`).
    fn rotation_unknown(&mut self) {
        if !self.params.recovery_enabled {
            return;
        }
        self.counts.rotation_unknown += 1;
        self.since_unknown_s = 0.0;
        self.hard_iron.reframe();
        self.set_recovering(true);
    }

    /// The next magnetometer reading is tested against the field model: off it, the rotation
    /// was lost (as `rotation_unknown`).
    fn rotation_uncertain(&mut self) {
        self.check_rotation = self.params.recovery_enabled && self.params.mag_enabled;
    }

    /// Over `gyr_range_rad_s` and `acc_range_m_s2`.
    fn set_full_scale(&mut self, gyr_range_rad_s: f64, acc_range_m_s2: f64) {
        self.params.gyr_range_rad_s = gyr_range_rad_s;
        self.params.acc_range_m_s2 = acc_range_m_s2;
        self.inclination.set_range(&self.params);
    }

    fn diagnostics(&self) -> Diagnostics {
        let mut d = self.diag.clone();
        let mut h = self.counts.clone();
        h.hard_iron_offset_ut = self.params.hard_iron_enabled.then(|| (*self.hard_iron.offset_ut()).into());
        h.field_strength_ut = self.hard_iron.field_inertial_ut().norm();
        h.hard_iron_excitation = self.hard_iron.excitation();
        h.hard_iron_learned = self.hard_iron.learned();
        h.gyr_bias_rad_s = (*self.bias.bias_rad_s()).into();
        d.hapsuit = Some(h);
        d
    }
}

#[cfg(test)]
mod tests;
