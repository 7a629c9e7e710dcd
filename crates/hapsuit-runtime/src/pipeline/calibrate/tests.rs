use super::*;
use hapsuit_core::arm::model::q_torso_segment_in_pose;
use hapsuit_core::orientation::{build, Method, Params};
use hapsuit_proto::PromptStep;
use nalgebra::Vector3;

use crate::pipeline::sensor::Estimate;

/// What the subject shows at one tick.
#[derive(Clone, Copy, PartialEq)]
enum Show {
    Pose(Pose),
    Moving,
}

/// Sensors showing `show` of a subject facing ψ with mountings X_s; `slip`: the left
/// forearm's sensor turned on its strap during T-poses.
fn show(sensors: &mut [SensorFilter; 7], show: Show, psi: f64, x: &[UnitQuaternion<f64>; 7], t_us: i64, slip: bool) {
    for (k, seg) in Segment::ALL.iter().enumerate() {
        let s = &mut sensors[k];
        let (p, still) = match show {
            Show::Pose(p) => (p, true),
            Show::Moving => (Pose::N, false),
        };
        s.still = still;
        // The bad case: the left forearm's sensor turned on its strap during the T-pose,
        // 0.5 rad (29°): within the pose gate's 30° (PoseCheckParams::default), so the pose is
        // taken, and beyond the fit's limit in the test that refuses it.
        let turn = if slip && p == Pose::T && k == 2 { UnitQuaternion::from_euler_angles(0.5, 0.0, 0.0) } else { UnitQuaternion::identity() };
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi) * q_torso_segment_in_pose(*seg, p) * turn * x[k];
        s.newest = Some(Estimate { t_us, q_earth_sensor: q });
    }
}

/// Sensors whose method has no magnetometer calibration (the warm-up needs none).
fn sensors() -> [SensorFilter; 7] {
    let est = build(Method::Hapsuit, &Params::new().with("hard_iron_enabled", false)).unwrap();
    std::array::from_fn(|_| SensorFilter::new(est.clone(), &LiveCalibrationParams::still_default()))
}

fn mountings() -> [UnitQuaternion<f64>; 7] {
    std::array::from_fn(|k| UnitQuaternion::from_euler_angles(0.2 * k as f64, -0.4, 0.1 * k as f64))
}

fn params() -> LiveCalibrationParams {
    LiveCalibrationParams { window_s: 0.3, pose_timeout_s: 2.0, warm_up_motion_s: 0.0, ..Default::default() }
}

/// Plays `script` (what is shown, ticks of 10 ms) from `*t`.
fn play(cal: &mut LiveCalibration, sensors: &mut [SensorFilter; 7], script: &[(Show, usize)], t: &mut i64, x: &[UnitQuaternion<f64>; 7], slip: bool) {
    for &(what, ticks) in script {
        for _ in 0..ticks {
            *t += 10_000;
            show(sensors, what, 1.1, x, *t, slip);
            cal.tick(*t, sensors);
        }
    }
}

const PROTOCOL: [(Show, usize); 6] =
    [(Show::Moving, 20), (Show::Pose(Pose::N), 40), (Show::Moving, 20), (Show::Pose(Pose::T), 40), (Show::Moving, 20), (Show::Pose(Pose::F), 40)];

#[test]
fn the_protocol_calibrates_and_a_still_moment_before_the_n_prompt_is_not_taken() {
    let (mut s, x) = (sensors(), mountings());
    let mut cal = LiveCalibration::new(params());
    cal.start(0);
    let mut t = 0;
    // Still in the N-pose from the start: without a movement after the prompt it waits.
    play(&mut cal, &mut s, &[(Show::Pose(Pose::N), 100)], &mut t, &x, false);
    assert_eq!(cal.view().stage, "n");
    assert_eq!(cal.prompt_step(), Some((PromptStep::PoseN, 1)));
    play(&mut cal, &mut s, &PROTOCOL, &mut t, &x, false);
    assert_eq!(cal.view().stage, "done", "{:?}", cal.stage);
    let c = cal.result.as_ref().unwrap();
    assert!((c.heading_rad - 1.1).abs() < 1e-6, "{}", c.heading_rad);
    for (k, seg) in Segment::ALL.iter().enumerate() {
        assert!(c.mounting(*seg).unwrap().angle_to(&x[k]) < 1e-6, "{seg}");
    }
    assert_eq!(cal.view().residual_rms_deg.len(), 7);
}

