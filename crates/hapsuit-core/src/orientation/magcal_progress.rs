//! How far an estimator's magnetometer calibration has got, 0 to 1 (the live calibration
//! wizard's bar): a diagnostic of the estimator, as each method decides convergence.
//! - paper (eqs. (9)–(15)): the Kalman filter's offset covariance P, from the prior σ₀ down to
//!   the converged σ_c, on a log scale (P shrinks geometrically with informative readings):
//!   progress = ln(σ₀/σ)/ln(σ₀/σ_c), σ = the largest offset component's standard deviation;
//!   1 only once the filter says it converged (which also checks the implied field strength).
//! - hapsuit: 1 once the hard-iron calibration has learned an offset (`HardIron::learned`, the
//!   first learning of `hard_iron_from_power_on`, which a torso reaches too: it turns round and
//!   bends, but never tips over, so its turning about all axes would stay at a few per cent).
//!   Until then, and without the first learning, the sensor's turning so far, the smallest
//!   eigenvalue of I − M̄ᵀM̄, against the turning after which offset and field are fitted
//!   together (`hard_iron_excitation_min`); below 1 while the first learning waits for its fit.
//!   That turning is within the fit's memory and falls again when the sensor stops turning, but
//!   what was learned stays: the runtime's `MagcalProgress` keeps the best each sensor reached.

use super::Estimator;

