//! The paper's attitude filter, eqs. (1)–(6), as its reference [5] (Madgwick et al. 2011) derives
//! it: each sample, the gyroscope's integration q_ω and one normalised gradient-descent step q_∇
//! on the accelerometer/magnetometer objective are blended, q = γ·q_∇ + (1 − γ)·q_ω.
//!
//! Parameters are kept independent of the sample rate. The paper's two per-sample numbers follow
//! from them at each step of length Δt:
//! - μ = ½·ω_max·Δt (eq. (5)): the gradient step must move the estimate at least as fast as the
//!   orientation can change ([5], the convergence condition μ_t = α‖q̇_ω‖Δt with α ≥ 1, bounded
//!   here by the fastest rotation to be followed, ω_max, so that q_∇ alone could track it);
//! - γ = β·Δt / μ = 2β/ω_max (eq. (6)): the weight that makes the correction's rate β, the
//!   gyroscope error [5]'s β stands for (β = √(3/4)·ω̃, ω̃ the gyroscope's error in rad/s).
//!
//! Note what eq. (6) implies and we keep, faithfully: the gyroscope's increment is weighted by
//! (1 − γ), so rotations are integrated (1 − γ) short and the gradient step makes up the rest.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::gradient::objective_gradient;

/// The paper filter's tuning, independent of the sample rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperAttitudeParams {
    /// β [rad/s]: the rate at which the gradient step corrects the estimate (quaternion units per
    /// second, as [5]'s β). Default 0.0756 = √(3/4)·5 °/s, the MPU-9250's specified gyroscope
    /// zero-rate offset (±5 °/s), the error the correction has to outrun.
    pub beta_rad_s: f64,
    /// ω_max [rad/s]: the fastest rotation the gradient step alone could follow; sets μ and γ.
    /// [5] asks for μ = α·‖q̇_ω‖·Δt with α ≫ 1, so that the gyroscope's weight (1 − γ) is ~1.
    /// Default 1745 = 50 × 2000 °/s (α = 50 over the MPU-9250's largest range): a rotation at
    /// full range is then integrated short by γ·34.9 rad/s = β/25, well within what β corrects.
    /// (With α = 1, ω_max = 34.9, the shortfall equals β/1 and fast trials drift.)
    pub omega_max_rad_s: f64,
}

impl Default for PaperAttitudeParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl PaperAttitudeParams {
    /// β = √(3/4)·5 °/s, ω_max = 50 × 2000 °/s (see the fields; a test checks the digits).
    pub const DEFAULT: Self = Self { beta_rad_s: 0.075_574_973_509_759_07, omega_max_rad_s: 1745.329_251_994_329_5 };

    /// γ of eq. (6), derived once: γ = β·Δt/μ with μ = ½·ω_max·Δt.
    pub fn gamma(&self) -> f64 {
        2.0 * self.beta_rad_s / self.omega_max_rad_s
    }
}

/// Which measurements the last update used.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AttitudeStep {
    /// The accelerometer reading had a direction and entered the gradient step.
    pub acc_used: bool,
    /// The magnetometer reading had a direction and entered the gradient step.
    pub mag_used: bool,
}

/// The paper filter's one state, the estimate (VQF's `getState`/`setState`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperAttitudeState {
    /// `q_earth_sensor` [w, x, y, z], as held (unit length to rounding).
    pub q_earth_sensor: [f64; 4],
}

/// The paper's filter: its constants and its one state, the estimate `q_earth_sensor`.
#[derive(Clone, Debug)]
pub struct PaperAttitude {
    params: PaperAttitudeParams,
    gamma: f64,
    half_omega_max_rad_s: f64,
    /// `q_earth_sensor`, unit length (kept as a plain quaternion: eq. (6) blends non-unit ones).
    q: Quaternion<f64>,
    /// The start `reset` goes back to.
    q0: Quaternion<f64>,
}

impl PaperAttitude {
    /// A filter starting at `q0_earth_sensor`. Panics on parameters that are not positive and
    /// finite (the builder in `orientation` checks them and reports an error instead).
    pub fn new(params: PaperAttitudeParams, q0_earth_sensor: UnitQuaternion<f64>) -> Self {
        assert!(params.beta_rad_s >= 0.0 && params.beta_rad_s.is_finite());
        assert!(params.omega_max_rad_s > 0.0 && params.omega_max_rad_s.is_finite());
        Self {
            params,
            gamma: params.gamma().min(1.0),
            half_omega_max_rad_s: 0.5 * params.omega_max_rad_s,
            q: *q0_earth_sensor.quaternion(),
            q0: *q0_earth_sensor.quaternion(),
        }
    }

    pub fn params(&self) -> &PaperAttitudeParams {
        &self.params
    }

