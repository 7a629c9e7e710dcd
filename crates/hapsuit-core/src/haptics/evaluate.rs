//! How a haptic coupling feels, measured on a run's samples (`hapsuit eval haptics`, the demo's
//! summary, the haptic-link tests): in free motion (the simulator's contact truth says the
//! gripper touches nothing) the force on the fingers' RMS and peak and how often it changes sign;
//! in contact the lag and RMS error of the rendered force against the gripper's own force
//! estimate; and the passivity observer's energy given to the finger since the start.

use super::error::HapticsError;
use super::passivity::PassivityObserver;

/// One side's samples, each array one value per instant (the host's ticks), in time order.
#[derive(Debug, Clone, Copy)]
pub struct HapticTrace<'a> {
    pub t_s: &'a [f64],
    /// The force rendered on the fingers [N], positive pushing them apart.
    pub force_n: &'a [f64],
    pub x_f_m: &'a [f64],
    /// The gripper's force estimate, what the coupling should render [N].
    pub gripper_force_n: &'a [f64],
    /// The simulator's truth: the gripper touches an object.
    pub contact: &'a [bool],
}

/// What the measures count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalParams {
    /// A sign reversal counts between samples whose |F| exceeds this [N].
    pub deadband_n: f64,
    /// The contact error starts this long after each touch [s].
    pub settle_s: f64,
    /// The lag of the rendered force is searched in [min_lag_s, max_lag_s] [s] (equal: the error
    /// at that lag, e.g. the link's one-way delay).
    pub min_lag_s: f64,
    pub max_lag_s: f64,
    /// The device's own damping at the finger [N·s/m]: the port the passivity observer watches is
    /// the device's (motor and mechanism) at the finger, F − b·ẋ_f, as in Colgate's condition.
    pub device_damping_n_s_per_m: f64,
}

impl Default for EvalParams {
    fn default() -> Self {
        Self { deadband_n: 0.2, settle_s: 0.1, min_lag_s: 0.0, max_lag_s: 0.5, device_damping_n_s_per_m: super::PinchDevice::spec().damping_n_s_per_m }
    }
}

/// The measures (serialised field for field: `hapsuit._core.haptic_evaluate`'s dict).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct HapticMetrics {
    pub free_s: f64,
    pub free_force_rms_n: f64,
    pub free_force_peak_n: f64,
    pub free_reversals_per_s: f64,
    /// Time in contact counted (from `settle_s` after each touch) [s].
    pub contact_s: f64,
    pub contacts: usize,
    /// The lag at which the rendered force best follows the gripper's [s], and the RMS of their
    /// difference there [N]. Zero when there was no contact.
    pub contact_lag_s: f64,
    pub contact_error_rms_n: f64,
    /// The passivity observer at the device's port (force F − b·ẋ_f): the largest energy given
    /// to the finger since the start, over the run [J] (≤ 0: never net energy to the finger),
    /// and at the end.
    pub energy_max_j: f64,
    pub energy_end_j: f64,
    /// The same for the motor's force alone (F), without the device's damping [J].
    pub motor_energy_max_j: f64,
}

fn rms(sum_sq: f64, n: usize) -> f64 {
    if n == 0 {
        0.0
    } else {
        (sum_sq / n as f64).sqrt()
    }
}

/// `values` at `t` by linear interpolation in `t_s` (held at the ends).
fn at(t_s: &[f64], values: &[f64], t: f64) -> f64 {
    let i = t_s.partition_point(|&x| x <= t);
    if i == 0 {
        return values[0];
    }
    if i == t_s.len() {
        return values[i - 1];
    }
    let (t0, t1) = (t_s[i - 1], t_s[i]);
    let u = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    values[i - 1] + u * (values[i] - values[i - 1])
}

