//! Online hard-iron calibration and the field model that magnetometer rejection tests against.
//!
//! A magnetometer with hard-iron offset b (a magnet moving with the sensor, the device's own
//! offset) reads m_k = R_kᵀ h + b, where R_k = q_inertial_sensor at sample k and h is the earth's
//! field in the gyroscope's inertial frame I, constant there up to the slow drift of that frame.
//! So b and h solve the linear least-squares problem
//!
//!   min Σ_k w_k |R_k (m_k − b) − h|²,   w_k = e^(−(t − t_k)/τ)   (τ = `hard_iron_tau_s`),
//!
//! whose normal equations need only five running sums: W = Σw, M = Σw R_k, u = Σw R_k m_k,
//! v = Σw m_k, q = Σw |m_k|². With M̄ = M/W (and ū, v̄, q̄ likewise), h = ū − M̄ b and
//! (I − M̄ᵀM̄) b = v̄ − M̄ᵀū; the mean squared residual is q̄ − 2 v̄·b + |b|² − |h|². The matrix
//! I − M̄ᵀM̄ measures how much the sensor has turned (0: one orientation only, 1: all of them);
//! where it is small, b is not observable and a prior decides (below).
//!
//! Three modes, with priors of weight ε (in units of the data's mean):
//! - **first learning** (with `hard_iron_from_power_on`, from power-on until the sensor has turned
//!   about all axes; otherwise the fit starts in tracking with b = 0): nothing is known yet, so b
//!   and h are both free (no prior), and the fit is accepted once it explains its data and the
//!   sensor has turned enough (`hard_iron_excitation_min`) about some axis: the middle eigenvalue
//!   of I − M̄ᵀM̄. Its smallest may stay small (a torso turns round and bends, but never tips
//!   over): that is the direction u of the sensor that kept to one inertial direction v, and an
//!   offset error δ along u only adds the constant R·δu ≈ δv to h, which the fit absorbs, so it
//!   does not turn the heading. Of the fits, the best-turned so far is kept.
//!   Readings are tested against the model of the first reading with b = 0 meanwhile, so a large
//!   offset shows as a disturbance; it must not start a relearning, which would hold h to that
//!   wrong field (b = 0 is not a learned offset).
//! - **tracking** (normal): h is free, b is held to its last learned offset with weight 1, so b
//!   moves only where the sensor has turned, and h follows the slow drift of I. A fit is accepted
//!   when its residual is small and the present sample fits the accepted model.
//! - **relearning**: a disturbance lasting `hard_iron_relearn_s` (a magnet attached to the sensor,
//!   or removed) restarts the fit with h held to the last accepted field: the earth's field has not
//!   turned in the inertial frame, so b = v̄ − M̄ᵀh is observable at once, without turning. A
//!   stationary magnet nearby does not fit this model once the sensor moves (its field is not
//!   constant in the sensor frame), so it is not learned. The fit returns to tracking once the
//!   sensor has turned enough (`hard_iron_excitation_min`) for b and h to be found together.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::lowpass::Smoothing;
use super::params::HapsuitParams;

mod eigenvalues;
use eigenvalues::eigenvalues_ascending;

/// How often the fit is solved [s]: the field model changes over seconds.
const SOLVE_PERIOD_S: f64 = 0.05;
/// Prior weight holding h to the field accepted before a relearning (data weight: 1); its
/// inverse holds b to the offset, so b absorbs the change.
const FIELD_PRIOR_WEIGHT: f64 = 100.0;
/// Prior weight holding b to its last learned value in tracking mode: as much as a memory's
/// worth of readings from all orientations, so the offset moves only when the data clearly say
/// so (a weaker prior let b absorb the inertial frame's drift and the room's field gradients).
const OFFSET_PRIOR_WEIGHT: f64 = 1.0;
/// Prior weight holding b to zero during the first learning: only a regularisation, so the
/// solve stays defined before the sensor has turned (the fit is not accepted then anyway).
const FIRST_OFFSET_PRIOR_WEIGHT: f64 = 1e-3;

/// The fit's running sums (module docs).
#[derive(Clone, Debug)]
struct FitSums {
    w: f64,
    m: Matrix3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    q: f64,
}

impl FitSums {
    fn zero() -> Self {
        Self { w: 0.0, m: Matrix3::zeros(), u: Vector3::zeros(), v: Vector3::zeros(), q: 0.0 }
    }
}

