//! Eq. (15)'s rate threshold and the convergence test's field range as bounds on squares, so
//! [`super::HardIronKalman::update`] decides without a square root per reading and exactly as the
//! roots would.

use super::MagCalParams;

/// `v ≥ b²` decides `√v ≥ b` (for b ≥ 0 and the correctly rounded, monotone square root) only
/// where v is clear of the rounded b² by more than its rounding: this factor puts the threshold
/// above (or, its reciprocal's counterpart `1 − 4ε`, below) the exact b² whatever b² rounded to.
const ABOVE_ROUNDING: f64 = 1.0 + 4.0 * f64::EPSILON;
const BELOW_ROUNDING: f64 = 1.0 - 4.0 * f64::EPSILON;

/// The constants `update` compares against, derived once from the parameters, so that the square
/// roots of eq. (15)'s ‖ω‖ and of the convergence test's field strength are taken only near their
/// thresholds: the same decisions and the same R to the bit, without a root per reading.
#[derive(Clone, Copy, Debug)]
pub(super) struct Thresholds {
    /// Above this ‖ω‖², ‖ω‖ ≥ l for certain, so eq. (15)'s R = 1/l (`inv_l`).
    pub(super) rate2_above_l: f64,
    /// 1/l, eq. (15)'s R at ‖ω‖ ≥ l (the same division `1/min(‖ω‖, l)` makes there).
    pub(super) inv_l: f64,
    /// Within these R_B² [µT²], R_B is within `field_min_ut..=field_max_ut` for certain.
    pub(super) field2_inside: (f64, f64),
}

impl Thresholds {
    pub(super) fn new(p: &MagCalParams) -> Self {
        let l = p.min_rate_rad_s;
        let (lo, hi) = (p.field_min_ut, p.field_max_ut);
        // Where a square underflows (or overflows), the smallest normal (largest finite) number
        // still decides on the safe side.
        let lo2 = if lo == 0.0 { 0.0 } else { (lo * lo * ABOVE_ROUNDING).max(f64::MIN_POSITIVE) };
        let hi2 = if hi.is_finite() { (hi * hi * BELOW_ROUNDING).min(f64::MAX) } else { hi * hi };
        Self {
            // At least the smallest normal number, so that l = 0 keeps ‖ω‖ = 0's R = ∞ (`None`).
            rate2_above_l: (l * l * ABOVE_ROUNDING).max(f64::MIN_POSITIVE),
            inv_l: 1.0 / l,
            field2_inside: (lo2, hi2),
        }
    }
}
