//! The paper's recursive hard-iron calibration, eqs. (9)–(15).
//!
//! A magnetometer with a hard-iron offset c reads m = B + c with ‖B‖ = R_B constant (the earth's
//! field), so its readings lie on a sphere: ‖m − c‖² = R_B² (eq. (9)). Expanded, this is linear in
//! the state x = (c_x, c_y, c_z, k) with k = ‖c‖² − R_B² (eqs. (10)–(12)):
//!
//!   y = ‖m‖² = H x,   H = [2m_x, 2m_y, 2m_z, −1],
//!
//! so a linear Kalman filter with a constant state estimates it (eqs. (13)–(14)): K = P Hᵀ/(H P Hᵀ
//! + R), x ← x + K (y − H x), P ← (I − K H) P. Eq. (15) sets the measurement noise from the
//! gyroscope rate: R = s/‖ω‖ when ‖ω‖ > l, and no update below the threshold l, so a still sensor
//! (whose repeated readings all sit on one point of the sphere) teaches nothing.
//!
//! **The scale s of eq. (15).** The paper writes R = 1/‖ω‖ without units, yet R is the variance of
//! a measurement in µT². We take s = (2‖m‖σ_m)² · ω_ref with ω_ref = 1 rad/s: (2‖m‖σ_m)² is the
//! variance of ‖m‖² caused by a per-axis field error σ_m [µT] (d‖m‖² = 2 m·dm), and the factor
//! ω_ref/‖ω‖ keeps the paper's law, counting a sample fully at 1 rad/s and less when turning
//! slower, when consecutive readings repeat the same point of the sphere and their errors are
//! correlated rather than independent. σ_m is a parameter (default 1 µT: the MPU-9250's
//! 0.6 µT resolution plus the unmodelled soft-iron and field non-uniformity of a worn sensor).
//!
//! **Process noise.** The paper's filter has none, so P only shrinks and it stops learning; its
//! stated aim is to follow a changing field. `offset_walk_ut_sqrt_s` > 0 lets the offset random-walk
//! (Q = q·Δt on c, and the matching (2‖c‖)²·q·Δt on k), so old readings fade. 0 in paper mode.

use nalgebra::{Matrix4, Vector3, Vector4};

/// Tuning of the hard-iron calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagCalParams {
    /// l of eq. (15) [rad/s]: below this gyroscope rate a sample is not used. Default 0.2 rad/s
    /// (11 °/s): well above a still MPU-9250's gyroscope offset (±5 °/s), so rest teaches nothing.
    pub min_rate_rad_s: f64,
    /// σ_m [µT]: the per-axis field error that sets the scale of R (module docs). Default 1 µT.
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
    /// The defaults the fields' docs give; `offset_walk_ut_sqrt_s` = 0 is the paper's filter.
    pub const DEFAULT: Self =
        Self {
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

/// The calibration's state: estimate x = (c, k), covariance P, counters.
#[derive(Clone, Debug)]
pub struct HardIronKalman {
    params: MagCalParams,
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
        Self { params, x: Vector4::zeros(), p: [0.0; 10], started: false, converged: false, updates: 0 }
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
        (self.offset_ut().norm_squared() - self.x[3]).max(0.0).sqrt()
    }

    /// The state (c_x, c_y, c_z, k) and its covariance P (units µT, µT²; µT², µT³, µT⁴).
    pub fn state(&self) -> (Vector4<f64>, Matrix4<f64>) {
        (self.x, Matrix4::from_fn(|i, j| self.p[P_INDEX[i][j]]))
    }

    /// Every offset component's standard deviation is below `converged_ut`, and the implied
    /// field strength is within `field_min_ut..=field_max_ut`.
    #[inline]
    pub fn converged(&self) -> bool {
        self.converged
    }

    fn check_converged(&self) -> bool {
        let t = self.params.converged_ut * self.params.converged_ut;
        // The field strength (a square root) only once the variances pass.
        self.started
            && self.p[P_DIAGONAL[0]] < t
            && self.p[P_DIAGONAL[1]] < t
            && self.p[P_DIAGONAL[2]] < t
            && (self.params.field_min_ut..=self.params.field_max_ut).contains(&self.field_strength_ut())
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
    /// whether it updated the estimate (false below the rate threshold l, eq. (15)). Always
    /// inlined, as the attitude filter's update is (it runs once per sample in loops).
    #[inline(always)]
    pub fn update(&mut self, mag_ut: &Vector3<f64>, gyr_rad_s: &Vector3<f64>, dt_s: f64) -> bool {
        let y = mag_ut.norm_squared();
        if !self.started {
            self.start(y);
        }
        if self.params.offset_walk_ut_sqrt_s > 0.0 {
            self.add_process_noise(dt_s);
        }
        let w2 = gyr_rad_s.norm_squared();
        if !(w2 > self.params.min_rate_rad_s * self.params.min_rate_rad_s) {
            return false;
        }
        let gyr_norm_rad_s = w2.sqrt();
        // Eq. (15), with the scale s of the module docs.
        let sigma_y = 2.0 * self.params.field_noise_ut;
        let r = sigma_y * sigma_y * y / gyr_norm_rad_s;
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
        let mut cal = HardIronKalman::new(MagCalParams::default());
        for (m, w) in turning_readings(offset, 30.0, 100.0) {
            cal.update(&m, &w, 0.01);
        }
        let err = (cal.offset_ut() - offset).norm();
        assert!(err < 0.5, "offset error {err} µT");
        assert!(cal.converged());
        assert!((cal.field_strength_ut() - 45.0).abs() < 0.5, "{}", cal.field_strength_ut());
    }

    #[test]
    fn a_still_sensor_teaches_nothing_and_the_estimate_does_not_drift() {
        let offset = Vector3::new(20.0, -20.0, 10.0);
        let mut cal = HardIronKalman::new(MagCalParams::default());
        for (m, w) in turning_readings(offset, 30.0, 100.0) {
            cal.update(&m, &w, 0.01);
        }
        let before = cal.offset_ut();
        let n_before = cal.updates();
        // Five minutes still, a slightly wrong reading each time (as if the field had changed),
        // with a gyroscope showing its offset only: nothing is learned.
        let m_still = Vector3::new(60.0, -10.0, 5.0);
        for _ in 0..30_000 {
            assert!(!cal.update(&m_still, &Vector3::new(0.03, 0.0, -0.04), 0.01));
        }
        assert_eq!(cal.updates(), n_before);
        assert_eq!(cal.offset_ut(), before);
    }

    #[test]
    fn with_process_noise_it_unlearns_an_offset_that_went_away() {
        let offset = Vector3::new(20.0, -20.0, 10.0);
        let params = MagCalParams { offset_walk_ut_sqrt_s: 1.0, ..MagCalParams::default() };
        let mut paper = HardIronKalman::new(MagCalParams::default());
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
