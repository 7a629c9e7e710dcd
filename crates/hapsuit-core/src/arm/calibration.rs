//! Sensor-to-segment calibration from the N-, T- and F-pose windows: the paper's eq. (16).
//!
//! In each pose p the model of SPEC.md fixes every segment's orientation in the torso frame,
//! Q_sp, and the torso frame at calibration is upright with heading ψ. A sensor's measured
//! orientation is then q_ES(s, p) = Rz(ψ) ⊗ Q_sp ⊗ X_s, X_s = q_segment_sensor the unknown mounting
//! (eq. (16) solved for the sensor-to-segment rotation). The unknowns ψ (one for the subject) and
//! X_s (one per sensor) are fitted by least squares over every segment and pose in the chordal
//! quaternion metric:
//! - ψ starts in closed form from the pose-to-pose rotations, which do not involve X_s:
//!   q_ES(s,p) ⊗ q_ES(s,N)⁻¹ = Rz(ψ)(Q_sp Q_sN⁻¹)Rz(ψ)⁻¹, so ψ is the 2-D Procrustes angle between
//!   the model's rotation vectors and the measured ones;
//! - then alternates two exact minimisations of the same objective: each X_s by quaternion
//!   averaging given ψ, and ψ as the principal direction of a 2×2 matrix given the X_s (the torso
//!   takes no part in this: its Q is the same in every pose, so it cannot tell ψ from its mounting).
//! Each sensor's residual says how well its three poses agree; a sensor whose one pose differs from
//! the other two by more than the limit refuses the calibration with a message that names it.

use nalgebra::{UnitQuaternion, Vector3};

use super::average::{mean_of, mean_rotation};
use super::model::{q_torso_segment_in_pose, Pose};
use super::segment::Segment;

/// The calibration's settings.
#[derive(Clone, Copy, Debug)]
pub struct CalibrationParams {
    /// A pose that differs from a sensor's other two poses by more than this refuses the
    /// calibration [deg]. Default 30°: on a real body (MuJoCo subjects, docs/mujoco-subjects.md)
    /// well-held poses differ by 11–28° in this leave-one-out measure (a carrying angle of up to
    /// 22° that SPEC's straight elbow lacks, the shoulder girdle, poses held a few degrees off),
    /// while a wrong pose is 45° or more off.
    pub max_pose_misfit_deg: f64,
}

impl Default for CalibrationParams {
    fn default() -> Self {
        CalibrationParams { max_pose_misfit_deg: 30.0 }
    }
}

/// One sensor's mean orientation q_earth_sensor in each pose window, in the order N, T, F.
#[derive(Clone, Debug)]
pub struct PoseWindows {
    pub segment: Segment,
    pub q_earth_sensor: [UnitQuaternion<f64>; 3],
}

/// How well one sensor fits the model of the poses.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorResidual {
    pub segment: Segment,
    /// Angle between the measured and the fitted orientation in each pose N, T, F [deg].
    pub pose_deg: [f64; 3],
    /// For each pose, the angle by which it differs from what the other two poses predict [deg].
    pub leave_one_out_deg: [f64; 3],
}

impl SensorResidual {
    /// Root mean square of `pose_deg` [deg].
    pub fn rms_deg(&self) -> f64 {
        (self.pose_deg.iter().map(|a| a * a).sum::<f64>() / 3.0).sqrt()
    }
}

/// A subject's calibration: heading at calibration and every sensor's mounting.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// ψ: the torso frame's heading at calibration, about the earth's z, from north [rad].
    pub heading_rad: f64,
    /// Each sensor's mounting q_segment_sensor.
    pub mountings: Vec<(Segment, UnitQuaternion<f64>)>,
    /// The residual of each sensor in the fit that produced the mounting (empty for a mounting
    /// that came from an N-pose-only re-calibration or a saved file).
    pub residuals: Vec<SensorResidual>,
}

