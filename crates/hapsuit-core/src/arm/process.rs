//! Processing a recorded session: per-sensor orientation (the gyroscope bias from the protocol's
//! still phase, the hard-iron offset from the whole session, then the whole-session estimate of
//! `orientation::offline`), the three-pose calibration (or a saved one), the arms' geometry, and
//! the body solver over the whole session. Either method works offline; each
//! gets its own offline settings (`offline_settings`) under the user's.

use nalgebra::{UnitQuaternion, Vector3};

use super::body_solver::{BodySolver, BodySolverParams, SensorTrack};
use super::calibration::{window_mean, Calibration, CalibrationError, CalibrationParams, PoseWindows};
use super::functional::{fit_arm_vectors, ArmVectors, FunctionalError, FunctionalParams, GeometryMethod};
use super::model::Pose;
use super::segment::{Segment, Side};
use crate::magcal::{fit_sphere, SphereFit, SphereFitParams};
use crate::orientation::offline::{self, OfflineSettings, PassSettings, Readings, SmoothParams};
use crate::orientation::{Diagnostics, Method, OrientationError, Params};
use crate::session::arms_csv::ArmRow;
use crate::session::imu_csv::ImuSeries;
use crate::session::meta::SessionMeta;

/// How to process.
#[derive(Clone, Debug)]
pub struct ProcessParams {
    pub method: Method,
    /// The method's parameters by name (`orientation::Params`): `ProcessParams::new` seeds the
    /// method's `offline_settings`; settings added later win.
    pub orientation: Params,
    pub calibration: CalibrationParams,
    pub solver: BodySolverParams,
    /// Offline: each magnetometer's hard-iron offset from the sphere through all its readings of
    /// the session (`magcal::sphere_fit`), removed before the method runs, with the method's own
    /// online calibration off, so the first estimates already have the right heading. A sensor
    /// whose fit is not trusted (it did not turn enough) keeps the method's online calibration,
    /// which starts from the fit's offset.
    pub mag_whole_session: bool,
    pub sphere_fit: SphereFitParams,
    /// Offline: blend a forward and a backward pass of the method (see `estimate_sensor`).
    pub smooth: bool,
    /// A gap between samples longer than this makes the integration lose track [s].
    pub smooth_gap_s: f64,
    /// A pass that has tracked this long since it last lost track is as good as one that has
    /// tracked longer: the blend weighs two such passes alike [s]. 8 s: 4 s was better on the
    /// MuJoCo tuning subjects but put a hand of `hapsuit simulate`'s seed 4 at 3.3° joint RMSE
    /// (docs/offline-processing.md, step 5).
    pub smooth_settle_s: f64,
    /// How the arms' segment vectors are found (`GeometryMethod::OFFLINE_DEFAULT` unless set).
    pub geometry: GeometryMethod,
    /// The functional geometry's settings (its girdle model among them).
    pub functional: FunctionalParams,
}

/// A method's settings for offline use, over its online defaults.
pub fn offline_settings(method: Method) -> Params {
    match method {
        // With the gyroscope bias taken from the still phase, the gyroscope drifts by hundredths
        // of a degree per second, so the attitude filter's correction can be slow: the arm
        // segments' accelerations, which the accelerometer cannot tell from gravity, then tilt
        // the estimate less. β = 0.01 rad/s (the online default is 0.076 rad/s).
        Method::Paper => Params::new().with("beta_rad_s", 0.01),
        // A recorded suit's offsets are unknown and may be large: where the whole-session fit is
        // not trusted, the filter learns them from the start (docs/orientation-hapsuit.md).
        // The gyroscope bias is the still phase's (`still_bias`); the filter's own estimate at
        // rest is off, as it takes a torso turning slowly about the vertical (gravity unchanged in
        // the sensor frame, the rate steady) for rest and its rate for bias.
        // The heading follows the field with τ = 6 s (online 15 s): offline the hard iron comes
        // from the whole session's sphere, so the field is trusted more, and the gyroscopes'
        // scale errors (a few %) turn the heading in the warm-up's fast turns. MuJoCo tuning
        // subjects 0-19, functional geometry, wrist RMS median: reach 4.23 -> 3.89, circle
        // 5.23 -> 4.32, mixed 5.29 -> 5.09, fast 7.07 -> 7.12, fast wide 3.70 -> 3.31 cm
        // (docs/offline-processing.md).
        Method::Hapsuit => Params::new().with("hard_iron_from_power_on", true).with("rest_bias_enabled", false).with("tau_mag_s", 6.0),
    }
}

impl ProcessParams {
    /// The offline defaults for `method`.
    pub fn new(method: Method) -> Self {
        ProcessParams {
            method,
            orientation: offline_settings(method),
            calibration: CalibrationParams::default(),
            solver: BodySolverParams::default(),
            mag_whole_session: true,
            sphere_fit: SphereFitParams::default(),
            smooth: true,
            smooth_gap_s: 0.05,
            smooth_settle_s: 8.0,
            geometry: GeometryMethod::OFFLINE_DEFAULT,
            functional: FunctionalParams::default(),
        }
    }
}

