//! Processing a recorded session: per-sensor orientation (the gyroscope bias from the protocol's
//! still phase, the hard-iron offset from the whole session, clipped readings kept out of the
//! filter's corrections, a forward and a backward pass blended), the three-pose calibration (or a
//! saved one), and the body solver over the whole session. Either method works offline; each
//! gets its own offline settings (`offline_settings`) under the user's.

use nalgebra::{UnitQuaternion, Vector3};

use super::body_solver::{slerp_shortest, BodySolver, BodySolverParams, SensorTrack};
use super::calibration::{window_mean, Calibration, CalibrationError, CalibrationParams, PoseWindows};
use super::functional::{fit_arm_vectors, ArmVectors, FunctionalError, FunctionalParams, GeometryMethod};
use super::model::Pose;
use super::segment::{Segment, Side};
use crate::magcal::{fit_sphere, SphereFit, SphereFitParams};
use crate::orientation::{build, Diagnostics, Method, OrientationError, OrientationEstimator, Params};
use crate::session::arms_csv::ArmRow;
use crate::session::imu_csv::ImuSeries;
use crate::session::device::DeviceSettings;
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
        Method::Hapsuit => Params::new().with("hard_iron_from_power_on", true).with("rest_bias_enabled", false),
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
#[derive(Debug, Clone, PartialEq)]
pub enum ProcessError {
    Orientation(OrientationError),
    Calibration(CalibrationError),
    Functional(FunctionalError),
    /// A phase the calibration needs is missing, or a sensor has no sample in it.
    Phase(String),
}

