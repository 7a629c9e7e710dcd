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

mod thresholds;
use thresholds::Thresholds;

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
mod tests;