impl Default for ProcessParams {
    /// The offline defaults for `Method::OFFLINE_DEFAULT`.
    fn default() -> Self {
        Self::new(Method::OFFLINE_DEFAULT)
    }
}

/// One sensor's orientation track and what its estimation saw.
#[derive(Clone, Debug)]
pub struct SensorResult {
    pub name: String,
    pub segment: Segment,
    pub t_us: Vec<i64>,
    pub q_earth_sensor: Vec<UnitQuaternion<f64>>,
    pub saturated: Vec<bool>,
    /// The gyroscope bias subtracted, from the still phase [rad/s].
    pub gyro_bias_rad_s: [f64; 3],
    /// The whole-session hard-iron fit (`ProcessParams::mag_whole_session`); its offset was
    /// removed from the readings (and, when it is not `trusted`, the method's online calibration
    /// learnt the rest).
    pub mag_fit: Option<SphereFit>,
    pub gyro_saturated: usize,
    pub accel_saturated: usize,
    pub diagnostics: Diagnostics,
}

/// A processed session.
#[derive(Clone, Debug)]
pub struct Processed {
    pub rows: Vec<ArmRow>,
    pub calibration: Calibration,
    pub sensors: Vec<SensorResult>,
    /// The functional calibration's segment vectors (empty with `GeometryMethod::Poses`).
    pub arm_vectors: Vec<ArmVectors>,
}

/// Why a session could not be processed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProcessError {
    #[error("orientation: {0}")]
    Orientation(OrientationError),
    #[error("calibration refused: {0}")]
    Calibration(CalibrationError),
    #[error(transparent)]
    Functional(FunctionalError),
    /// A phase the calibration needs is missing, or a sensor has no sample in it.
    #[error("{0}")]
    Phase(String),
}

/// The mean gyroscope reading over the still phase: the bias, as the protocol intends
/// (SPEC.md step 1). Zero without a still phase or with fewer than 20 readings in it.
pub(crate) fn still_bias(s: &ImuSeries, meta: &SessionMeta) -> Vector3<f64> {
    let Some(p) = meta.phase("still") else { return Vector3::zeros() };
    let (mut sum, mut n) = (Vector3::zeros(), 0usize);
    for (t, g) in s.t_us.iter().zip(&s.gyr_rad_s) {
        if *t >= p.start_us && *t <= p.end_us && g[0].is_finite() {
            sum += Vector3::from(*g);
            n += 1;
        }
    }
    if n >= 20 { sum / n as f64 } else { Vector3::zeros() }
}

/// One sensor: the still phase's gyroscope bias, the whole-session hard-iron fit when it is on,
/// then the whole-session estimate (`orientation::offline`).
fn estimate_sensor(s: &ImuSeries, segment: Segment, meta: &SessionMeta, params: &ProcessParams) -> Result<SensorResult, OrientationError> {
    let bias = still_bias(s, meta);
    let device = meta.sensors.iter().find(|i| i.name == s.name).map(|i| i.device).expect("series come from meta");
    let r = Readings::new(s, device, bias);
    let mag_fit = params.mag_whole_session.then(|| fit_sphere(&r.mag.iter().flatten().copied().collect::<Vec<_>>(), &params.sphere_fit)).flatten();
    // A fit not trusted still removes its offset, and the method's online calibration starts from
    // it: across the directions the readings spanned it is the circle's centre (a torso that
    // turned round), along the others the fit's prior holds it to 0, where the online calibration
    // would start anyway.
    let (main_params, offset) = match mag_fit {
        Some(fit) if fit.trusted => (params.orientation.clone().with(params.method.mag_cal_switch(), false), fit.offset_ut),
        Some(fit) => (params.orientation.clone(), fit.offset_ut),
        None => (params.orientation.clone(), Vector3::zeros()),
    };
    // The forward pass starts from the still phase's mean readings (the first 0.5 s without one).
    let t0 = s.t_us.first().copied().unwrap_or(0);
    let start_window_us = meta.phase("still").map(|p| (p.start_us, p.end_us)).unwrap_or((t0, t0 + 500_000));
    let settings = OfflineSettings {
        pass: PassSettings { method: params.method, params: &main_params, mag_offset_ut: offset, nominal_dt_s: 1.0 / params.solver.rate_hz, gap_s: params.smooth_gap_s },
        start_window_us,
        smooth: params.smooth.then_some(SmoothParams { settle_s: params.smooth_settle_s, rest: SmoothParams::REST }),
    };
    let (q, diagnostics) = offline::estimate(&r, &settings)?;
    Ok(SensorResult {
        name: s.name.clone(),
        segment,
        t_us: s.t_us.clone(),
        q_earth_sensor: q,
        gyro_saturated: r.gyro_saturated.iter().filter(|v| **v).count(),
        accel_saturated: r.saturated.iter().zip(&r.gyro_saturated).filter(|(a, g)| **a && !**g).count(),
        saturated: r.saturated,
        gyro_bias_rad_s: bias.into(),
        mag_fit,
        diagnostics,
    })
}

