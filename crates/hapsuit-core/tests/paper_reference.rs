//! The paper's method against reference vectors, on one fixed synthetic stream: the attitude
//! filter alone (eqs. (1)–(6)), the hard-iron calibration alone (eqs. (10)–(15): as printed, with
//! process noise, and with our gated rate law), and the whole estimator fed sample by sample, with
//! readings it must reject. The attitude rows were recorded from its straightforward
//! implementation (commit c0d5fcc, before the speed work of issue 2); the calibration and
//! estimator rows were regenerated deliberately when eq. (15) was made as printed (issue 13:
//! R = 1/min(‖ω‖, l), no ‖m‖² factor, no gating), and the `gated` rows hold the law used before. Any rewrite for speed must keep every value within 1e-12 (relative, for the
//! calibration's state and covariance, whose entries span µT to µT⁴).
//!
//! The file is written by the ignored test `write_reference_vectors`: run it only when the
//! method's arithmetic is meant to change, and say so in the commit.

use hapsuit_core::attitude::{PaperAttitude, PaperAttitudeParams};
use hapsuit_core::frames::quat_to_wxyz;
use hapsuit_core::magcal::{HardIronKalman, MagCalParams, RateLaw};
use hapsuit_core::orientation::{build, Method, OrientationEstimator, Params};
use nalgebra::{UnitQuaternion, Vector3};

const REFERENCE_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/paper_reference.txt");
const REFERENCE: &str = include_str!("data/paper_reference.txt");
const RATE_HZ: f64 = 285.714;
const SAMPLES: usize = 6000;
/// Every this many samples an orientation is recorded.
const EVERY: usize = 10;

struct Sample {
    gyr_rad_s: Vector3<f64>,
    acc_m_s2: Vector3<f64>,
    mag_ut: Option<Vector3<f64>>,
}

/// 21 s of a sensor turning about a wandering axis with gyroscope bias and noise, accelerometer
/// bursts, a 25 µT hard-iron offset and field noise; still from 8 s to 11 s (eq. (15) weighs it
/// by the gyroscope's bias, the gated law skips it); no magnetometer from 14 s to 15 s; one zero accelerometer and one NaN magnetometer
/// reading (both rejected).
fn stream() -> Vec<Sample> {
    let dt = 1.0 / RATE_HZ;
    let mut seed: u64 = 0x5eed_1234;
    let mut noise = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let b_earth = Vector3::new(19.0, -2.0, -43.0);
    let offset = Vector3::new(-14.0, 18.0, 9.0);
    let mut q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0);
    (0..SAMPLES)
        .map(|i| {
            let t = i as f64 * dt;
            let still = (8.0..11.0).contains(&t);
            let w = if still {
                Vector3::zeros()
            } else {
                Vector3::new(2.5 * (0.9 * t).sin(), 1.7 * (0.37 * t + 0.4).cos(), 0.8 + 0.9 * (1.7 * t).sin())
            };
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            let burst = if (t % 4.0) < 0.3 { Vector3::new(6.0, -4.0, 2.5) } else { Vector3::zeros() };
            let mut acc = q.inverse() * Vector3::new(0.0, 0.0, 9.81)
                + burst
                + Vector3::new(noise(), noise(), noise()) * 0.2;
            let mut mag = q.inverse() * b_earth + offset + Vector3::new(noise(), noise(), noise()) * 0.8;
            let gyr = w + Vector3::new(0.02, -0.015, 0.01) + Vector3::new(noise(), noise(), noise()) * 0.01;
            if i == 1234 {
                acc = Vector3::zeros();
            }
            if i == 2345 {
                mag.x = f64::NAN;
            }
            Sample { gyr_rad_s: gyr, acc_m_s2: acc, mag_ut: (!(14.0..15.0).contains(&t)).then_some(mag) }
        })
        .collect()
}

