//! One pass of an estimator over a whole recording, forward in time or backward (time reversed:
//! the samples in reverse order with the rate negated; the corrections by gravity and the field
//! do not depend on the direction of time), keeping for each sample how long the pass has
//! tracked, so that `super::smooth` can blend two passes.

use nalgebra::{UnitQuaternion, Vector3};

use super::hermite::hermite;
use super::readings::Readings;
use crate::attitude::init::initial_orientation;
use crate::orientation::{build, Diagnostics, Estimator, Method, OrientationError, OrientationEstimator, Params};

/// A gap across which the sensor may have turned this much at the rate on its edges [rad] loses
/// the rotation (tens of degrees in the fast moves of the MuJoCo subjects).
const LOST_GAP_TURN_RAD: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Where a pass starts.
pub enum Start<'a> {
    /// From mean readings at rest: gravity and the offset-corrected field (without an
    /// accelerometer reading, the estimator starts from its own first sample).
    Readings(Option<Vector3<f64>>, Option<Vector3<f64>>),
    /// From the other pass's end, as lost or as long tracking as it was there.
    Track(&'a Track),
}

/// One pass's estimates, and for each sample how long the pass has tracked since it started or
/// last regained track (`lost` false), or since it lost track (`lost` true) [s].
pub struct Track {
    pub q: Vec<UnitQuaternion<f64>>,
    pub age_s: Vec<f64>,
    pub lost: Vec<bool>,
}

/// The estimator a pass runs and its inputs' corrections.
pub struct PassSettings<'a> {
    pub method: Method,
    pub params: &'a Params,
    /// The hard-iron offset taken off every magnetometer reading [µT].
    pub mag_offset_ut: Vector3<f64>,
    /// The sampling interval [s], the step across lost samples.
    pub nominal_dt_s: f64,
    /// A gap between samples longer than this may lose the rotation; with a rest mask, it loses
    /// track [s].
    pub gap_s: f64,
}

/// Sets the estimator's orientation from mean readings at rest, which measure gravity and the
/// field (`attitude::init`).
fn start_from_readings(est: &mut Estimator, acc: &Option<Vector3<f64>>, mag: &Option<Vector3<f64>>) {
    if let Some(q0) = acc.as_ref().and_then(|a| initial_orientation(a, mag.as_ref())) {
        est.set_orientation(&q0);
    }
}

/// The estimator over every sample of `r`, forward or `backward`. With the `rest` mask (offline
/// smoothing): a clipped rate or a gap loses track, and a pass that lost track starts again at the
/// next rest.
pub fn run_pass(r: &Readings, s: &PassSettings<'_>, rest: Option<&[bool]>, backward: bool, start: Start<'_>) -> Result<(Track, Diagnostics), OrientationError> {
    let lost_gap_us = (s.gap_s * 1e6) as i64;
    let mut est = build(s.method, s.params)?;
    est.set_full_scale(r.device.gyro_range_rad_s, r.device.accel_range_m_s2);
    let n = r.len();
    // The pass's own sample order, time [s] and rate (time and rate negated backward).
    let idx = |k: usize| if backward { n - 1 - k } else { k };
    let time = |k: usize| if backward { -r.t_us[idx(k)] as f64 * 1e-6 } else { r.t_us[idx(k)] as f64 * 1e-6 };
    let rate = |k: usize| if backward { -r.gyr[idx(k)] } else { r.gyr[idx(k)] };
    let slope = |a: usize, b: usize| (rate(b) - rate(a)) / (time(b) - time(a)).max(1e-6);
    let mut lost_at: Option<f64> = None;
    let mut good_since = if n > 0 { time(0) } else { 0.0 };
    match start {
        Start::Readings(acc, mag) => start_from_readings(&mut est, &acc, &mag),
        Start::Track(other) if n > 0 => {
            est.set_orientation(&other.q[idx(0)]);
            if other.lost[idx(0)] {
                lost_at = Some(time(0) - other.age_s[idx(0)]);
            } else {
                good_since = time(0) - other.age_s[idx(0)];
            }
        }
        Start::Track(_) => {}
    }
    let no_acc = Vector3::repeat(f64::NAN);
    let mut q = vec![UnitQuaternion::identity(); n];
    let mut age_s = vec![0.0; n];
    let mut lost = vec![false; n];
    for k in 0..n {
        let i = idx(k);
        let dt_s = if k > 0 { time(k) - time(k - 1) } else { s.nominal_dt_s };
        if let Some(mask) = rest {
            // A clipped rate loses part of the rotation (even reconstructed, see `Readings`); a gap
            // bridged by the rate curve loses less, but the pass's run starts again there.
            if r.gyro_saturated[i] {
                lost_at = Some(time(k));
            } else if k > 0 && dt_s * 1e6 > lost_gap_us as f64 {
                good_since = time(k);
                if let Some(t) = lost_at.as_mut() {
                    *t = time(k);
                }
            }
            // Lost, and now at rest: start again from the readings, which at rest measure gravity
            // and the field (their means over the rest window).
            if lost_at.is_some() && mask[i] {
                let (acc, mag) = r.rest_window(mask, i, &s.mag_offset_ut);
                est.reset();
                start_from_readings(&mut est, &acc, &mag);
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
        let mag = r.mag[i].map(|m| m - s.mag_offset_ut);
        let steps = if k > 0 { (dt_s / s.nominal_dt_s).round().max(1.0) as usize } else { 1 };
        let h = dt_s / steps as f64;
        if steps > 1 {
            // Lost samples: the rate across the gap follows the cubic Hermite curve through the
            // rates and their slopes on both sides, integrated in steps of the nominal interval,
            // with no correction (nothing was measured there).
            let s0 = if k >= 2 { slope(k - 2, k - 1) } else { Vector3::zeros() } * dt_s;
            let s1 = if k + 1 < n { slope(k, k + 1) } else { Vector3::zeros() } * dt_s;
            for j in 1..steps {
                est.update(&hermite(rate(k - 1), s0, rate(k), s1, j as f64 / steps as f64), &no_acc, None, h);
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
