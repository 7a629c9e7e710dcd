use super::*;
use crate::arm::segment::{Link, Side};

/// A deterministic pseudo-random rotation (no RNG needed for a handful).
fn rotation(k: u32) -> UnitQuaternion<f64> {
    let f = k as f64;
    UnitQuaternion::from_euler_angles(1.3 * f + 0.2, (0.7 * f).sin() * 1.4, 2.9 * f - 1.0)
}

fn windows(psi: f64, mountings: &[(Segment, UnitQuaternion<f64>)], noise_rad: f64) -> Vec<PoseWindows> {
    mountings
        .iter()
        .enumerate()
        .map(|(i, (s, x))| {
            let q = Pose::ALL.map(|p| {
                let e = Vector3::new((i as f64 + 1.0).sin(), (2.0 * i as f64 + p as u8 as f64).cos(), 0.3).normalize();
                rz(psi) * q_torso_segment_in_pose(*s, p) * x * UnitQuaternion::from_scaled_axis(e * noise_rad)
            });
            PoseWindows { segment: *s, q_earth_sensor: q }
        })
        .collect()
}

fn all_mountings() -> Vec<(Segment, UnitQuaternion<f64>)> {
    Segment::ALL.iter().enumerate().map(|(i, s)| (*s, rotation(i as u32 + 3))).collect()
}

#[test]
fn random_mountings_and_heading_are_recovered() {
    let truth = all_mountings();
    for psi in [0.0, 1.2, -2.9, 3.1] {
        let cal = Calibration::from_poses(&windows(psi, &truth, 0.0), &CalibrationParams::default()).unwrap();
        assert!(crate::arm::joint_angles::wrap_pi(cal.heading_rad - psi).abs() < 1e-9, "ψ {psi}");
        for (s, x) in &truth {
            assert!(cal.mounting(*s).unwrap().angle_to(x) < 1e-9, "{s}");
        }
        assert!(cal.residuals.iter().all(|r| r.rms_deg() < 1e-6));
    }
}

#[test]
fn noise_gives_small_errors_and_residuals_of_its_size() {
    let truth = all_mountings();
    let noise = 1f64.to_radians();
    let cal = Calibration::from_poses(&windows(0.7, &truth, noise), &CalibrationParams::default()).unwrap();
    assert!((cal.heading_rad - 0.7).abs() < 1f64.to_radians());
    for (s, x) in &truth {
        assert!(cal.mounting(*s).unwrap().angle_to(x) < 1.5 * noise, "{s}");
    }
    assert!(cal.residuals.iter().all(|r| r.rms_deg() > 0.05 && r.rms_deg() < 1.5));
}

#[test]
fn a_pose_held_a_little_off_is_accepted_and_a_moved_one_refused_with_its_sensor_and_pose_named() {
    let truth = all_mountings();
    let lfa = Segment::Arm(Side::Left, Link::Forearm);
    let moved = |deg: f64| {
        let mut w = windows(0.3, &truth, 0.0);
        let i = w.iter().position(|w| w.segment == lfa).unwrap();
        // The strap turned between the N- and T-poses and back before the F-pose.
        w[i].q_earth_sensor[1] = w[i].q_earth_sensor[1] * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), deg.to_radians());
        Calibration::from_poses(&w, &CalibrationParams::default())
    };
    // 15° off, as a carrying angle or a pose held loosely gives: accepted.
    assert!(moved(15.0).is_ok());
    let err = moved(50.0).unwrap_err();
    let msg = err.to_string();
    // ψ is fitted to all poses, the bad one included, so the figure is near, not at, 50°.
    let CalibrationError::PoseMisfit { segment, pose, misfit_deg, .. } = err else { panic!("{msg}") };
    assert_eq!((segment, pose), (lfa, Pose::T));
    assert!((misfit_deg - 50.0).abs() < 4.0, "{msg}");
    assert!(msg.starts_with("left_forearm: the T-pose differs from the N- and F-poses by "), "{msg}");
}

#[test]
fn torso_alone_and_duplicates_are_refused() {
    let truth = all_mountings();
    let w = windows(0.0, &truth[..1], 0.0);
    assert_eq!(Calibration::from_poses(&w, &CalibrationParams::default()), Err(CalibrationError::NoArmSegment));
    let mut w = windows(0.0, &truth, 0.0);
    w.push(w[2].clone());
    assert!(matches!(Calibration::from_poses(&w, &CalibrationParams::default()), Err(CalibrationError::Duplicate(_))));
}

#[test]
fn one_arm_is_enough() {
    let truth: Vec<_> = all_mountings().into_iter().filter(|(s, _)| !matches!(s, Segment::Arm(Side::Left, _))).collect();
    let cal = Calibration::from_poses(&windows(-1.0, &truth, 0.0), &CalibrationParams::default()).unwrap();
    assert!((cal.heading_rad + 1.0).abs() < 1e-9);
}

#[test]
fn n_pose_recalibration_keeps_the_heading_and_finds_a_slipped_strap() {
    let mut truth = all_mountings();
    let cal = Calibration::from_poses(&windows(2.0, &truth, 0.0), &CalibrationParams::default()).unwrap();
    let rua = Segment::Arm(Side::Right, Link::UpperArm);
    let slipped = truth[4].1 * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.5);
    truth[4].1 = slipped;
    let q_n = rz(2.0) * q_torso_segment_in_pose(rua, Pose::N) * slipped;
    let re = cal.recalibrate_n_pose(&[(rua, q_n)]);
    assert_eq!(re.heading_rad, cal.heading_rad);
    assert!(re.mounting(rua).unwrap().angle_to(&slipped) < 1e-12);
    assert_eq!(re.mounting(Segment::Torso), cal.mounting(Segment::Torso));
}
