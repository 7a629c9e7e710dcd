//! Known-answer tests of the estimators on synthetic motion.

use nalgebra::{UnitQuaternion, Vector3};

use super::*;
use crate::attitude::{PaperAttitude, PaperAttitudeParams};
use crate::frames::quat_from_wxyz;

/// The earth's field in NWU [µT]: 20 µT north, 40 µT down (dip 63°).
fn b_earth_ut() -> Vector3<f64> {
    Vector3::new(20.0, 0.0, -40.0)
}

/// Ideal readings of a sensor at `q_earth_sensor` turning at `w_rad_s` (sensor frame), at rest
/// otherwise, with a hard-iron offset.
fn readings(q: &UnitQuaternion<f64>, offset_ut: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let acc = q.inverse() * Vector3::new(0.0, 0.0, 9.81);
    let mag = q.inverse() * b_earth_ut() + offset_ut;
    (acc, mag)
}

#[test]
fn a_still_sensor_converges_to_gravity_and_north_from_a_wrong_start() {
    let q_true = UnitQuaternion::from_euler_angles(0.3, -0.5, 2.0);
    let (acc, mag) = readings(&q_true, &Vector3::zeros());
    // 90° off in heading and 40° in tilt.
    let q_wrong = UnitQuaternion::from_euler_angles(0.3 + 0.7, -0.5, 2.0 + 1.57);
    let mut f = PaperAttitude::new(PaperAttitudeParams::default(), q_wrong);
    let dt = 0.01;
    for _ in 0..(120.0 / dt) as usize {
        f.update(&Vector3::zeros(), &acc, Some(&mag), dt);
    }
    // At the optimum the normalised step of eq. (5) still moves by γμ = β·Δt in whatever
    // direction rounding gives the gradient: the paper's filter settles within ~2β·Δt rad.
    let tol = 4.0 * PaperAttitudeParams::default().beta_rad_s * dt;
    let q = f.orientation();
    assert!((q * acc.normalize() - Vector3::z()).norm() < tol, "gravity not up");
    let north = q * mag;
    assert!(north.y.abs() < tol * north.norm(), "field not in the north-up plane: {north}");
    assert!(north.x > 0.0);
    assert!(q.angle_to(&q_true) < tol, "{}", q.angle_to(&q_true));
}

#[test]
fn the_estimator_starts_at_the_first_samples_orientation() {
    let q_true = UnitQuaternion::from_euler_angles(-1.0, 0.4, -2.5);
    let (acc, mag) = readings(&q_true, &Vector3::zeros());
    let mut e = build(Method::Paper, &Params::new()).unwrap();
    let dt = 0.01;
    let tol = 4.0 * PaperAttitudeParams::default().beta_rad_s * dt; // see the test above
    e.update(&Vector3::zeros(), &acc, Some(&mag), dt);
    assert!(e.orientation().angle_to(&q_true) < tol);
    // 6-axis: inclination right, and it stays right.
    let mut e6 = build(Method::Paper, &Params::new()).unwrap();
    for _ in 0..500 {
        e6.update(&Vector3::zeros(), &acc, None, dt);
    }
    assert!((e6.orientation() * acc.normalize() - Vector3::z()).norm() < tol);
}

/// A wandering rotation: the sensor turns about all axes at 1–3 rad/s.
fn rate_at(t: f64) -> Vector3<f64> {
    Vector3::new(2.0 * (0.7 * t).sin(), 1.5 * (0.31 * t).cos(), 1.0 + 0.5 * (1.3 * t).sin())
}

#[test]
fn learns_a_30_ut_hard_iron_offset_while_turning_and_keeps_it_while_still() {
    let offset = Vector3::new(-10.0, 25.0, 13.2); // 29.98 µT
    let rate_hz = 200.0;
    let dt = 1.0 / rate_hz;
    for gated in [false, true] {
        let mut e = build(Method::Paper, &Params::new().with("mag_cal_gated", gated)).unwrap();
        let mut q = UnitQuaternion::from_euler_angles(0.2, 0.1, 0.5);
        let mut t = 0.0;
        while t < 30.0 {
            let w = rate_at(t);
            let (acc, mag) = readings(&q, &offset);
            e.update(&w, &acc, Some(&mag), dt);
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            t += dt;
        }
        let cal = e.diagnostics().mag_cal.unwrap();
        let err = (Vector3::from(cal.offset_ut) - offset).norm();
        assert!(err < 0.5, "gated {gated}: offset error after 30 s: {err} µT");
        assert!(cal.converged);
        // Still for a minute, the gyroscope showing a 0.05 rad/s offset: eq. (15) as printed
        // keeps learning from the one point of the sphere, which is on it, so the estimate stays;
        // the gated law learns nothing. The orientation settles on the truth (heading from the
        // calibrated field).
        let before = Vector3::from(cal.offset_ut);
        let (acc, mag) = readings(&q, &offset);
        for _ in 0..(60.0 * rate_hz) as usize {
            e.update(&Vector3::new(0.03, -0.04, 0.0), &acc, Some(&mag), dt);
        }
        let after = e.diagnostics().mag_cal.unwrap();
        let moved = (Vector3::from(after.offset_ut) - before).norm();
        if gated {
            assert_eq!(moved, 0.0);
            assert!(after.skipped_slow as f64 >= 60.0 * rate_hz);
        } else {
            assert!(moved < 0.2 && after.skipped_slow == 0, "{moved} µT, {} skipped", after.skipped_slow);
        }
        assert!(e.orientation().angle_to(&q).to_degrees() < 3.0, "{}", e.orientation().angle_to(&q).to_degrees());
    }
}

