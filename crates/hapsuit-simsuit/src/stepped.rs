//! The simulated operator played straight into an in-process live pipeline on a stepped clock:
//! each IMU board's packet (the operator's exact signals as raw MPU-9250 readings, no sensor
//! errors) handed to `Pipeline::datagram` 2 ms before each 10 ms tick; the pipeline's Prompts
//! reach the operator through the left pinch board's link (the pinch boards announce the prompt
//! capability and have the clutches), so the operator ([`Operator`]) warms up, holds the poses,
//! starts its task and presses the clutch of each arm asked for (a Heartbeat with the clutch
//! input from that arm's pinch board); an emergency stop from the console 4 s after the
//! calibration and its release 0.5 s later make it press the clutches again (and any dashboard
//! commands the caller gives act too), against the simulated Baxter. No sockets, no threads and no wall clock: the same run
//! every time, about 40× faster than real time. It makes recordings for the replay and export tests (`hapsuit._core.record_stepped_run`).

use std::net::SocketAddr;
use std::path::PathBuf;

use hapsuit_core::arm::{Calibration, Side};
use hapsuit_core::orientation::Method;
use hapsuit_proto::control::INPUT_CLUTCH;
use hapsuit_proto::{
    decode, encode_to_array, AccelRange, BoardAction, BoardLink, BoardLinkParams, Capabilities, FirmwareVersion, GyroRange, Heartbeat,
    ImuPacket, ImuSettings, Packet, Payload, SuitKey, Window,
};
use hapsuit_runtime::pipeline::boards::{haptic_board, imu_board, side_index};
use hapsuit_runtime::pipeline::run::{apply, Command};
use hapsuit_runtime::pipeline::{Event, Pipeline, PipelineParams};
use hapsuit_runtime::recording::{Recorder, RecorderOptions};
use hapsuit_sim::imu::{exact_signals, EarthField};
use hapsuit_sim::robot_world::{SimBaxter, SimBaxterParams};
use hapsuit_sim::subject::scenario::ArmsAndTrunk;
use hapsuit_sim::subject::{Operator, Scenario, SubjectBody, Task, Traits};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_xorshift::XorShiftRng;

use super::imu_board::raw_sample;
use super::sim_backend::SimBackend;
use super::world::ask;

/// The pipeline clock at the start [µs] (a date in 2025, as a live run's Unix time would be).
pub const T0_US: i64 = 1_765_000_000_000_000;
const TICK_US: i64 = 10_000;
/// The boards' clocks at the handshake, just before the first tick [µs].
const BOARD_T0_US: u64 = 1_000_000;
/// The longest run: a calibration that never completes ends here [s].
const MAX_S: f64 = 300.0;
/// When the operator presses the clutch in its task [s of task time].
const CLUTCH_IN_TASK_S: f64 = 1.0;

/// What to run.
#[derive(Debug, Clone)]
pub struct SteppedRun {
    pub seed: u64,
    pub scenario: Scenario,
    /// Length of the task after the calibration protocol [s].
    pub task_s: f64,
    pub method: Method,
    pub key: SuitKey,
    pub urdf_text: String,
    /// Where to record (`NAME.mcap`), if anywhere.
    pub record: Option<PathBuf>,
    /// The dashboard's commands, each carried out (`pipeline::run::apply`) just before tick N
    /// (counted from 1), whether or not the pipeline takes it.
    pub commands: Vec<(u64, Command)>,
    /// The calibration's limit on a pose's misfit [deg] (`None`: the default); a small one makes
    /// the live calibration refuse a pose.
    pub max_pose_misfit_deg: Option<f64>,
}

/// What it did.
#[derive(Debug, Clone, PartialEq)]
pub struct SteppedReport {
    pub ticks: u64,
    pub calibrated_at_s: Option<f64>,
    /// Ticks at which each arm was commanded.
    pub commanded_ticks: [u64; 2],
    pub recording: Option<PathBuf>,
    /// The calibration in use at the end.
    pub calibration: Option<Calibration>,
}

fn encoded(p: &Packet, key: &SuitKey) -> Vec<u8> {
    let (b, n) = encode_to_array(p, key).expect("the suit's packets encode");
    b[..n].to_vec()
}

