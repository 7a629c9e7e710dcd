//! Rest detection, the core's one detector (hapsuit's filter, the offline smoother, and the live
//! calibration call it, each with its own thresholds): the sensor is at rest when, for `min_s`,
//! its gyroscope and accelerometer both stay close to their own low-passed values. A slow
//! constant rotation would pass the gyroscope test, but it turns gravity in the sensor frame,
//! which the accelerometer test catches.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::lowpass::Lowpass1;
use crate::frames::GRAVITY_M_S2;

/// The detector's thresholds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RestParams {
    /// Time constant of the low-passes the readings are compared with [s].
    pub tau_s: f64,
    /// The gyroscope within this of its low-pass [rad/s].
    pub gyr_rad_s: f64,
    /// The accelerometer within this of its low-pass [m/s²].
    pub acc_m_s2: f64,
    /// The rate's own norm below this [rad/s] (`f64::INFINITY`: no limit). With the bias
    /// removed (offline) a still sensor's rate is near zero, and a steady turn, which the
    /// low-pass tests pass, is refused.
    pub gyr_max_rad_s: f64,
    /// The specific force's norm within this of gravity [m/s²] (`f64::INFINITY`: no limit): the
    /// accelerometer then measures gravity alone (0.15 m/s² ≈ 1°).
    pub gravity_tol_m_s2: f64,
    /// All of these, for at least this long [s].
    pub min_s: f64,
}

/// [`RestDetector`]'s state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestState {
    /// The low-passed gyroscope [rad/s] and accelerometer [m/s²] (None before the first sample).
    pub gyr_lp_rad_s: Option<[f64; 3]>,
    pub acc_lp_m_s2: Option<[f64; 3]>,
    /// How long every test has passed [s].
    pub still_s: f64,
}

#[derive(Clone, Debug)]
pub struct RestDetector {
    gyr_lp: Lowpass1,
    acc_lp: Lowpass1,
    gyr_lp_rad_s: Vector3<f64>,
    still_s: f64,
    gyr_max_sq: f64,
    acc_max_sq: f64,
    rate_max_sq: f64,
    gravity_tol_m_s2: f64,
    min_s: f64,
}

impl RestDetector {
    pub fn new(p: &RestParams) -> Self {
        Self {
            gyr_lp: Lowpass1::new(p.tau_s),
            acc_lp: Lowpass1::new(p.tau_s),
            gyr_lp_rad_s: Vector3::zeros(),
            still_s: 0.0,
            gyr_max_sq: p.gyr_rad_s * p.gyr_rad_s,
            acc_max_sq: p.acc_m_s2 * p.acc_m_s2,
            rate_max_sq: p.gyr_max_rad_s * p.gyr_max_rad_s,
            gravity_tol_m_s2: p.gravity_tol_m_s2,
            min_s: p.min_s,
        }
    }

    /// Feeds one sample; returns whether the sensor is at rest.
    #[inline]
    pub fn update(&mut self, gyr_rad_s: &Vector3<f64>, acc_m_s2: &Vector3<f64>, dt_s: f64) -> bool {
        self.gyr_lp_rad_s = self.gyr_lp.update(gyr_rad_s, dt_s);
        let acc_lp = self.acc_lp.update(acc_m_s2, dt_s);
        let still = (gyr_rad_s - self.gyr_lp_rad_s).norm_squared() < self.gyr_max_sq
            && (acc_m_s2 - acc_lp).norm_squared() < self.acc_max_sq
            && gyr_rad_s.norm_squared() < self.rate_max_sq
            && (acc_m_s2.norm() - GRAVITY_M_S2).abs() < self.gravity_tol_m_s2;
        self.still_s = if still { self.still_s + dt_s } else { 0.0 };
        self.at_rest()
    }

    /// A sample without an accelerometer reading (clipped, or lost): the stillness so far ends,
    /// and the low-passes are left as they were (the reading would poison them).
    pub fn interrupt(&mut self) {
        self.still_s = 0.0;
    }

    pub fn at_rest(&self) -> bool {
        // Less a nanosecond: n samples of dt make n·dt in floating point either side of it.
        self.still_s >= self.min_s - 1e-9
    }

    pub fn state(&self) -> RestState {
        RestState { gyr_lp_rad_s: self.gyr_lp.value(), acc_lp_m_s2: self.acc_lp.value(), still_s: self.still_s }
    }