#[test]
fn batch_computes_exactly_what_online_computes() {
    let n = 3000;
    let dt = 1.0 / 285.714;
    let mut gyr = Vec::with_capacity(n);
    let mut acc = Vec::with_capacity(n);
    let mut mag = Vec::with_capacity(n);
    let mut q = UnitQuaternion::identity();
    for i in 0..n {
        let w = rate_at(i as f64 * dt);
        let (a, m) = readings(&q, &Vector3::new(5.0, -3.0, 8.0));
        gyr.push(w.into());
        acc.push(a.into());
        mag.push(m.into());
        q *= UnitQuaternion::from_scaled_axis(w * dt);
    }
    let mut out = vec![[0.0; 4]; n];
    let mut batch = build(Method::Paper, &Params::new()).unwrap();
    batch.update_batch(&BatchInput { gyr_rad_s: &gyr, acc_m_s2: &acc, mag_ut: Some(&mag), dt_s: dt }, &mut out).unwrap();
    let mut online = build(Method::Paper, &Params::new()).unwrap();
    for i in 0..n {
        online.update(&gyr[i].into(), &acc[i].into(), Some(&mag[i].into()), dt);
        assert_eq!(crate::frames::quat_to_wxyz(&online.orientation()), out[i], "sample {i}");
    }
    assert_eq!(batch.diagnostics(), online.diagnostics());
    // It tracked the motion.
    assert!(quat_from_wxyz(out[n - 1]).angle_to(&q).to_degrees() < 5.0);
}

#[test]
fn batch_refuses_mismatched_lengths_and_bad_time_steps() {
    let g = [[0.0, 0.0, 0.0]; 3];
    let a = [[0.0, 0.0, 9.8]; 2];
    let mut out = [[0.0; 4]; 3];
    let mut e = build(Method::Paper, &Params::new()).unwrap();
    let err = e.update_batch(&BatchInput { gyr_rad_s: &g, acc_m_s2: &a, mag_ut: None, dt_s: 0.01 }, &mut out).unwrap_err();
    assert!(err.to_string().contains("accelerometer has 2 samples, expected 3"), "{err}");
    let err = e.update_batch(&BatchInput { gyr_rad_s: &g, acc_m_s2: &g, mag_ut: None, dt_s: 0.0 }, &mut out).unwrap_err();
    assert!(matches!(err, OrientationError::BadTimeStep(_)));
}

#[test]
fn rejected_inputs_are_counted_and_do_not_poison_the_state() {
    let mut e = build(Method::Paper, &Params::new()).unwrap();
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    e.update(&Vector3::zeros(), &Vector3::new(0.0, 0.0, 9.8), Some(&nan), 0.01);
    e.update(&Vector3::zeros(), &Vector3::zeros(), Some(&Vector3::new(20.0, 0.0, -40.0)), 0.01);
    let d = e.diagnostics();
    assert_eq!((d.samples, d.mag_rejected, d.acc_rejected), (2, 1, 1));
    assert!(d.mag_cal.unwrap().offset_ut.iter().all(|v| v.is_finite()));
    assert!(e.orientation().coords.iter().all(|v| v.is_finite()));
}

#[test]
fn every_method_holds_a_set_orientation_and_resets_to_a_new_estimator() {
    // A still sensor at q_true: set there, an estimator stays there (no start-up from the first
    // sample turns it); after `reset` it starts from its next sample, as a new one does.
    let q_true = UnitQuaternion::from_euler_angles(0.4, -0.2, 1.1);
    let (acc, mag) = readings(&q_true, &Vector3::zeros());
    for m in Method::ALL {
        let mut e = build(*m, &Params::new().with(m.mag_cal_switch(), false)).unwrap();
        e.set_orientation(&q_true);
        assert!(e.orientation().angle_to(&q_true) < 1e-12, "{m:?}");
        for _ in 0..200 {
            e.update(&Vector3::zeros(), &acc, Some(&mag), 0.01);
        }
        assert!(e.orientation().angle_to(&q_true) < 1e-3, "{m:?}: {}", e.orientation().angle_to(&q_true));
        e.reset();
        let mut fresh = build(*m, &Params::new().with(m.mag_cal_switch(), false)).unwrap();
        let q_other = UnitQuaternion::from_euler_angles(-0.3, 0.5, -2.0);
        let (acc2, mag2) = readings(&q_other, &Vector3::zeros());
        e.update(&Vector3::zeros(), &acc2, Some(&mag2), 0.01);
        fresh.update(&Vector3::zeros(), &acc2, Some(&mag2), 0.01);
        assert!(e.orientation().angle_to(&fresh.orientation()) < 1e-12, "{m:?}");
        assert!(e.orientation().angle_to(&q_other) < 0.01, "{m:?}");
        assert_eq!(e.diagnostics().samples, 1);
    }
}
