//! The paper's recursive hard-iron calibration, eqs. (10)–(15).
//!
//! A magnetometer with a hard-iron offset c reads m = B + c with ‖B‖ = R_B constant (the earth's
//! field), so its readings lie on a sphere: ‖m − c‖² = R_B² (eq. (10)). Expanded, this is linear in
//! the state x = (c_x, c_y, c_z, k) with k = ‖c‖² − R_B²:
//!
//!   y = ‖m‖² = H x,   H = [2m_x, 2m_y, 2m_z, −1],
//!
//! so a linear Kalman filter with a constant state estimates it (eqs. (13)–(14)): K = P Hᵀ/(H P Hᵀ
//! + R), x ← x + K (y − H x), P ← (I − K H) P.
//!
//! **Eq. (15), as printed** (`RateLaw::Paper`, the paper method's default): the measurement noise
//! follows the gyroscope rate, R = 1/‖ω‖ for ‖ω‖ < l and R = 1/l for ‖ω‖ ≥ l, "to give more
//! relevance to the measures taken with a higher angular velocity". What the paper leaves open,
//! and what we assume:
//! - *Units.* ω in rad/s and m in µT, so R is in µT⁴ (the unit of y = ‖m‖²'s variance) with the
//!   printed numbers: R = 1/‖ω‖ µT⁴. With a constant state and no process noise the filter is a
//!   recursive weighted least-squares fit with weights 1/R = min(‖ω‖, l), so R's absolute scale
//!   only sets how much the prior (`offset_prior_ut`) counts against the data (next to nothing);
//!   the relative weights are the paper's whatever the unit.
//! - *R at ω = 0.* The limit of 1/‖ω‖, R = ∞: the reading changes nothing (K = 0). A gyroscope's
//!   noise and bias make an exact zero rare; any ‖ω‖ > 0 updates, however small.
//! - *The state.* Eq. (9) writes a three-element state (the offset c), while the measurement of
//!   eq. (10) keeps the radius term R_B², which is unknown (the local field is not given). We
//!   make the state four elements, (c, k): the only way the sphere equation is linear in it.
//!
//! **Gated** (`RateLaw::Gated`, ours, an option of the paper method: `mag_cal_gated`): no update
//! below l, so a still sensor, whose repeated readings all sit on one point of the sphere, teaches
//! nothing; above it R = s/‖ω‖ with s = (2‖m‖σ_m)² · ω_ref, ω_ref = 1 rad/s: (2‖m‖σ_m)² is the
//! variance of ‖m‖² caused by a per-axis field error σ_m [µT] (d‖m‖² = 2 m·dm), and ω_ref/‖ω‖
//! counts a sample fully at 1 rad/s and less when turning slower, when consecutive readings
//! repeat the same point of the sphere and their errors are correlated rather than independent.
//! σ_m is a parameter (default 1 µT: the MPU-9250's 0.6 µT resolution plus the unmodelled
//! soft-iron and field non-uniformity of a worn sensor). Its R is a variance in µT⁴, so the
//! covariance P means what it says and the convergence test on it is honest; the paper's R,
//! far below the readings' real noise, makes P claim convergence after a short arc.
//!
//! **Process noise** (ours). The paper's filter has none, so P only shrinks and it stops learning;
//! its stated aim is to follow a changing field. `offset_walk_ut_sqrt_s` > 0 lets the offset
//! random-walk (Q = q·Δt on c, and the matching (2‖c‖)²·q·Δt on k), so old readings fade. 0 in
//! paper mode.

use nalgebra::{Matrix4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// How the measurement noise R follows the gyroscope rate (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RateLaw {
    /// Eq. (15) as printed: R = 1/min(‖ω‖, l), every reading with ‖ω‖ > 0 updates.
    Paper,
    /// Ours: no update below l, R = (2‖m‖σ_m)²·(1 rad/s)/‖ω‖ above it.
    Gated,
}

