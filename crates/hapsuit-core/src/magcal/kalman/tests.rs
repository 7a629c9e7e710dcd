use super::*;
use nalgebra::UnitQuaternion;

/// Readings of a 45 µT field plus `offset` while the sensor turns about a wandering axis.
fn turning_readings(offset: Vector3<f64>, seconds: f64, rate_hz: f64) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let b_earth = Vector3::new(20.0, 0.0, -40.3);
    let dt = 1.0 / rate_hz;
    let mut q = UnitQuaternion::identity();
    let mut out = Vec::new();
    let mut t: f64 = 0.0;
    // A deterministic pseudo-noise, ±0.3 µT per axis.
    let mut seed: u64 = 12345;
    let mut noise = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.6
    };
    while t < seconds {
        let w = Vector3::new((0.7 * t).sin() * 2.0, (0.3 * t).cos() * 1.5, 1.0);
        q *= UnitQuaternion::from_scaled_axis(w * dt);
        let m = q.inverse() * b_earth + offset + Vector3::new(noise(), noise(), noise());
        out.push((m, w));
        t += dt;
    }
    out
}

#[test]
fn learns_a_30_ut_offset_within_half_a_microtesla_in_30_s() {
    let offset: Vector3<f64> = Vector3::new(20.0, -20.0, 10.0); // ‖c‖ = 30 µT
    assert!((offset.norm() - 30.0).abs() < 0.05);
    for rate_law in [RateLaw::Paper, RateLaw::Gated] {
        let mut cal = HardIronKalman::new(MagCalParams { rate_law, ..MagCalParams::default() });
        for (m, w) in turning_readings(offset, 30.0, 100.0) {
            cal.update(&m, &w, 0.01);
        }
        let err = (cal.offset_ut() - offset).norm();
        assert!(err < 0.5, "{rate_law:?}: offset error {err} µT");
        assert!(cal.converged());
        assert!((cal.field_strength_ut() - 45.0).abs() < 0.5, "{rate_law:?}: {}", cal.field_strength_ut());
    }
}

#[test]
fn eq_15_as_printed_r_is_one_over_the_rate_below_l_and_one_over_l_above() {
    let cal = HardIronKalman::new(MagCalParams::default());
    let l = MagCalParams::default().min_rate_rad_s;
    let y = 50.0 * 50.0;
    let r = |w: f64| cal.measurement_noise(y, &Vector3::new(0.6 * w, 0.0, -0.8 * w));
    assert_eq!(r(0.05), Some(1.0 / 0.05));
    assert_eq!(r(0.5 * l), Some(2.0 / l));
    assert_eq!(r(l), Some(1.0 / l));
    assert_eq!(r(3.0), Some(1.0 / l));
    assert_eq!(r(0.0), None, "R = ∞ at ω = 0");
    // The gated law: nothing below l, and R keeps falling above it, with the ‖m‖² factor.
    let gated = HardIronKalman::new(MagCalParams { rate_law: RateLaw::Gated, ..MagCalParams::default() });
    let rg = |w: f64| gated.measurement_noise(y, &Vector3::new(0.0, w, 0.0));
    assert_eq!(rg(0.5 * l), None);
    assert_eq!(rg(2.0), Some(4.0 * y / 2.0));
    assert_eq!(rg(4.0), Some(4.0 * y / 4.0));
}

/// `f` and the ulps around it.
fn around(f: f64) -> impl Iterator<Item = f64> {
    (-40i64..=40).map(move |k| f64::from_bits((f.to_bits() as i64 + k).max(0) as u64))
}