/// [`HardIron`]'s state: the fit's running sums (module docs), the accepted model, the mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HardIronState {
    /// W = Σw, M = Σw R_k (rows), u = Σw R_k m_k [µT], v = Σw m_k [µT], q = Σw |m_k|² [µT²].
    pub sum_w: f64,
    pub sum_r_inertial_sensor: [[f64; 3]; 3],
    pub sum_r_mag_ut: [f64; 3],
    pub sum_mag_ut: [f64; 3],
    pub sum_mag_sq_ut2: f64,
    /// The accepted offset b [µT], sensor frame, and the one tracking holds it to.
    pub offset_ut: [f64; 3],
    pub offset_prior_ut: [f64; 3],
    /// The accepted field h [µT], inertial frame, and the one a relearning holds it to.
    pub field_inertial_ut: [f64; 3],
    pub field_prior_inertial_ut: [f64; 3],
    /// The model has had its first reading.
    pub started: bool,
    /// Still in the first learning; it has accepted an offset; relearning.
    pub first: bool,
    pub learned: bool,
    pub relearning: bool,
    /// How long the readings have been disturbed [s], and since the last solve [s].
    pub disturbed_s: f64,
    pub since_solve_s: f64,
    /// The last fit's smallest and middle eigenvalue of I − M̄ᵀM̄, and the largest middle one a
    /// first-learning fit was accepted with.
    pub excitation: f64,
    pub turned: f64,
    pub best_turned: f64,
    /// The last fit's RMS residual [µT], and whether it explained its data.
    pub fit_rms_ut: f64,
    pub fit_consistent: bool,
}

/// The online calibration: running sums, accepted model, mode and diagnostics.
#[derive(Clone, Debug)]
pub struct HardIron {
    sums: FitSums,
    forget: Smoothing,
    offset_ut: Vector3<f64>,
    offset_prior_ut: Vector3<f64>,
    field_prior_inertial_ut: Vector3<f64>,
    field_inertial_ut: Vector3<f64>,
    started: bool,
    /// Still in the first learning (b and h free): until the sensor has turned about all axes.
    first: bool,
    /// The first learning has accepted an offset.
    learned: bool,
    relearning: bool,
    disturbed_s: f64,
    since_solve_s: f64,
    excitation: f64,
    /// The last fit's middle eigenvalue of I − M̄ᵀM̄ (how much the sensor has turned about some axis).
    turned: f64,
    /// The largest `turned` of a fit accepted in the first learning.
    best_turned: f64,
    fit_rms_ut: f64,
    fit_consistent: bool,
    enabled: bool,
    residual_max: f64,
    /// (residual_max·|h|)² for the accepted h [µT²].
    residual_max_sq_ut2: f64,
    relearn_s: f64,
    excitation_min: f64,
}

impl HardIron {
    pub fn new(p: &HapsuitParams) -> Self {
        Self {
            sums: FitSums::zero(),
            forget: Smoothing::new(p.hard_iron_tau_s),
            offset_ut: Vector3::zeros(),
            offset_prior_ut: Vector3::zeros(),
            field_prior_inertial_ut: Vector3::zeros(),
            field_inertial_ut: Vector3::zeros(),
            started: false,
            first: p.hard_iron_from_power_on,
            learned: false,
            relearning: false,
            disturbed_s: 0.0,
            since_solve_s: 0.0,
            excitation: 0.0,
            turned: 0.0,
            best_turned: 0.0,
            fit_rms_ut: 0.0,
            fit_consistent: true,
            enabled: p.hard_iron_enabled,
            residual_max: p.mag_residual_max,
            residual_max_sq_ut2: 0.0,
            relearn_s: p.hard_iron_relearn_s,
            excitation_min: p.hard_iron_excitation_min,
        }
    }

