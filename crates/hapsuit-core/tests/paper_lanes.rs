//! The paper filter side by side (`PaperLanes`) against the scalar filter (`PaperAttitude`) fed the
//! same samples, lane by lane: equal within 1e-12 at every sample, on BROAD's real recordings
//! (eight trials in eight lanes, ending at different times, one lane 6-axis) and on synthetic
//! streams with lanes at different rates (so different Δt, and lanes idle between their samples),
//! missing magnetometer samples, and readings the filter must reject (a zero accelerometer, a NaN
//! magnetometer).

use std::path::PathBuf;

use hapsuit_core::attitude::{LaneSamples, PaperAttitude, PaperAttitudeParams, PaperLanes};
use nalgebra::{UnitQuaternion, Vector3};

mod broad_trial;
use broad_trial::{broad_paths, broad_trial};

/// A multiple of 4, as a caller should choose (see `PaperLanes`): the suit's 7 sensors and a spare.
const LANES: usize = 8;
const TOLERANCE: f64 = 1e-12;

/// One lane's stream: (gyr, acc, mag, dt) per sample.
type Stream = Vec<(Vector3<f64>, Vector3<f64>, Option<Vector3<f64>>, f64)>;

/// The largest component difference of two estimates (q and −q are the same rotation; the
/// filters' signs agree, but do not depend on it).
fn differ(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let (a, b) = (a.quaternion().coords, b.quaternion().coords);
    (a - b).amax().min((a + b).amax())
}

/// Runs `streams[l]` in lane `l`, lane `l` taking a sample at global steps where `takes(l, step)`
/// (and it has samples left), beside a scalar filter per lane; panics on the first difference
/// above the tolerance. Returns the samples compared.
fn compare(streams: &[Stream; LANES], q0: [UnitQuaternion<f64>; LANES], takes: impl Fn(usize, usize) -> bool) -> usize {
    let params = PaperAttitudeParams::default();
    let mut lanes = PaperLanes::<LANES>::new(params, q0);
    let mut scalar = q0.map(|q| PaperAttitude::new(params, q));
    let mut next = [0usize; LANES];
    let mut compared = 0;
    let mut step = 0;
    while (0..LANES).any(|l| next[l] < streams[l].len()) {
        let mut s = LaneSamples::<LANES>::default();
        for l in 0..LANES {
            if next[l] < streams[l].len() && takes(l, step) {
                let (g, a, m, dt) = &streams[l][next[l]];
                s.set(l, g, a, m.as_ref(), *dt);
                scalar[l].update(g, a, m.as_ref(), *dt);
                next[l] += 1;
            }
        }
        lanes.update(&s);
        for l in 0..LANES {
            let d = differ(&lanes.orientation(l), &scalar[l].orientation());
            assert!(d <= TOLERANCE, "lane {l}, its sample {}: differs from the scalar filter by {d:.3e}", next[l]);
            compared += s.active[l] as usize;
        }
        step += 1;
    }
    compared
}

fn synthetic(lane: usize, rate_hz: f64, seconds: f64) -> Stream {
    let dt = 1.0 / rate_hz;
    let n = (seconds * rate_hz) as usize;
    let b_earth = Vector3::new(19.0, -2.0, -43.0);
    let mut q = UnitQuaternion::from_euler_angles(0.3 * lane as f64, -0.2, 1.0 + lane as f64);
    let mut seed: u64 = 0x5eed ^ lane as u64;
    let mut noise = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            let w = Vector3::new(2.5 * (0.9 * t + lane as f64).sin(), 1.7 * (0.37 * t).cos(), 0.8 + 0.9 * (1.7 * t).sin());
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            let mut acc = q.inverse() * Vector3::new(0.0, 0.0, 9.81) + Vector3::new(noise(), noise(), noise()) * 0.3;
            let mut mag = q.inverse() * b_earth + Vector3::new(noise(), noise(), noise());
            if i == 100 + lane {
                acc = Vector3::zeros();
            }
            if i == 200 + lane {
                mag.x = f64::NAN;
            }
            // Lanes 0–2 have a magnetometer at every third sample only, lane 3 none from 2 s to 3 s.
            let has_mag = match lane {
                0..=2 => i % 3 == lane,
                3 => !(2.0..3.0).contains(&t),
                _ => true,
            };
            (w + Vector3::new(noise(), noise(), noise()) * 0.01, acc, has_mag.then_some(mag), dt)
        })
        .collect()
}

#[test]
fn each_lane_equals_the_scalar_filter_on_synthetic_streams_at_different_rates() {
    // Lane l samples every (l % 3 + 1)-th global step of 600 Hz, so Δt differs between lanes and
    // lanes sit idle between their samples; lane 6 also with a jittered Δt.
    let mut streams: [Stream; LANES] = std::array::from_fn(|l| synthetic(l, 600.0 / (l % 3 + 1) as f64, 6.0));
    for (i, s) in streams[6].iter_mut().enumerate() {
        s.3 *= 1.0 + 0.2 * ((i * 7919) % 11) as f64 / 11.0;
    }
    let q0 = std::array::from_fn(|l| UnitQuaternion::from_euler_angles(0.1 * l as f64, 0.2, -0.3));
    let compared = compare(&streams, q0, |l, step| step % (l % 3 + 1) == 0);
    assert_eq!(compared, streams.iter().map(Vec::len).sum::<usize>());
}

#[test]
fn an_idle_lane_keeps_its_estimate_to_the_bit() {
    let q0 = std::array::from_fn(|l| UnitQuaternion::from_euler_angles(0.1 * l as f64, 0.2, -0.3));
    let mut lanes = PaperLanes::<LANES>::new(PaperAttitudeParams::default(), q0);
    let mut s = LaneSamples::<LANES>::default();
    s.set(2, &Vector3::new(1.0, 2.0, 3.0), &Vector3::new(0.0, 1.0, 9.0), None, 0.01);
    lanes.update(&s);
    for l in 0..LANES {
        assert_eq!(lanes.orientation(l) == q0[l], l != 2, "lane {l}");
    }
}

#[test]
fn each_lane_equals_the_scalar_filter_on_eight_broad_trials() {
    let paths = broad_paths();
    assert!(paths.len() >= LANES, "{} BROAD trials, expected at least {LANES}", paths.len());
    // Eight trials spread over the set, of different lengths; lane 6 without its magnetometer.
    let picked: Vec<&PathBuf> = (0..LANES).map(|l| &paths[l * paths.len() / LANES]).collect();
    let streams: [Stream; LANES] = std::array::from_fn(|l| {
        let (rate_hz, rows) = broad_trial(picked[l]);
        rows.into_iter().map(|[g, a, m]| (g, a, (l != 6).then_some(m), 1.0 / rate_hz)).collect()
    });
    let lengths: Vec<usize> = streams.iter().map(Vec::len).collect();
    assert!(lengths.iter().any(|&n| n != lengths[0]), "the trials should end at different times: {lengths:?}");
    let compared = compare(&streams, [UnitQuaternion::identity(); LANES], |_, _| true);
    assert_eq!(compared, lengths.iter().sum::<usize>());
}
