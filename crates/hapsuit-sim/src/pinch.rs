//! A simulated 1-DOF pinch haptic device and the operator's hand on it: the device of
//! `spec/pinch_device.toml` (a micromotor with a 300:1 gearhead turning a lever under the index
//! finger, the thumb on the frame, a magnetic encoder on the motor), and an index–thumb pinch that
//! behaves as a hand does: a mass, a grip that squeezes toward the distance the operator intends
//! with a stiffness and damping that rise with the grip force (the stretch reflex and
//! co-contraction of a firmer grasp: the impedance changes with the task), and a neural delay
//! before the force felt changes that impedance. The figures and their sources are in
//! `spec/haptics.md`, "The simulated hand". The finger distance x_f is the lever's position; the
//! motor's force at the finger is positive when it pushes the fingers apart.

use std::collections::VecDeque;

use hapsuit_core::haptics::PinchDevice;

/// The operator's index–thumb pinch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandParams {
    /// Effective mass of the index finger and thumb pads moving with the lever [kg].
    pub mass_kg: f64,
    /// Grip stiffness toward the intended distance with no force on the fingers [N/m] ...
    pub stiffness_relaxed_n_per_m: f64,
    /// ... rising by this much per newton of grip force felt [N/m per N].
    pub stiffness_per_newton_per_m: f64,
    /// Grip damping per unit of grip stiffness [s] (damping rises with stiffness).
    pub damping_per_stiffness_s: f64,
    /// Between the force on the fingers and the change of the grip's impedance [s].
    pub neural_delay_s: f64,
    /// Once the fingers feel something (a force above `feel_n` [N]) while squeezing, the hand
    /// closes further until it grips with at least `grip_force_n` [N] (a person grasps with the
    /// force the task needs, not to a distance), at `grip_rate_m_per_n_s` of intended distance
    /// per newton short per second [m/(N·s)].
    pub feel_n: f64,
    pub grip_force_n: f64,
    pub grip_rate_m_per_n_s: f64,
}

impl Default for HandParams {
    fn default() -> Self {
        Self { mass_kg: 0.010, stiffness_relaxed_n_per_m: 150.0, stiffness_per_newton_per_m: 10.0, damping_per_stiffness_s: 0.01, neural_delay_s: 0.06, feel_n: 0.05, grip_force_n: 4.0, grip_rate_m_per_n_s: 0.02 }
    }
}

impl HandParams {
    /// The grip's stiffness at a grip force of `force_n` [N/m].
    pub fn stiffness_n_per_m(&self, force_n: f64) -> f64 {
        self.stiffness_relaxed_n_per_m + self.stiffness_per_newton_per_m * force_n.max(0.0)
    }
}

/// The device's and the hand's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinchParams {
    pub device: PinchDevice,
    pub hand: HandParams,
}

impl Default for PinchParams {
    /// The device of `spec/pinch_device.toml`, the default hand.
    fn default() -> Self {
        Self { device: PinchDevice::spec(), hand: HandParams::default() }
    }
}

impl PinchParams {
    /// The smallest finger-distance step the encoder resolves [m].
    pub fn resolution_m(&self) -> f64 {
        self.device.resolution_m()
    }

    /// The largest force the motor renders at the finger [N].
    pub fn max_force_n(&self) -> f64 {
        self.device.max_force_n()
    }

    /// The device's own damping at the finger [N·s/m].
    pub fn damping_n_s_per_m(&self) -> f64 {
        self.device.damping_n_s_per_m
    }
}

/// The device's state with the hand on it.
#[derive(Debug, Clone, PartialEq)]
pub struct SimPinch {
    pub params: PinchParams,
    pub x_f_m: f64,
    pub v_f_m_s: f64,
    /// The distance the operator is trying to hold their fingers at [m].
    pub intent_m: f64,
    /// How much closer than `intent_m` the hand squeezes to grip with `grip_force_n` [m] (≥ 0;
    /// back to 0 when the intent opens past the fingers).
    pub grip_offset_m: f64,
    /// The force the motor applied over the last step [N].
    pub motor_force_n: f64,
    /// The force the fingers felt `neural_delay_s` ago: what their impedance answers to now [N].
    pub felt_delayed_n: f64,
    /// The forces felt within the neural delay, oldest first: (time [s], force [N]).
    felt: VecDeque<(f64, f64)>,
    t_s: f64,
}

impl SimPinch {
    pub fn new(params: PinchParams, x_f_m: f64) -> Self {
        Self { params, x_f_m, v_f_m_s: 0.0, intent_m: x_f_m, grip_offset_m: 0.0, motor_force_n: 0.0, felt_delayed_n: 0.0, felt: VecDeque::with_capacity(256), t_s: 0.0 }
    }

    /// The encoder's reading of the finger distance: quantised to whole counts.
    pub fn measured_m(&self) -> f64 {
        let r = self.params.resolution_m();
        (self.x_f_m / r).floor() * r
    }

    /// The grip's stiffness now [N/m].
    pub fn grip_stiffness_n_per_m(&self) -> f64 {
        self.params.hand.stiffness_n_per_m(self.felt_delayed_n)
    }

