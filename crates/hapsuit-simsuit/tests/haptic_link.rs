//! The haptic loop with the network in it, stepped (no sockets, no wall clock: the same run every
//! time, load-independent): the simulated hand on the pinch device's board (1 kHz), its state
//! reports up a link to the host (100 Hz), the host's coupling ([`HostCoupling`], what the live
//! pipeline runs) commanding the simulated gripper and sending set-points down the link, the
//! gripper closing on the demo's three objects in turn (the object between the fingers from
//! before the pinch to after the release, so the gripper also closes and opens in free air) and a
//! free-air pinch with nothing between the fingers. Both directions of the link carry a base
//! latency, an extra one-way delay and random loss. Measured with the core's haptic evaluation on
//! the simulator's contact truth: the figures of issue 14 are asserted, so a coupling that
//! oscillates, pulls in free air, lags its gripper, chatters on and off a contact or gives the
//! finger energy fails.

use std::collections::VecDeque;

use hapsuit_core::haptics::{
    evaluate, CouplingGains, CouplingMethod, EvalParams, FingerGripperMap, FingerHeard, ForceReflection, HapticMetrics, HapticTrace, HostCoupling,
    PinchDevice, ReflectParams,
};
use hapsuit_proto::{HapticState, Setpoint};
use hapsuit_runtime::pipeline::live::wire_setpoint;
use hapsuit_sim::gripper::{Contact, GripperParams, SimGripper};
use hapsuit_sim::objects::SimObject;
use hapsuit_sim::pinch::{PinchParams, SimPinch};
use hapsuit_simsuit::sim_board_clock::SimBoardClock;
use hapsuit_simsuit::haptic_board::HapticBoard;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_xorshift::XorShiftRng;

/// WiFi's own latency each way [µs].
const BASE_DELAY_US: i64 = 3_000;
const HOST_PERIOD_US: i64 = 10_000;

/// A one-way link: a delay and random loss.
struct Link<T> {
    delay_us: i64,
    loss: f64,
    queue: VecDeque<(i64, T)>,
}

impl<T> Link<T> {
    fn send(&mut self, rng: &mut XorShiftRng, now_us: i64, item: T) {
        if rng.random::<f64>() >= self.loss {
            self.queue.push_back((now_us + self.delay_us, item));
        }
    }
    fn due(&mut self, now_us: i64) -> Option<T> {
        if self.queue.front().is_some_and(|(t, _)| *t <= now_us) {
            self.queue.pop_front().map(|(_, x)| x)
        } else {
            None
        }
    }
}

/// The finger's intent: piecewise linear through (t [s], x [m]); and which object is between the
/// gripper's fingers over which interval.
struct Script {
    intent: Vec<(f64, f64)>,
    objects: Vec<(f64, f64, SimObject)>,
    duration_s: f64,
}

fn script() -> Script {
    let at = Vector3::zeros();
    let (open, squeeze) = (0.08, 0.02);
    let mut intent = vec![(0.0, open)];
    let mut objects = Vec::new();
    let mut t = 1.0;
    // A pinch in free air first: closing to 4 cm and opening again.
    intent.extend([(t, open), (t + 0.6, 0.04), (t + 1.6, 0.04), (t + 2.2, open)]);
    t += 3.5;
    for o in [SimObject::tennis_ball(at), SimObject::small_plastic_bottle(at), SimObject::glass(at)] {
        // As the demo's task: the fingers open at the object, a 0.6 s pinch, carried 4 s, 0.6 s to open.
        intent.extend([(t + 1.0, open), (t + 1.6, squeeze), (t + 5.6, squeeze), (t + 6.2, open)]);
        objects.push((t, t + 7.5, o));
        t += 8.5;
    }
    Script { intent, objects, duration_s: t }
}

fn intent_at(points: &[(f64, f64)], t: f64) -> f64 {
    let i = points.partition_point(|p| p.0 <= t);
    if i == 0 || i == points.len() {
        return points[i.saturating_sub(1)].1;
    }
    let ((t0, x0), (t1, x1)) = (points[i - 1], points[i]);
    x0 + (x1 - x0) * (t - t0) / (t1 - t0)
}

struct Run {
    t_s: Vec<f64>,
    force_n: Vec<f64>,
    x_f_m: Vec<f64>,
    gripper_force_n: Vec<f64>,
    contact: Vec<bool>,
}

