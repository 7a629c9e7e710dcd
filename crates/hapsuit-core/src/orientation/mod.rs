//! Orientation estimation: the interface every method implements (the paper's filter with its
//! magnetometer calibration, hapsuit's own filter), so the live pipeline, the batch API and the
//! evaluations treat them alike.
//!
//! - [`Method`]: the methods by name; [`build`] makes an [`Estimator`] of one from [`Params`]
//!   (named settings, an unknown name is an error).
//! - [`Estimator::update_batch`] / [`run_batch`]: whole arrays, the same computation as `update`.
//! - [`Diagnostics`]: inputs rejected and the magnetometer calibration's state.
//! - [`offline`]: the whole-session estimate (forward and backward passes blended).
//! - [`paper`]: the paper's method (attitude filter eqs. (1)–(6) fed by the calibration of
//!   eqs. (10)–(15)).

use nalgebra::{UnitQuaternion, Vector3};

pub mod batch;
pub mod diagnostics;
pub mod error;
pub mod estimator;
pub mod magcal_progress;
pub mod method;
pub mod offline;
pub mod paper;
pub mod params;

pub use batch::{run_batch, BatchInput};
pub use diagnostics::{Diagnostics, MagCalDiagnostics};
pub use error::OrientationError;
pub use estimator::{build, Estimator, EstimatorState};
pub use method::Method;
pub use paper::{PaperEstimator, PaperEstimatorState, PaperParams};
pub use params::{ParamInfo, ParamSet, ParamValue, Params};

/// An online orientation estimator of one IMU: magnetometer calibration (where the method has
/// one) and attitude filter behind one call.
pub trait OrientationEstimator {
    /// Feeds one sample, all in the sensor frame: gyroscope [rad/s], accelerometer [m/s²],
    /// magnetometer [µT] (`None` when this sample has no magnetometer reading, or for 6-axis use),
    /// and the time since the previous sample `dt_s` [s].
    fn update(
        &mut self,
        gyr_rad_s: &Vector3<f64>,
        acc_m_s2: &Vector3<f64>,
        mag_ut: Option<&Vector3<f64>>,
        dt_s: f64,
    );

    /// The current estimate `q_earth_sensor` (sensor to NWU earth frame).
    fn orientation(&self) -> UnitQuaternion<f64>;

    /// Sets the estimate `q_earth_sensor`, as a state that has converged there (VQF's
    /// `setState` for the attitude): the next samples correct it from here, without the start-up
    /// that sets the orientation from the first sample's gravity and field. Calibrations (hard
    /// iron, gyroscope bias) are kept.
    fn set_orientation(&mut self, q_earth_sensor: &UnitQuaternion<f64>);

    /// Back to the state the estimator was built in (VQF's `resetState`), its parameters and the
    /// full scales it was told kept.
    fn reset(&mut self);

    /// Inputs rejected so far and the calibration's state (see [`Diagnostics`]).
    fn diagnostics(&self) -> Diagnostics;

    /// The rotation over the next sample is not fully known (a clipped gyroscope rate, samples
    /// lost and bridged): a method that can recover (hapsuit's) leans on its absolute references
    /// until they agree again. The paper's filter, as printed, takes no notice.
    fn rotation_unknown(&mut self) {}

    /// The rotation over the next sample may not be known (samples lost across which the sensor
    /// may have turned): a method that can tell (hapsuit's, by the next magnetometer reading
    /// against its field model) recovers if it was not. The paper's filter takes no notice.
    fn rotation_uncertain(&mut self) {}

    /// The device's full scales [rad/s, m/s²] (its configuration, when known or changed), for a
    /// method that detects clipped readings (hapsuit's). The paper's filter takes no notice.
    fn set_full_scale(&mut self, _gyr_range_rad_s: f64, _acc_range_m_s2: f64) {}
}

#[cfg(test)]
mod tests;