impl std::fmt::Display for ProcessError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ProcessError::Orientation(e) => write!(f, "orientation: {e}"),
            ProcessError::Calibration(e) => write!(f, "calibration refused: {e}"),
            ProcessError::Functional(e) => e.fmt(f),
            ProcessError::Phase(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ProcessError {}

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

/// One sensor's readings made ready for the estimator: the still-phase bias off the gyroscope,
/// clipped accelerometer readings withheld (NaN: the filter then uses the gyroscope alone for
/// that sample, as it cannot tell a clipped direction from a true one), absent readings marked.
struct Readings {
    device: DeviceSettings,
    gyr: Vec<Vector3<f64>>,
    acc: Vec<Vector3<f64>>,
    mag: Vec<Option<Vector3<f64>>>,
    gyro_saturated: Vec<bool>,
    saturated: Vec<bool>,
}

impl Readings {
    fn new(s: &ImuSeries, meta: &SessionMeta, bias: Vector3<f64>) -> Readings {
        let device = meta.sensors.iter().find(|i| i.name == s.name).map(|i| i.device).expect("series come from meta");
        let n = s.len();
        let mut r = Readings { device, gyr: Vec::with_capacity(n), acc: Vec::with_capacity(n), mag: Vec::with_capacity(n), gyro_saturated: Vec::with_capacity(n), saturated: Vec::with_capacity(n) };
        let mut last_gyr = Vector3::zeros();
        for i in 0..n {
            let (g, a, m) = (s.gyr_rad_s[i], s.acc_m_s2[i], s.mag_ut[i]);
            let gyr_sat = g[0].is_finite() && device.gyro_saturated(&g);
            let acc_sat = a[0].is_finite() && device.accel_saturated(&a);
            // An absent gyroscope reading holds the last rate.
            let gyr = if g[0].is_finite() { Vector3::from(g) - bias } else { last_gyr };
            last_gyr = gyr;
            r.gyr.push(gyr);
            r.acc.push(if acc_sat || !a[0].is_finite() { Vector3::repeat(f64::NAN) } else { Vector3::from(a) });
            r.mag.push(m[0].is_finite().then(|| Vector3::from(m)));
            r.gyro_saturated.push(gyr_sat);
            r.saturated.push(gyr_sat || acc_sat);
        }
        r.reconstruct_clipped_rates(&s.t_us, device.gyro_range_rad_s, &bias);
        r
    }

    /// A clipped rate is only a lower bound of the true one: on each axis, a run of clipped
    /// samples is replaced by the cubic Hermite curve through the unclipped rates and slopes on
    /// both sides (the rate is smooth, so it rises above the range and comes back), never below
    /// the clipped value.
    fn reconstruct_clipped_rates(&mut self, t_us: &[i64], range_rad_s: f64, bias: &Vector3<f64>) {
        let n = self.gyr.len();
        let margin = 1.5 * range_rad_s / 32768.0;
        let t = |i: usize| t_us[i] as f64 * 1e-6;
        for axis in 0..3 {
            let clipped = |g: &Vector3<f64>| (g[axis] + bias[axis]).abs() >= range_rad_s - margin;
            let mut i = 0;
            while i < n {
                if !clipped(&self.gyr[i]) {
                    i += 1;
                    continue;
                }
                let a = i;
                while i < n && clipped(&self.gyr[i]) {
                    i += 1;
                }
                let b = i; // the run is a..b
                if a < 2 || b + 1 >= n {
                    continue;
                }
                let (g0, g1) = (self.gyr[a - 1][axis], self.gyr[b][axis]);
                let span = t(b) - t(a - 1);
                let s0 = (g0 - self.gyr[a - 2][axis]) / (t(a - 1) - t(a - 2)).max(1e-6) * span;
                let s1 = (self.gyr[b + 1][axis] - g1) / (t(b + 1) - t(b)).max(1e-6) * span;
                for k in a..b {
                    let u = (t(k) - t(a - 1)) / span;
                    let (u2, u3) = (u * u, u * u * u);
                    let h = g0 * (2.0 * u3 - 3.0 * u2 + 1.0) + s0 * (u3 - 2.0 * u2 + u) + g1 * (-2.0 * u3 + 3.0 * u2) + s1 * (u3 - u2);
                    let c = self.gyr[k][axis];
                    if h * c > 0.0 && h.abs() > c.abs() {
                        self.gyr[k][axis] = h;
                    }
                }
            }
        }
    }
}

/// A gap across which the sensor may have turned this much at the rate on its edges [rad] loses
/// the rotation (tens of degrees in the fast moves of the MuJoCo subjects).
const LOST_GAP_TURN_RAD: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// The estimator run over every sample, forward in time or backward (time reversed: the samples
/// in reverse order with the rate negated; the corrections by gravity and the field do not
/// depend on the direction of time).
#[allow(clippy::too_many_arguments)]
fn run_filter(
    r: &Readings,
    t_us: &[i64],
    method: Method,
    params: &Params,
    mag_offset_ut: &Vector3<f64>,
    nominal_dt_s: f64,
    backward: bool,
    seed: Seed<'_>,
    rest: Option<(&[bool], i64)>,
    lost_gap_us: i64,
) -> Result<(Track, Diagnostics), OrientationError> {
    // The estimator, told the device's full scales.
    let fresh = || {
        build(method, params).map(|mut e| {
            e.set_full_scale(r.device.gyro_range_rad_s, r.device.accel_range_m_s2);
            e
        })
    };
    let mut est = fresh()?;
    let n = t_us.len();
    let mut lost_at: Option<f64> = None;
    let mut good_since = 0.0;
    if let Seed::Readings(acc, mag) = &seed {
        seed_readings(&mut est, acc, mag.as_ref());
    }
    if let Seed::Track(seed) = seed {
        // Start from the other pass's end state, as lost or as long tracking as it was there.
        let last = if backward { t_us.len() - 1 } else { 0 };
        let start_s = if backward { -(t_us[last] as f64) * 1e-6 } else { t_us[last] as f64 * 1e-6 };
        // The field from the nearest magnetometer reading to the seeding sample.
        let near = |i: usize| r.mag[i].map(|m| m - mag_offset_ut);
        let mag = if backward { (0..=last).rev().find_map(near) } else { (last..n).find_map(near) };
        seed_orientation(&mut est, &seed.q[last], mag.as_ref());
        if seed.lost[last] {
            lost_at = Some(start_s - seed.age_s[last]);
        } else {
            good_since = start_s - seed.age_s[last];
        }
    }
    // The pass's own sample order, time [s] and rate (time and rate negated backward).
    let idx = |k: usize| if backward { n - 1 - k } else { k };
    let time = |k: usize| if backward { -t_us[idx(k)] as f64 * 1e-6 } else { t_us[idx(k)] as f64 * 1e-6 };
    let rate = |k: usize| if backward { -r.gyr[idx(k)] } else { r.gyr[idx(k)] };
    let slope = |a: usize, b: usize| (rate(b) - rate(a)) / (time(b) - time(a)).max(1e-6);
    let no_acc = Vector3::repeat(f64::NAN);
    let mut q = vec![UnitQuaternion::identity(); n];
    let mut age_s = vec![0.0; n];
    let mut lost = vec![false; n];
    if !matches!(seed, Seed::Track(_)) {
        good_since = time(0);
    }
    for k in 0..n {
        let i = idx(k);
        let dt_s = if k > 0 { time(k) - time(k - 1) } else { nominal_dt_s };
        if let Some((mask, gap_us)) = rest {
            // A clipped rate loses part of the rotation (even reconstructed, see `Readings`); a gap
            // bridged by the rate curve loses less, but the pass's run starts again there.
            if r.gyro_saturated[i] {
                lost_at = Some(time(k));
            } else if k > 0 && dt_s * 1e6 > gap_us as f64 {
                good_since = time(k);
                if let Some(t) = lost_at.as_mut() {
                    *t = time(k);
                }
            }
            // Lost, and now at rest: start again from the readings, which at rest measure gravity
            // and the field (their means over the rest window).
            if lost_at.is_some() && mask[i] {
                let w = rest_window(r, mask, i, mag_offset_ut);
                est = fresh()?;
                seed_readings(&mut est, &w.0, w.1.as_ref());
                lost_at = None;
                good_since = time(k);
            }
        }
        // A clipped rate, or a long gap in fast motion: the rotation over this step is not fully
        // known. Any other long gap: it may not be (a fast move may hide in it; the rate curve
        // bridges a calm one well).
        if k > 0 && dt_s * 1e6 > lost_gap_us as f64 {
            if rate(k - 1).norm().max(rate(k).norm()) * dt_s > LOST_GAP_TURN_RAD {
                est.rotation_unknown();
            } else {
                est.rotation_uncertain();
            }
        }
        if r.gyro_saturated[i] {
            est.rotation_unknown();
        }
        let mag = r.mag[i].map(|m| m - mag_offset_ut);
        let steps = if k > 0 { (dt_s / nominal_dt_s).round().max(1.0) as usize } else { 1 };
        let h = dt_s / steps as f64;
        if steps > 1 {
            // Lost samples: the rate across the gap follows the cubic Hermite curve through the
            // rates and their slopes on both sides, integrated in steps of the nominal interval,
            // with no correction (nothing was measured there).
            let (g0, g1) = (rate(k - 1), rate(k));
            let s0 = if k >= 2 { slope(k - 2, k - 1) } else { Vector3::zeros() } * dt_s;
            let s1 = if k + 1 < n { slope(k, k + 1) } else { Vector3::zeros() } * dt_s;
            for j in 1..steps {
                let u = j as f64 / steps as f64;
                let (u2, u3) = (u * u, u * u * u);
                let g = g0 * (2.0 * u3 - 3.0 * u2 + 1.0) + s0 * (u3 - 2.0 * u2 + u) + g1 * (-2.0 * u3 + 3.0 * u2) + s1 * (u3 - u2);
                est.update(&g, &no_acc, None, h);
            }
        }
        if h > 0.0 {
            est.update(&rate(k), &r.acc[i], mag.as_ref(), h);
        }
        q[i] = est.orientation();
        match lost_at {
            Some(t) => {
                lost[i] = true;
                age_s[i] = time(k) - t;
            }
            None => age_s[i] = time(k) - good_since,
        }
    }
    Ok((Track { q, age_s, lost }, est.diagnostics()))
}

/// Where a pass starts: from mean readings at rest (gravity and the offset-corrected field), or
/// from the other pass's end.
enum Seed<'a> {
    Readings(Vector3<f64>, Option<Vector3<f64>>),
    Track(&'a Track),
}

/// The mean accelerometer and offset-corrected magnetometer readings over the still phase (the
/// first 0.5 s without one): the forward pass starts from them rather than from its first sample,
/// which may lack a magnetometer reading (its heading would then be arbitrary, and a slow filter
/// takes minutes to turn it round) or fall in a start-up transient.
fn start_readings(r: &Readings, t_us: &[i64], meta: &SessionMeta, mag_offset_ut: &Vector3<f64>) -> Seed<'static> {
    let t0 = t_us.first().copied().unwrap_or(0);
    let (lo, hi) = meta.phase("still").map(|p| (p.start_us, p.end_us)).unwrap_or((t0, t0 + 500_000));
    let inside = |i: &usize| t_us[*i] >= lo && t_us[*i] <= hi;
    let acc: Vec<Vector3<f64>> = (0..t_us.len()).filter(inside).map(|i| r.acc[i]).filter(|a| a.x.is_finite()).collect();
    let mag: Vec<Vector3<f64>> = (0..t_us.len()).filter(inside).filter_map(|i| r.mag[i]).map(|m| m - mag_offset_ut).collect();
    let mean = |v: &[Vector3<f64>]| (!v.is_empty()).then(|| v.iter().sum::<Vector3<f64>>() / v.len() as f64);
    match mean(&acc) {
        Some(a) => Seed::Readings(a, mean(&mag)),
        None => Seed::Readings(Vector3::repeat(f64::NAN), None),
    }
}