/// Tuning of the hard-iron calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagCalParams {
    /// Eq. (15) as printed, or our gated law (module docs). Default: the paper's.
    pub rate_law: RateLaw,
    /// l of eq. (15) [rad/s]: the rate above which R stops falling (paper), or below which a
    /// sample is not used (gated). Default 0.2 rad/s (11 °/s): well above a still MPU-9250's
    /// gyroscope offset (±5 °/s).
    pub min_rate_rad_s: f64,
    /// σ_m [µT]: the per-axis field error that sets the scale of R in the gated law (module
    /// docs). Default 1 µT.
    pub field_noise_ut: f64,
    /// Prior standard deviation of each offset component [µT]. Default 100 µT: larger than any
    /// offset that leaves the MPU-9250's ±4800 µT range usable at earth-field resolution matters.
    pub offset_prior_ut: f64,
    /// The estimate counts as converged when every offset component's standard deviation is below
    /// this [µT]. Default 1 µT (about 1° of heading in a 50 µT field's horizontal part).
    pub converged_ut: f64,
    /// Random-walk intensity of the offset [µT/√s]; 0 (the paper) never forgets.
    pub offset_walk_ut_sqrt_s: f64,
    /// The range of field strengths R_B [µT] an estimate may imply and count as converged.
    /// Default 22–67 µT, the geomagnetic field's range over the earth's surface. It rejects the
    /// fit the sphere equation admits when readings cluster (a sensor moved more than turned, or
    /// moved through a non-uniform field): a tiny sphere centred on the cluster, c ≈ m, R_B ≈ 0.
    pub field_min_ut: f64,
    pub field_max_ut: f64,
}

impl MagCalParams {
    /// The defaults the fields' docs give; `rate_law` = `Paper` and `offset_walk_ut_sqrt_s` = 0
    /// are the paper's filter.
    pub const DEFAULT: Self =
        Self {
            rate_law: RateLaw::Paper,
            min_rate_rad_s: 0.2,
            field_noise_ut: 1.0,
            offset_prior_ut: 100.0,
            converged_ut: 1.0,
            offset_walk_ut_sqrt_s: 0.0,
            field_min_ut: 22.0,
            field_max_ut: 67.0,
        };
}

impl Default for MagCalParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Where P_ij is in `HardIronKalman::p`, which keeps P's upper triangle row by row (P00 P01 P02
/// P03 P11 P12 P13 P22 P23 P33): P is symmetric, so its 10 distinct entries are kept and updated,
/// not 16.
const P_INDEX: [[usize; 4]; 4] = [[0, 1, 2, 3], [1, 4, 5, 6], [2, 5, 7, 8], [3, 6, 8, 9]];
/// Where P_kk is in `HardIronKalman::p`.
const P_DIAGONAL: [usize; 4] = [0, 4, 7, 9];

/// `v ≥ b²` decides `√v ≥ b` (for b ≥ 0 and the correctly rounded, monotone square root) only
/// where v is clear of the rounded b² by more than its rounding: this factor puts the threshold
/// above (or, its reciprocal's counterpart `1 − 4ε`, below) the exact b² whatever b² rounded to.
const ABOVE_ROUNDING: f64 = 1.0 + 4.0 * f64::EPSILON;
const BELOW_ROUNDING: f64 = 1.0 - 4.0 * f64::EPSILON;

/// The constants `update` compares against, derived once from the parameters, so that the square
/// roots of eq. (15)'s ‖ω‖ and of the convergence test's field strength are taken only near their
/// thresholds: the same decisions and the same R to the bit, without a root per reading.
#[derive(Clone, Copy, Debug)]
struct Thresholds {
    /// Above this ‖ω‖², ‖ω‖ ≥ l for certain, so eq. (15)'s R = 1/l (`inv_l`).
    rate2_above_l: f64,
    /// 1/l, eq. (15)'s R at ‖ω‖ ≥ l (the same division `1/min(‖ω‖, l)` makes there).
    inv_l: f64,
    /// Within these R_B² [µT²], R_B is within `field_min_ut..=field_max_ut` for certain.
    field2_inside: (f64, f64),
}

