//! Low-pass filters with a time constant in seconds, exact for any step, so a filter behaves the
//! same at any sample rate (and across a changing step).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The smoothing factor α = 1 − e^(−Δt/τ) of a first-order low-pass, cached for the last step:
/// the exponential is computed only when Δt changes.
#[derive(Clone, Debug)]
pub struct Smoothing {
    tau_s: f64,
    dt_s: f64,
    alpha: f64,
}

impl Smoothing {
    pub fn new(tau_s: f64) -> Self {
        Self { tau_s, dt_s: f64::NAN, alpha: 0.0 }
    }

    /// α for a step of `dt_s`.
    #[inline]
    pub fn alpha(&mut self, dt_s: f64) -> f64 {
        if dt_s != self.dt_s {
            self.dt_s = dt_s;
            self.alpha = -(-dt_s / self.tau_s).exp_m1();
        }
        self.alpha
    }
}

/// A first-order low-pass of a 3-vector, started at its first input.
#[derive(Clone, Debug)]
pub struct Lowpass1 {
    smoothing: Smoothing,
    state: Option<Vector3<f64>>,
}

impl Lowpass1 {
    pub fn new(tau_s: f64) -> Self {
        Self { smoothing: Smoothing::new(tau_s), state: None }
    }

    /// Feeds one sample and returns the filtered value.
    #[inline]
    pub fn update(&mut self, x: &Vector3<f64>, dt_s: f64) -> Vector3<f64> {
        let a = self.smoothing.alpha(dt_s);
        let y = match self.state {
            Some(y) => y + (x - y) * a,
            None => *x,
        };
        self.state = Some(y);
        y
    }

    /// The filtered value, in the input's unit (None before the first input): the state.
    pub fn value(&self) -> Option<[f64; 3]> {
        self.state.map(Into::into)
    }

    /// Sets the state `value` returns.
    pub fn set_value(&mut self, value: Option<[f64; 3]>) {
        self.state = value.map(Vector3::from);
    }
}

/// [`Lowpass2`]'s state, in the input's unit: the output y and the delay line z1, z2 (direct
/// form II transposed); its coefficients follow from τ and the next step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lowpass2State {
    pub y: [f64; 3],
    pub z1: [f64; 3],
    pub z2: [f64; 3],
    /// It has had its first input.
    pub started: bool,
    /// τ changed: the delay line is settled to y at the next step.
    pub resteady: bool,
}

/// A second-order Butterworth low-pass of a 3-vector with cut-off f_c = √2/(2πτ), so its
/// delay at low frequencies is τ like a first-order filter of τ, but it falls off at −40 dB/decade
/// and stays flat below f_c, which takes acceleration bursts out of the gravity estimate with less
/// lag than two first-order stages. Discretised by the bilinear transform with the cut-off
/// pre-warped, coefficients recomputed when the step changes; started at its first input.
#[derive(Clone, Debug)]
pub struct Lowpass2 {
    tau_s: f64,
    dt_s: f64,
    b0: f64,
    a1: f64,
    a2: f64,
    z1: Vector3<f64>,
    z2: Vector3<f64>,
    y: Vector3<f64>,
    started: bool,
    /// The time constant changed: settle the state at the next step.
    resteady: bool,
}

impl Lowpass2 {
    pub fn new(tau_s: f64) -> Self {
        Self { tau_s, dt_s: f64::NAN, b0: 0.0, a1: 0.0, a2: 0.0, z1: Vector3::zeros(), z2: Vector3::zeros(), y: Vector3::zeros(), started: false, resteady: false }
    }

    fn coefficients(&mut self, dt_s: f64) {
        let fc_hz = std::f64::consts::SQRT_2 / (2.0 * std::f64::consts::PI * self.tau_s);
        let k = (std::f64::consts::PI * fc_hz * dt_s).tan();
        let norm = 1.0 / (1.0 + std::f64::consts::SQRT_2 * k + k * k);
        self.b0 = k * k * norm;
        self.a1 = 2.0 * (k * k - 1.0) * norm;
        self.a2 = (1.0 - std::f64::consts::SQRT_2 * k + k * k) * norm;
        self.dt_s = dt_s;
    }

    /// Restarts as a filter that has seen `x` for ever in steps of `dt_s`.
    pub fn start_at(&mut self, x: &Vector3<f64>, dt_s: f64) {
        self.started = false;
        self.resteady = false;
        self.update(x, dt_s);
    }

    /// Changes the time constant [s] (a recovering filter forgets faster). The state restarts as
    /// that of a filter that has seen its last output for ever, so the output does not jump (the
    /// old state does not fit the new coefficients).
    pub fn set_tau(&mut self, tau_s: f64) {
        if tau_s != self.tau_s {
            self.tau_s = tau_s;
            self.dt_s = f64::NAN;
            self.resteady = self.started;
        }
    }