/// One pass's estimates, and for each sample how long the pass has tracked since it started or
/// last regained track (`lost` false), or since it lost track (`lost` true) [s].
struct Track {
    q: Vec<UnitQuaternion<f64>>,
    age_s: Vec<f64>,
    lost: Vec<bool>,
}

/// Sets a fresh estimator's orientation from readings over a negligible step: an estimator sets
/// its first orientation from its first sample's gravity and field directions.
fn seed_readings(est: &mut crate::orientation::Estimator, acc: &Vector3<f64>, mag: Option<&Vector3<f64>>) {
    est.update(&Vector3::zeros(), acc, mag, 1e-9);
}

/// Sets a fresh estimator's orientation to `q0`, by the readings gravity and the field would give
/// in that orientation: the field of `mag_ut` (a reading of this sensor, offset removed) with its
/// strength and dip, pointing north.
fn seed_orientation(est: &mut crate::orientation::Estimator, q0: &UnitQuaternion<f64>, mag_ut: Option<&Vector3<f64>>) {
    let inv = q0.inverse();
    let field = mag_ut.map(|m| {
        let e = q0 * m;
        Vector3::new(e.xy().norm(), 0.0, e.z)
    });
    seed_readings(est, &(inv * Vector3::new(0.0, 0.0, crate::frames::GRAVITY_M_S2)), field.map(|f| inv * f).as_ref());
}

