//! A haptic board: the pinch device's 1 kHz loop. Each tick reads the encoder, interpolates the
//! host's latest set-point to the present on the board's clock (X_g + Ẋ_g·(t − t_sp), so it does
//! not step between set-points), applies the core's coupling law (eq. 17,
//! [`hapsuit_core::haptics::coupling_force`], or its one-sided form
//! [`hapsuit_core::haptics::push_force`] for a set-point in push mode, its wall started at the
//! finger ([`hapsuit_core::haptics::PushEntry`]), there through the passivity controller
//! [`hapsuit_core::haptics::PassivityController`]) with the set-point's gains, and holds
//! the force on the motor for one period. Reports its state at 100 Hz with the newest four reports' samples.

use std::collections::VecDeque;

use hapsuit_core::haptics::{coupling_force, push_force, CouplingGains, DevicePort, PassivityController, PushEntry};
use hapsuit_proto::haptic::{FLAG_CURRENT_LIMITED, FLAG_FORCE_LIMITED};
use hapsuit_proto::{CouplingMode, HapticSample, HapticState, LoopState, Setpoint, Window};

use super::sim_board_clock::SimBoardClock;
use hapsuit_sim::pinch::SimPinch;

/// The loop's period [µs] (1 kHz).
pub const LOOP_PERIOD_US: u64 = 1000;
/// Loop ticks per haptic-state packet (100 Hz).
pub const REPORT_EVERY: u64 = 10;
/// Samples per haptic-state packet.
pub const HAPTIC_WINDOW: usize = 4;
/// A set-point older than this (board clock) is not followed: the loop falls to Watchdog and
/// applies no force [µs].
pub const WATCHDOG_US: i64 = 250_000;
/// Extrapolation of a set-point is limited to this long either way [s].
const MAX_EXTRAPOLATION_S: f64 = 0.1;
/// The motor current at the largest force, an assumed 1 A stall current [mA].
const MAX_CURRENT_MA: f64 = 1000.0;

/// One haptic board.
#[derive(Debug, Clone)]
pub struct HapticBoard {
    pub clock: SimBoardClock,
    pub device: SimPinch,
    setpoint: Option<(Setpoint, u32)>,
    pub state: LoopState,
    last_measured_m: Option<f64>,
    reports: VecDeque<HapticSample>,
    pub ticks: u64,
    pub setpoints_received: u64,
    /// The force the loop commanded in its last tick [N].
    pub force_n: f64,
    /// The passivity controller on the push-mode force (Ryu and Hannaford).
    pub passivity: PassivityController,
    /// The push's start at the finger ([`PushEntry`]).
    pub push_entry: PushEntry,
}

impl HapticBoard {
    pub fn new(clock: SimBoardClock, device: SimPinch) -> Self {
        Self { clock, device, setpoint: None, state: LoopState::Idle, last_measured_m: None, reports: VecDeque::new(), ticks: 0, setpoints_received: 0, force_n: 0.0, passivity: PassivityController::default(), push_entry: PushEntry::default() }
    }

    /// A set-point from the host (with its packet's sequence number).
    pub fn on_setpoint(&mut self, setpoint: Setpoint, seq: u32) {
        self.setpoint = Some((setpoint, seq));
        self.setpoints_received += 1;
    }

    /// The set-point's X_g at board time `board_us`, its rate, its gains and whether it only
    /// pushes, when it is to be followed.
    fn target(&self, board_us: u64) -> Result<Option<(f64, f64, CouplingGains, bool)>, LoopState> {
        let Some((sp, _)) = self.setpoint else { return Ok(None) };
        if sp.mode == CouplingMode::Free {
            return Ok(None);
        }
        let age_us = board_us as i64 - sp.t_board_us as i64;
        if age_us > WATCHDOG_US {
            return Err(LoopState::Watchdog);
        }
        let port = DevicePort { damping_n_s_per_m: self.device.params.damping_n_s_per_m(), period_s: LOOP_PERIOD_US as f64 * 1e-6 };
        let gains = CouplingGains::new(f64::from(sp.stiffness_n_per_m), f64::from(sp.damping_n_s_per_m), f64::from(sp.force_max_n).max(1e-6), port)
            .map_err(|_| LoopState::Fault)?;
        let dt_s = (age_us as f64 * 1e-6).clamp(-MAX_EXTRAPOLATION_S, MAX_EXTRAPOLATION_S);
        let v_g = f64::from(sp.v_g_um_s) * 1e-6;
        Ok(Some((f64::from(sp.x_g_um) * 1e-6 + v_g * dt_s, v_g, gains, sp.mode == CouplingMode::Push)))
    }

