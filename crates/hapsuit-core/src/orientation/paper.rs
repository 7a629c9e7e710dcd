//! The paper's method as one estimator: each magnetometer reading first updates the hard-iron
//! calibration (eqs. (10)–(15), `magcal::kalman`, eq. (15) as printed), then the calibrated reading, with the gyroscope
//! and accelerometer, feeds the attitude filter (eqs. (1)–(6), `attitude::paper`).
//!
//! Two choices the paper leaves open, and ours:
//! - The attitude filter gets the calibrated field only once the calibration has converged (every
//!   offset component known to `mag_cal_converged_ut`); before that, the raw reading. An estimate
//!   from the first readings of a small arc can be far off, worse than no correction.
//! - The first sample with an accelerometer direction sets the orientation (`attitude::init`),
//!   with the magnetometer's heading when there is one.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::attitude::init::initial_orientation;
use crate::attitude::{PaperAttitude, PaperAttitudeParams, PaperAttitudeState};
use crate::frames::quat_to_wxyz;
use crate::magcal::{HardIronKalman, HardIronKalmanState, MagCalParams, RateLaw};

use super::batch::BatchInput;
use super::diagnostics::{Diagnostics, MagCalDiagnostics};
use super::error::OrientationError;
use super::params::{flag, number, ParamInfo, ParamSet, ParamValue};
use super::OrientationEstimator;

/// The paper method's parameters (names as set from Python).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperParams {
    pub attitude: PaperAttitudeParams,
    /// The online hard-iron calibration is on (the paper uses it).
    pub mag_cal_enabled: bool,
    pub mag_cal: MagCalParams,
}

impl PaperParams {
    pub const DEFAULT: Self =
        Self { attitude: PaperAttitudeParams::DEFAULT, mag_cal_enabled: true, mag_cal: MagCalParams::DEFAULT };
}

impl Default for PaperParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

const A: PaperAttitudeParams = PaperAttitudeParams::DEFAULT;
const M: MagCalParams = MagCalParams::DEFAULT;

impl ParamSet for PaperParams {
    const METHOD: &'static str = "paper";
    const INFO: &'static [ParamInfo] = &[
        ParamInfo { name: "beta_rad_s", doc: "correction rate β of the gradient step [rad/s]; γ = 2β/ω_max (eq. (6))", default: ParamValue::Number(A.beta_rad_s) },
        ParamInfo { name: "omega_max_rad_s", doc: "fastest rotation the gradient step follows [rad/s]; μ = ½·ω_max·Δt (eq. (5))", default: ParamValue::Number(A.omega_max_rad_s) },
        ParamInfo { name: "mag_cal", doc: "online hard-iron calibration on (eqs. (10)–(15))", default: ParamValue::Flag(true) },
        ParamInfo { name: "mag_cal_min_rate_rad_s", doc: "l of eq. (15) [rad/s]: R = 1/min(‖ω‖, l); with mag_cal_gated, slower samples are not used", default: ParamValue::Number(M.min_rate_rad_s) },
        ParamInfo { name: "mag_cal_gated", doc: "ours, not the paper's: no update below l and R = (2‖m‖σ_m)²·(1 rad/s)/‖ω‖ above it (off: eq. (15) as printed)", default: ParamValue::Flag(false) },
        ParamInfo { name: "mag_cal_field_noise_ut", doc: "with mag_cal_gated: per-axis field error σ_m [µT] setting R's scale", default: ParamValue::Number(M.field_noise_ut) },
        ParamInfo { name: "mag_cal_offset_prior_ut", doc: "prior standard deviation of each offset component [µT]", default: ParamValue::Number(M.offset_prior_ut) },
        ParamInfo { name: "mag_cal_converged_ut", doc: "converged when each offset component's standard deviation is below this [µT]", default: ParamValue::Number(M.converged_ut) },
        ParamInfo { name: "mag_cal_offset_walk_ut_sqrt_s", doc: "process noise: offset random walk [µT/√s]; 0 (the paper) never forgets", default: ParamValue::Number(M.offset_walk_ut_sqrt_s) },
        ParamInfo { name: "mag_cal_field_min_ut", doc: "smallest field strength a converged estimate may imply [µT]", default: ParamValue::Number(M.field_min_ut) },
        ParamInfo { name: "mag_cal_field_max_ut", doc: "largest field strength a converged estimate may imply [µT]", default: ParamValue::Number(M.field_max_ut) },
    ];

    fn set_known(&mut self, name: &str, value: ParamValue) -> Result<(), String> {
        match name {
            "beta_rad_s" => self.attitude.beta_rad_s = number(value, 0.0, false)?,
            "omega_max_rad_s" => self.attitude.omega_max_rad_s = number(value, 0.0, true)?,
            "mag_cal" => self.mag_cal_enabled = flag(value)?,
            "mag_cal_min_rate_rad_s" => self.mag_cal.min_rate_rad_s = number(value, 0.0, false)?,
            "mag_cal_gated" => self.mag_cal.rate_law = if flag(value)? { RateLaw::Gated } else { RateLaw::Paper },
            "mag_cal_field_noise_ut" => self.mag_cal.field_noise_ut = number(value, 0.0, true)?,
            "mag_cal_offset_prior_ut" => self.mag_cal.offset_prior_ut = number(value, 0.0, true)?,
            "mag_cal_converged_ut" => self.mag_cal.converged_ut = number(value, 0.0, true)?,
            "mag_cal_offset_walk_ut_sqrt_s" => self.mag_cal.offset_walk_ut_sqrt_s = number(value, 0.0, false)?,
            "mag_cal_field_min_ut" => self.mag_cal.field_min_ut = number(value, 0.0, false)?,
            "mag_cal_field_max_ut" => self.mag_cal.field_max_ut = number(value, 0.0, true)?,
            _ => unreachable!("from_params checks names against INFO"),
        }
        if self.attitude.beta_rad_s > 0.5 * self.attitude.omega_max_rad_s {
            return Err(format!("needs β ≤ ω_max/2 (γ ≤ 1), got β = {} and ω_max = {}", self.attitude.beta_rad_s, self.attitude.omega_max_rad_s));
        }
        Ok(())
    }
}