impl Thresholds {
    fn new(p: &MagCalParams) -> Self {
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

/// [`HardIronKalman`]'s state (VQF's `getState`/`setState`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HardIronKalmanState {
    /// The offset c [µT] and k = ‖c‖² − R_B² [µT²].
    pub offset_ut: [f64; 3],
    pub k_ut2: f64,
    /// P's upper triangle row by row, P00 P01 P02 P03 P11 P12 P13 P22 P23 P33 [µT², µT³, µT⁴ as
    /// the entries pair c and k].
    pub covariance_upper: [f64; 10],
    /// The prior has been set from a first reading.
    pub started: bool,
    /// `converged()` as of the last change.
    pub converged: bool,
    /// Readings that updated the estimate.
    pub updates: u64,
}

/// The calibration's state: estimate x = (c, k), covariance P, counters.
#[derive(Clone, Debug)]
pub struct HardIronKalman {
    params: MagCalParams,
    thresholds: Thresholds,
    /// (c_x, c_y, c_z) [µT], k = ‖c‖² − R_B² [µT²].
    x: Vector4<f64>,
    /// P's upper triangle, indexed through `P_INDEX`.
    p: [f64; 10],
    started: bool,
    /// `converged()` as of the last change of x or P (checked there, not per reading).
    converged: bool,
    updates: u64,
}

impl HardIronKalman {
    pub fn new(params: MagCalParams) -> Self {
        Self { params, thresholds: Thresholds::new(&params), x: Vector4::zeros(), p: [0.0; 10], started: false, converged: false, updates: 0 }
    }

    pub fn params(&self) -> &MagCalParams {
        &self.params
    }

    /// The offset estimate c [µT] (zero before the first reading).
    pub fn offset_ut(&self) -> Vector3<f64> {
        self.x.fixed_rows::<3>(0).into_owned()
    }

    /// The radius R_B = √(‖c‖² − k) of the sphere [µT], i.e. the field's strength.
    pub fn field_strength_ut(&self) -> f64 {
        self.field_strength2_ut2().sqrt()
    }

    /// R_B² = max(‖c‖² − k, 0) [µT²].
    #[inline(always)]
    fn field_strength2_ut2(&self) -> f64 {
        (self.offset_ut().norm_squared() - self.x[3]).max(0.0)
    }

    /// The estimate (c_x, c_y, c_z, k) and its covariance P (units µT, µT²; µT², µT³, µT⁴).
    pub fn estimate(&self) -> (Vector4<f64>, Matrix4<f64>) {
        (self.x, Matrix4::from_fn(|i, j| self.p[P_INDEX[i][j]]))
    }

    pub fn state(&self) -> HardIronKalmanState {
        let x = &self.x;
        HardIronKalmanState {
            offset_ut: [x[0], x[1], x[2]],
            k_ut2: x[3],
            covariance_upper: self.p,
            started: self.started,
            converged: self.converged,
            updates: self.updates,
        }
    }

    pub fn set_state(&mut self, s: &HardIronKalmanState) {
        let [cx, cy, cz] = s.offset_ut;
        self.x = Vector4::new(cx, cy, cz, s.k_ut2);
        self.p = s.covariance_upper;
        (self.started, self.converged, self.updates) = (s.started, s.converged, s.updates);
    }

    /// Back to no reading (VQF's `resetState`).
    pub fn reset(&mut self) {
        *self = Self::new(self.params);
    }

    /// Every offset component's standard deviation is below `converged_ut`, and the implied
    /// field strength is within `field_min_ut..=field_max_ut`.
    #[inline]
    pub fn converged(&self) -> bool {
        self.converged
    }

    fn check_converged(&self) -> bool {
        let t = self.params.converged_ut * self.params.converged_ut;
        // The field strength only once the variances pass, and its square root only when R_B² is
        // within rounding of a bound (`Thresholds`): the same answer as comparing R_B itself.
        let field_ok = || {
            let f2 = self.field_strength2_ut2();
            let (lo2, hi2) = self.thresholds.field2_inside;
            (f2 >= lo2 && f2 <= hi2) || (self.params.field_min_ut..=self.params.field_max_ut).contains(&f2.sqrt())
        };
        self.started && self.p[P_DIAGONAL[0]] < t && self.p[P_DIAGONAL[1]] < t && self.p[P_DIAGONAL[2]] < t && field_ok()
    }

    /// The number of readings that updated the estimate.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// The reading with the estimated offset removed.
    #[inline]
    pub fn calibrated(&self, mag_ut: &Vector3<f64>) -> Vector3<f64> {
        mag_ut - self.offset_ut()
    }

