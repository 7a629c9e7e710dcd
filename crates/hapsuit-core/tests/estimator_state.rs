//! Every estimator's state API (VQF's `getState`/`setState`/`resetState`): N samples of a BROAD
//! trial, the state taken and set on a newly built estimator of the same parameters (through a
//! serde JSON round trip, which must give the state back unchanged), then both continue: their
//! outputs are equal to the bit at every sample, and so are their states at the end. `reset`
//! gives the state of a newly built estimator. A state that does not fit is refused by name.

use hapsuit_core::attitude::hapsuit::{HapsuitFilter, HapsuitParams};
use hapsuit_core::attitude::{LaneSamples, PaperAttitude, PaperAttitudeParams, PaperLanes};
use hapsuit_core::magcal::{HardIronKalman, MagCalParams};
use hapsuit_core::orientation::{build, Estimator, Method, OrientationError, OrientationEstimator, Params};
use nalgebra::{UnitQuaternion, Vector3};
use serde::de::DeserializeOwned;
use serde::Serialize;

mod broad_trial;
use broad_trial::{broad_dir, broad_trial};

/// Samples before the state is taken, and after (BROAD's rate is 286 Hz: 14 s, then 14 s more).
const BEFORE: usize = 4000;
const AFTER: usize = 4000;

type Row = [Vector3<f64>; 3];

fn trial(name: &str) -> (f64, Vec<Row>) {
    let (rate_hz, rows) = broad_trial(&broad_dir().join(name));
    assert!(rows.len() >= BEFORE + AFTER, "{name}: {} samples", rows.len());
    (rate_hz, rows)
}

/// `s` through JSON and back, which must be `s` again.
fn round_trip<S: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(s: &S) -> S {
    let back: S = serde_json::from_str(&serde_json::to_string(s).unwrap()).unwrap();
    assert_eq!(&back, s, "the JSON round trip changed the state");
    back
}

fn bits(q: &UnitQuaternion<f64>) -> [u64; 4] {
    [q.w, q.i, q.j, q.k].map(f64::to_bits)
}

/// Runs `rows[..BEFORE]` through `a`, moves its state into `b` (a newly built estimator) with
/// `transfer`, and runs both over the next `AFTER` rows, comparing `out` to the bit.
fn continue_both<E>(mut a: E, mut b: E, rows: &[Row], mut step: impl FnMut(&mut E, &Row), out: impl Fn(&E) -> Vec<u64>, transfer: impl Fn(&E, &mut E)) -> (E, E) {
    for r in &rows[..BEFORE] {
        step(&mut a, r);
    }
    assert_ne!(out(&a), out(&b), "the runs before changed nothing");
    transfer(&a, &mut b);
    for (k, r) in rows[BEFORE..BEFORE + AFTER].iter().enumerate() {
        step(&mut a, r);
        step(&mut b, r);
        assert_eq!(out(&a), out(&b), "sample {} after the state was set", k + 1);
    }
    (a, b)
}

#[test]
fn the_paper_attitude_filter_continues_to_the_bit_from_its_state() {
    let (rate_hz, rows) = trial("21_undisturbed_fast_combined.mat");
    let new = || PaperAttitude::new(PaperAttitudeParams::default(), UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3));
    let (mut a, b) = continue_both(
        new(),
        new(),
        &rows,
        |f, [g, acc, m]| {
            f.update(g, acc, Some(m), 1.0 / rate_hz);
        },
        |f| bits(&f.orientation()).to_vec(),
        |a, b| b.set_state(&round_trip(&a.state())),
    );
    assert_eq!(a.state(), b.state());
    a.reset();
    assert_eq!(a.state(), new().state());
}

#[test]
fn the_paper_filter_s_lanes_continue_to_the_bit_from_their_state() {
    const LANES: usize = 8;
    let (rate_hz, rows) = trial("21_undisturbed_fast_combined.mat");
    let new = || PaperLanes::<LANES>::new(PaperAttitudeParams::default(), std::array::from_fn(|l| UnitQuaternion::from_euler_angles(0.1 * l as f64, 0.2, 0.3)));
    // Lane l takes the trial from sample 100·l on; odd lanes without the magnetometer.
    let mut k = 0;
    let mut at = 0;
    let (mut a, b) = continue_both(
        new(),
        new(),
        &rows,
        |f, _| {
            let mut s = LaneSamples::<LANES>::default();
            for l in 0..LANES {
                let [g, acc, m] = &rows[(k + 100 * l) % rows.len()];
                s.set(l, g, acc, (l % 2 == 0).then_some(m), 1.0 / rate_hz);
            }
            f.update(&s);
            // Each filter steps once per row: the second of a pair does not advance the rows.
            at += 1;
            if at > BEFORE && (at - BEFORE) % 2 == 1 {
                return;
            }
            k += 1;
        },
        |f| (0..LANES).flat_map(|l| bits(&f.orientation(l))).collect(),
        |a, b| b.set_state(&round_trip(&a.state())).unwrap(),
    );
    assert_eq!(a.state(), b.state());
    assert!(matches!(a.clone().set_state(&a.state()[..LANES - 1]), Err(OrientationError::StateMismatch(_))));
    a.reset();
    assert_eq!(a.state(), new().state());
}