/// Samples at rest: over ±`half` samples around, the rate below 0.2 rad/s and the specific force
/// within 0.15 m/s² of gravity, so that the accelerometer measures gravity alone (to ≈ 1°).
fn rest_mask(r: &Readings, half: usize) -> Vec<bool> {
    let n = r.gyr.len();
    let quiet: Vec<bool> = (0..n)
        .map(|i| r.gyr[i].norm() < 0.2 && (r.acc[i].norm() - crate::frames::GRAVITY_M_S2).abs() < 0.15)
        .collect();
    (0..n).map(|i| i >= half && i + half < n && quiet[i - half..=i + half].iter().all(|q| *q)).collect()
}

/// The mean accelerometer and (offset-corrected) magnetometer readings over the rest window
/// around sample i.
fn rest_window(r: &Readings, mask: &[bool], i: usize, mag_offset_ut: &Vector3<f64>) -> (Vector3<f64>, Option<Vector3<f64>>) {
    let (mut lo, mut hi) = (i, i);
    while lo > 0 && mask[lo - 1] && i - lo < 10 {
        lo -= 1;
    }
    while hi + 1 < mask.len() && mask[hi + 1] && hi - i < 10 {
        hi += 1;
    }
    let acc = (lo..=hi).map(|k| r.acc[k]).sum::<Vector3<f64>>() / (hi - lo + 1) as f64;
    let mags: Vec<Vector3<f64>> = (lo..=hi).filter_map(|k| r.mag[k].map(|m| m - mag_offset_ut)).collect();
    let mag = (!mags.is_empty()).then(|| mags.iter().sum::<Vector3<f64>>() / mags.len() as f64);
    (acc, mag)
}



/// The forward pass's weight in the blend at one instant, from each pass's (age, lost) (`Track`).
/// A pass's error after it lost track decays as its correction catches up, so the pass that has
/// run longer is much the better one: the weights go with the fourth power of the run times, a
/// smooth switch that still averages the two where they ran alike. Two passes that have both
/// tracked for `settle_s` count alike: their errors are then the filter's lag, of opposite signs
/// forward and backward, which the mean cancels. A pass that lost track and has not yet regained
/// it at a rest counts for a thousandth. Where both lost track (in a stretch of clipped rates),
/// the one that lost it more recently has missed less rotation, so the weights go the other way.
fn forward_weight((fwd_age_s, fwd_lost): (f64, bool), (bwd_age_s, bwd_lost): (f64, bool), settle_s: f64) -> f64 {
    let (a, b) = (fwd_age_s.max(0.0).powi(4), bwd_age_s.max(0.0).powi(4));
    let settled = |age: f64| age.clamp(0.0, settle_s).powi(4);
    let (wa, wb) = match (fwd_lost, bwd_lost) {
        (false, false) => (settled(fwd_age_s), settled(bwd_age_s)),
        (true, false) => (1e-3 * a, b),
        (false, true) => (a, 1e-3 * b),
        (true, true) => (b, a),
    };
    if wa + wb > 0.0 { wa / (wa + wb) } else { 0.5 }
}