    /// One reading `mag_ut` [µT] with the gyroscope reading `gyr_rad_s` over `dt_s`. Returns
    /// whether it updated the estimate (false at ‖ω‖ = 0, and below the threshold l with the
    /// gated law). Always inlined, as the attitude filter's update is (it runs once per sample
    /// in loops).
    #[inline(always)]
    pub fn update(&mut self, mag_ut: &Vector3<f64>, gyr_rad_s: &Vector3<f64>, dt_s: f64) -> bool {
        let y = mag_ut.norm_squared();
        if !self.started {
            self.start(y);
        }
        if self.params.offset_walk_ut_sqrt_s > 0.0 {
            self.add_process_noise(dt_s);
        }
        let Some(r) = self.measurement_noise(y, gyr_rad_s) else {
            return false;
        };
        // Eqs. (12)–(14), written out for H = [2m_x, 2m_y, 2m_z, −1] and a symmetric P:
        //   P Hᵀ = 2·(P_i0 m_x + P_i1 m_y + P_i2 m_z) − P_i3,   S = H P Hᵀ + R,
        //   x ← x + P Hᵀ·(y − H x)/S,   P ← (I − K H) P = P − (P Hᵀ)(P Hᵀ)ᵀ/S,
        // the last on P's 10 distinct entries (the outer product of one vector with itself is
        // symmetric, so P stays symmetric to the bit). Sums in nalgebra's order (a matrix-vector
        // product column by column, a 4-vector dot product pairwise), the same to the bit.
        let (mx, my, mz) = (2.0 * mag_ut.x, 2.0 * mag_ut.y, 2.0 * mag_ut.z);
        let p = &mut self.p;
        let ph: [f64; 4] = std::array::from_fn(|i| {
            let row = P_INDEX[i];
            p[row[0]] * mx + p[row[1]] * my + p[row[2]] * mz - p[row[3]]
        });
        let inv_s = 1.0 / ((mx * ph[0] + mz * ph[2]) + (my * ph[1] - ph[3]) + r);
        let x = &mut self.x;
        let gain = (y - ((mx * x[0] + mz * x[2]) + (my * x[1] - x[3]))) * inv_s;
        for (xi, phi) in x.iter_mut().zip(ph) {
            *xi += phi * gain;
        }
        for i in 0..4 {
            for j in i..4 {
                p[P_INDEX[i][j]] -= ph[i] * ph[j] * inv_s;
            }
        }
        self.updates += 1;
        self.converged = self.check_converged();
        true
    }

    /// R of eq. (15) for a reading with ‖m‖² = `y_ut2` at rate `gyr_rad_s` (module docs), or
    /// `None` when the reading is not used (R = ∞).
    #[inline(always)]
    fn measurement_noise(&self, y_ut2: f64, gyr_rad_s: &Vector3<f64>) -> Option<f64> {
        self.noise_at_rate2(y_ut2, gyr_rad_s.norm_squared())
    }

    /// `measurement_noise` given ‖ω‖² = `w2` [rad²/s²].
    #[inline(always)]
    fn noise_at_rate2(&self, y_ut2: f64, w2: f64) -> Option<f64> {
        let l = self.params.min_rate_rad_s;
        match self.params.rate_law {
            // Eq. (15): 1/min(‖ω‖, l), which is 1/l for certain above `rate2_above_l` (no root).
            RateLaw::Paper if w2 >= self.thresholds.rate2_above_l => Some(self.thresholds.inv_l),
            RateLaw::Paper if w2 > 0.0 => Some(1.0 / w2.sqrt().min(l)),
            RateLaw::Gated if w2 > l * l => {
                let sigma_y = 2.0 * self.params.field_noise_ut;
                Some(sigma_y * sigma_y * y_ut2 / w2.sqrt())
            }
            _ => None,
        }
    }

    /// The prior at the first reading: no offset (c = 0), so k = −‖m‖², with the prior spread of c
    /// and the matching spread of k (‖c‖² − R_B² moves by 2‖m‖·σ_c + σ_c² when c does).
    fn start(&mut self, y_ut2: f64) {
        let sc = self.params.offset_prior_ut;
        let sk = 2.0 * y_ut2.sqrt() * sc + sc * sc;
        self.x = Vector4::new(0.0, 0.0, 0.0, -y_ut2);
        self.p = [0.0; 10];
        for (k, v) in P_DIAGONAL.into_iter().zip([sc * sc, sc * sc, sc * sc, sk * sk]) {
            self.p[k] = v;
        }
        self.started = true;
    }