    /// The estimate `q_earth_sensor`.
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::new_unchecked(self.q)
    }

    /// Restarts from a given orientation (e.g. the first sample's, see `init`).
    pub fn set_orientation(&mut self, q_earth_sensor: UnitQuaternion<f64>) {
        self.q = *q_earth_sensor.quaternion();
    }

    pub fn state(&self) -> PaperAttitudeState {
        PaperAttitudeState { q_earth_sensor: [self.q.w, self.q.i, self.q.j, self.q.k] }
    }

    pub fn set_state(&mut self, s: &PaperAttitudeState) {
        let [w, x, y, z] = s.q_earth_sensor;
        self.q = Quaternion::new(w, x, y, z);
    }

    /// Back to the orientation it was built with (VQF's `resetState`).
    pub fn reset(&mut self) {
        self.q = self.q0;
    }

    /// One sample, in the sensor frame: gyroscope [rad/s], accelerometer [any unit] and
    /// magnetometer [any unit, hard-iron offset already removed], over `dt_s` [s]. Always inlined:
    /// called once per sample in loops, where a call's argument passing through memory costs more
    /// than a tenth of the update.
    #[inline(always)]
    pub fn update(
        &mut self,
        gyr_rad_s: &Vector3<f64>,
        acc: &Vector3<f64>,
        mag: Option<&Vector3<f64>>,
        dt_s: f64,
    ) -> AttitudeStep {
        let q = self.q;
        // Eqs. (1)–(2): q̇_ω = ½ q ⊗ (0, ω), integrated over one step: q_ω = q + q̇_ω·Δt
        // (`q_omega_rate` = q ⊗ (0, ω) = 2·q̇_ω).
        let q_omega_rate = pure_product(&q, gyr_rad_s);
        let Some(a) = normalized(acc) else {
            // No direction to correct toward: the step is the gyroscope's alone.
            self.q = unit(q + q_omega_rate * (0.5 * dt_s));
            return AttitudeStep::default();
        };
        let m = mag.and_then(normalized);
        // Eqs. (3)–(5): the objective's gradient g; q_∇ = q − μ·g/‖g‖.
        let g = objective_gradient(&q, &a, m.as_ref());
        let g_norm2 = g.norm_squared();
        // Eq. (6), q ∝ γ·q_∇ + (1 − γ)·q_ω, with q_∇ and q_ω substituted:
        //   γ·q_∇ + (1 − γ)·q_ω = b − γμ·g/‖g‖,   b = q + (1 − γ)·½Δt·q ⊗ (0, ω),
        // and, since the renormalisation removes any positive factor, scaled by ‖g‖:
        //   q = w/‖w‖,   w = ‖g‖·b − γμ·g,   ‖w‖² = ‖g‖²·(‖b‖² + (γμ)²) − 2γμ·‖g‖·(b·g).
        // The same quaternion as blending q_∇ and q_ω literally (to rounding), with one division
        // instead of two, and ‖w‖ from sums that are ready before ‖g‖ is, on the chain of
        // dependent operations from one sample's estimate to the next.
        let b = q + q_omega_rate * ((1.0 - self.gamma) * 0.5 * dt_s);
        self.q = if g_norm2 > 0.0 {
            let gamma_mu = self.gamma * self.half_omega_max_rad_s * dt_s;
            let g_norm = g_norm2.sqrt();
            let w = b * g_norm - g * gamma_mu;
            // Products grouped so that ‖g‖ meets one multiplication on its way to ‖w‖, and ‖w‖
            // one division per component.
            let w_norm2 = g_norm2 * (b.norm_squared() + gamma_mu * gamma_mu) - g_norm * (2.0 * gamma_mu * b.dot(&g));
            w / w_norm2.sqrt()
        } else {
            // At the objective's minimum q_∇ = q: the blend is b.
            unit(b)
        };
        AttitudeStep { acc_used: true, mag_used: m.is_some() }
    }
}

/// q ⊗ (0, ω): nalgebra's product with the zero real part's terms left out, term for term in its
/// order otherwise, so the result is the same to the bit (bar the sign of a zero), in 12
/// multiplications instead of 16. ½·Δt is applied after as one factor: ½ is exact, so
/// (x·½)·Δt = x·(½·Δt) to the bit.
#[inline(always)]
pub(crate) fn pure_product(q: &Quaternion<f64>, w: &Vector3<f64>) -> Quaternion<f64> {
    Quaternion::new(
        -(q.i * w.x) - q.j * w.y - q.k * w.z,
        q.w * w.x + q.j * w.z - q.k * w.y,
        q.w * w.y - q.i * w.z + q.k * w.x,
        q.w * w.z + q.i * w.y - q.j * w.x,
    )
}

/// The direction of `v`, or `None` for a zero or non-finite reading (one division, not three;
/// `n2 < ∞` is false for NaN and ∞ alike, two comparisons instead of `is_finite`'s bit tests).
#[inline(always)]
fn normalized(v: &Vector3<f64>) -> Option<Vector3<f64>> {
    let n2 = v.norm_squared();
    (n2 > 0.0 && n2 < f64::INFINITY).then(|| v * (1.0 / n2.sqrt()))
}

/// `q` scaled to unit length (one division, not four).
#[inline(always)]
fn unit(q: Quaternion<f64>) -> Quaternion<f64> {
    q * (1.0 / q.norm())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gyroscope_only_integrates_a_constant_rate_exactly() {
        // Without an accelerometer direction the update is eq. (1)–(2) alone; the first-order step
        // plus renormalisation has an O(Δt³) error per step, so at 1 kHz a 90° turn is exact to
        // far better than 1e-6 rad.
        let mut f = PaperAttitude::new(PaperAttitudeParams::default(), UnitQuaternion::identity());
        let w = Vector3::new(0.3, -1.2, 0.5);
        let dt = 1e-3;
        let n = 1000;
        for _ in 0..n {
            f.update(&w, &Vector3::zeros(), None, dt);
        }
        let expected = UnitQuaternion::from_scaled_axis(w * (n as f64 * dt));
        assert!(f.orientation().angle_to(&expected) < 1e-6, "{}", f.orientation().angle_to(&expected));
    }

    #[test]
    fn defaults_are_what_their_docs_say() {
        let d = PaperAttitudeParams::default();
        assert!((d.beta_rad_s - 0.75_f64.sqrt() * 5.0_f64.to_radians()).abs() < 1e-15);
        assert!((d.omega_max_rad_s - 50.0 * 2000.0_f64.to_radians()).abs() < 1e-9);
    }

    #[test]
    fn gamma_follows_beta_and_omega_max() {
        let p = PaperAttitudeParams { beta_rad_s: 0.1, omega_max_rad_s: 20.0 };
        assert!((p.gamma() - 0.01).abs() < 1e-15);
    }
}