    /// One loop period ending at simulation time `t_us`, the operator aiming at `intent_m`.
    /// Returns the state packet to send when one is due.
    pub fn tick(&mut self, t_us: f64, intent_m: f64) -> Option<HapticState> {
        let board_us = self.clock.board_us(t_us);
        let period_s = LOOP_PERIOD_US as f64 * 1e-6;
        let x_m = self.device.measured_m();
        let v_m_s = self.last_measured_m.map_or(0.0, |last| (x_m - last) / period_s);
        self.last_measured_m = Some(x_m);
        let target = self.target(board_us);
        if !matches!(target, Ok(Some((.., true)))) {
            self.push_entry.reset();
        }
        let (force, state) = match target {
            Ok(Some((x_g, v_g, gains, false))) => (coupling_force(&gains, 1.0, x_m, v_m_s, x_g, v_g), LoopState::Coupling),
            Ok(Some((x_g, v_g, gains, true))) => {
                let wall = self.push_entry.wall_m(x_g, x_m);
                let push = push_force(&gains, 1.0, x_m, v_m_s, wall, v_g);
                (self.passivity.step(push, v_m_s, period_s), LoopState::Coupling)
            }
            Ok(None) => (0.0, LoopState::Idle),
            Err(state) => (0.0, state),
        };
        self.state = state;
        self.device.intent_m = intent_m;
        self.device.step(period_s, force);
        self.force_n = force;
        self.ticks += 1;
        if self.ticks % REPORT_EVERY != 0 {
            return None;
        }
        let p = self.device.params;
        let max_force = p.max_force_n();
        let mut flags = 0;
        if force.abs() >= max_force {
            flags |= FLAG_CURRENT_LIMITED;
        }
        if self.setpoint.is_some_and(|(sp, _)| force.abs() >= f64::from(sp.force_max_n) && sp.force_max_n > 0.0) {
            flags |= FLAG_FORCE_LIMITED;
        }
        let applied = self.device.motor_force_n;
        let sample = HapticSample {
            t_us: board_us,
            encoder_counts: (x_m / p.resolution_m()).round() as i32,
            x_f_um: (x_m * 1e6).round() as i32,
            motor_current_ma: (applied / max_force * MAX_CURRENT_MA).round() as i16,
            force_cmd_mn: (force * 1e3).round().clamp(-32768.0, 32767.0) as i16,
            force_raw: 0,
            flags,
        };
        if self.reports.len() == HAPTIC_WINDOW {
            self.reports.pop_front();
        }
        self.reports.push_back(sample);
        let samples = Window::from_slice(self.reports.make_contiguous())?;
        Some(HapticState { loop_rate_hz: 1000, loop_state: self.state, setpoint_seq: self.setpoint.map_or(0, |(_, s)| s), samples })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hapsuit_sim::pinch::PinchParams;

    fn setpoint(t_board_us: u64, x_g_m: f64, v_g_m_s: f64) -> Setpoint {
        Setpoint {
            t_board_us,
            x_g_um: (x_g_m * 1e6) as i32,
            v_g_um_s: (v_g_m_s * 1e6) as i32,
            stiffness_n_per_m: 1000.0,
            damping_n_s_per_m: 0.5,
            force_max_n: 10.0,
            mode: CouplingMode::Couple,
        }
    }

    #[test]
    fn the_finger_squeezing_past_the_set_point_is_held_near_it() {
        let clock = SimBoardClock { offset_us: 1e6, drift_ppm: 30.0 };
        let mut b = HapticBoard::new(clock, SimPinch::new(PinchParams::default(), 0.08));
        // No set-point: the finger closes freely to its intent.
        for k in 1..=1000 {
            b.tick(k as f64 * 1000.0, 0.02);
        }
        assert!((b.device.x_f_m - 0.02).abs() < 1e-3 && b.state == LoopState::Idle);
        // Gripper at 5 cm: against 200 N/m of squeeze toward 2 cm, K_h = 1000 N/m holds the finger
        // at (1000·0.05 + 200·0.02)/1200 = 4.5 cm.
        let mut last = None;
        for k in 1001..=3000 {
            let t = k as f64 * 1000.0;
            if k % 10 == 0 {
                b.on_setpoint(setpoint(clock.board_us(t), 0.05, 0.0), k as u32);
            }
            last = b.tick(t, 0.02).or(last);
        }
        assert!((b.device.x_f_m - 0.045).abs() < 5e-4, "{}", b.device.x_f_m);
        let state = last.unwrap();
        assert_eq!(state.loop_state, LoopState::Coupling);
        assert_eq!(state.samples.len(), HAPTIC_WINDOW);
        // Set-points stop: after the watchdog the force goes and the finger closes again.
        for k in 3001..=4000 {
            b.tick(k as f64 * 1000.0, 0.02);
        }
        assert_eq!(b.state, LoopState::Watchdog);
        assert!((b.device.x_f_m - 0.02).abs() < 1e-3);
    }
}