impl Estimator {
    /// Progress of the magnetometer calibration in [0, 1]; None when it has none (off).
    pub fn mag_cal_progress(&self) -> Option<f64> {
        match self {
            Estimator::Paper(e) => {
                let cal = e.mag_cal()?;
                if cal.converged() {
                    return Some(1.0);
                }
                if cal.updates() == 0 {
                    return Some(0.0);
                }
                let (_, p) = cal.estimate();
                let sigma_ut = p[(0, 0)].max(p[(1, 1)]).max(p[(2, 2)]).max(0.0).sqrt();
                let (prior, done) = (cal.params().offset_prior_ut, cal.params().converged_ut);
                Some(((prior / sigma_ut).ln() / (prior / done).ln()).clamp(0.0, 0.99))
            }
            Estimator::Hapsuit(f) => {
                let p = f.params();
                if !(p.hard_iron_enabled && p.mag_enabled) {
                    return None;
                }
                let hard_iron = f.hard_iron();
                if hard_iron.learned() {
                    return Some(1.0);
                }
                let turned = (hard_iron.excitation() / p.hard_iron_excitation_min).clamp(0.0, 1.0);
                // From power-on, only the first learning's accepted fit completes the calibration.
                Some(if p.hard_iron_from_power_on {
                    turned.min(0.99)
                } else {
                    turned
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::orientation::{build, Estimator, Method, OrientationEstimator, Params};
    use nalgebra::{UnitQuaternion, Vector3};

    /// Feeds `seconds` of a sensor at 100 Hz with a 30 µT hard-iron offset, turning about a
    /// wandering axis at ~1.5 rad/s (or still); returns the best progress so far every second.
    fn progress(method: Method, params: Params, seconds: usize, turning: bool) -> Vec<Option<f64>> {
        let mut est = build(method, &params).unwrap();
        let b_earth_ut = Vector3::new(20.0, 0.0, -40.0);
        let offset_ut = Vector3::new(30.0, -12.0, 8.0);
        let g = Vector3::new(0.0, 0.0, 9.81);
        let mut q = UnitQuaternion::identity();
        let mut out = vec![];
        let mut best: Option<f64> = None;
        for k in 0..seconds * 100 {
            let t = k as f64 * 0.01;
            let w = if turning {
                Vector3::new(1.5 * (0.7 * t).sin(), 1.2 * (0.3 * t).cos(), 0.9)
            } else {
                Vector3::zeros()
            };
            q *= UnitQuaternion::from_scaled_axis(w * 0.01);
            let mag = q.inverse_transform_vector(&b_earth_ut) + offset_ut;
            est.update(&w, &q.inverse_transform_vector(&g), Some(&mag), 0.01);
            if let Some(p) = est.mag_cal_progress() {
                best = Some(best.map_or(p, |b| b.max(p)));
            }
            if k % 100 == 99 {
                out.push(best);
            }
        }
        out
    }

    #[test]
    fn progress_rises_to_one_while_turning_and_stays_at_zero_at_rest() {
        for method in [Method::Paper, Method::Hapsuit] {
            // The paper method with its gated option (ours): eq. (15) as printed (issue 13) lets
            // a still sensor's readings shrink P, and its R, far below a reading's variance,
            // claims convergence within a second of turning.
            let params = if method == Method::Paper {
                Params::new().with("mag_cal_gated", true)
            } else {
                Params::new()
            };
            let still = progress(method, params.clone(), 5, false);
            assert!(
                still.iter().all(|p| p.unwrap() < 1e-9),
                "{method:?} still: {still:?}"
            );
            let turning = progress(method, params, 40, true);
            let p: Vec<f64> = turning.iter().map(|p| p.unwrap()).collect();
            assert!(p[0] < 1.0, "{method:?} done after 1 s: {p:?}");
            assert_eq!(*p.last().unwrap(), 1.0, "{method:?} never done: {p:?}");
        }
        // The paper's filter reaches 1 exactly when it reports convergence.
        let mut est = build(Method::Paper, &Params::new()).unwrap();
        assert_eq!(est.mag_cal_progress(), Some(0.0));
        est.update(
            &Vector3::new(1.0, 0.0, 0.0),
            &Vector3::new(0.0, 0.0, 9.81),
            Some(&Vector3::new(20.0, 0.0, -40.0)),
            0.01,
        );
        let Estimator::Paper(e) = &est else {
            unreachable!()
        };
        assert!(!e.mag_cal().unwrap().converged());
        assert!(est.mag_cal_progress().unwrap() < 1.0);
    }

    /// A torso's motion (`hard_iron_from_power_on`, as in the live pipeline): it turns round
    /// and bends forward and sideways, but never tips over, so the sensor's turning about all
    /// axes stays well short of `hard_iron_excitation_min`; the first learning finds the offset
    /// all the same, and the bar is full exactly once it has.
    #[test]
    fn a_torso_that_never_tips_over_completes_once_its_offset_is_learned() {
        let params = Params::new().with("hard_iron_from_power_on", true);
        let mut est = build(Method::Hapsuit, &params).unwrap();
        let (b_earth_ut, offset_ut, g) = (
            Vector3::new(20.0, 0.0, -40.0),
            Vector3::new(-28.0, 17.0, 22.0),
            Vector3::new(0.0, 0.0, 9.81),
        );
        let (mut learned_at, mut before, mut turned_max) = (None, vec![], 0.0_f64);
        for k in 0..6000 {
            let t = k as f64 * 0.01;
            // Yaw swinging ±80°, leaning up to 11° forward and 6° sideways.
            let q = UnitQuaternion::from_euler_angles(
                0.1 * (0.9 * t).sin(),
                0.2 * (0.5 * t).sin().abs(),
                1.4 * (0.3 * t).sin(),
            );
            let q_next = UnitQuaternion::from_euler_angles(
                0.1 * (0.9 * (t + 0.01)).sin(),
                0.2 * (0.5 * (t + 0.01)).sin().abs(),
                1.4 * (0.3 * (t + 0.01)).sin(),
            );
            let w = (q.inverse() * q_next).scaled_axis() / 0.01;
            est.update(
                &w,
                &q.inverse_transform_vector(&g),
                Some(&(q.inverse_transform_vector(&b_earth_ut) + offset_ut)),
                0.01,
            );
            let Estimator::Hapsuit(f) = &est else {
                unreachable!()
            };
            let p = est.mag_cal_progress().unwrap();
            assert_eq!(p == 1.0, f.hard_iron().learned(), "at {t} s: progress {p}");
            turned_max =
                turned_max.max(f.hard_iron().excitation() / f.params().hard_iron_excitation_min);
            match learned_at {
                None if p == 1.0 => learned_at = Some(t),
                None => before.push(p),
                Some(_) => {}
            }
        }
        let at = learned_at.expect("the torso's offset was never learned");
        assert!(
            at < 40.0 && !before.is_empty() && before.iter().all(|p| *p < 1.0),
            "learned at {at} s"
        );
        // The turning alone would never have filled the bar.
        assert!(
            turned_max < 0.5,
            "the torso turned about all axes ({turned_max})"
        );
    }

    #[test]
    fn a_method_without_magnetometer_calibration_has_no_progress() {
        assert_eq!(
            progress(Method::Paper, Params::new().with("mag_cal", false), 1, true),
            vec![None]
        );
        assert_eq!(
            progress(
                Method::Hapsuit,
                Params::new().with("hard_iron_enabled", false),
                1,
                true
            ),
            vec![None]
        );
    }
}