    fn add_process_noise(&mut self, dt_s: f64) {
        let q = self.params.offset_walk_ut_sqrt_s * self.params.offset_walk_ut_sqrt_s * dt_s;
        let c2 = self.offset_ut().norm_squared();
        for (k, v) in P_DIAGONAL.into_iter().zip([q, q, q, 4.0 * c2 * q]) {
            self.p[k] += v;
        }
        self.converged = self.check_converged();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// Readings of a 45 µT field plus `offset` while the sensor turns about a wandering axis.
    fn turning_readings(offset: Vector3<f64>, seconds: f64, rate_hz: f64) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        let b_earth = Vector3::new(20.0, 0.0, -40.3);
        let dt = 1.0 / rate_hz;
        let mut q = UnitQuaternion::identity();
        let mut out = Vec::new();
        let mut t: f64 = 0.0;
        // A deterministic pseudo-noise, ±0.3 µT per axis.
        let mut seed: u64 = 12345;
        let mut noise = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.6
        };
        while t < seconds {
            let w = Vector3::new((0.7 * t).sin() * 2.0, (0.3 * t).cos() * 1.5, 1.0);
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            let m = q.inverse() * b_earth + offset + Vector3::new(noise(), noise(), noise());
            out.push((m, w));
            t += dt;
        }
        out
    }

    #[test]
    fn learns_a_30_ut_offset_within_half_a_microtesla_in_30_s() {
        let offset: Vector3<f64> = Vector3::new(20.0, -20.0, 10.0); // ‖c‖ = 30 µT
        assert!((offset.norm() - 30.0).abs() < 0.05);
        for rate_law in [RateLaw::Paper, RateLaw::Gated] {
            let mut cal = HardIronKalman::new(MagCalParams { rate_law, ..MagCalParams::default() });
            for (m, w) in turning_readings(offset, 30.0, 100.0) {
                cal.update(&m, &w, 0.01);
            }
            let err = (cal.offset_ut() - offset).norm();
            assert!(err < 0.5, "{rate_law:?}: offset error {err} µT");
            assert!(cal.converged());
            assert!((cal.field_strength_ut() - 45.0).abs() < 0.5, "{rate_law:?}: {}", cal.field_strength_ut());
        }
    }

    #[test]
    fn eq_15_as_printed_r_is_one_over_the_rate_below_l_and_one_over_l_above() {
        let cal = HardIronKalman::new(MagCalParams::default());
        let l = MagCalParams::default().min_rate_rad_s;
        let y = 50.0 * 50.0;
        let r = |w: f64| cal.measurement_noise(y, &Vector3::new(0.6 * w, 0.0, -0.8 * w));
        assert_eq!(r(0.05), Some(1.0 / 0.05));
        assert_eq!(r(0.5 * l), Some(2.0 / l));
        assert_eq!(r(l), Some(1.0 / l));
        assert_eq!(r(3.0), Some(1.0 / l));
        assert_eq!(r(0.0), None, "R = ∞ at ω = 0");
        // The gated law: nothing below l, and R keeps falling above it, with the ‖m‖² factor.
        let gated = HardIronKalman::new(MagCalParams { rate_law: RateLaw::Gated, ..MagCalParams::default() });
        let rg = |w: f64| gated.measurement_noise(y, &Vector3::new(0.0, w, 0.0));
        assert_eq!(rg(0.5 * l), None);
        assert_eq!(rg(2.0), Some(4.0 * y / 2.0));
        assert_eq!(rg(4.0), Some(4.0 * y / 4.0));
    }

    /// `f` and the ulps around it.
    fn around(f: f64) -> impl Iterator<Item = f64> {
        (-40i64..=40).map(move |k| f64::from_bits((f.to_bits() as i64 + k).max(0) as u64))
    }