    pub fn state(&self) -> HardIronState {
        let s = &self.sums;
        HardIronState {
            sum_w: s.w,
            sum_r_inertial_sensor: std::array::from_fn(|i| std::array::from_fn(|j| s.m[(i, j)])),
            sum_r_mag_ut: s.u.into(),
            sum_mag_ut: s.v.into(),
            sum_mag_sq_ut2: s.q,
            offset_ut: self.offset_ut.into(),
            offset_prior_ut: self.offset_prior_ut.into(),
            field_inertial_ut: self.field_inertial_ut.into(),
            field_prior_inertial_ut: self.field_prior_inertial_ut.into(),
            started: self.started,
            first: self.first,
            learned: self.learned,
            relearning: self.relearning,
            disturbed_s: self.disturbed_s,
            since_solve_s: self.since_solve_s,
            excitation: self.excitation,
            turned: self.turned,
            best_turned: self.best_turned,
            fit_rms_ut: self.fit_rms_ut,
            fit_consistent: self.fit_consistent,
        }
    }

    pub fn set_state(&mut self, s: &HardIronState) {
        let m = &s.sum_r_inertial_sensor;
        self.sums = FitSums { w: s.sum_w, m: Matrix3::from_fn(|i, j| m[i][j]), u: s.sum_r_mag_ut.into(), v: s.sum_mag_ut.into(), q: s.sum_mag_sq_ut2 };
        self.offset_ut = s.offset_ut.into();
        self.offset_prior_ut = s.offset_prior_ut.into();
        self.field_inertial_ut = s.field_inertial_ut.into();
        self.field_prior_inertial_ut = s.field_prior_inertial_ut.into();
        // The rejection bound follows from the accepted field, as `update` and `solve` set it.
        self.residual_max_sq_ut2 = (self.residual_max * self.residual_max) * self.field_inertial_ut.norm_squared();
        (self.started, self.first, self.learned, self.relearning) = (s.started, s.first, s.learned, s.relearning);
        (self.disturbed_s, self.since_solve_s) = (s.disturbed_s, s.since_solve_s);
        (self.excitation, self.turned, self.best_turned) = (s.excitation, s.turned, s.best_turned);
        (self.fit_rms_ut, self.fit_consistent) = (s.fit_rms_ut, s.fit_consistent);
    }

    /// The accepted hard-iron offset b [µT], sensor frame (zero when calibration is off).
    pub fn offset_ut(&self) -> &Vector3<f64> {
        &self.offset_ut
    }

    /// The accepted field model h [µT] in the inertial frame.
    pub fn field_inertial_ut(&self) -> &Vector3<f64> {
        &self.field_inertial_ut
    }

    /// Whether the first learning has accepted an offset.
    pub fn learned(&self) -> bool {
        self.learned
    }

    /// Whether a detected change is being learned (h held, b refitted).
    pub fn relearning(&self) -> bool {
        self.relearning
    }

    /// The last fit's smallest eigenvalue of I − M̄ᵀM̄ (how much the sensor has turned).
    pub fn excitation(&self) -> f64 {
        self.excitation
    }

    /// The last fit's root-mean-square residual [µT].
    pub fn fit_rms_ut(&self) -> f64 {
        self.fit_rms_ut
    }

    /// Feeds one reading `mag_ut` with `r_inertial_sensor`; returns the calibrated reading turned
    /// into the inertial frame, and whether it is disturbed (does not fit the accepted model).
    #[inline]
    pub fn update(&mut self, r_inertial_sensor: &Matrix3<f64>, mag_ut: &Vector3<f64>, dt_s: f64) -> (Vector3<f64>, bool) {
        if !self.started {
            self.started = true;
            self.field_inertial_ut = r_inertial_sensor * (mag_ut - self.offset_ut);
            self.residual_max_sq_ut2 = (self.residual_max * self.residual_max) * self.field_inertial_ut.norm_squared();
        }
        let mag_inertial = r_inertial_sensor * (mag_ut - self.offset_ut);
        let disturbed = (mag_inertial - self.field_inertial_ut).norm_squared() > self.residual_max_sq_ut2;

        let keep = 1.0 - self.forget.alpha(dt_s);
        let s = &mut self.sums;
        s.w = keep * s.w + 1.0;
        s.m = s.m * keep + r_inertial_sensor;
        s.u = s.u * keep + r_inertial_sensor * mag_ut;
        s.v = s.v * keep + mag_ut;
        s.q = keep * s.q + mag_ut.norm_squared();

        self.disturbed_s = if disturbed { self.disturbed_s + dt_s } else { 0.0 };
        // While relearning, a fit that still explains its data is kept: the disturbance it learns
        // is the one that started it.
        if !self.first && self.disturbed_s >= self.relearn_s && !(self.relearning && self.fit_consistent) {
            self.start_relearning();
        }
        self.since_solve_s += dt_s;
        if self.since_solve_s >= SOLVE_PERIOD_S {
            self.since_solve_s = 0.0;
            self.solve(dt_s);
        }
        (mag_inertial, disturbed)
    }