/// [`PaperEstimator`]'s state: the attitude filter's, the calibration's (None when it is off),
/// the start-up and the counters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperEstimatorState {
    pub attitude: PaperAttitudeState,
    pub mag_cal: Option<HardIronKalmanState>,
    /// The orientation has been set from a first accelerometer direction (or `set_orientation`).
    pub initialised: bool,
    /// Samples fed, and those whose accelerometer or magnetometer reading had no direction.
    pub samples: u64,
    pub acc_rejected: u64,
    pub mag_rejected: u64,
    /// Readings the calibration did not use (R = ∞).
    pub skipped_slow: u64,
}

/// The paper's method, online.
#[derive(Clone, Debug)]
pub struct PaperEstimator {
    params: PaperParams,
    attitude: PaperAttitude,
    mag_cal: Option<HardIronKalman>,
    initialised: bool,
    diag: Diagnostics,
    skipped_slow: u64,
}

impl PaperEstimator {
    pub fn new(params: PaperParams) -> Self {
        Self {
            params,
            attitude: PaperAttitude::new(params.attitude, UnitQuaternion::identity()),
            mag_cal: params.mag_cal_enabled.then(|| HardIronKalman::new(params.mag_cal)),
            initialised: false,
            diag: Diagnostics::default(),
            skipped_slow: 0,
        }
    }

    /// The calibration, when it is on.
    pub fn mag_cal(&self) -> Option<&HardIronKalman> {
        self.mag_cal.as_ref()
    }

    pub fn state(&self) -> PaperEstimatorState {
        PaperEstimatorState {
            attitude: self.attitude.state(),
            mag_cal: self.mag_cal.as_ref().map(HardIronKalman::state),
            initialised: self.initialised,
            samples: self.diag.samples,
            acc_rejected: self.diag.acc_rejected,
            mag_rejected: self.diag.mag_rejected,
            skipped_slow: self.skipped_slow,
        }
    }

    /// Continues from `s`, another estimator's state of these parameters (a calibration's state
    /// needs the calibration on, and the other way round).
    pub fn set_state(&mut self, s: &PaperEstimatorState) -> Result<(), OrientationError> {
        match (self.mag_cal.as_mut(), &s.mag_cal) {
            (Some(cal), Some(c)) => cal.set_state(c),
            (None, None) => {}
            (on, _) => {
                let on = if on.is_some() { "on" } else { "off" };
                return Err(OrientationError::StateMismatch(format!("the magnetometer calibration is {on} here, not in the state")));
            }
        }
        self.attitude.set_state(&s.attitude);
        self.initialised = s.initialised;
        self.diag.samples = s.samples;
        self.diag.acc_rejected = s.acc_rejected;
        self.diag.mag_rejected = s.mag_rejected;
        self.skipped_slow = s.skipped_slow;
        Ok(())
    }
}

impl Default for PaperEstimator {
    fn default() -> Self {
        Self::new(PaperParams::DEFAULT)
    }
}

impl PaperEstimator {
    /// The magnetometer half of `update`: rejects a reading without a direction, feeds the
    /// calibration, and returns the reading the attitude filter gets (calibrated once converged).
    /// It does not depend on the attitude, so the batch path runs it a sample ahead.
    #[inline(always)]
    fn calibrate(&mut self, gyr_rad_s: &Vector3<f64>, mag_ut: Option<&Vector3<f64>>, dt_s: f64) -> Option<Vector3<f64>> {
        let mag_ut = match mag_ut {
            Some(m) if m.iter().all(|v| v.is_finite()) && m.norm_squared() > 0.0 => m,
            Some(_) => {
                self.diag.mag_rejected += 1;
                return None;
            }
            None => return None,
        };
        let Some(cal) = self.mag_cal.as_mut() else {
            return Some(*mag_ut);
        };
        if !cal.update(mag_ut, gyr_rad_s, dt_s) {
            self.skipped_slow += 1;
        }
        Some(if cal.converged() { cal.calibrated(mag_ut) } else { *mag_ut })
    }

