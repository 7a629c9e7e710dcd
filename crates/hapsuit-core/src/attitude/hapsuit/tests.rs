//! Known-answer tests of the whole filter on synthetic motion.

use nalgebra::{UnitQuaternion, Vector3};

use super::*;
use crate::orientation::OrientationEstimator;

const G: f64 = 9.81;
const DEG: f64 = std::f64::consts::PI / 180.0;

/// The earth's field in NWU [µT]: 20 µT north, 40 µT down.
fn b_earth_ut() -> Vector3<f64> {
    Vector3::new(20.0, 0.0, -40.0)
}

/// A smooth wandering rotation rate [rad/s] (sensor frame), about 60 °/s, all axes.
fn turning_rate(t: f64) -> Vector3<f64> {
    Vector3::new((0.7 * t).sin(), (0.43 * t + 1.0).sin(), 0.6 * (0.31 * t + 2.0).cos()) * 1.1
}

/// Runs `f` over `seconds` of ideal readings (plus gyroscope bias and hard-iron offset given per
/// time); the truth starts at `q0`. Returns the true orientation at the end.
fn run(
    f: &mut HapsuitFilter,
    q0: UnitQuaternion<f64>,
    seconds: f64,
    rate_hz: f64,
    rate: impl Fn(f64) -> Vector3<f64>,
    bias_rad_s: Vector3<f64>,
    offset_ut: impl Fn(f64) -> Vector3<f64>,
    mut check: impl FnMut(f64, &HapsuitFilter, &UnitQuaternion<f64>),
) -> UnitQuaternion<f64> {
    let dt = 1.0 / rate_hz;
    let mut q = q0;
    for k in 0..(seconds * rate_hz).round() as usize {
        let t = k as f64 * dt;
        let w = rate(t);
        q *= UnitQuaternion::from_scaled_axis(w * dt);
        let acc = q.inverse() * Vector3::new(0.0, 0.0, G);
        let mag = q.inverse() * b_earth_ut() + offset_ut(t);
        f.update(&(w + bias_rad_s), &acc, Some(&mag), dt);
        check(t, f, &q);
    }
    q
}

fn still(_: f64) -> Vector3<f64> {
    Vector3::zeros()
}

fn no_offset(_: f64) -> Vector3<f64> {
    Vector3::zeros()
}

fn hapsuit(f: &HapsuitFilter) -> HapsuitDiagnostics {
    f.diagnostics().hapsuit.expect("hapsuit diagnostics")
}

#[test]
fn a_still_sensor_finds_gravity_and_north_from_its_first_samples() {
    let q0 = UnitQuaternion::from_euler_angles(0.4, -0.6, 2.2);
    let mut f = HapsuitFilter::default();
    let q = run(&mut f, q0, 5.0, 100.0, still, Vector3::zeros(), no_offset, |_, _, _| {});
    let up = f.orientation().inverse() * Vector3::z();
    assert!((up - q.inverse() * Vector3::z()).norm() < 1e-9, "gravity not up");
    assert!(f.orientation().angle_to(&q) < 1e-6, "{} rad off", f.orientation().angle_to(&q));
}

#[test]
fn the_gyroscope_bias_is_learned_at_rest() {
    let bias = Vector3::new(1.0, -2.0, 0.5) * DEG;
    let mut f = HapsuitFilter::default();
    run(&mut f, UnitQuaternion::identity(), 80.0, 200.0, still, bias, no_offset, |_, _, _| {});
    let err = (f.gyr_bias_rad_s() - bias).norm();
    assert!(err < 0.01 * DEG, "bias off by {} °/s", err / DEG);
    assert!(hapsuit(&f).rest_samples > 0 && hapsuit(&f).last_at_rest);
}

/// `gyr_bias_from_power_on`: the first still phase gives the bias at once (its rest samples
/// averaged); without it the estimate follows with `tau_bias_rest_s` = 10 s, a fraction of it
/// after the same 4 s (2.5 s of them at rest).
#[test]
fn the_first_still_phase_gives_the_bias_at_once_from_power_on_only() {
    let bias = Vector3::new(1.0, -2.0, 0.5) * DEG;
    let after_4_s = |p: HapsuitParams| {
        let mut f = HapsuitFilter::new(p);
        run(&mut f, UnitQuaternion::identity(), 4.0, 100.0, still, bias, no_offset, |_, _, _| {});
        (f.gyr_bias_rad_s() - bias).norm() / bias.norm()
    };
    let on = after_4_s(HapsuitParams { gyr_bias_from_power_on: true, ..HapsuitParams::DEFAULT });
    let off = after_4_s(HapsuitParams::DEFAULT);
    assert!(on < 0.05, "from power-on: {:.0} % of the bias left", 100.0 * on);
    assert!(off > 0.5, "default: {:.0} % of the bias left", 100.0 * off);
}

