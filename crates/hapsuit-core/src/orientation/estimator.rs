//! Building an estimator from a method and named parameters, behind one enum so the live
//! pipeline, the batch path and Python hold any method alike without boxing.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::batch::{run_batch, BatchInput};
use super::diagnostics::Diagnostics;
use super::error::OrientationError;
use super::method::Method;
use super::paper::{PaperEstimator, PaperEstimatorState, PaperParams};
use super::params::{ParamSet, Params};
use super::OrientationEstimator;
use crate::attitude::hapsuit::{HapsuitFilter, HapsuitParams, HapsuitState};

/// An estimator of any method.
#[derive(Clone, Debug)]
pub enum Estimator {
    Paper(PaperEstimator),
    Hapsuit(HapsuitFilter),
}

/// An estimator's state, tagged by its method (`{"method": "hapsuit", ...}`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "lowercase")]
pub enum EstimatorState {
    Paper(PaperEstimatorState),
    Hapsuit(HapsuitState),
}

/// The estimator of `method` with `params` set over its defaults; an unknown parameter name or a
/// bad value is an error naming it.
pub fn build(method: Method, params: &Params) -> Result<Estimator, OrientationError> {
    Ok(match method {
        Method::Paper => Estimator::Paper(PaperEstimator::new(PaperParams::from_params(params)?)),
        Method::Hapsuit => Estimator::Hapsuit(HapsuitFilter::new(HapsuitParams::from_params(params)?)),
    })
}

impl Estimator {
    pub fn method(&self) -> Method {
        match self {
            Estimator::Paper(_) => Method::Paper,
            Estimator::Hapsuit(_) => Method::Hapsuit,
        }
    }

    /// The state (VQF's `getState`): everything that changes per sample.
    pub fn state(&self) -> EstimatorState {
        match self {
            Estimator::Paper(e) => EstimatorState::Paper(e.state()),
            Estimator::Hapsuit(e) => EstimatorState::Hapsuit(e.state()),
        }
    }

    /// Continues from `s` (VQF's `setState`): another estimator's state, of this method and these
    /// parameters; the next samples give what they give that one, to the bit.
    pub fn set_state(&mut self, s: &EstimatorState) -> Result<(), OrientationError> {
        match (self, s) {
            (Estimator::Paper(e), EstimatorState::Paper(s)) => e.set_state(s),
            (Estimator::Hapsuit(e), EstimatorState::Hapsuit(s)) => {
                e.set_state(s);
                Ok(())
            }
            (e, s) => {
                let got = match s {
                    EstimatorState::Paper(_) => Method::Paper,
                    EstimatorState::Hapsuit(_) => Method::Hapsuit,
                };
                Err(OrientationError::StateMismatch(format!("a {got} state for a {} estimator", e.method())))
            }
        }
    }

    /// Every sample of whole arrays through this estimator, writing `q_earth_sensor` [w, x, y, z]
    /// (w ≥ 0) per sample: exactly what `update` one sample at a time computes (see `batch`).
    /// The method is dispatched once per call, so the loop is compiled per method.
    pub fn update_batch(&mut self, input: &BatchInput<'_>, q_out: &mut [[f64; 4]]) -> Result<(), OrientationError> {
        match self {
            Estimator::Paper(e) => e.update_batch(input, q_out),
            Estimator::Hapsuit(e) => run_batch(e, input, q_out),
        }
    }
}

impl OrientationEstimator for Estimator {
    #[inline]
    fn update(&mut self, gyr_rad_s: &Vector3<f64>, acc_m_s2: &Vector3<f64>, mag_ut: Option<&Vector3<f64>>, dt_s: f64) {
        match self {
            Estimator::Paper(e) => e.update(gyr_rad_s, acc_m_s2, mag_ut, dt_s),
            Estimator::Hapsuit(e) => e.update(gyr_rad_s, acc_m_s2, mag_ut, dt_s),
        }
    }

    fn orientation(&self) -> UnitQuaternion<f64> {
        match self {
            Estimator::Paper(e) => e.orientation(),
            Estimator::Hapsuit(e) => e.orientation(),
        }
    }

    fn set_orientation(&mut self, q_earth_sensor: &UnitQuaternion<f64>) {
        match self {
            Estimator::Paper(e) => e.set_orientation(q_earth_sensor),
            Estimator::Hapsuit(e) => e.set_orientation(q_earth_sensor),
        }
    }

    fn reset(&mut self) {
        match self {
            Estimator::Paper(e) => e.reset(),
            Estimator::Hapsuit(e) => e.reset(),
        }
    }

    fn diagnostics(&self) -> Diagnostics {
        match self {
            Estimator::Paper(e) => e.diagnostics(),
            Estimator::Hapsuit(e) => e.diagnostics(),
        }
    }

    fn rotation_unknown(&mut self) {
        match self {
            Estimator::Paper(e) => e.rotation_unknown(),
            Estimator::Hapsuit(e) => e.rotation_unknown(),
        }
    }

    fn rotation_uncertain(&mut self) {
        match self {
            Estimator::Paper(e) => e.rotation_uncertain(),
            Estimator::Hapsuit(e) => e.rotation_uncertain(),
        }
    }

    fn set_full_scale(&mut self, gyr_range_rad_s: f64, acc_range_m_s2: f64) {
        match self {
            Estimator::Paper(e) => e.set_full_scale(gyr_range_rad_s, acc_range_m_s2),
            Estimator::Hapsuit(e) => e.set_full_scale(gyr_range_rad_s, acc_range_m_s2),
        }
    }
}