    #[test]
    fn the_thresholds_decide_as_the_square_roots_do_to_the_bit() {
        // Eq. (15)'s R and the convergence test's field range without their roots (`Thresholds`)
        // against the roots themselves, at and a few ulps around each bound, for bounds whose
        // squares round up, round down and are exact (and l = 0).
        for l in [0.2, 0.1, 1.0 / 3.0, 0.7, 1e-3, 2.0, 0.0, 1e-200, 1e200] {
            let cal = HardIronKalman::new(MagCalParams { min_rate_rad_s: l, ..MagCalParams::default() });
            for w2 in around(l * l).chain([0.0, f64::MIN_POSITIVE, 1e-300, 1e300, f64::INFINITY]) {
                let printed = (w2 > 0.0).then(|| 1.0 / w2.sqrt().min(l));
                let got = cal.noise_at_rate2(2500.0, w2);
                assert_eq!(got.map(f64::to_bits), printed.map(f64::to_bits), "l = {l}, ‖ω‖² = {w2:e}");
            }
        }
        for (lo, hi) in [(22.0, 67.0), (0.1, 1.0 / 3.0), (1.1, 1e200), (1e-200, 2.0), (0.0, f64::INFINITY), (30.0, 20.0)] {
            let mut cal = HardIronKalman::new(MagCalParams { field_min_ut: lo, field_max_ut: hi, ..MagCalParams::default() });
            cal.start(2500.0);
            cal.p = [0.0; 10];
            for f2 in around(lo * lo).chain(around(hi * hi)).chain([0.0, f64::MIN_POSITIVE, 1e-300, 1.0, 1e4, f64::MAX, f64::INFINITY]) {
                // c = 0, so R_B² = −k.
                cal.x = Vector4::new(0.0, 0.0, 0.0, -f2);
                let printed = (lo..=hi).contains(&cal.field_strength_ut());
                assert_eq!(cal.check_converged(), printed, "field {lo}..={hi} µT, R_B² = {f2:e}");
            }
        }
    }

    #[test]
    fn as_printed_a_slowly_turning_sensor_still_updates_and_gated_it_teaches_nothing() {
        let offset = Vector3::new(20.0, -20.0, 10.0);
        for rate_law in [RateLaw::Paper, RateLaw::Gated] {
            let mut cal = HardIronKalman::new(MagCalParams { rate_law, ..MagCalParams::default() });
            for (m, w) in turning_readings(offset, 30.0, 100.0) {
                cal.update(&m, &w, 0.01);
            }
            let before = cal.offset_ut();
            let n_before = cal.updates();
            // Five minutes still, a slightly wrong reading each time (as if the field had
            // changed), with a gyroscope showing its offset only.
            let m_still = Vector3::new(60.0, -10.0, 5.0);
            for _ in 0..30_000 {
                let used = cal.update(&m_still, &Vector3::new(0.03, 0.0, -0.04), 0.01);
                assert_eq!(used, rate_law == RateLaw::Paper);
            }
            match rate_law {
                RateLaw::Gated => {
                    assert_eq!(cal.updates(), n_before);
                    assert_eq!(cal.offset_ut(), before);
                }
                // Eq. (15) weighs each still reading a quarter of a turning one (0.05 against
                // l = 0.2 rad/s): the estimate follows the wrong reading.
                RateLaw::Paper => {
                    assert_eq!(cal.updates(), n_before + 30_000);
                    assert!((cal.offset_ut() - before).norm() > 1.0, "{}", cal.offset_ut() - before);
                }
            }
        }
    }

    #[test]
    fn with_process_noise_it_unlearns_an_offset_that_went_away() {
        let offset = Vector3::new(20.0, -20.0, 10.0);
        // With the gated law, whose R is the readings' variance, so that P and the walk's Q are
        // on one scale (the paper's R is far below it, module docs).
        let gated = MagCalParams { rate_law: RateLaw::Gated, ..MagCalParams::default() };
        let params = MagCalParams { offset_walk_ut_sqrt_s: 1.0, ..gated };
        let mut paper = HardIronKalman::new(gated);
        let mut forgetting = HardIronKalman::new(params);
        for (m, w) in turning_readings(offset, 60.0, 100.0) {
            paper.update(&m, &w, 0.01);
            forgetting.update(&m, &w, 0.01);
        }
        for (m, w) in turning_readings(Vector3::zeros(), 60.0, 100.0) {
            paper.update(&m, &w, 0.01);
            forgetting.update(&m, &w, 0.01);
        }
        assert!(forgetting.offset_ut().norm() < 1.0, "{}", forgetting.offset_ut());
        assert!(paper.offset_ut().norm() > 5.0, "the paper's filter keeps half its memory");
    }
}
