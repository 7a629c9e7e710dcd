//! One IMU's online estimate: its samples, as they arrive, through the core's orientation
//! estimator (magnetometer calibration and attitude filter of the chosen method), each sample's
//! board time mapped onto the pipeline clock. Keeps the newest two estimates for the body solver's
//! interpolation, tells whether the sensor is still (the core's rest detector, for the live
//! calibration), and flags a disturbed magnetic field.

use hapsuit_core::attitude::hapsuit::rest::{RestDetector, RestParams};
use hapsuit_core::orientation::{Estimator, OrientationEstimator};
use hapsuit_proto::{AccelRange, GyroRange, ImuSample, ImuSettings};
use nalgebra::{UnitQuaternion, Vector3};

/// The local field's magnitude is taken as undisturbed within these bounds [µT] (the earth's
/// field is 25..65 µT everywhere).
pub const MAG_UNDISTURBED_UT: (f64, f64) = (20.0, 70.0);
/// Samples lost across a gap up to this long are bridged [s]: the rotation over it integrated
/// from the rates either side (trapezoid). A longer gap is a board that was away: its rotation
/// is not integrated (one period's step at the new rate). Either way the estimator is told the
/// rotation is uncertain (a method that can tell checks it against the next magnetometer
/// reading, and recovers from its references if it was lost). (Cutting a 200 ms burst's gap to
/// 100 ms, as before, dropped half the rotation across it: 5.7° at 1 rad/s, which the heading's
/// τ_mag = 15 s took that long to undo.)
const MAX_BRIDGED_S: f64 = 0.5;
/// A step longer than this many of the board's periods lost samples.
const LOST_SAMPLE_STEPS: f64 = 1.5;
/// The step before the first two samples tell the board's period [s] (the suit's 100 Hz).
const FIRST_STEP_S: f64 = 0.01;

/// One timed estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Pipeline clock [µs].
    pub t_us: i64,
    pub q_earth_sensor: UnitQuaternion<f64>,
}

/// One sensor's filter and its newest estimates.
#[derive(Debug, Clone)]
pub struct SensorFilter {
    estimator: Estimator,
    /// Board time of the newest sample taken [µs] (samples repeat across packets' windows).
    last_board_us: Option<u64>,
    /// Its gyroscope reading [rad/s], for bridging a gap.
    last_gyr_rad_s: Vector3<f64>,
    /// The board's sample period: the shortest step seen [s].
    period_s: f64,
    pub previous: Option<Estimate>,
    pub newest: Option<Estimate>,
    /// The sensor is still as of the newest sample (the calibration's stillness test).
    pub still: bool,
    rest: RestDetector,
    /// The newest magnetometer reading was overflowing or out of [`MAG_UNDISTURBED_UT`].
    pub mag_disturbed: bool,
    pub mag_norm_ut: Option<f64>,
    pub samples: u64,
    /// The device's full scales the estimator was last told (the packets state them).
    full_scale: Option<(GyroRange, AccelRange)>,
}

impl SensorFilter {
    /// A sensor's filter, `still` by the rest detector of `still` (`LiveCalibrationParams::still`).
    pub fn new(estimator: Estimator, still: &RestParams) -> Self {
        Self {
            estimator,
            last_board_us: None,
            last_gyr_rad_s: Vector3::zeros(),
            period_s: f64::INFINITY,
            previous: None,
            newest: None,
            still: false,
            rest: RestDetector::new(still),
            mag_disturbed: false,
            mag_norm_ut: None,
            samples: 0,
            full_scale: None,
        }
    }

    /// The board's ranges as its packet states them: a reading at full scale is clipped, which
    /// the estimator treats as a rotation it does not know (issue 13, item 3); told to it when
    /// they change, before the packet's samples are fed.
    pub fn set_full_scale(&mut self, settings: &ImuSettings) {
        let ranges = (settings.gyro_range, settings.accel_range);
        if self.full_scale != Some(ranges) {
            self.full_scale = Some(ranges);
            self.estimator.set_full_scale(settings.gyro_range.range_rad_s(), settings.accel_range.range_m_s2());
        }
    }

