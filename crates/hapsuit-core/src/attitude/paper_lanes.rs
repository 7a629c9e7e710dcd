//! The paper's attitude filter, eqs. (1)–(6), for `N` sensors side by side: one update steps every
//! lane, each with its own samples and step length Δt, in a structure-of-arrays layout with no
//! branch per lane (a missing accelerometer or magnetometer direction is a mask, both sides are
//! computed and one is selected), so the compiler turns the loop over the lanes into SIMD
//! instructions. On x86-64 the update runs with AVX (4 lanes of f64 per instruction) when the
//! processor has it, else with the baseline's SSE2 (2 lanes). Choose `N` a multiple of 4: the
//! compiler vectorises whole groups of lanes only. The vectorisation is the compiler's choice and
//! not guaranteed: on this machine 8 lanes ran at 22.5 ns per sensor update (7 scalar filters
//! side by side: 46.8) in a release build with `CARGO_PROFILE_RELEASE_INCREMENTAL=true`, but at
//! ~60 ns in a non-incremental one, which left the loop scalar (bench/rust/benches/attitude.rs).
//! With one gradient call and one renormalisation per lane, by 1/‖x‖ (see `step`): 25.1 ns (the
//! scalar filter alone 68.6, criterion's median) at a load average of 18 on the 2 cores, which
//! distorts both; 3 AVX divisions and 5 square roots in the vectorised loop.
//!
//! The arithmetic is [`PaperAttitude::update`](super::PaperAttitude::update)'s, operation for
//! operation in its order, and the gradient is [`objective_gradient`] itself; the one difference
//! is the renormalisation's rounding (a multiplication by 1/‖w‖ for a division by ‖w‖, see
//! `step`). So each lane equals the scalar filter fed the same samples (tests/paper_lanes.rs holds that within 1e-12 on
//! BROAD and on synthetic streams with lanes of different Δt and missing magnetometer samples).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::gradient::objective_gradient;
use super::paper::{pure_product, PaperAttitudeParams, PaperAttitudeState};
use crate::orientation::OrientationError;

/// One update's samples for `N` lanes, structure of arrays: `gyr_rad_s[axis][lane]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneSamples<const N: usize> {
    /// Gyroscope [rad/s], sensor frame.
    pub gyr_rad_s: [[f64; N]; 3],
    /// Accelerometer [any unit], sensor frame.
    pub acc: [[f64; N]; 3],
    /// Magnetometer [any unit, hard-iron offset removed], sensor frame; read only where `has_mag`.
    pub mag: [[f64; N]; 3],
    /// The lane has a magnetometer sample this step (the scalar filter's `Some(mag)`).
    pub has_mag: [bool; N],
    /// The lane has a sample at all this step; a lane without one keeps its estimate.
    pub active: [bool; N],
    /// The lane's step length [s].
    pub dt_s: [f64; N],
}

impl<const N: usize> Default for LaneSamples<N> {
    fn default() -> Self {
        Self { gyr_rad_s: [[0.0; N]; 3], acc: [[0.0; N]; 3], mag: [[0.0; N]; 3], has_mag: [false; N], active: [false; N], dt_s: [0.0; N] }
    }
}

impl<const N: usize> LaneSamples<N> {
    /// Puts one lane's sample in (as the scalar filter's `update(gyr, acc, mag, dt)` takes it).
    pub fn set(&mut self, lane: usize, gyr_rad_s: &Vector3<f64>, acc: &Vector3<f64>, mag: Option<&Vector3<f64>>, dt_s: f64) {
        for axis in 0..3 {
            self.gyr_rad_s[axis][lane] = gyr_rad_s[axis];
            self.acc[axis][lane] = acc[axis];
            self.mag[axis][lane] = mag.map_or(0.0, |m| m[axis]);
        }
        self.has_mag[lane] = mag.is_some();
        self.active[lane] = true;
        self.dt_s[lane] = dt_s;
    }
}

