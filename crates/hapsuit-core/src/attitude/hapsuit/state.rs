//! The filter's state (VQF's `getState`/`setState`): everything that changes per sample, in
//! plain fields, so a filter can be saved, restored, or started where another one is. A filter of
//! the same parameters given another's state continues as that one would, to the bit.

use serde::{Deserialize, Serialize};

use super::gyro_bias::GyroBiasState;
use super::hard_iron::HardIronState;
use super::heading::HeadingState;
use super::inclination::InclinationState;
use super::rest::RestState;
use super::{HapsuitDiagnostics, HapsuitFilter};
use crate::frames::{quat_from_wxyz_exact, quat_to_wxyz_exact};
use crate::orientation::OrientationEstimator;

/// [`HapsuitFilter`]'s state; `q_earth_sensor = q_earth_tilt ⊗ q_tilt_inertial ⊗ q_inertial_sensor`
/// (the first two in `heading` and `inclination`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HapsuitState {
    /// The strapdown integration [w, x, y, z].
    pub q_inertial_sensor: [f64; 4],
    /// Since the last inclination correction and the last magnetometer reading used [s].
    pub since_tilt_s: f64,
    pub since_mag_s: f64,
    /// Since the last rotation that was not known [s] (None: none yet).
    pub since_unknown_s: Option<f64>,
    pub recovering: bool,
    /// The previous sample's rate was at full scale.
    pub gyr_clipped_before: bool,
    /// The next magnetometer reading tells whether the rotation was lost.
    pub check_rotation: bool,
    /// The device's full scales the filter was told [rad/s, m/s²].
    pub gyr_range_rad_s: f64,
    pub acc_range_m_s2: f64,
    pub rest: RestState,
    pub gyr_bias: GyroBiasState,
    pub inclination: InclinationState,
    pub heading: HeadingState,
    pub hard_iron: HardIronState,
    /// Samples fed, and those whose accelerometer or magnetometer reading had no direction.
    pub samples: u64,
    pub acc_rejected: u64,
    pub mag_rejected: u64,
    /// The counts since the filter was built (the estimates' fields are filled in when read).
    pub counts: HapsuitDiagnostics,
}

impl HapsuitFilter {
    pub fn state(&self) -> HapsuitState {
        HapsuitState {
            q_inertial_sensor: quat_to_wxyz_exact(&self.q_inertial_sensor),
            since_tilt_s: self.since_tilt_s,
            since_mag_s: self.since_mag_s,
            since_unknown_s: self.since_unknown_s.is_finite().then_some(self.since_unknown_s),
            recovering: self.recovering,
            gyr_clipped_before: self.gyr_clipped_before,
            check_rotation: self.check_rotation,
            gyr_range_rad_s: self.params.gyr_range_rad_s,
            acc_range_m_s2: self.params.acc_range_m_s2,
            rest: self.rest.state(),
            gyr_bias: self.bias.state(),
            inclination: self.inclination.state(),
            heading: self.heading.state(),
            hard_iron: self.hard_iron.state(),
            samples: self.diag.samples,
            acc_rejected: self.diag.acc_rejected,
            mag_rejected: self.diag.mag_rejected,
            counts: self.counts.clone(),
        }
    }

    /// Continues from `s` (another filter's `state`, of these parameters but for the full scales,
    /// which `s` holds).
    pub fn set_state(&mut self, s: &HapsuitState) {
        self.set_full_scale(s.gyr_range_rad_s, s.acc_range_m_s2);
        self.q_inertial_sensor = quat_from_wxyz_exact(&s.q_inertial_sensor);
        self.since_tilt_s = s.since_tilt_s;
        self.since_mag_s = s.since_mag_s;
        self.since_unknown_s = s.since_unknown_s.unwrap_or(f64::INFINITY);
        self.recovering = s.recovering;
        self.gyr_clipped_before = s.gyr_clipped_before;
        self.check_rotation = s.check_rotation;
        self.rest.set_state(&s.rest);
        self.bias.set_state(&s.gyr_bias);
        self.inclination.set_state(&s.inclination, s.recovering);
        self.heading.set_state(&s.heading);
        self.hard_iron.set_state(&s.hard_iron);
        self.diag.samples = s.samples;
        self.diag.acc_rejected = s.acc_rejected;
        self.diag.mag_rejected = s.mag_rejected;
        self.counts = s.counts.clone();
        self.update_q_earth_inertial();
    }
}
