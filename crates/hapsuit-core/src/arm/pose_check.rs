//! Whether the person holds the calibration pose asked of them, whatever the mountings: the live
//! calibration's gate before a pose is captured.
//!
//! A sensor strapped at an unknown rotation X on its segment reads q_ES = q_E,seg · X, so the
//! rotation it makes from the N-pose to a pose P, seen in the earth frame,
//! q_ES(P) · q_ES(N)⁻¹ = q_E,seg(P) · q_E,seg(N)⁻¹, does not depend on X. With the trunk upright
//! facing ψ in both poses (SPEC.md's protocol) the arm model gives it:
//! Rz(ψ) · q_T,seg(P) · q_T,seg(N)⁻¹ · Rz(ψ)⁻¹ — for every arm segment (elbows and wrists
//! straight) a 90° turn about the torso's forward axis in the T-pose and about its left axis in
//! the F-pose, the two arms turning in opposite senses in T and in the same sense in F; none for
//! the torso. So each sensor's gravity direction turns by 90° from N to T and from N to F, and the
//! T- and F-turns differ by 90° in heading. ψ is fitted to the arm segments (least squares over a
//! grid of headings), or given: the three poses face one heading, so the F-pose is checked at the
//! T-pose's.

use std::f64::consts::TAU;

use nalgebra::{UnitQuaternion, Vector3};

use super::model::{q_torso_segment_in_pose, Pose};
use super::segment::Segment;

/// The gate's setting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseCheckParams {
    /// A segment whose turn from the N-pose is further than this from the pose's [deg]. Far
    /// wider than a person's imprecision (a few degrees) and far narrower than the 90° between
    /// two poses, so a wrong pose never passes and a held one always does; the three-pose fit
    /// (eq. (16)) then judges to its own, finer limit.
    pub tolerance_deg: f64,
}

impl Default for PoseCheckParams {
    fn default() -> Self {
        PoseCheckParams { tolerance_deg: 30.0 }
    }
}

/// A pose that fits: the heading it faces and its worst segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseFit {
    pub heading_rad: f64,
    /// The segment furthest from the pose and by how much [deg].
    pub worst: Option<(Segment, f64)>,
}

/// A pose that does not fit, naming the sensor's segment.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PoseMismatch {
    /// `segment` turned `off_deg` away from what `pose` implies (turned `turned_deg` from the
    /// N-pose, where the pose turns it `expected_deg`).
    #[error(
        "{segment}: not the {}-pose: {off_deg:.0}° from it (turned {turned_deg:.0}° from the N-pose, the {}-pose turns it {expected_deg:.0}°; limit {limit_deg:.0}°)",
        pose.name(),
        pose.name()
    )]
    Off { segment: Segment, pose: Pose, off_deg: f64, turned_deg: f64, expected_deg: f64, limit_deg: f64 },
    /// A segment of `now` has no N-pose to compare with.
    #[error("{segment}: no N-pose to compare the pose with")]
    NoReference { segment: Segment },
}

fn rz(psi: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi)
}

/// The turn from the N-pose to `pose` the arm model gives `segment`, in the torso frame.
pub fn model_turn(segment: Segment, pose: Pose) -> UnitQuaternion<f64> {
    q_torso_segment_in_pose(segment, pose) * q_torso_segment_in_pose(segment, Pose::N).inverse()
}

/// Each segment's misfit [rad] at heading ψ: the angle between its measured turn and the model's.
fn misfits<'a>(turns: &'a [(Segment, UnitQuaternion<f64>, UnitQuaternion<f64>)], psi: f64) -> impl Iterator<Item = (Segment, f64)> + 'a {
    let (r, r_inv) = (rz(psi), rz(-psi));
    turns.iter().map(move |(s, measured, model)| (*s, measured.angle_to(&(r * model * r_inv))))
}

/// The heading that best fits the arm segments' turns (least squares over a 1° grid, then 0.02°
/// about the best); 0 when no segment depends on it.
fn fit_heading(turns: &[(Segment, UnitQuaternion<f64>, UnitQuaternion<f64>)]) -> f64 {
    let cost = |psi: f64| misfits(turns, psi).map(|(_, a)| a * a).sum::<f64>();
    let best = |centre: f64, step: f64, n: i32| {
        (-n..=n).map(|i| centre + f64::from(i) * step).min_by(|a, b| cost(*a).total_cmp(&cost(*b))).unwrap_or(centre)
    };
    let coarse = best(0.0, TAU / 360.0, 180);
    best(coarse, TAU / 360.0 / 50.0, 50).rem_euclid(TAU)
}