#[test]
fn the_hard_iron_kalman_filter_continues_to_the_bit_from_its_state() {
    let (rate_hz, rows) = trial("32_disturbed_attached_magnet_1cm.mat");
    let new = || HardIronKalman::new(MagCalParams::default());
    let (mut a, b) = continue_both(
        new(),
        new(),
        &rows,
        |f, [g, _, m]| {
            f.update(m, g, 1.0 / rate_hz);
        },
        |f| {
            let (x, p) = f.estimate();
            x.iter().chain(p.iter()).map(|v| v.to_bits()).chain([f.updates(), u64::from(f.converged())]).collect()
        },
        |a, b| b.set_state(&round_trip(&a.state())),
    );
    assert_eq!(a.state(), b.state());
    a.reset();
    assert_eq!(a.state(), new().state());
}

/// An estimator through `Estimator`'s state (as Python's `get_state`/`set_state` take it).
fn check_estimator(method: Method, params: &Params, trial_name: &str, before_split: impl Fn(&mut Estimator)) {
    let (rate_hz, rows) = trial(trial_name);
    let new = || build(method, params).unwrap();
    // A device's full scales told to the first estimator only: the state carries them.
    let mut first = new();
    first.set_full_scale(2000f64.to_radians(), 16.0 * 9.81);
    let mut n = 0;
    let (mut a, b) = continue_both(
        first,
        new(),
        &rows,
        |e, [g, acc, m]| {
            n += 1;
            if n == BEFORE - 20 {
                before_split(e);
            }
            e.update(g, acc, Some(m), 1.0 / rate_hz);
        },
        |e| bits(&e.orientation()).to_vec(),
        |a, b| b.set_state(&round_trip(&a.state())).unwrap(),
    );
    assert_eq!(a.state(), b.state());
    assert_eq!(a.diagnostics(), b.diagnostics());
    // Another method's state is refused, by name.
    let other = build(if method == Method::Paper { Method::Hapsuit } else { Method::Paper }, &Params::new()).unwrap();
    let e = a.clone().set_state(&other.state()).unwrap_err().to_string();
    assert!(e.contains(other.method().name()) && e.contains(method.name()), "{e}");
    a.reset();
    let mut fresh = new();
    fresh.set_full_scale(2000f64.to_radians(), 16.0 * 9.81);
    assert_eq!(a.state(), fresh.state());
}

#[test]
fn the_paper_method_continues_to_the_bit_from_its_state() {
    check_estimator(Method::Paper, &Params::new(), "21_undisturbed_fast_combined.mat", |_| {});
    // Its calibration's state needs its calibration on.
    let on = build(Method::Paper, &Params::new()).unwrap();
    let mut off = build(Method::Paper, &Params::new().with("mag_cal", false)).unwrap();
    assert!(matches!(off.set_state(&on.state()), Err(OrientationError::StateMismatch(_))));
}

#[test]
fn hapsuit_s_filter_continues_to_the_bit_from_its_state() {
    // An attached magnet (relearning), the first learning from power-on, and a split while it
    // recovers from a rotation that was not known.
    check_estimator(Method::Hapsuit, &Params::new(), "32_disturbed_attached_magnet_1cm.mat", |_| {});
    check_estimator(Method::Hapsuit, &Params::new().with("hard_iron_from_power_on", true), "08_undisturbed_fast_rotation_with_breaks_A.mat", |_| {});
    check_estimator(Method::Hapsuit, &Params::new(), "04_undisturbed_slow_rotation_with_breaks_A.mat", |e| e.rotation_unknown());
    // The filter's own type, as the estimator holds it.
    let f = HapsuitFilter::new(HapsuitParams::default());
    assert_eq!(f.state(), round_trip(&HapsuitFilter::default().state()));
}