    /// The inertial frame was lost (a rotation that is not known): the fit's past readings and
    /// the field model are in the old frame, so they are dropped and the model starts again from
    /// the next reading with the offset kept (b is fixed to the sensor, the rotation did not
    /// change it). No disturbance is pending.
    pub fn reframe(&mut self) {
        self.sums = FitSums::zero();
        self.started = false;
        self.relearning = false;
        self.disturbed_s = 0.0;
    }

    /// A lasting disturbance: forget the fit and learn b again with h held.
    fn start_relearning(&mut self) {
        self.sums = FitSums::zero();
        self.relearning = true;
        self.field_prior_inertial_ut = self.field_inertial_ut;
        self.fit_consistent = true;
        self.disturbed_s = 0.0;
    }

    /// Solves the fit with the mode's priors and accepts it when it explains the data.
    fn solve(&mut self, dt_s: f64) {
        let s = &self.sums;
        let inv_w = 1.0 / s.w;
        let (m, u, v, q) = (s.m * inv_w, s.u * inv_w, s.v * inv_w, s.q * inv_w);
        let mtm = m.transpose() * m;
        let [smallest, middle, _] = eigenvalues_ascending(&(Matrix3::identity() - mtm));
        self.excitation = smallest.max(0.0);
        self.turned = middle.max(0.0);
        let (eps_b, eps_h) = if self.first {
            (FIRST_OFFSET_PRIOR_WEIGHT, 0.0)
        } else if self.relearning {
            (1.0 / FIELD_PRIOR_WEIGHT, FIELD_PRIOR_WEIGHT)
        } else {
            (OFFSET_PRIOR_WEIGHT, 0.0)
        };
        let h_prior = self.field_prior_inertial_ut;
        let b = if self.enabled {
            // [(1+ε_b) I − M̄ᵀM̄/(1+ε_h)] b = v̄ + ε_b b₀ − M̄ᵀ(ū + ε_h h₀)/(1+ε_h)
            let a = Matrix3::identity() * (1.0 + eps_b) - mtm / (1.0 + eps_h);
            let rhs = v + self.offset_prior_ut * eps_b - m.transpose() * (u + h_prior * eps_h) / (1.0 + eps_h);
            match a.cholesky() {
                Some(c) => c.solve(&rhs),
                None => return,
            }
        } else {
            Vector3::zeros()
        };
        let h = (u - m * b + h_prior * eps_h) / (1.0 + eps_h);
        // Mean squared residual of the fit: mean |R(m − b) − h|², expanded over the sums.
        let ms = q - 2.0 * v.dot(&b) + b.norm_squared() - 2.0 * h.dot(&(u - m * b)) + h.norm_squared();
        self.fit_rms_ut = ms.max(0.0).sqrt();
        let consistent = self.fit_rms_ut <= self.residual_max * h.norm();
        self.fit_consistent = consistent;
        let accept = if self.first {
            // The best-turned fit so far: as the memory forgets the turns of a sensor that then
            // keeps still, the fits lose b's observability and are not taken. Turned about all
            // axes, the fit ends the first learning.
            let turned = self.excitation >= self.excitation_min || self.turned >= self.excitation_min.max(self.best_turned);
            consistent && turned && s.w * dt_s >= self.relearn_s
        } else if self.relearning {
            consistent && s.w * dt_s >= self.relearn_s
        } else {
            consistent && self.disturbed_s == 0.0
        };
        if accept {
            self.offset_ut = b;
            self.field_inertial_ut = h;
            self.residual_max_sq_ut2 = (self.residual_max * self.residual_max) * h.norm_squared();
            if self.first {
                self.learned = true;
                self.best_turned = self.turned;
            }
            if self.first && self.excitation >= self.excitation_min {
                self.first = false;
                self.offset_prior_ut = b;
            } else if self.relearning && self.excitation >= self.excitation_min {
                self.relearning = false;
                self.offset_prior_ut = b;
            }
        }
    }
}