#[test]
fn a_wrong_pose_is_not_taken_and_the_prompt_says_which_sensor() {
    let (mut s, x) = (sensors(), mountings());
    let mut cal = LiveCalibration::new(params());
    cal.start(0);
    let mut t = 0;
    play(&mut cal, &mut s, &PROTOCOL[..3], &mut t, &x, false);
    // The F-pose held (still) when the T-pose is asked: never captured, the prompt says why.
    play(&mut cal, &mut s, &[(Show::Pose(Pose::F), 100)], &mut t, &x, false);
    let v = cal.view();
    assert_eq!(v.stage, "t");
    let msg = v.message.unwrap();
    assert!(msg.starts_with("hold the T-pose still: ") && msg.contains("arm: not the T-pose"), "{msg}");
    // The person moves into the T-pose: taken.
    play(&mut cal, &mut s, &[(Show::Moving, 10), (Show::Pose(Pose::T), 40)], &mut t, &x, false);
    assert_eq!(cal.view().stage, "f");
    // Moving all the time: it waits, then asks again (attempt 2) past the timeout.
    play(&mut cal, &mut s, &[(Show::Moving, 210)], &mut t, &x, false);
    let v = cal.view();
    assert_eq!((v.stage, v.attempt), ("f", 2), "{:?}", cal.stage);
    assert!(v.message.unwrap().contains("not taken in 2 s: not held still"));
    play(&mut cal, &mut s, &[(Show::Pose(Pose::F), 40)], &mut t, &x, false);
    assert_eq!(cal.view().stage, "done", "{:?}", cal.stage);
}

#[test]
fn a_pose_the_fit_refuses_is_asked_again_then_refused_and_retried() {
    let (mut s, mut x) = (sensors(), mountings());
    // The fit's limit tighter than the pose gate's (30°), so a pose the gate takes can be one
    // the fit refuses.
    let fit = CalibrationParams { max_pose_misfit_deg: 20.0 };
    let mut cal = LiveCalibration::new(LiveCalibrationParams { max_attempts: 2, fit, ..params() });
    assert!(cal.retry_pose().is_err(), "nothing to retry before a calibration");
    assert!(cal.quick_n(0).is_err(), "no heading to keep yet");
    cal.start(0);
    let mut t = 0;
    // The left forearm's strap slipped during the T-pose: the fit refuses T and asks again.
    play(&mut cal, &mut s, &PROTOCOL, &mut t, &x, true);
    let v = cal.view();
    assert_eq!((v.stage, v.attempt), ("t", 2), "{:?}", cal.stage);
    assert!(v.message.unwrap().contains("refused by the fit: left_forearm"));
    play(&mut cal, &mut s, &[(Show::Moving, 20), (Show::Pose(Pose::T), 40)], &mut t, &x, true);
    let v = cal.view();
    assert_eq!(v.stage, "refused", "{:?}", cal.stage);
    assert!(v.message.unwrap().starts_with("left_forearm"));
    assert!(cal.result.is_none());
    // The console's retry: T again, N and F kept (never shown again).
    assert_eq!(cal.retry_pose(), Ok(Pose::T));
    assert_eq!(cal.view().stage, "t");
    play(&mut cal, &mut s, &[(Show::Pose(Pose::T), 40)], &mut t, &x, false);
    assert_eq!(cal.view().stage, "t", "a retried pose waits for a movement first");
    play(&mut cal, &mut s, &[(Show::Moving, 20), (Show::Pose(Pose::T), 40)], &mut t, &x, false);
    assert_eq!(cal.view().stage, "done", "{:?}", cal.stage);
    let c = cal.result.clone().unwrap();
    assert!((c.heading_rad - 1.1).abs() < 1e-6, "{}", c.heading_rad);
    assert!(cal.retry_pose().is_err(), "a calibration that fits has nothing to retry");
    for (k, q) in cal.q_torso_sensor(&s).iter().enumerate() {
        let expected = q_torso_segment_in_pose(Segment::ALL[k], Pose::T) * x[k];
        assert!(q.unwrap().angle_to(&expected) < 1e-6, "{}", Segment::ALL[k]);
    }
    // The left forearm's strap slips by 0.4 rad; one N-pose re-solves its mounting, heading kept.
    x[2] = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.4) * x[2];
    cal.quick_n(t).unwrap();
    play(&mut cal, &mut s, &[(Show::Moving, 5), (Show::Pose(Pose::N), 45)], &mut t, &x, false);
    assert_eq!(cal.view().stage, "done", "{:?}", cal.stage);
    let q = cal.result.as_ref().unwrap();
    assert_eq!(q.heading_rad, c.heading_rad);
    for (k, seg) in Segment::ALL.iter().enumerate() {
        assert!(q.mounting(*seg).unwrap().angle_to(&x[k]) < 1e-6, "{seg}");
    }
    let mut fresh = LiveCalibration::new(LiveCalibrationParams::default());
    fresh.load(c.clone());
    assert_eq!(fresh.view().stage, "done");
    assert_eq!(fresh.result, Some(c));
}