/// One sensor: the whole-session hard-iron fit when it is on, then the forward pass and,
/// offline, the backward pass started from the forward pass's end, blended so that each instant
/// leans on the pass that has run longer since it last lost track (a gap, a clipped rate, the
/// record's start).
fn estimate_sensor(s: &ImuSeries, segment: Segment, meta: &SessionMeta, params: &ProcessParams) -> Result<SensorResult, OrientationError> {
    let bias = still_bias(s, meta);
    let r = Readings::new(s, meta, bias);
    let dt = 1.0 / params.solver.rate_hz;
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
    let gap_us = (params.smooth_gap_s * 1e6) as i64;
    let mask = if params.smooth { rest_mask(&r, 5) } else { Vec::new() };
    let rest = params.smooth.then_some((mask.as_slice(), gap_us));
    let start = start_readings(&r, &s.t_us, meta, &offset);
    let (fwd, diagnostics) = run_filter(&r, &s.t_us, params.method, &main_params, &offset, dt, false, start, rest, gap_us)?;
    let mut q = fwd.q.clone();
    if params.smooth {
        let (bwd, _) = run_filter(&r, &s.t_us, params.method, &main_params, &offset, dt, true, Seed::Track(&fwd), rest, gap_us)?;
        for i in 0..q.len() {
            let w_forward = forward_weight((fwd.age_s[i], fwd.lost[i]), (bwd.age_s[i], bwd.lost[i]), params.smooth_settle_s);
            q[i] = slerp_shortest(&bwd.q[i], &fwd.q[i], w_forward);
        }
    }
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
    use crate::session::meta::{SensorInfo, Subject};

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

    #[test]
    fn the_blend_weighs_settled_passes_alike_and_a_pass_that_just_regained_track_little() {
        // Both tracking, one for 20 s, the other for 100 s: alike once both passed 4 s.
        assert_eq!(forward_weight((20.0, false), (100.0, false), 4.0), 0.5);
        // One regained track 1 s ago: the other, settled, dominates (1/257).
        let w = forward_weight((1.0, false), (100.0, false), 4.0);
        assert!(w > 0.0 && w < 0.004, "{w}");
        // Lost and not regained: a thousandth of the run-time weight; both lost: the more recent.
        assert!(forward_weight((50.0, true), (30.0, false), 4.0) < 0.01);
        assert!(forward_weight((0.5, true), (3.0, true), 4.0) > 0.99);
    }

    #[test]
    fn a_clipped_rate_peak_is_reconstructed_above_the_range() {
        // A bell-shaped rate peaking at 1.6× the range on x, clipped by the device.
        let device = DeviceSettings::paper();
        let range = device.gyro_range_rad_s;
        let mut s = ImuSeries::new("lfa");
        let truth: Vec<f64> = (0..100).map(|i| 1.6 * range * (-((i as f64 - 50.0) / 12.0).powi(2)).exp()).collect();
        for (i, g) in truth.iter().enumerate() {
            s.push(i as i64 * 10_000, [g.min(range), 0.1, 0.0], [0.0, 0.0, 9.8], [20.0, 0.0, -40.0]);
        }
        let meta = SessionMeta {
            subject: Subject { upperarm_length_m: 0.3, forearm_length_m: 0.25, hand_length_m: 0.18, shoulder_width_m: 0.4 },
            sensors: vec![SensorInfo { name: "lfa".into(), segment: Segment::Torso, device }],
            phases: vec![],
        };
        let r = Readings::new(&s, &meta, Vector3::zeros());
        assert!(r.gyro_saturated.iter().filter(|v| **v).count() > 10);
        let lost = |g: &dyn Fn(usize) -> f64| (0..100).map(|i| truth[i] - g(i)).sum::<f64>() * 0.01;
        let clipped = lost(&|i| truth[i].min(range));
        let rebuilt = lost(&|i| r.gyr[i].x);
        // The clipped rate misses ≈ 16° of rotation; the curve recovers about three quarters.
        assert!(clipped.to_degrees() > 15.0, "{}", clipped.to_degrees());
        assert!(rebuilt.abs() < 0.35 * clipped, "{} of {}", rebuilt.to_degrees(), clipped.to_degrees());
        assert!(r.gyr.iter().all(|g| g.y == 0.1));
    }
}