/// Measures `trace`.
pub fn evaluate(trace: &HapticTrace, params: &EvalParams) -> Result<HapticMetrics, HapticsError> {
    let n = trace.t_s.len();
    for (name, len) in [("force_n", trace.force_n.len()), ("x_f_m", trace.x_f_m.len()), ("gripper_force_n", trace.gripper_force_n.len()), ("contact", trace.contact.len())] {
        if len != n {
            return Err(HapticsError::BadTrace(format!("{name} has {len} samples, t_s has {n}")));
        }
    }
    if let Some(k) = (1..n).find(|&k| !(trace.t_s[k] > trace.t_s[k - 1])) {
        return Err(HapticsError::BadTrace(format!("t_s is not increasing at sample {k}")));
    }
    let mut m = HapticMetrics::default();
    if n < 2 {
        return Ok(m);
    }
    let dt = |k: usize| if k + 1 < n { trace.t_s[k + 1] - trace.t_s[k] } else { trace.t_s[k] - trace.t_s[k - 1] };
    // Free motion.
    let (mut free_n, mut free_sq, mut reversals, mut last_sign) = (0usize, 0.0, 0usize, 0.0f64);
    for k in 0..n {
        if trace.contact[k] {
            last_sign = 0.0;
            continue;
        }
        let f = trace.force_n[k];
        free_n += 1;
        free_sq += f * f;
        m.free_s += dt(k);
        m.free_force_peak_n = m.free_force_peak_n.max(f.abs());
        if f.abs() > params.deadband_n {
            if last_sign != 0.0 && f.signum() != last_sign {
                reversals += 1;
            }
            last_sign = f.signum();
        }
    }
    m.free_force_rms_n = rms(free_sq, free_n);
    m.free_reversals_per_s = if m.free_s > 0.0 { reversals as f64 / m.free_s } else { 0.0 };
    // Contact, from `settle_s` after each touch.
    let mut counted = Vec::new();
    let mut touch_t = f64::NAN;
    for k in 0..n {
        if trace.contact[k] && (k == 0 || !trace.contact[k - 1]) {
            touch_t = trace.t_s[k];
            m.contacts += 1;
        }
        if trace.contact[k] && trace.t_s[k] >= touch_t + params.settle_s {
            counted.push(k);
            m.contact_s += dt(k);
        }
    }
    if !counted.is_empty() {
        let step = (trace.t_s[n - 1] - trace.t_s[0]) / (n - 1) as f64;
        let lags = ((params.max_lag_s - params.min_lag_s).max(0.0) / step).floor() as usize;
        let error = |lag: f64| {
            let sq: f64 = counted.iter().map(|&k| (trace.force_n[k] - at(trace.t_s, trace.gripper_force_n, trace.t_s[k] - lag)).powi(2)).sum();
            rms(sq, counted.len())
        };
        let lag_at = |i: usize| params.min_lag_s + i as f64 * step;
        let (lag, err) = (0..=lags).map(|i| (lag_at(i), error(lag_at(i)))).min_by(|a, b| a.1.total_cmp(&b.1)).expect("min_lag_s at least");
        m.contact_lag_s = lag;
        m.contact_error_rms_n = err;
    }
    // The passivity observers over the whole run: at the port (the device's damping at the
    // sample-to-sample rate) and of the motor alone.
    let (mut port, mut motor) = (PassivityObserver::default(), PassivityObserver::default());
    (m.energy_max_j, m.motor_energy_max_j) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for k in 0..n {
        let v = if k > 0 { (trace.x_f_m[k] - trace.x_f_m[k - 1]) / (trace.t_s[k] - trace.t_s[k - 1]) } else { 0.0 };
        m.energy_max_j = m.energy_max_j.max(port.step(trace.force_n[k] - params.device_damping_n_s_per_m * v, trace.x_f_m[k]));
        m.motor_energy_max_j = m.motor_energy_max_j.max(motor.step(trace.force_n[k], trace.x_f_m[k]));
    }
    m.energy_end_j = port.energy_j;
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 10 s at 100 Hz: free for 5 s, then in contact.
    fn trace(force: impl Fn(f64, bool) -> f64, gripper: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<bool>) {
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.01).collect();
        let contact: Vec<bool> = t.iter().map(|&t| t >= 5.0).collect();
        let f = t.iter().zip(&contact).map(|(&t, &c)| force(t, c)).collect();
        let g = t.iter().map(|&t| gripper(t)).collect();
        let x = vec![0.05; t.len()];
        (t, f, x, g, contact)
    }

    fn run(v: &(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<bool>)) -> HapticMetrics {
        evaluate(&HapticTrace { t_s: &v.0, force_n: &v.1, x_f_m: &v.2, gripper_force_n: &v.3, contact: &v.4 }, &EvalParams::default()).unwrap()
    }

    #[test]
    fn a_chattering_free_motion_is_measured_and_a_delayed_contact_force_is_found_at_its_lag() {
        let grip = |t: f64| if t >= 5.0 { 4.0 + (t - 5.0) } else { 0.0 };
        // ±3 N at 5 Hz in free air: RMS 3/√2, 10 reversals a second; the gripper's force 0.12 s late.
        let v = trace(|t, c| if c { grip(t - 0.12) } else { 3.0 * (std::f64::consts::TAU * 5.0 * t + 0.3).sin() }, grip);
        let m = run(&v);
        assert!((m.free_force_rms_n - 3.0 / 2f64.sqrt()).abs() < 0.05, "{m:?}");
        assert!((m.free_reversals_per_s - 10.0).abs() < 0.5, "{m:?}");
        assert!((m.contact_lag_s - 0.12).abs() < 1e-9 && m.contact_error_rms_n < 1e-9, "{m:?}");
        assert_eq!(m.contacts, 1);
        assert!((m.contact_s - 4.9).abs() < 0.02, "{m:?}");
        // Nothing in free air, an offset of 1 N in contact.
        let v = trace(|t, c| if c { grip(t) + 1.0 } else { 0.0 }, grip);
        let m = run(&v);
        assert_eq!((m.free_force_rms_n, m.free_reversals_per_s), (0.0, 0.0));
        assert!((m.contact_error_rms_n - 1.0).abs() < 1e-9 && m.contact_lag_s == 0.0, "{m:?}");
        // At a lag fixed off the best one (min = max): the error there, 1 N + 50 ms × 1 N/s.
        let p = EvalParams { min_lag_s: 0.05, max_lag_s: 0.05, ..EvalParams::default() };
        let m = evaluate(&HapticTrace { t_s: &v.0, force_n: &v.1, x_f_m: &v.2, gripper_force_n: &v.3, contact: &v.4 }, &p).unwrap();
        assert!((m.contact_lag_s - 0.05).abs() < 1e-12 && (m.contact_error_rms_n - 1.05).abs() < 1e-9, "{m:?}");
    }

    #[test]
    fn the_energy_is_the_passivity_observers_and_bad_traces_are_refused() {
        let mut v = trace(|_, _| 2.0, |_| 0.0);
        // The fingers open 1 cm under 2 N: 0.02 J given.
        v.2 = (0..1000).map(|k| 0.05 + 1e-5 * k as f64).collect();
        let m = run(&v);
        // 1 mm/s against the device's damping: b·v·Δx less (the first half-step at v = 0).
        let b = EvalParams::default().device_damping_n_s_per_m;
        assert!((m.energy_end_j - (2.0 * 999e-5 - b * 1e-3 * 998.5e-5)).abs() < 1e-12 && m.energy_max_j == m.energy_end_j, "{m:?}");
        assert!((m.motor_energy_max_j - 2.0 * 999e-5).abs() < 1e-9, "{m:?}");
        let short = [0.0; 3];
        let err = evaluate(&HapticTrace { t_s: &v.0, force_n: &short, x_f_m: &v.2, gripper_force_n: &v.3, contact: &v.4 }, &EvalParams::default()).unwrap_err();
        assert!(err.to_string().contains("force_n has 3 samples"), "{err}");
        let t = [0.0, 0.01, 0.01];
        let err = evaluate(&HapticTrace { t_s: &t, force_n: &short, x_f_m: &short, gripper_force_n: &short, contact: &[false; 3] }, &EvalParams::default()).unwrap_err();
        assert!(err.to_string().contains("not increasing at sample 2"), "{err}");
    }
}