    /// Feeds one sample stamped `host_t_us` on the pipeline clock. Samples at or before the
    /// newest one taken (the overlapping windows, late packets) are skipped: returns whether it
    /// was used.
    pub fn feed(&mut self, sample: &ImuSample, host_t_us: i64) -> bool {
        if self.last_board_us.is_some_and(|t| sample.t_us <= t) {
            return false;
        }
        let gyr = Vector3::from(sample.gyr_rad_s);
        // The step and the rate over it.
        let (dt_s, step_gyr_rad_s) = match self.last_board_us {
            None => (FIRST_STEP_S, gyr),
            Some(t) => {
                let dt_s = (sample.t_us - t) as f64 * 1e-6;
                let period_s = self.period_s.min(dt_s);
                if dt_s <= LOST_SAMPLE_STEPS * period_s {
                    self.period_s = period_s;
                    (dt_s, gyr)
                } else {
                    self.estimator.rotation_uncertain();
                    if dt_s <= MAX_BRIDGED_S {
                        (dt_s, 0.5 * (self.last_gyr_rad_s + gyr))
                    } else {
                        (if self.period_s.is_finite() { self.period_s } else { FIRST_STEP_S }, gyr)
                    }
                }
            }
        };
        self.last_board_us = Some(sample.t_us);
        self.last_gyr_rad_s = gyr;
        let acc = Vector3::from(sample.acc_m_s2);
        let mag = sample.mag_ut.map(Vector3::from);
        self.estimator.update(&step_gyr_rad_s, &acc, mag.as_ref(), dt_s);
        // Stillness is judged on the sample's own rate, not the bridged one.
        self.still = if acc.iter().all(|v| v.is_finite()) {
            self.rest.update(&gyr, &acc, dt_s)
        } else {
            self.rest.interrupt();
            false
        };
        if sample.mag_overflow {
            self.mag_disturbed = true;
            self.mag_norm_ut = None;
        } else if let Some(m) = mag {
            let n = m.norm();
            self.mag_norm_ut = Some(n);
            self.mag_disturbed = !(MAG_UNDISTURBED_UT.0..=MAG_UNDISTURBED_UT.1).contains(&n);
        }
        self.previous = self.newest;
        self.newest = Some(Estimate { t_us: host_t_us, q_earth_sensor: self.estimator.orientation() });
        self.samples += 1;
        true
    }

    /// Forget the stream (a board restarted): the next sample starts over, and so does stillness.
    pub fn restart(&mut self) {
        self.last_board_us = None;
        self.rest.interrupt();
        self.still = false;
        self.period_s = f64::INFINITY;
    }