#[test]
fn the_gyroscope_bias_is_learned_in_motion() {
    // No rest at all: only the inclination corrections in motion can reveal the bias.
    let bias = Vector3::new(0.5, -0.4, 0.3) * DEG;
    let p = HapsuitParams { rest_bias_enabled: false, tau_bias_motion_s: 30.0, ..HapsuitParams::DEFAULT };
    let mut f = HapsuitFilter::new(p);
    run(&mut f, UnitQuaternion::identity(), 600.0, 100.0, turning_rate, bias, no_offset, |_, _, _| {});
    // While turning at ~60 °/s a sensor-frame bias mostly cancels itself in the orientation, so
    // the corrections reveal it slowly (gyro_bias docs): most of it, on every axis, in 10 min.
    let est = f.gyr_bias_rad_s();
    for i in 0..3 {
        assert!(est[i] * bias[i] > 0.0 && (est[i] - bias[i]).abs() < 0.5 * bias[i].abs(), "axis {i}: {} vs {} °/s", est[i] / DEG, bias[i] / DEG);
    }
    // Without the motion estimate the same bias stays unknown.
    let mut off = HapsuitFilter::new(HapsuitParams { motion_bias_enabled: false, ..p });
    run(&mut off, UnitQuaternion::identity(), 60.0, 100.0, turning_rate, bias, no_offset, |_, _, _| {});
    assert_eq!(*off.gyr_bias_rad_s(), Vector3::zeros());
}

#[test]
fn a_brief_field_disturbance_is_rejected_and_flagged() {
    let mut f = HapsuitFilter::default();
    let disturbed = |t: f64| (20.0..21.0).contains(&t);
    let offset = |t: f64| if disturbed(t) { Vector3::new(0.0, 25.0, 10.0) } else { Vector3::zeros() };
    let mut flagged = 0;
    let mut worst_rad: f64 = 0.0;
    run(&mut f, UnitQuaternion::identity(), 25.0, 100.0, still, Vector3::zeros(), offset, |t, f, q| {
        let d = hapsuit(f);
        if disturbed(t) {
            assert!(d.last_mag_disturbed, "not rejected at {t} s");
            flagged += 1;
        }
        if t > 5.0 {
            worst_rad = worst_rad.max(f.orientation().angle_to(q));
        }
    });
    assert_eq!(hapsuit(&f).mag_disturbed, flagged);
    assert!(worst_rad < 0.01 * DEG, "heading moved by {} °", worst_rad / DEG);
    // With rejection off the same disturbance turns the heading.
    let mut open = HapsuitFilter::new(HapsuitParams { mag_rejection_enabled: false, ..HapsuitParams::DEFAULT });
    let q = run(&mut open, UnitQuaternion::identity(), 21.0, 100.0, still, Vector3::zeros(), offset, |_, _, _| {});
    assert!(open.orientation().angle_to(&q) > 1.0 * DEG);
}

/// A suit switched on (`hard_iron_from_power_on`): the offset is there from power-on (nothing was
/// learned before it), large against the earth's field. The first learning finds it as the sensor turns, and the heading
/// is right at once after (not after decaying over `tau_mag_s`).
#[test]
fn an_offset_present_from_power_on_is_learned_and_the_heading_follows() {
    let magnet_ut = Vector3::new(-28.0, 17.0, 22.0);
    let mut f = HapsuitFilter::new(HapsuitParams { hard_iron_from_power_on: true, ..HapsuitParams::DEFAULT });
    let mut worst_after_rad: f64 = 0.0;
    let mut learned_at = None;
    run(&mut f, UnitQuaternion::from_euler_angles(0.2, -0.1, 2.0), 40.0, 100.0, turning_rate, Vector3::zeros(), |_| magnet_ut, |t, f, q| {
        if learned_at.is_none() && f.hard_iron().learned() {
            learned_at = Some(t);
        }
        if t > 20.0 {
            worst_after_rad = worst_after_rad.max(f.orientation().angle_to(q));
        }
    });
    let at = learned_at.expect("never learned");
    assert!(at < 15.0, "learned at {at} s");
    let o = Vector3::from(hapsuit(&f).hard_iron_offset_ut.unwrap());
    assert!((o - magnet_ut).norm() < 1.0, "offset {o}");
    assert!(worst_after_rad < 1.0 * DEG, "worst error {} °", worst_after_rad / DEG);
}

