//! The eigenvalues of a symmetric 3×3 matrix in closed form, for [`super::HardIron`]'s test of how
//! much the sensor has turned (the middle eigenvalue of I − M̄ᵀM̄).

use nalgebra::Matrix3;

/// The eigenvalues of a symmetric 3×3 matrix, smallest first, in closed form (the trigonometric
/// solution of the characteristic cubic).
pub(super) fn eigenvalues_ascending(a: &Matrix3<f64>) -> [f64; 3] {
    let p1 = a[(0, 1)].powi(2) + a[(0, 2)].powi(2) + a[(1, 2)].powi(2);
    let tr = a.trace() / 3.0;
    let p2 = (a[(0, 0)] - tr).powi(2) + (a[(1, 1)] - tr).powi(2) + (a[(2, 2)] - tr).powi(2) + 2.0 * p1;
    if p2 <= 1e-30 {
        return [tr; 3];
    }
    let p = (p2 / 6.0).sqrt();
    let b = (a - Matrix3::identity() * tr) / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let largest = tr + 2.0 * p * phi.cos();
    let smallest = tr + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    [smallest, 3.0 * tr - largest - smallest, largest]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    #[test]
    fn eigenvalues_match_a_known_spectrum() {
        let r = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1).to_rotation_matrix().into_inner();
        let a = r * Matrix3::from_diagonal(&Vector3::new(0.2, 0.9, 0.55)) * r.transpose();
        let e = eigenvalues_ascending(&a);
        for (got, want) in e.iter().zip([0.2, 0.55, 0.9]) {
            assert!((got - want).abs() < 1e-12, "{e:?}");
        }
        assert_eq!(eigenvalues_ascending(&Matrix3::identity()), [1.0; 3]);
    }
}