/// Whether `now` (each segment's q_earth_sensor) holds `pose`, given each segment's N-pose
/// orientation `n_pose`, facing `heading_rad` if given (else the best-fitting heading).
pub fn check_pose(
    pose: Pose,
    n_pose: &[(Segment, UnitQuaternion<f64>)],
    now: &[(Segment, UnitQuaternion<f64>)],
    heading_rad: Option<f64>,
    params: &PoseCheckParams,
) -> Result<PoseFit, PoseMismatch> {
    let mut turns = Vec::with_capacity(now.len());
    for (segment, q_now) in now {
        let q_n = n_pose.iter().find(|(s, _)| s == segment).map(|(_, q)| q).ok_or(PoseMismatch::NoReference { segment: *segment })?;
        turns.push((*segment, q_now * q_n.inverse(), model_turn(*segment, pose)));
    }
    let psi = heading_rad.unwrap_or_else(|| fit_heading(&turns));
    let mut worst: Option<(Segment, f64)> = None;
    for (segment, misfit) in misfits(&turns, psi) {
        let off_deg = misfit.to_degrees();
        if off_deg > params.tolerance_deg {
            let (_, measured, model) = turns.iter().find(|(s, ..)| *s == segment).expect("a segment of the turns");
            return Err(PoseMismatch::Off {
                segment,
                pose,
                off_deg,
                turned_deg: measured.angle().to_degrees(),
                expected_deg: model.angle().to_degrees(),
                limit_deg: params.tolerance_deg,
            });
        }
        if worst.is_none_or(|(_, w)| off_deg > w) {
            worst = Some((segment, off_deg));
        }
    }
    Ok(PoseFit { heading_rad: psi, worst })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::segment::{Link, Side};
    use crate::arm::ArmModel;

    /// A deterministic spread of rotations (no random generator in the core's dependencies).
    fn mounting(k: usize) -> UnitQuaternion<f64> {
        let a = k as f64;
        UnitQuaternion::from_euler_angles(1.3 * a + 0.4, -0.9 * a + 2.1, 2.7 * a - 1.0)
    }

    /// Each sensor's q_earth_sensor in `joints` (θ1..θ7 per side) of a subject facing ψ, with
    /// mountings `x`, the trunk turned by `trunk`.
    fn sensors(joints: [[f64; 7]; 2], psi: f64, x: &[UnitQuaternion<f64>; 7], trunk: UnitQuaternion<f64>) -> Vec<(Segment, UnitQuaternion<f64>)> {
        Segment::ALL
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let q_t_seg = match s {
                    Segment::Torso => UnitQuaternion::identity(),
                    Segment::Arm(side, link) => {
                        let arm = ArmModel { side: *side, upperarm_length_m: 0.3, forearm_length_m: 0.25, hand_length_m: 0.18, shoulder_width_m: 0.38 };
                        arm.q_torso_segment(*link, &joints[if *side == Side::Left { 0 } else { 1 }])
                    }
                };
                (*s, rz(psi) * trunk * q_t_seg * x[k])
            })
            .collect()
    }

    fn pose_joints(pose: Pose) -> [[f64; 7]; 2] {
        [pose.joint_angles(Side::Left), pose.joint_angles(Side::Right)]
    }

    /// A person's imprecise pose: every joint a few degrees off (deterministic per `k`).
    fn sloppy(pose: Pose, k: usize, deg: f64) -> [[f64; 7]; 2] {
        let mut q = pose_joints(pose);
        for (i, arm) in q.iter_mut().enumerate() {
            for (j, v) in arm.iter_mut().enumerate() {
                *v += deg.to_radians() * ((7 * i + j + 3 * k) as f64 * 2.39).sin();
            }
        }
        q
    }

    #[test]
    fn well_held_poses_fit_under_any_mounting_and_face_the_heading() {
        let p = PoseCheckParams::default();
        for k in 0..20 {
            let x: [UnitQuaternion<f64>; 7] = std::array::from_fn(|i| mounting(7 * k + i));
            let psi = 0.31 * k as f64 - 2.5;
            let lean = UnitQuaternion::from_euler_angles(0.03, -0.04, 0.0);
            let n = sensors(sloppy(Pose::N, k, 4.0), psi, &x, UnitQuaternion::identity());
            let t = sensors(sloppy(Pose::T, k + 1, 4.0), psi, &x, lean);
            let fit_t = check_pose(Pose::T, &n, &t, None, &p).unwrap_or_else(|e| panic!("k {k}: {e}"));
            let dpsi = (fit_t.heading_rad - psi).rem_euclid(TAU);
            assert!(dpsi.min(TAU - dpsi) < 5f64.to_radians(), "k {k}: heading {} for {psi}", fit_t.heading_rad);
            assert!(fit_t.worst.unwrap().1 < 15.0, "k {k}: {:?}", fit_t.worst);
            let f = sensors(sloppy(Pose::F, k + 2, 4.0), psi, &x, UnitQuaternion::identity());
            check_pose(Pose::F, &n, &f, Some(fit_t.heading_rad), &p).unwrap_or_else(|e| panic!("k {k}: {e}"));
            // Exact poses fit exactly.
            let exact = sensors(pose_joints(Pose::F), psi, &x, UnitQuaternion::identity());
            let n_exact = sensors(pose_joints(Pose::N), psi, &x, UnitQuaternion::identity());
            assert!(check_pose(Pose::F, &n_exact, &exact, Some(psi), &p).unwrap().worst.unwrap().1 < 1e-6);
        }
    }

    #[test]
    fn wrong_poses_are_refused_naming_the_sensor_and_the_pose() {
        let p = PoseCheckParams::default();
        let x: [UnitQuaternion<f64>; 7] = std::array::from_fn(mounting);
        let psi = 0.8;
        let n = sensors(pose_joints(Pose::N), psi, &x, UnitQuaternion::identity());
        // Still in the N-pose when the T-pose is asked: every arm segment is 90° off.
        let e = check_pose(Pose::T, &n, &n, None, &p).unwrap_err();
        let PoseMismatch::Off { pose, off_deg, turned_deg, expected_deg, .. } = e else { panic!("{e}") };
        assert_eq!(pose, Pose::T);
        assert!((off_deg - 90.0).abs() < 1.0 && turned_deg < 1e-6 && (expected_deg - 90.0).abs() < 1e-6, "{e}");
        // The F-pose held when the T-pose is asked (at any heading: the arms turn in the same
        // sense, not in opposite senses), and the T-pose when the F-pose is asked at T's heading.
        let f = sensors(pose_joints(Pose::F), psi, &x, UnitQuaternion::identity());
        let t = sensors(pose_joints(Pose::T), psi, &x, UnitQuaternion::identity());
        assert!(matches!(check_pose(Pose::T, &n, &f, None, &p), Err(PoseMismatch::Off { pose: Pose::T, .. })));
        let e = check_pose(Pose::F, &n, &t, Some(psi), &p).unwrap_err();
        assert!(matches!(e, PoseMismatch::Off { pose: Pose::F, off_deg, .. } if off_deg > 90.0), "{e}");
        // Only the left forearm bent (elbow at 60°): it is the one named, with the pose.
        let mut q = pose_joints(Pose::T);
        q[0][3] = 60f64.to_radians();
        let e = check_pose(Pose::T, &n, &sensors(q, psi, &x, UnitQuaternion::identity()), None, &p).unwrap_err();
        let lfa = Segment::Arm(Side::Left, Link::Forearm);
        assert!(matches!(e, PoseMismatch::Off { segment, pose: Pose::T, .. } if segment == lfa), "{e}");
        assert!(e.to_string().starts_with("left_forearm: not the T-pose"), "{e}");
        // The trunk turned round by 45° while the arms made the T-pose: the torso is named.
        let turned = sensors(pose_joints(Pose::T), psi, &x, rz(45f64.to_radians()));
        let e = check_pose(Pose::T, &n, &turned, Some(psi), &p).unwrap_err();
        assert!(matches!(e, PoseMismatch::Off { segment: Segment::Torso, .. }), "{e}");
        // A segment without an N-pose.
        assert_eq!(check_pose(Pose::T, &n[..1], &t, None, &p), Err(PoseMismatch::NoReference { segment: Segment::ALL[1] }));
    }

    /// The messages the operator reads (thiserror's, the same text as the hand-written ones
    /// before; with the calibration's own errors).
    #[test]
    fn errors_read_as_the_operator_is_told() {
        use crate::arm::segment::{Link, Side};
        use crate::arm::CalibrationError;
        let forearm = Segment::Arm(Side::Left, Link::Forearm);
        let off = PoseMismatch::Off { segment: forearm, pose: Pose::T, off_deg: 31.4, turned_deg: 58.6, expected_deg: 90.0, limit_deg: 25.0 };
        assert_eq!(off.to_string(), "left_forearm: not the T-pose: 31° from it (turned 59° from the N-pose, the T-pose turns it 90°; limit 25°)");
        assert_eq!(PoseMismatch::NoReference { segment: Segment::Torso }.to_string(), "torso: no N-pose to compare the pose with");
        let misfit = CalibrationError::PoseMisfit { segment: forearm, pose: Pose::T, misfit_deg: 23.4, limit_deg: 10.0 };
        assert_eq!(misfit.to_string(), "left_forearm: the T-pose differs from the N- and F-poses by 23° (limit 10°): a wrong pose, or the sensor moved on its strap");
        let misfit = CalibrationError::PoseMisfit { segment: forearm, pose: Pose::N, misfit_deg: 12.0, limit_deg: 10.0 };
        assert!(misfit.to_string().starts_with("left_forearm: the N-pose differs from the T- and F-poses by 12°"), "{misfit}");
        assert_eq!(CalibrationError::Duplicate(Segment::Torso).to_string(), "torso: listed twice in the calibration");
        assert_eq!(CalibrationError::NoArmSegment.to_string(), "calibration needs at least one arm segment: the torso alone does not define the heading");
    }
}