    pub fn set_state(&mut self, s: &RestState) {
        self.gyr_lp.set_value(s.gyr_lp_rad_s);
        self.acc_lp.set_value(s.acc_lp_m_s2);
        // `update` keeps the gyroscope's low-pass output beside it (zero before the first sample).
        self.gyr_lp_rad_s = s.gyr_lp_rad_s.map_or_else(Vector3::zeros, Vector3::from);
        self.still_s = s.still_s;
    }

    /// The low-passed gyroscope [rad/s]: at rest, the bias plus noise averaged over `tau_s`.
    pub fn gyr_lp_rad_s(&self) -> &Vector3<f64> {
        &self.gyr_lp_rad_s
    }
}

/// For a whole recording (offline): whether each sample lies in the middle of a rest, i.e. the
/// detector run forward is at rest `min_s / 2` after it, so the stillness spans `min_s / 2` on
/// either side. A sample whose accelerometer reading is not finite interrupts the rest.
pub fn rest_mask(p: &RestParams, t_us: &[i64], gyr_rad_s: &[Vector3<f64>], acc_m_s2: &[Vector3<f64>]) -> Vec<bool> {
    let n = t_us.len();
    let mut detector = RestDetector::new(p);
    let at_rest: Vec<bool> = (0..n)
        .map(|i| {
            let dt_s = if i > 0 { (t_us[i] - t_us[i - 1]) as f64 * 1e-6 } else { 0.0 };
            if acc_m_s2[i].iter().all(|v| v.is_finite()) {
                detector.update(&gyr_rad_s[i], &acc_m_s2[i], dt_s)
            } else {
                detector.interrupt();
                false
            }
        })
        .collect();
    let half_us = (0.5 * p.min_s * 1e6).round() as i64;
    let mut j = 0;
    (0..n)
        .map(|i| {
            while j < n && t_us[j] < t_us[i] + half_us {
                j += 1;
            }
            j < n && at_rest[j]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::hapsuit::HapsuitParams;

    #[test]
    fn rest_after_min_time_and_not_while_turning_slowly() {
        let p = HapsuitParams::default().rest();
        let dt = 0.01;
        let mut rest = RestDetector::new(&p);
        let bias = Vector3::new(0.02, -0.01, 0.03);
        let g = Vector3::new(0.0, 0.0, 9.81);
        let mut first_rest_s = None;
        for k in 0..300 {
            if rest.update(&bias, &g, dt) && first_rest_s.is_none() {
                first_rest_s = Some(k as f64 * dt);
            }
        }
        let t = first_rest_s.expect("never at rest");
        assert!((t - p.min_s).abs() < 0.02, "rest after {t} s");
        assert!((rest.gyr_lp_rad_s() - bias).norm() < 1e-12);
        // A constant 10 °/s turn about x: the gyroscope is steady, gravity turns in the sensor frame.
        let mut rest = RestDetector::new(&p);
        let w = 10f64.to_radians();
        for k in 0..1000 {
            let a = k as f64 * dt * w;
            let acc = Vector3::new(0.0, 9.81 * a.sin(), 9.81 * a.cos());
            assert!(!rest.update(&Vector3::new(w, 0.0, 0.0), &acc, dt), "at rest at step {k}");
        }
    }

    #[test]
    fn the_offline_mask_is_centred_on_the_rest_and_a_missing_reading_breaks_it() {
        // Still from 1.0 s to 2.0 s between two shakes, 100 Hz; one accelerometer reading lost at 1.5 s.
        let p = RestParams { tau_s: 0.05, gyr_rad_s: 0.2, acc_m_s2: 0.15, gyr_max_rad_s: 0.2, gravity_tol_m_s2: 0.15, min_s: 0.1 };
        let t_us: Vec<i64> = (0..300).map(|i| i * 10_000).collect();
        let shake = |i: i64| if (100..200).contains(&i) { 0.0 } else { 3.0 * ((i as f64) * 1.3).sin() };
        let gyr: Vec<Vector3<f64>> = (0..300).map(|i| Vector3::new(shake(i), 0.0, 0.0)).collect();
        let mut acc: Vec<Vector3<f64>> = (0..300).map(|i| Vector3::new(0.0, shake(i), 9.81)).collect();
        acc[150] = Vector3::repeat(f64::NAN);
        let mask = rest_mask(&p, &t_us, &gyr, &acc);
        let rest: Vec<usize> = (0..300).filter(|i| mask[*i]).collect();
        assert!(!rest.is_empty());
        // Inside the still stretch only, clear of its edges by half the window, and not across the lost reading.
        assert!(rest.iter().all(|i| (105..=195).contains(i) && (*i < 145 || *i > 150)), "{rest:?}");
        assert!(mask[120] && mask[180]);
    }
}