    /// The estimator, for its diagnostics (the wizard's magnetometer calibration progress).
    pub fn estimator(&self) -> &Estimator {
        &self.estimator
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::calibrate::LiveCalibrationParams;
    use hapsuit_core::orientation::{build, Method, Params};

    fn filter() -> SensorFilter {
        SensorFilter::new(build(Method::Hapsuit, &Params::new()).unwrap(), &LiveCalibrationParams::still_default())
    }

    fn sample(t_us: u64, mag_ut: Option<[f64; 3]>) -> ImuSample {
        ImuSample { t_us, gyr_rad_s: [0.0, 0.0, 0.5], acc_m_s2: [0.0, 0.0, 9.81], mag_ut, temp_c: 20.0, mag_overflow: false }
    }

    /// Two samples at 250 °/s: clipped on a ±250 °/s board (the filter's recovery starts), a
    /// rate like any other on a ±2000 °/s one.
    #[test]
    fn the_packets_full_scale_decides_what_is_clipped() {
        let unknown = |gyro_range: GyroRange| {
            let mut f = filter();
            f.set_full_scale(&ImuSettings { gyro_range, ..ImuSettings::default() });
            let rate = GyroRange::Dps250.range_rad_s();
            for k in 0..3u64 {
                let s = ImuSample { gyr_rad_s: [rate, 0.0, 0.0], ..sample(1_000 + 10_000 * k, None) };
                assert!(f.feed(&s, k as i64));
            }
            f.estimator().diagnostics().hapsuit.expect("hapsuit's counts").rotation_unknown
        };
        assert!(unknown(GyroRange::Dps250) >= 1);
        assert_eq!(unknown(GyroRange::Dps2000), 0);
    }

    #[test]
    fn repeated_samples_are_skipped_and_the_field_is_watched() {
        let mut f = filter();
        assert!(f.feed(&sample(1_000, Some([20.0, 0.0, -40.0])), 5));
        assert!(!f.mag_disturbed);
        assert!(!f.feed(&sample(1_000, None), 6));
        assert!(!f.feed(&sample(900, None), 6));
        assert!(f.feed(&sample(11_000, Some([200.0, 0.0, 0.0])), 15));
        assert!(f.mag_disturbed);
        assert_eq!(f.samples, 2);
        assert_eq!(f.previous.unwrap().t_us, 5);
        assert_eq!(f.newest.unwrap().t_us, 15);
        assert!(!f.still, "turning at 0.5 rad/s");
        f.restart();
        assert!(f.feed(&sample(10, None), 20));
    }

    /// Still by the core's rest detector (`LiveCalibrationParams::still_default`): a sensor at
    /// rest (its bias only) from its 10th sample (0.1 s) on, one turning steadily at 0.2 rad/s
    /// never (the rate's own limit, 0.15 rad/s: the low-pass tests alone would pass it), and a
    /// restart starts the stillness over.
    #[test]
    fn stillness_is_the_core_rest_detector_s() {
        let run = |f: &mut SensorFilter, gyr_rad_s: [f64; 3], t0_us: u64| -> Vec<bool> {
            (0..30).map(|k| f.feed(&ImuSample { gyr_rad_s, ..sample(t0_us + 10_000 * k, None) }, 0) && f.still).collect()
        };
        let mut f = filter();
        let bias = [0.02, -0.01, 0.03];
        assert_eq!(run(&mut f, bias, 1_000).iter().position(|s| *s), Some(9));
        f.restart();
        assert_eq!(run(&mut f, bias, 10).iter().position(|s| *s), Some(9), "after a restart");
        assert!(run(&mut filter(), [0.0, 0.0, 0.2], 1_000).iter().all(|s| !s));
    }

    /// Turning at 1 rad/s about the vertical, the samples of a 200 ms loss burst lost (the
    /// window's resent samples do not reach across it): the rotation over the gap is bridged, the
    /// heading right after it the same as without the gap. (Cut to 100 ms as before: 5.7° behind.)
    #[test]
    fn the_rotation_across_lost_samples_is_bridged_not_cut() {
        let rate_rad_s = 1.0;
        let heading_deg = |lost: std::ops::Range<u64>| {
            let mut f = filter();
            for k in (0..150u64).filter(|k| !lost.contains(k)) {
                let s = ImuSample { gyr_rad_s: [0.0, 0.0, rate_rad_s], acc_m_s2: [0.0, 0.0, 9.81], ..sample(10_000 * k, None) };
                assert!(f.feed(&s, 10_000 * k as i64));
            }
            // The sensor's x axis in the earth frame, about the vertical.
            let x = f.newest.unwrap().q_earth_sensor * Vector3::x();
            x.y.atan2(x.x).to_degrees()
        };
        let whole = heading_deg(0..0);
        let bridged = heading_deg(100..120);
        // 1.5 s at 1 rad/s (the first sample's step included): 85.9°.
        assert!((whole - 1.5f64.to_degrees()).abs() < 1.0, "{whole}°");
        assert!((bridged - whole).abs() < 0.1, "after the gap {bridged}°, without it {whole}°");
    }
}