    /// The attitude half of `update`, given `calibrate`'s reading.
    #[inline(always)]
    fn filter(&mut self, gyr_rad_s: &Vector3<f64>, acc_m_s2: &Vector3<f64>, mag_cal_ut: Option<&Vector3<f64>>, dt_s: f64) {
        self.diag.samples += 1;
        if !self.initialised {
            if let Some(q0) = initial_orientation(acc_m_s2, mag_cal_ut) {
                self.attitude.set_orientation(q0);
                self.initialised = true;
            }
        }
        let step = self.attitude.update(gyr_rad_s, acc_m_s2, mag_cal_ut, dt_s);
        self.diag.acc_rejected += u64::from(!step.acc_used);
    }

    /// `run_batch` for this method: the same updates, with each sample's calibration done
    /// while the previous sample's attitude is computed (the two chains of dependent operations
    /// then overlap in the processor instead of following each other).
    pub fn update_batch(&mut self, input: &BatchInput<'_>, q_out: &mut [[f64; 4]]) -> Result<(), OrientationError> {
        let n = input.check(q_out.len())?;
        let v = |a: &[f64; 3]| Vector3::new(a[0], a[1], a[2]);
        let dt = input.dt_s;
        let mag = |i: usize| input.mag_ut.map(|m| v(&m[i]));
        let mut next = if n > 0 { self.calibrate(&v(&input.gyr_rad_s[0]), mag(0).as_ref(), dt) } else { None };
        for i in 0..n {
            let mag_cal_ut = next;
            if i + 1 < n {
                next = self.calibrate(&v(&input.gyr_rad_s[i + 1]), mag(i + 1).as_ref(), dt);
            }
            self.filter(&v(&input.gyr_rad_s[i]), &v(&input.acc_m_s2[i]), mag_cal_ut.as_ref(), dt);
            q_out[i] = quat_to_wxyz(&self.attitude.orientation());
        }
        Ok(())
    }
}

impl OrientationEstimator for PaperEstimator {
    #[inline]
    fn update(&mut self, gyr_rad_s: &Vector3<f64>, acc_m_s2: &Vector3<f64>, mag_ut: Option<&Vector3<f64>>, dt_s: f64) {
        let mag_cal_ut = self.calibrate(gyr_rad_s, mag_ut, dt_s);
        self.filter(gyr_rad_s, acc_m_s2, mag_cal_ut.as_ref(), dt_s);
    }

    fn orientation(&self) -> UnitQuaternion<f64> {
        self.attitude.orientation()
    }

    fn set_orientation(&mut self, q_earth_sensor: &UnitQuaternion<f64>) {
        self.attitude.set_orientation(*q_earth_sensor);
        self.initialised = true;
    }

    fn reset(&mut self) {
        *self = Self::new(self.params);
    }

    fn diagnostics(&self) -> Diagnostics {
        let mut d = self.diag.clone();
        d.mag_cal = self.mag_cal.as_ref().map(|cal| {
            let (x, p) = cal.estimate();
            MagCalDiagnostics {
                offset_ut: cal.offset_ut().into(),
                field_strength_ut: cal.field_strength_ut(),
                state: x.into(),
                covariance: std::array::from_fn(|i| std::array::from_fn(|j| p[(i, j)])),
                converged: cal.converged(),
                updates: cal.updates(),
                skipped_slow: self.skipped_slow,
            }
        });
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orientation::Params;

    #[test]
    fn the_info_table_lists_the_defaults() {
        // Setting every parameter to its listed default gives the defaults back.
        let mut p = Params::new();
        for info in PaperParams::INFO {
            p.set(info.name, info.default);
        }
        assert_eq!(PaperParams::from_params(&p).unwrap(), PaperParams::default());
        assert!(PaperParams::default().mag_cal_enabled);
    }

    #[test]
    fn settings_apply_and_bad_ones_are_named() {
        let p = PaperParams::from_params(&Params::new().with("beta_rad_s", 0.2).with("mag_cal", false)).unwrap();
        assert_eq!(p.attitude.beta_rad_s, 0.2);
        assert!(!p.mag_cal_enabled);
        let e = PaperParams::from_params(&Params::new().with("beta", 0.2)).unwrap_err().to_string();
        assert!(e.contains("'beta'") && e.contains("beta_rad_s"), "{e}");
        let e = PaperParams::from_params(&Params::new().with("beta_rad_s", -1.0)).unwrap_err().to_string();
        assert!(e.contains("beta_rad_s") && e.contains("-1"), "{e}");
        let e = PaperParams::from_params(&Params::new().with("mag_cal", 1.0)).unwrap_err().to_string();
        assert!(e.contains("true or false"), "{e}");
    }
}