/// The whole script through the loop; the host's record of each tick (as the live pipeline
/// records `/haptic/<side>`, `/robot/<side>/gripper` and `/sim/<side>/gripper_contact`).
fn run(method: CouplingMethod, extra_delay_ms: f64, loss: f64, seed: u64) -> Run {
    let s = script();
    let mut rng = XorShiftRng::seed_from_u64(seed);
    let delay_us = BASE_DELAY_US + (extra_delay_ms * 1e3) as i64;
    let mut up: Link<HapticState> = Link { delay_us, loss, queue: VecDeque::new() };
    let mut down: Link<Setpoint> = Link { delay_us, loss, queue: VecDeque::new() };
    let mut board = HapticBoard::new(SimBoardClock { offset_us: 0.0, drift_ppm: 0.0 }, SimPinch::new(PinchParams::default(), 0.08));
    let mut gripper = SimGripper::new(GripperParams::default());
    let map = FingerGripperMap::DEFAULT;
    let paper = CouplingGains::PAPER;
    let reflect = ForceReflection::new(ReflectParams::default(), PinchDevice::spec().port(1e-3)).unwrap();
    let mut host = HostCoupling::new(method, map, paper, reflect);
    let (mut x_f, mut v_f, mut force_heard) = (None::<f64>, 0.0, 0.0);
    let mut out = Run { t_s: vec![], force_n: vec![], x_f_m: vec![], gripper_force_n: vec![], contact: vec![] };
    let end_us = (s.duration_s * 1e6) as i64;
    let mut t_us = 0i64;
    while t_us < end_us {
        t_us += 1000;
        let t = t_us as f64 * 1e-6;
        let object = s.objects.iter().find(|(a, b, _)| (*a..*b).contains(&t)).map(|(_, _, o)| Contact { width_m: o.width_m, stiffness_n_per_m: o.stiffness_n_per_m });
        while let Some(sp) = down.due(t_us) {
            board.on_setpoint(sp, 0);
        }
        if let Some(state) = board.tick(t_us as f64, intent_at(&s.intent, t)) {
            up.send(&mut rng, t_us, state);
        }
        while let Some(state) = up.due(t_us) {
            let samples = state.samples.as_slice();
            let last = samples.last().unwrap();
            x_f = Some(f64::from(last.x_f_um) * 1e-6);
            force_heard = f64::from(last.force_cmd_mn) * 1e-3;
            if let [.., a, b] = samples {
                v_f = f64::from(b.x_f_um - a.x_f_um) / (b.t_us - a.t_us) as f64;
            }
        }
        if t_us % HOST_PERIOD_US == 0 {
            // The host's tick: the gripper as measured, the command, the set-point, the record.
            let (opening, force) = (gripper.opening_m, gripper.force_n);
            let finger = x_f.map(|x_f_m| FingerHeard { x_f_m, v_f_m_s: v_f, force_n: force_heard });
            if let Some(f) = &finger {
                let cmd = host.gripper_command(f);
                gripper.command_holding(cmd.opening_m, cmd.holding_force_n);
            }
            let c = host.tick(opening, force, HOST_PERIOD_US as f64 * 1e-6, finger.as_ref());
            down.send(&mut rng, t_us, wire_setpoint(&c, t_us as u64));
            if let Some(x) = x_f {
                out.t_s.push(t);
                out.force_n.push(force_heard);
                out.x_f_m.push(x);
                out.gripper_force_n.push(force);
                out.contact.push(gripper.contact_force_n > 0.0);
            }
        }
        gripper.step(1e-3, object);
    }
    out
}

fn measure_with(r: &Run, params: &EvalParams) -> HapticMetrics {
    let trace = HapticTrace { t_s: &r.t_s, force_n: &r.force_n, x_f_m: &r.x_f_m, gripper_force_n: &r.gripper_force_n, contact: &r.contact };
    evaluate(&trace, params).unwrap()
}

fn measure(r: &Run) -> HapticMetrics {
    measure_with(r, &EvalParams::default())
}

/// The contact error with the rendered force taken as the gripper's delayed by exactly the link's
/// one-way delay (issue 14's wording), not at the best lag.
fn contact_error_at_one_way_n(r: &Run, extra_ms: f64) -> f64 {
    let lag = one_way_s(extra_ms);
    measure_with(r, &EvalParams { min_lag_s: lag, max_lag_s: lag, ..EvalParams::default() }).contact_error_rms_n
}

fn dump(name: &str, r: &Run) {
    if let Some(dir) = std::env::var_os("HAPSUIT_HAPTIC_DUMP") {
        let mut text = String::from("t_s,force_n,x_f_m,gripper_force_n,contact\n");
        for k in 0..r.t_s.len() {
            text += &format!("{},{},{},{},{}\n", r.t_s[k], r.force_n[k], r.x_f_m[k], r.gripper_force_n[k], u8::from(r.contact[k]));
        }
        std::fs::write(std::path::Path::new(&dir).join(format!("{name}.csv")), text).unwrap();
    }
}