/// The recorded values, by name: the attitude filter alone (`attitude`), the calibration alone
/// as printed, with process noise and gated (`magcal_x`, `magcal_p`, `walk_x`, `walk_p`,
/// `gated_x`, `gated_p`), the estimator
/// (`estimator`, and its calibration's final `estimator_x`, `estimator_p`).
fn compute() -> Vec<(String, Vec<f64>)> {
    let dt = 1.0 / RATE_HZ;
    let input = stream();
    let mut out = Vec::new();

    let mut attitude = PaperAttitude::new(PaperAttitudeParams::default(), UnitQuaternion::from_euler_angles(0.2, 0.0, 0.9));
    for (i, s) in input.iter().enumerate() {
        let mag = s.mag_ut.filter(|m| m.iter().all(|v| v.is_finite()));
        attitude.update(&s.gyr_rad_s, &s.acc_m_s2, mag.as_ref(), dt);
        if i % EVERY == 0 {
            out.push(("attitude".to_owned(), quat_to_wxyz(&attitude.orientation()).to_vec()));
        }
    }

    for (name, walk, rate_law) in [("magcal", 0.0, RateLaw::Paper), ("walk", 0.7, RateLaw::Paper), ("gated", 0.0, RateLaw::Gated)] {
        let mut cal = HardIronKalman::new(MagCalParams { offset_walk_ut_sqrt_s: walk, rate_law, ..MagCalParams::default() });
        for s in &input {
            if let Some(m) = s.mag_ut.filter(|m| m.iter().all(|v| v.is_finite())) {
                cal.update(&m, &s.gyr_rad_s, dt);
            }
        }
        let (x, p) = cal.estimate();
        out.push((format!("{name}_x"), x.iter().copied().collect()));
        out.push((format!("{name}_p"), p.iter().copied().collect()));
    }

    let mut est = build(Method::Paper, &Params::new()).unwrap();
    for (i, s) in input.iter().enumerate() {
        est.update(&s.gyr_rad_s, &s.acc_m_s2, s.mag_ut.as_ref(), dt);
        if i % EVERY == 0 {
            out.push(("estimator".to_owned(), quat_to_wxyz(&est.orientation()).to_vec()));
        }
    }
    let cal = est.diagnostics().mag_cal.unwrap();
    out.push(("estimator_x".to_owned(), cal.state.to_vec()));
    out.push(("estimator_p".to_owned(), cal.covariance.as_flattened().to_vec()));
    out
}

fn parse(text: &str) -> Vec<(String, Vec<f64>)> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .enumerate()
        .map(|(i, l)| {
            let mut it = l.split_whitespace();
            let name = it.next().unwrap_or_else(|| panic!("reference line {}: empty", i + 1)).to_owned();
            let values = it.map(|v| v.parse().unwrap_or_else(|e| panic!("reference line {}: {v:?}: {e}", i + 1))).collect();
            (name, values)
        })
        .collect()
}

#[test]
fn the_paper_method_computes_what_its_reference_implementation_computed() {
    let expected = parse(REFERENCE);
    let got = compute();
    assert_eq!(got.len(), expected.len(), "number of recorded rows");
    for (row, ((name, g), (ename, e))) in got.iter().zip(&expected).enumerate() {
        assert_eq!(name, ename, "row {row}");
        assert_eq!(g.len(), e.len(), "row {row} ({name})");
        // Covariance and state entries are compared relative to their row's largest entry.
        let scale = if name.starts_with("attitude") || name == "estimator" { 1.0 } else { e.iter().fold(0.0_f64, |m, v| m.max(v.abs())) };
        for (j, (a, b)) in g.iter().zip(e).enumerate() {
            assert!((a - b).abs() <= 1e-12 * scale, "row {row} ({name}) entry {j}: {a:e} vs reference {b:e}");
        }
    }
    // The stream exercised what it was made for: as printed, the still readings update (the
    // gyroscope's bias makes ‖ω‖ > 0); gated, they are skipped.
    for (gated, skipped) in [(false, 0.0), (true, 2.9 * RATE_HZ)] {
        let mut est = build(Method::Paper, &Params::new().with("mag_cal_gated", gated)).unwrap();
        for s in stream() {
            est.update(&s.gyr_rad_s, &s.acc_m_s2, s.mag_ut.as_ref(), 1.0 / RATE_HZ);
        }
        let d = est.diagnostics();
        let cal = d.mag_cal.unwrap();
        assert_eq!((d.acc_rejected, d.mag_rejected), (1, 1));
        assert!(cal.converged && cal.skipped_slow as f64 >= skipped && (gated || cal.skipped_slow == 0), "{cal:?}");
    }
}

#[test]
#[ignore = "writes the reference file; run only when the method's arithmetic is meant to change"]
fn write_reference_vectors() {
    let mut text = String::from("# name values... (see tests/paper_reference.rs)\n");
    for (name, values) in compute() {
        text.push_str(&name);
        for v in values {
            text.push_str(&format!(" {v:?}"));
        }
        text.push('\n');
    }
    let tmp = format!("{REFERENCE_PATH}.tmp");
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, REFERENCE_PATH).unwrap();
}