    /// Moves the state by `share` (0..1) toward that of a filter that has seen `x` for ever: an
    /// input known to be good pulls the output to it faster than the filter's own time constant.
    pub fn pull(&mut self, x: &Vector3<f64>, share: f64, dt_s: f64) {
        if dt_s != self.dt_s {
            self.coefficients(dt_s);
        }
        if self.resteady {
            self.settle();
        }
        if !self.started {
            self.update(x, dt_s);
            return;
        }
        self.settle();
        self.y += (x - self.y) * share;
        self.settle();
    }

    /// The state of a filter that has seen its output `y` for ever.
    fn settle(&mut self) {
        self.z1 = self.y * (1.0 - self.b0);
        self.z2 = self.y * (self.b0 - self.a2);
        self.resteady = false;
    }

    /// The last output (zero before the first input).
    pub fn value(&self) -> Vector3<f64> {
        self.y
    }

    pub fn state(&self) -> Lowpass2State {
        Lowpass2State { y: self.y.into(), z1: self.z1.into(), z2: self.z2.into(), started: self.started, resteady: self.resteady }
    }

    /// Takes `s` with time constant `tau_s` (the coefficients are computed afresh at the next step).
    pub fn set_state(&mut self, s: &Lowpass2State, tau_s: f64) {
        self.tau_s = tau_s;
        self.dt_s = f64::NAN;
        (self.y, self.z1, self.z2) = (s.y.into(), s.z1.into(), s.z2.into());
        (self.started, self.resteady) = (s.started, s.resteady);
    }

    /// Feeds one sample and returns the filtered value (direct form II transposed; b1 = 2·b0,
    /// b2 = b0).
    #[inline]
    pub fn update(&mut self, x: &Vector3<f64>, dt_s: f64) -> Vector3<f64> {
        if dt_s != self.dt_s {
            self.coefficients(dt_s);
        }
        if !self.started {
            // The state of a filter that has seen `x` for ever.
            self.started = true;
            self.z1 = x * (1.0 - self.b0);
            self.z2 = x * (self.b0 - self.a2);
            self.y = *x;
            return *x;
        }
        let y = x * self.b0 + self.z1;
        self.z1 = x * (2.0 * self.b0) - y * self.a1 + self.z2;
        self.z2 = x * self.b0 - y * self.a2;
        self.y = y;
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step input reaches 1 − 1/e of its height after one τ, at any rate.
    #[test]
    fn first_order_step_response_is_rate_independent() {
        for rate_hz in [50.0, 285.714, 1000.0] {
            let dt = 1.0 / rate_hz;
            let mut lp = Lowpass1::new(2.0);
            lp.update(&Vector3::zeros(), dt);
            let n = (2.0 * rate_hz).round() as usize;
            let mut y = Vector3::zeros();
            for _ in 0..n {
                y = lp.update(&Vector3::new(1.0, 0.0, 0.0), dt);
            }
            let expected = 1.0 - (-(n as f64) * dt / 2.0).exp();
            assert!((y.x - expected).abs() < 1e-12, "{rate_hz} Hz: {} vs {expected}", y.x);
            assert!((expected - (1.0 - (-1.0f64).exp())).abs() < 0.01);
        }
    }

    /// The second-order filter attenuates a 1 Hz oscillation far more than a first-order one of
    /// the same τ, passes a constant unchanged, and starts at its first input.
    #[test]
    fn second_order_rolls_off_faster() {
        let dt = 0.002;
        let (mut lp1, mut lp2) = (Lowpass1::new(3.0), Lowpass2::new(3.0));
        let start = Vector3::new(5.0, -1.0, 2.0);
        let mut lp = Lowpass2::new(3.0);
        for _ in 0..100 {
            let y = lp.update(&start, dt);
            assert!((y - start).norm() < 1e-9, "{y}");
        }
        let (mut peak1, mut peak2) = (0.0f64, 0.0f64);
        for k in 0..20_000 {
            let t = k as f64 * dt;
            let x = Vector3::new(5.0 + (2.0 * std::f64::consts::PI * t).sin(), 0.0, 0.0);
            let (y1, y2) = (lp1.update(&x, dt), lp2.update(&x, dt));
            if t > 30.0 {
                peak1 = peak1.max((y1.x - 5.0).abs());
                peak2 = peak2.max((y2.x - 5.0).abs());
            }
        }
        assert!(peak1 < 0.06 && peak2 < 0.3 * peak1, "first {peak1}, second {peak2}");
    }
}