fn one_way_s(extra_ms: f64) -> f64 {
    (BASE_DELAY_US as f64 * 1e-3 + extra_ms) * 1e-3
}

/// Issue 14's figures for free motion: next to nothing, no chatter.
fn assert_free_in_air(label: &str, m: &HapticMetrics) {
    println!("{label}: {m:?}");
    assert!(m.contacts >= 3, "{label}: every object touched");
    assert!(m.free_force_rms_n <= 0.3, "{label}: free-motion force RMS {} N", m.free_force_rms_n);
    assert!(m.free_reversals_per_s <= 1.0, "{label}: {} sign reversals per second in free motion", m.free_reversals_per_s);
}

/// Issue 14's figures in contact: from 100 ms after each touch the rendered force follows the
/// gripper's within 1 N RMS, at a lag within the round trip and the host's tick and also at
/// exactly the link's one-way delay, and the passivity observer never sees net energy given to
/// the finger.
fn assert_feels_the_object(label: &str, r: &Run, m: &HapticMetrics, extra_ms: f64) {
    assert!(m.contacts == 3, "{label}: {} contacts, not one per object (a contact that chatters on and off)", m.contacts);
    assert!(m.contact_error_rms_n <= 1.0, "{label}: contact force off the gripper's by {} N RMS", m.contact_error_rms_n);
    let at_one_way = contact_error_at_one_way_n(r, extra_ms);
    println!("{label}: contact error at the one-way delay ({:.0} ms): {at_one_way:.3} N RMS", one_way_s(extra_ms) * 1e3);
    assert!(at_one_way <= 1.0, "{label}: contact force off the gripper's delayed by the one-way delay by {at_one_way} N RMS");
    assert!(m.contact_lag_s <= 2.0 * one_way_s(extra_ms) + 0.03, "{label}: lag {} s", m.contact_lag_s);
    assert!(m.energy_max_j <= 0.0, "{label}: the finger was given {} J net", m.energy_max_j);
}

#[test]
fn force_reflection_feels_right_on_the_link_as_it_is() {
    let r = run(CouplingMethod::Reflect, 0.0, 0.0, 7);
    dump("reflect_0ms", &r);
    let m = measure(&r);
    assert_free_in_air("reflect", &m);
    assert_feels_the_object("reflect", &r, &m, 0.0);
}

/// With 50 and 100 ms more each way and 10 % loss both ways: the same figures, free and in
/// contact (the finger closes past the object before the touch is known; the board starts the
/// wall at the finger, the hand squeezes on to its grip force and the gripper squeezes with the
/// finger's force, so neither is pushed).
#[test]
fn force_reflection_feels_right_through_delay_and_loss() {
    for extra_ms in [50.0, 100.0] {
        for seed in [7, 8] {
            let r = run(CouplingMethod::Reflect, extra_ms, 0.1, seed);
            dump(&format!("reflect_{extra_ms}ms_{seed}"), &r);
            let label = format!("reflect, +{extra_ms} ms, 10 % loss, seed {seed}");
            let m = measure(&r);
            assert_free_in_air(&label, &m);
            assert_feels_the_object(&label, &r, &m, extra_ms);
        }
    }
}

/// The gripper's force stays within the finger's: no spike from a command deep past the object.
#[test]
fn the_grippers_force_never_exceeds_what_the_finger_feels_by_much() {
    for extra_ms in [0.0, 100.0] {
        let r = run(CouplingMethod::Reflect, extra_ms, 0.1, 7);
        let peak_g = r.gripper_force_n.iter().cloned().fold(0.0, f64::max);
        let peak_f = r.force_n.iter().cloned().fold(0.0, f64::max);
        assert!(peak_g <= peak_f + 1.0, "+{extra_ms} ms: the gripper's force peaked at {peak_g} N, the finger's at {peak_f} N");
    }
}

#[test]
fn the_papers_coupling_chatters_in_free_air_as_issue_14_saw() {
    let r = run(CouplingMethod::Paper, 0.0, 0.0, 7);
    dump("paper", &r);
    let m = measure(&r);
    println!("paper: {m:?}");
    // The measures see what the issue saw in the demo: force in free motion, many reversals.
    assert!(m.free_force_rms_n > 1.0 && m.free_reversals_per_s > 5.0, "{m:?}");
}