/// `N` paper filters with one set of parameters: their estimates `q_earth_sensor`, by component
/// (`q[0]` the real parts w, then x, y, z).
#[derive(Clone, Debug)]
pub struct PaperLanes<const N: usize> {
    params: PaperAttitudeParams,
    gamma: f64,
    half_omega_max_rad_s: f64,
    q: [[f64; N]; 4],
    /// The starts `reset` goes back to.
    q0: [[f64; N]; 4],
}

impl<const N: usize> PaperLanes<N> {
    /// `N` filters starting at `q0_earth_sensor`; the parameters are checked as
    /// [`PaperAttitude::new`](super::PaperAttitude::new) checks them (same panics).
    pub fn new(params: PaperAttitudeParams, q0_earth_sensor: [UnitQuaternion<f64>; N]) -> Self {
        assert!(params.beta_rad_s >= 0.0 && params.beta_rad_s.is_finite());
        assert!(params.omega_max_rad_s > 0.0 && params.omega_max_rad_s.is_finite());
        let mut lanes = Self { params, gamma: params.gamma().min(1.0), half_omega_max_rad_s: 0.5 * params.omega_max_rad_s, q: [[0.0; N]; 4], q0: [[0.0; N]; 4] };
        for (lane, q0) in q0_earth_sensor.iter().enumerate() {
            lanes.set_orientation(lane, *q0);
        }
        lanes.q0 = lanes.q;
        lanes
    }

    /// Each lane's state, as the scalar filter's.
    pub fn state(&self) -> Vec<PaperAttitudeState> {
        let q = &self.q;
        (0..N).map(|l| PaperAttitudeState { q_earth_sensor: [q[0][l], q[1][l], q[2][l], q[3][l]] }).collect()
    }

    /// Sets every lane's state (`N` of them).
    pub fn set_state(&mut self, lanes: &[PaperAttitudeState]) -> Result<(), OrientationError> {
        if lanes.len() != N {
            return Err(OrientationError::StateMismatch(format!("{} lanes' states for {N} lanes", lanes.len())));
        }
        for (l, s) in lanes.iter().enumerate() {
            for (c, v) in s.q_earth_sensor.iter().enumerate() {
                self.q[c][l] = *v;
            }
        }
        Ok(())
    }

    /// Every lane back to the orientation it was built with.
    pub fn reset(&mut self) {
        self.q = self.q0;
    }

    pub fn params(&self) -> &PaperAttitudeParams {
        &self.params
    }

    /// Lane `lane`'s estimate `q_earth_sensor`.
    pub fn orientation(&self, lane: usize) -> UnitQuaternion<f64> {
        let q = &self.q;
        UnitQuaternion::new_unchecked(Quaternion::new(q[0][lane], q[1][lane], q[2][lane], q[3][lane]))
    }

    /// Restarts one lane from a given orientation.
    pub fn set_orientation(&mut self, lane: usize, q_earth_sensor: UnitQuaternion<f64>) {
        let q = q_earth_sensor.quaternion();
        [self.q[0][lane], self.q[1][lane], self.q[2][lane], self.q[3][lane]] = [q.w, q.i, q.j, q.k];
    }

    /// One step of every active lane.
    pub fn update(&mut self, s: &LaneSamples<N>) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the processor has AVX (checked just above).
            unsafe { self.update_avx(s) };
            return;
        }
        self.update_lanes(s);
    }

    /// [`Self::update_lanes`] compiled for AVX: the same operations (no FMA: that would round
    /// differently from the scalar filter), four lanes per instruction.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn update_avx(&mut self, s: &LaneSamples<N>) {
        self.update_lanes(s);
    }

    #[inline(always)]
    fn update_lanes(&mut self, s: &LaneSamples<N>) {
        let (gamma, half_omega_max) = (self.gamma, self.half_omega_max_rad_s);
        for l in 0..N {
            let q = Quaternion::new(self.q[0][l], self.q[1][l], self.q[2][l], self.q[3][l]);
            let gyr = Vector3::new(s.gyr_rad_s[0][l], s.gyr_rad_s[1][l], s.gyr_rad_s[2][l]);
            let acc = Vector3::new(s.acc[0][l], s.acc[1][l], s.acc[2][l]);
            let mag = Vector3::new(s.mag[0][l], s.mag[1][l], s.mag[2][l]);
            let next = step(&q, &gyr, &acc, &mag, s.has_mag[l], s.dt_s[l], gamma, half_omega_max);
            let next = if s.active[l] { next } else { q };
            [self.q[0][l], self.q[1][l], self.q[2][l], self.q[3][l]] = [next.w, next.i, next.j, next.k];
        }
    }
}