/// Why a calibration was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// No arm segment: the heading cannot be told from the torso alone.
    #[error("calibration needs at least one arm segment: the torso alone does not define the heading")]
    NoArmSegment,
    /// A segment is listed twice.
    #[error("{0}: listed twice in the calibration")]
    Duplicate(Segment),
    /// A sensor's poses disagree.
    #[error(
        "{segment}: the {}-pose differs from the {}- and {}-poses by {misfit_deg:.0}° (limit {limit_deg:.0}°): a wrong pose, or the sensor moved on its strap",
        pose.name(),
        other_poses(*pose)[0],
        other_poses(*pose)[1]
    )]
    PoseMisfit { segment: Segment, pose: Pose, misfit_deg: f64, limit_deg: f64 },
}

/// The two poses other than `pose`, in protocol order.
fn other_poses(pose: Pose) -> [&'static str; 2] {
    let mut others = Pose::ALL.iter().filter(|p| **p != pose).map(|p| p.name());
    [others.next().unwrap_or_default(), others.next().unwrap_or_default()]
}

fn rz(psi: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi)
}

/// The mounting that best fits the given poses for heading ψ (quaternion average of
/// (Rz(ψ) Q_sp)⁻¹ q_ES(s, p)).
fn fit_mounting(w: &PoseWindows, psi: f64, poses: &[usize]) -> UnitQuaternion<f64> {
    let xs: Vec<_> = poses
        .iter()
        .map(|&p| (rz(psi) * q_torso_segment_in_pose(w.segment, Pose::ALL[p])).inverse() * w.q_earth_sensor[p])
        .collect();
    mean_of(&xs).expect("at least one pose")
}

/// ψ in closed form from the pose-to-pose rotation vectors of the arm segments.
fn initial_heading(windows: &[PoseWindows]) -> f64 {
    let (mut dot, mut cross) = (0.0, 0.0);
    for w in windows.iter().filter(|w| w.segment != Segment::Torso) {
        let q_n = q_torso_segment_in_pose(w.segment, Pose::N);
        for p in 1..3 {
            let a = (q_torso_segment_in_pose(w.segment, Pose::ALL[p]) * q_n.inverse()).scaled_axis();
            let b = (w.q_earth_sensor[p] * w.q_earth_sensor[0].inverse()).scaled_axis();
            dot += a.x * b.x + a.y * b.y;
            cross += a.x * b.y - a.y * b.x;
        }
    }
    cross.atan2(dot)
}

/// ψ given the mountings: maximises Σ ⟨r_sp, Rz(ψ)⟩², r_sp = q_ES(s,p) ⊗ (Q_sp X_s)⁻¹.
fn heading_given_mountings(windows: &[PoseWindows], x: &[UnitQuaternion<f64>]) -> f64 {
    let (mut m00, mut m01, mut m11) = (0.0, 0.0, 0.0);
    for (w, xs) in windows.iter().zip(x).filter(|(w, _)| w.segment != Segment::Torso) {
        for (p, pose) in Pose::ALL.iter().enumerate() {
            let r = w.q_earth_sensor[p] * (q_torso_segment_in_pose(w.segment, *pose) * xs).inverse();
            m00 += r.w * r.w;
            m01 += r.w * r.k;
            m11 += r.k * r.k;
        }
    }
    (2.0 * m01).atan2(m00 - m11)
}

fn angle_deg(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    a.angle_to(b).to_degrees()
}