    /// Advances by `dt_s` with the motor commanded to `force_cmd_n` at the finger (held over the
    /// step, as a 1 kHz loop's output is; saturated at the motor's limit). Integrated in 10 µs
    /// sub-steps, semi-implicit Euler.
    pub fn step(&mut self, dt_s: f64, force_cmd_n: f64) {
        let (d, h) = (self.params.device, self.params.hand);
        let f_motor = force_cmd_n.clamp(-d.max_force_n(), d.max_force_n());
        self.motor_force_n = f_motor;
        // The neural delay: the impedance now answers to the force felt `neural_delay_s` ago.
        self.felt.push_back((self.t_s, f_motor));
        while self.felt.front().is_some_and(|&(t, _)| t <= self.t_s - h.neural_delay_s) {
            self.felt_delayed_n = self.felt.pop_front().expect("checked").1;
        }
        // Grip-force regulation: squeezing (the intent at or inside the fingers) and feeling
        // something, the hand closes on until its grip is `grip_force_n` (as it felt it, the
        // neural delay ago); an intent that opens past the fingers lets go.
        if self.intent_m > self.x_f_m + 1e-3 {
            self.grip_offset_m = 0.0;
        } else if self.felt_delayed_n > h.feel_n || self.grip_offset_m > 0.0 {
            let short_n = h.grip_force_n - self.felt_delayed_n;
            self.grip_offset_m = (self.grip_offset_m + h.grip_rate_m_per_n_s * short_n * dt_s).max(0.0);
        }
        let intent_m = (self.intent_m - self.grip_offset_m).max(d.min_distance_m);
        let k = h.stiffness_n_per_m(self.felt_delayed_n);
        let b = k * h.damping_per_stiffness_s;
        let mass = d.moving_mass_kg + h.mass_kg;
        let n = (dt_s / 1e-5).ceil().max(1.0) as usize;
        let step = dt_s / n as f64;
        for _ in 0..n {
            let f_hand = k * (intent_m - self.x_f_m) - b * self.v_f_m_s;
            let a = (f_hand + f_motor - d.damping_n_s_per_m * self.v_f_m_s) / mass;
            self.v_f_m_s += a * step;
            self.x_f_m += self.v_f_m_s * step;
            if self.x_f_m < d.min_distance_m || self.x_f_m > d.max_distance_m {
                self.x_f_m = self.x_f_m.clamp(d.min_distance_m, d.max_distance_m);
                self.v_f_m_s = 0.0;
            }
        }
        self.t_s += dt_s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_encoder_quantises_to_the_specs_resolution() {
        let p = PinchParams::default();
        let d = SimPinch::new(p, 0.05 + 0.4 * p.resolution_m());
        assert!((d.measured_m() - 0.05).abs() <= p.resolution_m());
        assert_eq!((d.measured_m() / p.resolution_m()).fract(), 0.0);
    }

    #[test]
    fn the_finger_squeezes_toward_its_intent_and_stiffens_after_the_neural_delay() {
        let mut d = SimPinch::new(PinchParams::default(), 0.08);
        d.intent_m = 0.02;
        for _ in 0..2000 {
            d.step(0.001, 0.0);
        }
        assert!((d.x_f_m - 0.02).abs() < 1e-4, "{}", d.x_f_m);
        // 4 N apart: the grip is still relaxed until the neural delay has passed ...
        let k_relaxed = d.grip_stiffness_n_per_m();
        for _ in 0..50 {
            d.step(0.001, 4.0);
        }
        assert_eq!(d.grip_stiffness_n_per_m(), k_relaxed);
        for _ in 0..20 {
            d.step(0.001, 4.0);
        }
        // ... then stiffer by 10 N/m per N: the fingers rest 4 N / 190 N/m short of the intent.
        assert!((d.grip_stiffness_n_per_m() - 190.0).abs() < 1e-9);
        for _ in 0..2000 {
            d.step(0.001, 4.0);
        }
        assert!((d.x_f_m - (0.02 + 4.0 / 190.0)).abs() < 1e-4, "{}", d.x_f_m);
    }

    #[test]
    fn holding_something_the_hand_squeezes_on_to_its_grip_force_and_lets_go_when_it_opens() {
        let mut d = SimPinch::new(PinchParams::default(), 0.05);
        // A wall at 5 cm and an intent just inside it: the relaxed grip presses 0.75 N ...
        d.intent_m = 0.045;
        let wall = |x: f64| (4000.0 * (0.05 - x)).max(0.0);
        for _ in 0..3000 {
            let f = wall(d.x_f_m);
            d.step(0.001, f);
        }
        // ... and the hand, feeling it, closes on until it grips with its grip force.
        let grip = d.params.hand.grip_force_n;
        assert!((wall(d.x_f_m) - grip).abs() < 0.2, "{} N", wall(d.x_f_m));
        assert!(d.grip_offset_m > 0.0);
        // Opening the intent past the fingers lets go.
        d.intent_m = 0.08;
        d.step(0.001, wall(d.x_f_m));
        assert_eq!(d.grip_offset_m, 0.0);
        // In free air nothing is felt: the fingers stop at the intent.
        let mut d = SimPinch::new(PinchParams::default(), 0.08);
        d.intent_m = 0.04;
        for _ in 0..2000 {
            d.step(0.001, 0.0);
        }
        assert!((d.x_f_m - 0.04).abs() < 1e-4 && d.grip_offset_m == 0.0, "{}", d.x_f_m);
    }
}