#[test]
fn the_thresholds_decide_as_the_square_roots_do_to_the_bit() {
    // Eq. (15)'s R and the convergence test's field range without their roots (`Thresholds`)
    // against the roots themselves, at and a few ulps around each bound, for bounds whose
    // squares round up, round down and are exact (and l = 0).
    for l in [0.2, 0.1, 1.0 / 3.0, 0.7, 1e-3, 2.0, 0.0, 1e-200, 1e200] {
        let cal = HardIronKalman::new(MagCalParams { min_rate_rad_s: l, ..MagCalParams::default() });
        for w2 in around(l * l).chain([0.0, f64::MIN_POSITIVE, 1e-300, 1e300, f64::INFINITY]) {
            let printed = (w2 > 0.0).then(|| 1.0 / w2.sqrt().min(l));
            let got = cal.noise_at_rate2(2500.0, w2);
            assert_eq!(got.map(f64::to_bits), printed.map(f64::to_bits), "l = {l}, ‖ω‖² = {w2:e}");
        }
    }
    for (lo, hi) in [(22.0, 67.0), (0.1, 1.0 / 3.0), (1.1, 1e200), (1e-200, 2.0), (0.0, f64::INFINITY), (30.0, 20.0)] {
        let mut cal = HardIronKalman::new(MagCalParams { field_min_ut: lo, field_max_ut: hi, ..MagCalParams::default() });
        cal.start(2500.0);
        cal.p = [0.0; 10];
        for f2 in around(lo * lo).chain(around(hi * hi)).chain([0.0, f64::MIN_POSITIVE, 1e-300, 1.0, 1e4, f64::MAX, f64::INFINITY]) {
            // c = 0, so R_B² = −k.
            cal.x = Vector4::new(0.0, 0.0, 0.0, -f2);
            let printed = (lo..=hi).contains(&cal.field_strength_ut());
            assert_eq!(cal.check_converged(), printed, "field {lo}..={hi} µT, R_B² = {f2:e}");
        }
    }
}

#[test]
fn as_printed_a_slowly_turning_sensor_still_updates_and_gated_it_teaches_nothing() {
    let offset = Vector3::new(20.0, -20.0, 10.0);
    for rate_law in [RateLaw::Paper, RateLaw::Gated] {
        let mut cal = HardIronKalman::new(MagCalParams { rate_law, ..MagCalParams::default() });
        for (m, w) in turning_readings(offset, 30.0, 100.0) {
            cal.update(&m, &w, 0.01);
        }
        let before = cal.offset_ut();
        let n_before = cal.updates();
        // Five minutes still, a slightly wrong reading each time (as if the field had
        // changed), with a gyroscope showing its offset only.
        let m_still = Vector3::new(60.0, -10.0, 5.0);
        for _ in 0..30_000 {
            let used = cal.update(&m_still, &Vector3::new(0.03, 0.0, -0.04), 0.01);
            assert_eq!(used, rate_law == RateLaw::Paper);
        }
        match rate_law {
            RateLaw::Gated => {
                assert_eq!(cal.updates(), n_before);
                assert_eq!(cal.offset_ut(), before);
            }
            // Eq. (15) weighs each still reading a quarter of a turning one (0.05 against
            // l = 0.2 rad/s): the estimate follows the wrong reading.
            RateLaw::Paper => {
                assert_eq!(cal.updates(), n_before + 30_000);
                assert!((cal.offset_ut() - before).norm() > 1.0, "{}", cal.offset_ut() - before);
            }
        }
    }
}

#[test]
fn with_process_noise_it_unlearns_an_offset_that_went_away() {
    let offset = Vector3::new(20.0, -20.0, 10.0);
    // With the gated law, whose R is the readings' variance, so that P and the walk's Q are
    // on one scale (the paper's R is far below it, module docs).
    let gated = MagCalParams { rate_law: RateLaw::Gated, ..MagCalParams::default() };
    let params = MagCalParams { offset_walk_ut_sqrt_s: 1.0, ..gated };
    let mut paper = HardIronKalman::new(gated);
    let mut forgetting = HardIronKalman::new(params);
    for (m, w) in turning_readings(offset, 60.0, 100.0) {
        paper.update(&m, &w, 0.01);
        forgetting.update(&m, &w, 0.01);
    }
    for (m, w) in turning_readings(Vector3::zeros(), 60.0, 100.0) {
        paper.update(&m, &w, 0.01);
        forgetting.update(&m, &w, 0.01);
    }
    assert!(forgetting.offset_ut().norm() < 1.0, "{}", forgetting.offset_ut());
    assert!(paper.offset_ut().norm() > 5.0, "the paper's filter keeps half its memory");
}