/// One lane's step, [`PaperAttitude::update`](super::PaperAttitude::update) without its branches.
/// Where the scalar filter branches, the lane selects operands instead of results, so the
/// divider and the square root run once per lane and step for what the scalar filter's cases
/// need between them (they are the slowest instructions, four lanes' worth every few cycles):
/// - the magnetometer's direction, or zero where there is none: the gradient's magnetometer
///   terms are then exact zeros (h = 0, b = 0, f_b = 0), so one call gives
///   `objective_gradient(q, a, None)` to the bit;
/// - one renormalisation of w (eq. (6)), of b (the objective's minimum) or of the gyroscope's step
///   alone (no accelerometer direction): x·(1/‖x‖), one division where the scalar filter's w/‖w‖
///   makes four. The two differ by a rounding per step, which the filter does not amplify
///   (tests/paper_lanes.rs: within 1e-12 of the scalar filter over whole BROAD trials).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn step(q: &Quaternion<f64>, gyr_rad_s: &Vector3<f64>, acc: &Vector3<f64>, mag: &Vector3<f64>, has_mag: bool, dt_s: f64, gamma: f64, half_omega_max_rad_s: f64) -> Quaternion<f64> {
    // Eqs. (1)–(2): q ⊗ (0, ω) = 2·q̇_ω.
    let q_omega_rate = pure_product(q, gyr_rad_s);
    let (a, acc_ok) = direction(acc);
    let (m, mag_ok) = direction(mag);
    let m = if has_mag && mag_ok { m } else { Vector3::zeros() };
    // Eqs. (3)–(5): the gradient, with the magnetometer's terms zero where it has no reading.
    let g = objective_gradient(q, &a, Some(&m));
    let g_norm2 = g.norm_squared();
    // Eq. (6), as the scalar filter writes it (see paper.rs).
    let b = q + q_omega_rate * ((1.0 - gamma) * 0.5 * dt_s);
    let gamma_mu = gamma * half_omega_max_rad_s * dt_s;
    let g_norm = g_norm2.sqrt();
    let w = b * g_norm - g * gamma_mu;
    let w_norm2 = g_norm2 * (b.norm_squared() + gamma_mu * gamma_mu) - g_norm * (2.0 * gamma_mu * b.dot(&g));
    // No accelerometer direction: the gyroscope's step alone; at the objective's minimum: b.
    let plain = select(acc_ok, b, q + q_omega_rate * (0.5 * dt_s));
    let corrected = acc_ok && g_norm2 > 0.0;
    let x = select(corrected, w, plain);
    let x_norm2 = if corrected { w_norm2 } else { plain.norm_squared() };
    x * (1.0 / x_norm2.sqrt())
}

#[inline(always)]
fn select(c: bool, a: Quaternion<f64>, b: Quaternion<f64>) -> Quaternion<f64> {
    Quaternion::new(if c { a.w } else { b.w }, if c { a.i } else { b.i }, if c { a.j } else { b.j }, if c { a.k } else { b.k })
}

/// paper.rs's `normalized` as (direction, whether there is one); the direction of a reading
/// without one is not used.
#[inline(always)]
fn direction(v: &Vector3<f64>) -> (Vector3<f64>, bool) {
    let n2 = v.norm_squared();
    (v * (1.0 / n2.sqrt()), n2 > 0.0 && n2 < f64::INFINITY)
}