#[test]
fn a_magnet_attached_and_removed_is_learned_and_unlearned() {
    let magnet_ut = Vector3::new(30.0, -25.0, 15.0);
    let attached = |t: f64| (30.0..90.0).contains(&t);
    let offset = |t: f64| if attached(t) { magnet_ut } else { Vector3::zeros() };
    let mut f = HapsuitFilter::default();
    let mut worst_rad: f64 = 0.0;
    run(&mut f, UnitQuaternion::identity(), 150.0, 100.0, turning_rate, Vector3::zeros(), offset, |t, f, q| {
        let d = hapsuit(f);
        worst_rad = worst_rad.max(f.orientation().angle_to(q));
        if (50.0..90.0).contains(&t) {
            let o = Vector3::from(d.hard_iron_offset_ut.unwrap());
            assert!((o - magnet_ut).norm() < 1.0, "offset {o} at {t} s");
        }
    });
    let d = hapsuit(&f);
    assert!(Vector3::from(d.hard_iron_offset_ut.unwrap()).norm() < 1.0, "{:?}", d.hard_iron_offset_ut);
    assert!(d.hard_iron_relearnings >= 2, "{}", d.hard_iron_relearnings);
    assert!(worst_rad < 2.0 * DEG, "worst error {} °", worst_rad / DEG);
}

#[test]
fn the_magnetometer_never_changes_the_inclination() {
    // Same motion, one filter fed a wildly wrong field with rejection off: identical tilt.
    let p = HapsuitParams { mag_rejection_enabled: false, hard_iron_enabled: false, ..HapsuitParams::DEFAULT };
    let (mut good, mut bad) = (HapsuitFilter::new(p), HapsuitFilter::new(p));
    let dt = 0.01;
    let mut q = UnitQuaternion::identity();
    for k in 0..3000 {
        let t = k as f64 * dt;
        q *= UnitQuaternion::from_scaled_axis(turning_rate(t) * dt);
        let acc = q.inverse() * Vector3::new(0.0, 0.0, G) + Vector3::new((3.0 * t).sin(), 0.0, 1.0);
        let mag = q.inverse() * b_earth_ut();
        let wrong = Vector3::new(50.0 * (0.9 * t).sin(), -30.0, 70.0 * (0.2 * t).cos());
        good.update(&turning_rate(t), &acc, Some(&mag), dt);
        bad.update(&turning_rate(t), &acc, Some(&wrong), dt);
        let up_good = good.orientation().inverse() * Vector3::z();
        let up_bad = bad.orientation().inverse() * Vector3::z();
        assert!((up_good - up_bad).norm() < 1e-9, "inclination differs at {t} s");
    }
}

#[test]
fn saturated_accelerometer_samples_are_counted_and_make_no_correction() {
    let mut f = HapsuitFilter::default();
    let dt = 0.01;
    for _ in 0..100 {
        f.update(&Vector3::zeros(), &Vector3::new(0.0, 0.0, G), None, dt);
    }
    let before = f.orientation();
    // A 3 g burst along x (the ±2 g range clips it): no tilt correction from it.
    for _ in 0..20 {
        f.update(&Vector3::zeros(), &Vector3::new(2.0 * G, 0.0, G), None, dt);
        assert!(hapsuit(&f).last_acc_saturated);
    }
    assert!(f.orientation().angle_to(&before) < 1e-12);
    assert_eq!(hapsuit(&f).acc_saturated, 20);
}

#[test]
fn the_result_does_not_depend_on_the_sample_rate() {
    let bias = Vector3::new(0.3, 0.2, -0.4) * DEG;
    let mut est = Vec::new();
    for rate_hz in [100.0, 400.0] {
        let mut f = HapsuitFilter::default();
        let q = run(&mut f, UnitQuaternion::identity(), 60.0, rate_hz, turning_rate, bias, no_offset, |_, _, _| {});
        assert!(f.orientation().angle_to(&q) < 3.0 * DEG);
        est.push(f.orientation());
    }
    // The same motion sampled 4× faster gives nearly the same estimate (time constants in
    // seconds); they differ by less than a third of their error from the truth.
    assert!(est[0].angle_to(&est[1]) < 0.5 * DEG, "{} °", est[0].angle_to(&est[1]) / DEG);
}

