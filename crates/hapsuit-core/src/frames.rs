//! Quaternion and frame conventions shared by every module (SPEC.md "Units and quaternions").
//!
//! The project stores quaternions as nalgebra's `UnitQuaternion<f64>` in memory and as
//! `[w, x, y, z]` arrays at every boundary (Python, files, wire). `q_ab` rotates b-frame vectors
//! into frame a: `v_a = q_ab * v_b`.

use nalgebra::{Quaternion, UnitQuaternion};

/// Standard gravity [m/s²].
pub const GRAVITY_M_S2: f64 = 9.80665;

/// A quaternion `[w, x, y, z]` as nalgebra's unit quaternion (normalised on the way in).
pub fn quat_from_wxyz(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// A unit quaternion as `[w, x, y, z]`, with the sign chosen so that `w >= 0` (q and −q are the
/// same rotation; SPEC.md allows either, and a canonical sign makes outputs comparable).
pub fn quat_to_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [s * q.w, s * q.i, s * q.j, s * q.k]
}

/// A unit quaternion's components `[w, x, y, z]` as held: no sign chosen, no renormalisation, so
/// [`quat_from_wxyz_exact`] gives it back to the bit (an estimator's state).
pub fn quat_to_wxyz_exact(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// The unit quaternion of `[w, x, y, z]` as given (not renormalised): [`quat_to_wxyz_exact`]'s inverse.
pub fn quat_from_wxyz_exact(q: &[f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// `q_enu_nwu`: the +90° turn about z that takes NWU vectors into ENU (north = ENU's y).
pub fn q_enu_nwu() -> UnitQuaternion<f64> {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    UnitQuaternion::new_unchecked(Quaternion::new(h, 0.0, 0.0, h))
}

/// Sensor-to-ENU from sensor-to-NWU: `q_enu_s = q_enu_nwu ⊗ q_nwu_s` (BROAD README).
pub fn nwu_to_enu(q_nwu_s: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    q_enu_nwu() * q_nwu_s
}

/// Sensor-to-NWU from sensor-to-ENU: `q_nwu_s = q_enu_nwu⁻¹ ⊗ q_enu_s`.
pub fn enu_to_nwu(q_enu_s: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    q_enu_nwu().inverse() * q_enu_s
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn nwu_north_is_enu_y() {
        // NWU's x (north) must land on ENU's y; NWU's y (west) on ENU's −x.
        let r = q_enu_nwu();
        assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
        assert!((r * Vector3::y() + Vector3::x()).norm() < 1e-15);
        assert!((r * Vector3::z() - Vector3::z()).norm() < 1e-15);
    }

    #[test]
    fn enu_nwu_round_trip_and_sign() {
        let q = quat_from_wxyz([-0.3, 0.5, -0.1, 0.8]);
        let back = enu_to_nwu(&nwu_to_enu(&q));
        assert!(back.angle_to(&q) < 1e-12);
        assert!(quat_to_wxyz(&q)[0] >= 0.0);
        let a = quat_to_wxyz(&q);
        let n = (a.iter().map(|v| v * v).sum::<f64>()).sqrt();
        assert!((n - 1.0).abs() < 1e-15);
    }
}