/// The mean orientation of each sensor in each of the given pose windows (in that order; the
/// others are left as the identity).
pub fn pose_windows(meta: &SessionMeta, sensors: &[SensorResult], poses: &[Pose]) -> Result<Vec<PoseWindows>, ProcessError> {
    let mut out = Vec::new();
    for s in sensors {
        let mut q = [UnitQuaternion::identity(); 3];
        for (k, pose) in poses.iter().enumerate() {
            let p = meta.phase(pose.name()).ok_or_else(|| {
                ProcessError::Phase(format!("session.toml: no {}-pose phase ([[phase]] name = \"{}\"), which calibration needs", pose.name(), pose.name()))
            })?;
            let inside: Vec<UnitQuaternion<f64>> =
                s.t_us.iter().zip(&s.q_earth_sensor).filter(|(t, _)| **t >= p.start_us && **t <= p.end_us).map(|(_, q)| *q).collect();
            q[k] = window_mean(&inside).ok_or_else(|| {
                ProcessError::Phase(format!("imu.csv: sensor {} has no sample in the {}-pose ({}..{} µs)", s.name, pose.name(), p.start_us, p.end_us))
            })?;
        }
        out.push(PoseWindows { segment: s.segment, q_earth_sensor: q });
    }
    Ok(out)
}

/// Where the calibration comes from.
#[derive(Clone, Debug)]
pub enum CalibrationSource {
    /// The session's N-, T- and F-pose windows (eq. (16)).
    Poses,
    /// A subject's saved calibration, used as it is.
    Saved(Calibration),
    /// A saved calibration re-done from this session's N-pose window alone, keeping its heading
    /// (after a strap slipped, or for a new session of the same subject).
    NPose(Calibration),
}

/// Processes a session: orientation of every sensor, then [`calibrate_and_solve`].
pub fn process_session(
    meta: &SessionMeta,
    imu: &[ImuSeries],
    params: &ProcessParams,
    source: CalibrationSource,
) -> Result<Processed, ProcessError> {
    let sensors: Vec<SensorResult> = imu
        .iter()
        .zip(&meta.sensors)
        .map(|(s, info)| estimate_sensor(s, info.segment, meta, params))
        .collect::<Result<_, _>>()
        .map_err(ProcessError::Orientation)?;
    calibrate_and_solve(meta, imu, sensors, params, source)
}

/// From every sensor's orientation track (this module's estimate or another estimator's): the
/// calibration, the arms' geometry (`params.geometry`), and the body solver from the first to
/// the last sample.
pub fn calibrate_and_solve(
    meta: &SessionMeta,
    imu: &[ImuSeries],
    sensors: Vec<SensorResult>,
    params: &ProcessParams,
    source: CalibrationSource,
) -> Result<Processed, ProcessError> {
    let calibration = match source {
        CalibrationSource::Poses => {
            Calibration::from_poses(&pose_windows(meta, &sensors, &Pose::ALL)?, &params.calibration).map_err(ProcessError::Calibration)?
        }
        CalibrationSource::Saved(c) => c,
        CalibrationSource::NPose(c) => {
            let n: Vec<(Segment, UnitQuaternion<f64>)> =
                pose_windows(meta, &sensors, &[Pose::N])?.into_iter().map(|w| (w.segment, w.q_earth_sensor[0])).collect();
            c.recalibrate_n_pose(&n)
        }
    };
    let tracks: Vec<SensorTrack> = sensors
        .iter()
        .map(|s| SensorTrack { segment: s.segment, t_us: &s.t_us, q_earth_sensor: &s.q_earth_sensor, saturated: &s.saturated })
        .collect();
    let arm_vectors = match params.geometry {
        GeometryMethod::Poses => Vec::new(),
        GeometryMethod::Functional => fit_arm_vectors(meta, imu, &tracks, &calibration, &params.functional).map_err(ProcessError::Functional)?,
    };
    let geometry = arm_vectors.iter().filter_map(|v| Some((v.side, v.geometry(&calibration)?))).collect();
    let arms = Side::BOTH.iter().map(|side| meta.subject.arm(*side)).collect();
    let solver = BodySolver::new(arms, calibration, params.solver).with_geometry(geometry);
    let start = sensors.iter().filter_map(|s| s.t_us.first()).min().copied().unwrap_or(0);
    let end = sensors.iter().filter_map(|s| s.t_us.last()).max().copied().unwrap_or(0);
    // Output instants on the grid of the session clock (multiples of the period).
    let period = (1e6 / params.solver.rate_hz).round() as i64;
    let rows = solver.solve(&tracks, start.div_euclid(period) * period + period, end);
    Ok(Processed { rows, calibration: solver.calibration, sensors, arm_vectors })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orientation::build;

    #[test]
    fn every_method_builds_from_its_offline_settings_with_and_without_its_calibration() {
        for m in Method::ALL {
            let p = ProcessParams::new(*m);
            assert_eq!(p.method, *m);
            build(*m, &p.orientation).unwrap();
            build(*m, &p.orientation.clone().with(m.mag_cal_switch(), false)).unwrap();
        }
        assert_eq!(ProcessParams::default().method, Method::OFFLINE_DEFAULT);
    }
}