#[test]
fn the_warm_up_ends_when_the_magnetometers_are_calibrated_not_on_a_clock() {
    // hapsuit's filter from power-on: no offset learned from these still readings.
    let est = build(Method::Hapsuit, &Params::new().with("hard_iron_from_power_on", true)).unwrap();
    let mut s: [SensorFilter; 7] = std::array::from_fn(|_| SensorFilter::new(est.clone(), &LiveCalibrationParams::still_default()));
    let mut cal = LiveCalibration::new(LiveCalibrationParams { warm_up_max_s: 30.0, ..params() });
    cal.start(0);
    let x = mountings();
    let mut t = 0;
    play(&mut cal, &mut s, &[(Show::Moving, 2900)], &mut t, &x, false);
    let v = cal.view();
    assert_eq!(v.stage, "warm_up");
    assert!(v.progress < 1.0 && v.message.unwrap().contains("magnetometer calibration"));
    assert!(cal.events.is_empty());
    // At the longest warm-up it goes on, saying which sensors are not done.
    play(&mut cal, &mut s, &[(Show::Moving, 100)], &mut t, &x, false);
    assert_eq!(cal.view().stage, "n");
    play(&mut cal, &mut s, &PROTOCOL, &mut t, &x, false);
    assert_eq!(cal.view().stage, "done");
    assert!(cal.view().message.unwrap().starts_with("magnetometer calibration incomplete after 30 s: torso"));
    // Sensors without magnetometer calibration: the warm-up ends after its motion (0.5 s
    // of turning; a pause does not count).
    let mut s = sensors();
    let mut cal = LiveCalibration::new(LiveCalibrationParams { warm_up_motion_s: 0.5, ..params() });
    cal.start(0);
    let mut t = 0;
    play(&mut cal, &mut s, &[(Show::Moving, 30), (Show::Pose(Pose::N), 100), (Show::Moving, 20)], &mut t, &x, false);
    assert_eq!(cal.view().stage, "warm_up", "0.49 s of turning");
    play(&mut cal, &mut s, &[(Show::Moving, 1)], &mut t, &x, false);
    assert_eq!(cal.view().stage, "n");
    assert_eq!(cal.events, vec![CalibrationEvent::WarmUp { start_us: 0, end_us: 1_510_000, complete: true }]);
}
