//! The cubic Hermite curve between two values with their slopes: the offline smoother's model of
//! a rate where it was not measured (a clipped stretch, lost samples), as the rate of a moving
//! limb is smooth.

use std::ops::{Add, Mul};

/// The cubic Hermite curve at `u` ∈ [0, 1] from `p0` (slope `m0`) to `p1` (slope `m1`), the
/// slopes per unit of `u` (a slope in time times the span): h00·p0 + h10·m0 + h01·p1 + h11·m1.
pub fn hermite<T>(p0: T, m0: T, p1: T, m1: T, u: f64) -> T
where
    T: Copy + Add<Output = T> + Mul<f64, Output = T>,
{
    let (u2, u3) = (u * u, u * u * u);
    p0 * (2.0 * u3 - 3.0 * u2 + 1.0) + m0 * (u3 - 2.0 * u2 + u) + p1 * (-2.0 * u3 + 3.0 * u2) + m1 * (u3 - u2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn the_curve_passes_its_ends_with_their_slopes_and_is_exact_for_a_cubic() {
        // f(u) = u³ − 2u + 1: f(0) = 1, f'(0) = −2, f(1) = 0, f'(1) = 1.
        let f = |u: f64| u * u * u - 2.0 * u + 1.0;
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            assert!((hermite(1.0, -2.0, 0.0, 1.0, u) - f(u)).abs() < 1e-12);
        }
        let v = hermite(Vector3::new(1.0, 2.0, 3.0), Vector3::zeros(), Vector3::new(3.0, 2.0, 1.0), Vector3::zeros(), 0.5);
        assert!((v - Vector3::new(2.0, 2.0, 2.0)).norm() < 1e-12);
    }
}
