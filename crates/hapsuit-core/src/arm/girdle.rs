//! The shoulder girdle's rhythm: the glenohumeral centre moves with the humerus' elevation, as
//! the clavicle elevates and protracts about the sternoclavicular joint (SPEC.md's model has the
//! shoulder centre fixed in the torso). A literature average, not fitted per subject:
//! - clavicle elevation ≈ 0.09° per degree of humerothoracic elevation (Ludewig et al., JBJS 91
//!   (2009) 378–389: 6–12° of clavicle elevation over 100–120° of arm elevation; Inman et al. 1944:
//!   the shoulder rises 2–3 cm by 90°);
//! - protraction ≈ 0.08°/° times the forward share of the humerus' direction (Roby-Brami et al.
//!   2003, forward reaching), retraction ≈ 0.04°/° times the sideways share (Ludewig et al. 2009);
//! - the clavicle 0.16 m long (14–16 cm), running back, out and slightly up from the sternum.
//!
//! The shift is measured from the N-pose (arm hanging: no elevation, no shift), as the truth's
//! shoulder point is the N-pose's.

use nalgebra::{UnitQuaternion, Vector3};

use super::segment::Side;

/// The rhythm's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GirdleRhythm {
    /// Sternoclavicular joint to glenohumeral centre, left side, torso frame [m] (mirrored in y
    /// for the right).
    pub clavicle_left_m: Vector3<f64>,
    /// Clavicle elevation per radian of humerus elevation.
    pub elevation_per_rad: f64,
    /// Clavicle protraction per radian of elevation, times the forward share.
    pub protraction_per_rad: f64,
    /// Clavicle retraction per radian of elevation, times the sideways share.
    pub retraction_per_rad: f64,
}

impl GirdleRhythm {
    /// The literature average above.
    pub fn literature() -> Self {
        GirdleRhythm {
            clavicle_left_m: Vector3::new(-0.25, 0.96, 0.1).normalize() * 0.16,
            elevation_per_rad: 0.09,
            protraction_per_rad: 0.08,
            retraction_per_rad: 0.04,
        }
    }

    /// The same clavicle with the three gains (elevation, protraction, retraction per radian)
    /// given, e.g. fitted to a subject (`functional`).
    pub fn with_gains(&self, gains: [f64; 3]) -> Self {
        GirdleRhythm { elevation_per_rad: gains[0], protraction_per_rad: gains[1], retraction_per_rad: gains[2], ..*self }
    }

    /// The humerus' elevation from hanging [rad] and the forward and sideways shares of its
    /// horizontal direction, and the clavicle's lever on `side`, torso frame.
    fn geometry(&self, side: Side, u: &Vector3<f64>) -> (f64, f64, f64, Vector3<f64>) {
        let elevation = (-u.z).clamp(-1.0, 1.0).acos();
        let horizontal = u.xy().norm().max(1e-9);
        let lever = Vector3::new(self.clavicle_left_m.x, side.sign() * self.clavicle_left_m.y, self.clavicle_left_m.z);
        (elevation, u.x.max(0.0) / horizontal, u.y.abs() / horizontal, lever)
    }

    /// The shift's first-order parts, one per gain: the shift is ≈ Σ gainᵢ · partᵢ (the arc's
    /// chord for small clavicle angles), torso frame [m per unit gain]. The functional
    /// calibration fits the gains to a subject through these.
    pub fn shift_parts_torso_m(&self, side: Side, humerus_dir_torso: &Vector3<f64>) -> [Vector3<f64>; 3] {
        let s = side.sign();
        let (elevation, forward, sideways, lever) = self.geometry(side, humerus_dir_torso);
        let up = (Vector3::x() * s).cross(&lever) * elevation;
        let ahead = (-Vector3::z() * s).cross(&lever) * elevation;
        [up, ahead * forward, -ahead * sideways]
    }

    /// The shoulder centre's shift from its N-pose place, torso frame [m], for the humerus
    /// pointing along the unit vector `humerus_dir_torso` (shoulder to elbow).
    pub fn shoulder_shift_torso_m(&self, side: Side, humerus_dir_torso: &Vector3<f64>) -> Vector3<f64> {
        let s = side.sign();
        let (elevation, forward, sideways, lever) = self.geometry(side, humerus_dir_torso);
        // Elevation about s·x_T (the lateral end up), then protraction about −s·z_T (forward).
        let up = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(Vector3::x() * s), self.elevation_per_rad * elevation);
        let protraction = (self.protraction_per_rad * forward - self.retraction_per_rad * sideways) * elevation;
        let fwd = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(-Vector3::z() * s), protraction);
        fwd * (up * lever) - lever
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shoulder_rises_two_to_three_cm_at_ninety_degrees_and_not_at_rest() {
        let g = GirdleRhythm::literature();
        for side in Side::BOTH {
            assert!(g.shoulder_shift_torso_m(side, &-Vector3::z()).norm() < 1e-12);
            // T-pose: the arm sideways, the shoulder up and (retraction) back.
            let t = g.shoulder_shift_torso_m(side, &(Vector3::y() * side.sign()));
            assert!(t.z > 0.02 && t.z < 0.03, "{side:?} {t}");
            assert!(t.x < 0.0 && t.y.abs() < 0.01, "{side:?} {t}");
            // F-pose: up and forward.
            let f = g.shoulder_shift_torso_m(side, &Vector3::x());
            assert!(f.z > 0.02 && f.x > 0.0, "{side:?} {f}");
        }
        // The first-order parts add up to the shift, to second order in the clavicle's angles.
        let u = Vector3::new(0.6, 0.3, -0.2).normalize();
        let p = g.shift_parts_torso_m(Side::Left, &u);
        let linear = p[0] * g.elevation_per_rad + p[1] * g.protraction_per_rad + p[2] * g.retraction_per_rad;
        let exact = g.shoulder_shift_torso_m(Side::Left, &u);
        assert!((linear - exact).norm() < 0.1 * exact.norm(), "{linear} {exact}");
        let doubled = g.with_gains([2.0 * g.elevation_per_rad, 2.0 * g.protraction_per_rad, 2.0 * g.retraction_per_rad]);
        assert!((doubled.shoulder_shift_torso_m(Side::Left, &u) - 2.0 * exact).norm() < 0.2 * exact.norm());
        // Mirror symmetry.
        let l = g.shoulder_shift_torso_m(Side::Left, &Vector3::new(0.5, 0.5, -0.7).normalize());
        let r = g.shoulder_shift_torso_m(Side::Right, &Vector3::new(0.5, -0.5, -0.7).normalize());
        assert!((l - Vector3::new(r.x, -r.y, r.z)).norm() < 1e-12);
    }
}
