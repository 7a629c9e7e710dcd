//! The best magnetometer calibration progress each sensor has reached, for the calibration
//! wizard: the progress itself is the estimator's diagnostic
//! (`hapsuit_core::orientation::Estimator::mag_cal_progress`); the turning it reads falls again
//! when a sensor stops turning, so this keeps each sensor's best.

use super::sensor::SensorFilter;

/// The best magnetometer calibration progress each sensor (indexed as `Segment::ALL`) reached.
#[derive(Debug, Clone, Default)]
pub struct MagcalProgress {
    best: [Option<f64>; 7],
}

impl MagcalProgress {
    /// Takes in the sensors' present progress; returns the best so far of each.
    pub fn update(&mut self, sensors: &[SensorFilter; 7]) -> [Option<f64>; 7] {
        for (best, s) in self.best.iter_mut().zip(sensors) {
            if let Some(p) = s.estimator().mag_cal_progress() {
                *best = Some(best.map_or(p, |b| b.max(p)));
            }
        }
        self.best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::calibrate::LiveCalibrationParams;
    use hapsuit_core::orientation::{build, Method, Params};
    use nalgebra::{UnitQuaternion, Vector3};

    #[test]
    fn the_sensors_keep_their_best_progress() {
        use hapsuit_proto::ImuSample;
        let est = build(Method::Hapsuit, &Params::new()).unwrap();
        let mut sensors: [SensorFilter; 7] = std::array::from_fn(|_| {
            SensorFilter::new(est.clone(), &LiveCalibrationParams::still_default())
        });
        sensors[1] = SensorFilter::new(
            build(
                Method::Hapsuit,
                &Params::new().with("hard_iron_enabled", false),
            )
            .unwrap(),
            &LiveCalibrationParams::still_default(),
        );
        let mut progress = MagcalProgress::default();
        let start = progress.update(&sensors);
        assert_eq!(start[1], None);
        assert!(
            start.iter().flatten().all(|p| *p == 0.0),
            "no filter has seen a reading: {start:?}"
        );
        // Sensor 0 turns for 20 s, then holds still for 60 s; sensor 1 has no hard-iron calibration.
        let (b_earth_ut, g) = (Vector3::new(20.0, 0.0, -40.0), Vector3::new(0.0, 0.0, 9.81));
        let mut q = UnitQuaternion::identity();
        let (mut seen_max, mut best) = (0.0_f64, [None; 7]);
        for k in 0..8000u64 {
            let t = k as f64 * 0.01;
            let w = if t < 20.0 {
                Vector3::new(1.5 * (0.7 * t).sin(), 1.2 * (0.3 * t).cos(), 0.9)
            } else {
                Vector3::zeros()
            };
            q *= UnitQuaternion::from_scaled_axis(w * 0.01);
            let sample = ImuSample {
                t_us: 10_000 * (k + 1),
                gyr_rad_s: w.into(),
                acc_m_s2: q.inverse_transform_vector(&g).into(),
                mag_ut: Some(
                    (q.inverse_transform_vector(&b_earth_ut) + Vector3::new(30.0, -12.0, 8.0))
                        .into(),
                ),
                temp_c: 20.0,
                mag_overflow: false,
            };
            for s in sensors.iter_mut().take(2) {
                s.feed(&sample, k as i64);
            }
            seen_max = seen_max.max(sensors[0].estimator().mag_cal_progress().unwrap());
            if k % 10 == 0 {
                best = progress.update(&sensors);
            }
        }
        let now = sensors[0].estimator().mag_cal_progress().unwrap();
        assert!(
            best[0].unwrap() > 0.9 && best[0].unwrap() <= seen_max,
            "{best:?} {seen_max}"
        );
        assert!(
            now < best[0].unwrap(),
            "still for a minute: the turning within the memory fell ({now})"
        );
        assert_eq!(best[1], None);
        assert!(
            best[2..].iter().all(|p| *p == Some(0.0)),
            "sensors without readings: {best:?}"
        );
    }
}