/// What a watcher sees after each tick: the pipeline and the simulated operator's truth.
pub struct Tick<'a> {
    /// Ticks run so far (from 1), and the most the run can have.
    pub tick: u64,
    pub ticks: u64,
    /// Simulation time at this tick [s] (the pipeline clock is [`T0_US`] + this).
    pub t_s: f64,
    pub pipeline: &'a Pipeline,
    pub body: &'a SubjectBody,
    pub operator: &'a Operator,
    pub field: &'a EarthField,
}

/// Runs it; `on_tick(tick, ticks)` after each tick (a caller may stop the process there).
pub fn run_stepped(run: &SteppedRun, on_tick: &mut dyn FnMut(u64, u64)) -> Result<SteppedReport, String> {
    run_stepped_watched(run, &mut |t: &Tick| on_tick(t.tick, t.ticks))
}

/// Runs it; `watch` sees the pipeline and the truth after each tick (tests of the estimates).
pub fn run_stepped_watched(run: &SteppedRun, watch: &mut dyn FnMut(&Tick)) -> Result<SteppedReport, String> {
    let mut rng = XorShiftRng::seed_from_u64(run.seed);
    let body = SubjectBody::random(&mut rng);
    let traits = Traits::random(&mut rng);
    let motion = ArmsAndTrunk::task(&mut rng, run.scenario, 0.0, Vector3::zeros(), run.task_s);
    let mut operator = Operator::new(&mut rng, traits, Task { motion, clutch_press_s: CLUTCH_IN_TASK_S, duration_s: run.task_s, arms: [true; 2] });
    let field = EarthField::new(48.0, 1.1);
    let mut params = PipelineParams::new([body.arm(Side::Left), body.arm(Side::Right)], SimBaxterParams::default().table_z_m);
    params.method = run.method;
    if let Some(limit) = run.max_pose_misfit_deg {
        params.calibration.fit.max_pose_misfit_deg = limit;
    }
    let sim = SimBaxter::new(&run.urdf_text, SimBaxterParams::default()).map_err(|e| e.to_string())?;
    let mut p = Pipeline::new(params, run.key.clone(), 0x5EED ^ run.seed as u32, &run.urdf_text, Box::new(SimBackend::new(sim))).map_err(|e| e.to_string())?;
    if let Some(path) = &run.record {
        let rec = Recorder::create(path, RecorderOptions::default()).map_err(|e| e.to_string())?;
        p.record_to(rec, T0_US, &run.urdf_text).map_err(|e| e.to_string())?;
    }
    let settings = ImuSettings { gyro_range: GyroRange::Dps2000, accel_range: AccelRange::G16, ..Default::default() };
    let firmware = FirmwareVersion { major: 1, minor: 0, patch: 0 };
    let link = |id: u8, caps: u32| BoardLink::new(id, firmware, Capabilities(caps), 77 + u64::from(id), BoardLinkParams::default());
    let addr = |id: u8| SocketAddr::from(([127, 0, 0, 1], 42_000 + u16::from(id)));
    let mut boards: Vec<(usize, BoardLink, SocketAddr)> =
        body.sensors.iter().enumerate().map(|(k, s)| (k, link(imu_board(s.segment), Capabilities::IMU), addr(imu_board(s.segment)))).collect();
    // The pinch boards (left, right) show the prompts and have the clutch inputs; their haptic
    // loops are not simulated here.
    let pinch_caps = Capabilities::HAPTIC | Capabilities::CLUTCH_INPUT | Capabilities::PROMPT;
    let mut pinch = Side::BOTH.map(|side| (link(haptic_board(side), pinch_caps), addr(haptic_board(side))));
    let err = |e: hapsuit_runtime::pipeline::PipelineError| e.to_string();
    for (link, addr) in boards.iter_mut().map(|(_, l, a)| (l, a)).chain(pinch.iter_mut().map(|(l, a)| (l, a))) {
        let BoardAction::SendHello(hello) = link.poll(BOARD_T0_US) else { return Err("a new board link says Hello first".into()) };
        p.datagram(&encoded(&hello, &run.key), *addr, T0_US).map_err(err)?;
        let welcome: Vec<_> = p.receiver.take_outgoing().collect();
        let packet = decode(welcome[0].data(), &run.key).map_err(|e| e.to_string())?;
        link.on_packet(&packet, BOARD_T0_US + 1).map_err(|e| e.to_string())?;
    }
    p.calibration.start(T0_US);
    let ticks = (MAX_S * 1e6) as i64 / TICK_US;
    let mut report = SteppedReport { ticks: 0, calibrated_at_s: None, commanded_ticks: [0; 2], recording: None, calibration: None };
    let mut calibrated_at: Option<i64> = None;
    let mut clutch_was_down: [Option<bool>; 2] = [None; 2];
    for i in 1..=ticks {
        let t_s = (i * TICK_US) as f64 * 1e-6;
        let t_us = T0_US + i * TICK_US;
        let board_t = (i * TICK_US) as u64 + BOARD_T0_US;
        operator.step(t_s);
        if operator.finished() {
            break;
        }
        for (k, link, addr) in &mut boards {
            let e = exact_signals(&body, &operator.timeline, &field, *k, t_s);
            let sample = raw_sample(&settings, board_t, e.gyr_rad_s.into(), e.acc_m_s2.into(), e.mag_ut.into());
            let imu = ImuPacket { settings, samples: Window::from_slice(&[sample]).expect("one sample fits") };
            let packet = link.outgoing(Payload::Imu(imu), board_t).map_err(|e| e.to_string())?;
            p.datagram(&encoded(&packet, &run.key), *addr, t_us - 2_000).map_err(err)?;
        }
        // The operator's clutches: a Heartbeat from a pinch board when its input changes or one
        // is due (each pinch board's clutch toggles its own arm).
        for (side, (link, addr)) in Side::BOTH.into_iter().zip(&mut pinch) {
            let k = side_index(side);
            let down = operator.clutch_down(side, t_s);
            let due = matches!(link.poll(board_t), BoardAction::HeartbeatDue);
            // At once when welcomed (the host's link completes on the board's first packet).
            if clutch_was_down[k] != Some(down) || due {
                clutch_was_down[k] = Some(down);
                let hb = Heartbeat { inputs: if down { INPUT_CLUTCH } else { 0 }, ..Default::default() };
                let packet = link.outgoing(Payload::Heartbeat(hb), board_t).map_err(|e| e.to_string())?;
                p.datagram(&encoded(&packet, &run.key), *addr, t_us - 1_500).map_err(err)?;
            }
        }
        // The console: an emergency stop 4 s after the calibration, released after 0.5 s.
        match calibrated_at.map(|at| i - at) {
            Some(400) => {
                p.command(Event::EmergencyStop);
            }
            Some(450) => {
                p.command(Event::ReleaseEmergencyStop);
            }
            _ => {}
        }
        for (_, c) in run.commands.iter().filter(|(at, _)| *at == i as u64) {
            // Between the datagrams and the tick, as the live loop does.
            let _ = apply(&mut p, c.clone(), t_us - 1_000);
        }
        p.tick(t_us).map_err(err)?;
        // What the pipeline sends: the pinch boards' links take their packets (pings keep them
        // alive); the left one's prompts reach the operator (both show the same).
        let outgoing: Vec<(SocketAddr, Vec<u8>)> = p.receiver.take_outgoing().map(|o| (o.to, o.data().to_vec())).collect();
        for (to, bytes) in outgoing {
            let Some(k) = pinch.iter().position(|(_, addr)| *addr == to) else { continue };
            let Ok(packet) = decode(&bytes, &run.key) else { continue };
            if pinch[k].0.on_packet(&packet, board_t).is_ok() && k == 0 {
                if let Payload::Prompt(prompt) = packet.payload {
                    operator.hear(t_s, ask(&prompt));
                }
            }
        }
        if calibrated_at.is_none() && p.calibration.result.is_some() {
            calibrated_at = Some(i);
            report.calibrated_at_s = Some(t_s);
        }
        for k in 0..2 {
            report.commanded_ticks[k] += u64::from(p.view.hold.is_none() && p.teleop.engaged(k));
        }
        report.ticks += 1;
        watch(&Tick { tick: report.ticks, ticks: ticks as u64, t_s, pipeline: &p, body: &body, operator: &operator, field: &field });
    }
    report.calibration.clone_from(&p.calibration.result);
    report.recording = p.finish_recording().map_err(err)?;
    Ok(report)
}