/// A turn about the sensor's x at 600 °/s for 0.4 s (a flick), on top of `turning_rate`, read by
/// a gyroscope of ±250 °/s: clipped at full scale (the largest count), so the filter loses about
/// 140° of rotation. Returns the errors [°] at the burst's end and 1, 3 and 6 s after it, and the
/// diagnostics.
fn clipped_flick(p: HapsuitParams) -> ([f64; 4], HapsuitDiagnostics) {
    let range = crate::session::device::PAPER_GYRO_RANGE_RAD_S;
    let full_scale = range * 32767.0 / 32768.0;
    let rate = |t: f64| turning_rate(t) + if (10.0..10.4).contains(&t) { Vector3::new(600.0 * DEG, 0.0, 0.0) } else { Vector3::zeros() };
    let read = |t: f64| rate(t).map(|w| w.clamp(-full_scale, full_scale));
    let mut f = HapsuitFilter::new(p);
    let dt = 0.01;
    let mut q = UnitQuaternion::identity();
    let mut errors = [0.0; 4];
    for k in 0..1700 {
        let t = k as f64 * dt;
        q *= UnitQuaternion::from_scaled_axis(rate(t) * dt);
        let acc = q.inverse() * Vector3::new(0.0, 0.0, G);
        let mag = q.inverse() * b_earth_ut();
        f.update(&read(t), &acc, Some(&mag), dt);
        for (i, at) in [10.4, 11.4, 13.4, 16.4].iter().enumerate() {
            if (t - at).abs() < dt / 2.0 {
                errors[i] = f.orientation().angle_to(&q) / DEG;
            }
        }
    }
    (errors, hapsuit(&f))
}

#[test]
fn a_clipped_rate_is_detected_and_the_attitude_recovers_within_seconds() {
    let (e, d) = clipped_flick(HapsuitParams::DEFAULT);
    assert!(e[0] > 60.0, "the flick should lose most of its rotation: {e:?}");
    assert!(d.rotation_unknown >= 30 && d.recovering_samples > 0 && !d.recovering, "{d:?}");
    assert!(e[2] < 5.0 && e[3] < 1.0, "not recovered: {e:?}");
    // Without the recovery the heading follows with τ_mag = 15 s: still far off.
    let (slow, d) = clipped_flick(HapsuitParams { recovery_enabled: false, ..HapsuitParams::DEFAULT });
    assert_eq!(d.rotation_unknown, 0);
    assert!(slow[3] > 10.0 && slow[3] > 10.0 * e[3], "{slow:?} vs {e:?}");
}

#[test]
fn rates_beyond_the_range_told_are_not_taken_as_clipped() {
    // A device wider than the range the filter was told (BROAD's reads 900 °/s): its rates pass
    // ±250 °/s without sticking there, so nothing is clipped; told the range, neither.
    for full_scale in [None, Some(2000.0 * DEG)] {
        let mut f = HapsuitFilter::default();
        if let Some(r) = full_scale {
            f.set_full_scale(r, 16.0 * G);
        }
        let dt = 0.005;
        for k in 0..2000 {
            let t = k as f64 * dt;
            let w = Vector3::new(900.0 * DEG * (3.0 * t).sin(), 300.0 * DEG * (1.3 * t).cos(), 0.0);
            f.update(&w, &Vector3::new(0.0, 0.0, G), None, dt);
        }
        assert_eq!(hapsuit(&f).rotation_unknown, 0, "{full_scale:?}");
    }
}

#[test]
fn the_full_scale_told_sets_what_is_saturated() {
    // The same 3 g burst: clipped at ±2 g (no correction), a reading like any other at ±16 g.
    for (range, saturated) in [(2.0 * G, true), (16.0 * G, false)] {
        let mut f = HapsuitFilter::default();
        f.set_full_scale(2000.0 * DEG, range);
        for _ in 0..20 {
            f.update(&Vector3::zeros(), &Vector3::new(2.0 * G, 0.0, G), None, 0.01);
        }
        assert_eq!(hapsuit(&f).acc_saturated > 0, saturated, "range {range}");
    }
}

#[test]
fn an_uncertain_rotation_is_recovered_from_only_when_the_field_says_it_was_lost() {
    // Still, then a gap reported uncertain; across it the sensor turned 90° about z, or did not.
    for (turn_deg, lost, recovery) in [(90.0, true, true), (0.0, false, true), (90.0, false, false)] {
        let mut f = HapsuitFilter::new(HapsuitParams { recovery_enabled: recovery, ..HapsuitParams::DEFAULT });
        let dt = 0.01;
        let mut q = UnitQuaternion::identity();
        for k in 0..1000 {
            if k == 500 {
                q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn_deg * DEG) * q;
                f.rotation_uncertain();
            }
            f.update(&Vector3::zeros(), &(q.inverse() * Vector3::new(0.0, 0.0, G)), Some(&(q.inverse() * b_earth_ut())), dt);
        }
        let d = hapsuit(&f);
        assert_eq!(d.rotation_unknown > 0, lost, "turn {turn_deg}°: {d:?}");
        // Lost, the heading is found again from the field within the 5 s left (to the 2° at which
        // the recovery ends and the normal τ_mag = 15 s takes over); without the recovery, not.
        let off_deg = f.orientation().angle_to(&q) / DEG;
        assert!(if recovery { off_deg < 2.5 } else { off_deg > 45.0 }, "turn {turn_deg}°, recovery {recovery}: {off_deg} ° off");
    }
}