impl Calibration {
    /// Calibrates from the N-, T- and F-pose windows of every sensor.
    pub fn from_poses(windows: &[PoseWindows], params: &CalibrationParams) -> Result<Calibration, CalibrationError> {
        for (i, w) in windows.iter().enumerate() {
            if windows[..i].iter().any(|o| o.segment == w.segment) {
                return Err(CalibrationError::Duplicate(w.segment));
            }
        }
        if windows.iter().all(|w| w.segment == Segment::Torso) {
            return Err(CalibrationError::NoArmSegment);
        }
        let all = [0, 1, 2];
        let mut psi = initial_heading(windows);
        let mut x: Vec<_> = windows.iter().map(|w| fit_mounting(w, psi, &all)).collect();
        // Alternating exact minimisations: monotone in the objective; converges in a few steps
        // because the poses are 90° apart and the problem is well conditioned.
        for _ in 0..100 {
            let next = heading_given_mountings(windows, &x);
            let step = crate::arm::joint_angles::wrap_pi(next - psi).abs();
            psi = next;
            x = windows.iter().map(|w| fit_mounting(w, psi, &all)).collect();
            if step < 1e-12 {
                break;
            }
        }
        let residuals: Vec<SensorResidual> = windows
            .iter()
            .zip(&x)
            .map(|(w, xs)| {
                let mut pose_deg = [0.0; 3];
                let mut loo_deg = [0.0; 3];
                for (p, pose) in Pose::ALL.iter().enumerate() {
                    let q_fit = rz(psi) * q_torso_segment_in_pose(w.segment, *pose);
                    pose_deg[p] = angle_deg(&(q_fit * xs), &w.q_earth_sensor[p]);
                    let others: Vec<usize> = all.iter().copied().filter(|&o| o != p).collect();
                    let x_loo = fit_mounting(w, psi, &others);
                    loo_deg[p] = angle_deg(&(q_fit * x_loo), &w.q_earth_sensor[p]);
                }
                SensorResidual { segment: w.segment, pose_deg, leave_one_out_deg: loo_deg }
            })
            .collect();
        // Refuse on the worst sensor, naming the pose that disagrees with the other two.
        let worst = residuals
            .iter()
            .flat_map(|r| (0..3).map(move |p| (r, p)))
            .max_by(|a, b| a.0.leave_one_out_deg[a.1].total_cmp(&b.0.leave_one_out_deg[b.1]));
        if let Some((r, p)) = worst {
            if r.leave_one_out_deg[p] > params.max_pose_misfit_deg {
                return Err(CalibrationError::PoseMisfit {
                    segment: r.segment,
                    pose: Pose::ALL[p],
                    misfit_deg: r.leave_one_out_deg[p],
                    limit_deg: params.max_pose_misfit_deg,
                });
            }
        }
        Ok(Calibration {
            heading_rad: crate::arm::joint_angles::wrap_pi(psi),
            mountings: windows.iter().map(|w| w.segment).zip(x).collect(),
            residuals,
        })
    }

    /// An N-pose-only re-calibration (after a strap slipped): the subject stands in the N-pose
    /// facing the calibration heading ψ again, which is kept; each given sensor's mounting is
    /// re-solved from its N-pose orientation alone, X_s = (Rz(ψ) Q_sN)⁻¹ q_ES(s, N). The other
    /// sensors keep theirs.
    pub fn recalibrate_n_pose(&self, n_pose: &[(Segment, UnitQuaternion<f64>)]) -> Calibration {
        let mut out = self.clone();
        for (segment, q_es) in n_pose {
            let x = (rz(self.heading_rad) * q_torso_segment_in_pose(*segment, Pose::N)).inverse() * q_es;
            out.residuals.retain(|r| r.segment != *segment);
            match out.mountings.iter_mut().find(|(s, _)| s == segment) {
                Some(m) => m.1 = x,
                None => out.mountings.push((*segment, x)),
            }
        }
        out
    }

    /// The mounting q_segment_sensor of a segment's sensor.
    pub fn mounting(&self, segment: Segment) -> Option<&UnitQuaternion<f64>> {
        self.mountings.iter().find(|(s, _)| *s == segment).map(|(_, q)| q)
    }

    /// The segment's orientation in the earth frame from its sensor's: q_ES ⊗ X_s⁻¹.
    pub fn q_earth_segment(&self, segment: Segment, q_earth_sensor: &UnitQuaternion<f64>) -> Option<UnitQuaternion<f64>> {
        self.mounting(segment).map(|x| q_earth_sensor * x.inverse())
    }
}

/// The mean orientation of a window of estimates (for [`PoseWindows`]).
pub fn window_mean(q_earth_sensor: &[UnitQuaternion<f64>]) -> Option<UnitQuaternion<f64>> {
    mean_rotation(q_earth_sensor.iter().map(|q| (q, 1.0)))
}

#[cfg(test)]
mod tests;
