//! The wrist centre from the segment orientations, not through the joint angles: the wrist
//! relative to the shoulder is the upper arm's vector (shoulder to elbow centre, fixed in its
//! segment frame) plus the forearm's (elbow to wrist centre, fixed in its frame), turned into the
//! torso frame, plus the shoulder centre's own shift where a girdle rhythm is given. In SPEC's
//! model the upper arm points along its frame 3's x (DH row 3 has a = l_ua) and the forearm along
//! its frame 5's y (row 5's d = l_fa lies along z₄, which is y₅), with no girdle; the functional
//! calibration (`functional`) learns both vectors from the motion. The elbow's and wrist's 2-DOF
//! projections cannot bend this position.

use nalgebra::{UnitQuaternion, Vector3};

use super::girdle::GirdleRhythm;
use super::model::ArmModel;
use super::segment::Side;

/// An arm's segment vectors and girdle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmGeometry {
    /// Shoulder centre to elbow centre in the upper arm's segment frame (DH frame 3) [m].
    pub upperarm_m: Vector3<f64>,
    /// Elbow centre to wrist centre in the forearm's segment frame (DH frame 5) [m].
    pub forearm_m: Vector3<f64>,
    /// The shoulder centre's motion with arm elevation; `None`: fixed in the torso (SPEC.md).
    pub girdle: Option<GirdleRhythm>,
}

impl ArmGeometry {
    /// SPEC.md's model: l_ua along x₃, l_fa along y₅, no girdle.
    pub fn spec(model: &ArmModel) -> Self {
        ArmGeometry { upperarm_m: Vector3::x() * model.upperarm_length_m, forearm_m: Vector3::y() * model.forearm_length_m, girdle: None }
    }

    /// The wrist centre relative to the shoulder centre's N-pose place, torso frame [m].
    pub fn wrist_torso_m(&self, side: Side, q_torso_upperarm: &UnitQuaternion<f64>, q_torso_forearm: &UnitQuaternion<f64>) -> Vector3<f64> {
        let upper = q_torso_upperarm * self.upperarm_m;
        let shift = self.girdle.map(|g| g.shoulder_shift_torso_m(side, &upper.normalize())).unwrap_or_else(Vector3::zeros);
        shift + upper + q_torso_forearm * self.forearm_m
    }
}

/// The wrist centre relative to the shoulder centre in SPEC's model, in the torso frame [m].
pub fn wrist_torso_m(
    model: &ArmModel,
    q_torso_upperarm: &UnitQuaternion<f64>,
    q_torso_forearm: &UnitQuaternion<f64>,
) -> Vector3<f64> {
    ArmGeometry::spec(model).wrist_torso_m(model.side, q_torso_upperarm, q_torso_forearm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::model::Pose;
    use crate::arm::segment::{Link, Side};

    #[test]
    fn matches_forward_kinematics() {
        for side in Side::BOTH {
            let m = ArmModel { side, upperarm_length_m: 0.31, forearm_length_m: 0.27, hand_length_m: 0.2, shoulder_width_m: 0.4 };
            let q = [0.5, -0.7, 1.2, 0.9, -1.4, 0.3, -0.2];
            let w = wrist_torso_m(&m, &m.q_torso_segment(Link::UpperArm, &q), &m.q_torso_segment(Link::Forearm, &q));
            assert!((w - m.wrist_torso_m(&q)).norm() < 1e-12);
        }
    }

    #[test]
    fn a_girdle_adds_its_shift_and_a_bent_forearm_vector_moves_the_wrist() {
        let m = ArmModel { side: Side::Left, upperarm_length_m: 0.3, forearm_length_m: 0.25, hand_length_m: 0.2, shoulder_width_m: 0.4 };
        let q = Pose::T.joint_angles(Side::Left);
        let (ua, fa) = (m.q_torso_segment(Link::UpperArm, &q), m.q_torso_segment(Link::Forearm, &q));
        let mut g = ArmGeometry::spec(&m);
        g.girdle = Some(GirdleRhythm::literature());
        let shift = GirdleRhythm::literature().shoulder_shift_torso_m(Side::Left, &Vector3::y());
        assert!((g.wrist_torso_m(Side::Left, &ua, &fa) - m.wrist_torso_m(&q) - shift).norm() < 1e-12);
        // A forearm vector 3 cm off its frame's y (a carrying angle) shows in the wrist.
        g.girdle = None;
        g.forearm_m += Vector3::z() * 0.03;
        assert!(((g.wrist_torso_m(Side::Left, &ua, &fa) - m.wrist_torso_m(&q)).norm() - 0.03).abs() < 1e-12);
    }

}
