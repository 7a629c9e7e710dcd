//! The live pipeline against simulated IMU boards (the protocol's own board state machine) on a
//! stepped clock: it holds without calibration, drives the simulated Baxter once engaged, holds
//! when a sensor's data stops and resumes only when the operator engages, holds on an emergency
//! stop;
//! under loss, duplication and reordering every sample reaches its filter once; bad packets are
//! rejected and counted.

use std::net::SocketAddr;

use hapsuit_core::arm::{ArmModel, Calibration, Segment, Side};
use hapsuit_proto::{
    encode_to_array, BoardAction, BoardLink, BoardLinkParams, Capabilities, FirmwareVersion, ImuPacket, ImuRawSample,
    ImuSettings, Payload, SuitKey, Window,
};
use hapsuit_proto::control::{Heartbeat, INPUT_CLUTCH};
use hapsuit_runtime::pipeline::calibrate::CalibrationStage;
use hapsuit_runtime::pipeline::run::{apply, Command, Reply};
use hapsuit_runtime::pipeline::boards::{haptic_board, imu_board, side_index};
use hapsuit_simsuit::sim_backend::SimBackend;
use hapsuit_runtime::pipeline::{Event, HoldReason, Pipeline, PipelineParams};
use hapsuit_runtime::clock::{Clock, Stopwatch};
use hapsuit_runtime::receiver::Incoming;
use hapsuit_runtime::stats::Stage;
use hapsuit_runtime::stats::RejectKind;
use hapsuit_sim::robot_world::{SimBaxter, SimBaxterParams};
use nalgebra::UnitQuaternion;
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};

const T0_US: i64 = 1_765_000_000_000_000;

fn key() -> SuitKey {
    SuitKey::from_bytes([9; 32])
}

fn urdf() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/baxter/baxter.urdf")).unwrap()
}

fn human(side: Side) -> ArmModel {
    ArmModel { side, upperarm_length_m: 0.3, forearm_length_m: 0.25, hand_length_m: 0.18, shoulder_width_m: 0.38 }
}

/// The operator engages both arms.
fn engage_both(p: &mut Pipeline) {
    for side in Side::BOTH {
        let out = p.command(Event::Engage(side));
        assert!(out.ok && out.changed, "{out:?}");
    }
}

fn pipeline() -> Pipeline {
    let params = PipelineParams::new([human(Side::Left), human(Side::Right)], -0.25);
    let sim = SimBaxter::new(&urdf(), SimBaxterParams::default()).unwrap();
    Pipeline::new(params, key(), 42, &urdf(), Box::new(SimBackend::new(sim))).unwrap()
}

/// A board at rest whose packets carry its newest `window` samples.
struct Board {
    link: BoardLink,
    addr: SocketAddr,
    history: Vec<ImuRawSample>,
    window: usize,
}

impl Board {
    fn new(id: u8, window: usize) -> Self {
        let fw = FirmwareVersion { major: 1, minor: 0, patch: 0 };
        let link = BoardLink::new(id, fw, Capabilities(Capabilities::IMU), 0xC0DE + u64::from(id), BoardLinkParams::default());
        Self { link, addr: SocketAddr::from(([127, 0, 0, 1], 41_000 + u16::from(id))), history: vec![], window }
    }

    fn encode(p: &hapsuit_proto::Packet) -> Vec<u8> {
        let (buf, len) = encode_to_array(p, &key()).unwrap();
        buf[..len].to_vec()
    }

    fn board_us(host_us: i64) -> u64 {
        (host_us - T0_US + 5_000_000) as u64
    }

    fn connect(&mut self, p: &mut Pipeline, host_us: i64) {
        let BoardAction::SendHello(hello) = self.link.poll(Self::board_us(host_us)) else { panic!("no hello") };
        p.datagram(&Self::encode(&hello), self.addr, host_us).unwrap();
        let welcome: Vec<_> = p.receiver.take_outgoing().collect();
        let w = hapsuit_proto::decode(welcome.last().unwrap().data(), &key()).unwrap();
        self.link.on_packet(&w, Self::board_us(host_us)).unwrap();
    }

    /// The packet of the sample taken at `host_us`.
    fn imu(&mut self, host_us: i64) -> Vec<u8> {
        let t = Self::board_us(host_us);
        self.history.push(ImuRawSample { t_us: t, acc: [0, 0, 16_384], mag: [1_300, 0, -1_900], flags: 1, ..Default::default() });
        let from = self.history.len().saturating_sub(self.window);
        let imu = ImuPacket { settings: ImuSettings::default(), samples: Window::from_slice(&self.history[from..]).unwrap() };
        Self::encode(&self.link.outgoing(Payload::Imu(imu), t).unwrap())
    }
}

fn boards(p: &mut Pipeline, window: usize) -> Vec<Board> {
    Segment::ALL
        .iter()
        .map(|s| {
            let mut b = Board::new(imu_board(*s), window);
            b.connect(p, T0_US);
            b
        })
        .collect()
}

/// Runs 10 ms ticks from `from_us` for `n` ticks, every board sending a sample per tick when `send`.
fn run(p: &mut Pipeline, boards: &mut [Board], from_us: i64, n: i64, send: bool) -> i64 {
    let mut t = from_us;
    for _ in 0..n {
        t += 10_000;
        if send {
            for b in boards.iter_mut() {
                let bytes = b.imu(t - 2_000);
                p.datagram(&bytes, b.addr, t - 1_000).unwrap();
            }
        }
        p.tick(t).unwrap();
    }
    t
}

#[test]
fn holds_until_calibrated_then_on_stale_data_and_estop_and_resumes_only_when_engaged() {
    let mut p = pipeline();
    let mut bs = boards(&mut p, 4);
    let mut t = run(&mut p, &mut bs, T0_US, 50, true);
    assert_eq!(p.view.hold, Some(HoldReason::NoCalibration));
    p.calibration.result = Some(Calibration {
        heading_rad: 0.0,
        mountings: Segment::ALL.iter().map(|s| (*s, UnitQuaternion::identity())).collect(),
        residuals: vec![],
    });
    t = run(&mut p, &mut bs, t, 5, true);
    assert_eq!(p.view.hold, Some(HoldReason::AwaitingClutch), "a hold ends only through the clutch");
    engage_both(&mut p);
    t = run(&mut p, &mut bs, t, 20, true);
    assert_eq!(p.view.hold, None);
    assert!(p.teleop.engaged(0) && p.teleop.engaged(1));
    assert!(p.view.wrist_torso_m[0].is_some() && p.view.target_base_m[1].is_some());

    // Data stops: the first tick with the newest estimate > 100 ms old holds.
    let last_sample_us = p.sensors.iter().map(|s| s.newest.unwrap().t_us).min().unwrap();
    let mut held_at = None;
    for _ in 0..20 {
        t = run(&mut p, &mut bs, t, 1, false);
        if matches!(p.view.hold, Some(HoldReason::Stale(_))) && held_at.is_none() {
            held_at = Some(t);
        }
    }
    let held_at = held_at.expect("held when data stopped");
    assert!(held_at - last_sample_us > 100_000 && held_at - last_sample_us <= 110_000, "{}", held_at - last_sample_us);
    assert!(!p.teleop.engaged(0) && !p.teleop.engaged(1));
    let q_held = p.backend.read_state().unwrap();
    t = run(&mut p, &mut bs, t, 10, false);
    let q_later = p.backend.read_state().unwrap();
    for side in Side::BOTH {
        assert_eq!(q_held.arm(side).unwrap().q_rad, q_later.arm(side).unwrap().q_rad, "held still");
    }
    // Data back: still held until the clutch.
    t = run(&mut p, &mut bs, t, 10, true);
    assert_eq!(p.view.hold, Some(HoldReason::AwaitingClutch));
    engage_both(&mut p);
    t = run(&mut p, &mut bs, t, 2, true);
    assert_eq!(p.view.hold, None);
    // Emergency stop: held from the next tick (10 ms), until the clutch after release.
    assert!(p.command(Event::EmergencyStop).changed);
    t = run(&mut p, &mut bs, t, 1, true);
    assert_eq!(p.view.hold, Some(HoldReason::EmergencyStop));
    assert!(p.command(Event::ReleaseEmergencyStop).changed);
    t = run(&mut p, &mut bs, t, 3, true);
    assert_eq!(p.view.hold, Some(HoldReason::AwaitingClutch));
    engage_both(&mut p);
    run(&mut p, &mut bs, t, 1, true);
    assert_eq!(p.view.hold, None);
}

#[test]
fn the_stages_are_timed_by_the_injected_stopwatch_and_arrival_to_command_on_the_pipeline_clock() {
    let mut p = pipeline();
    // A stepped clock nobody moves: every stage takes exactly 0 µs by it.
    p.set_stopwatch(Stopwatch::on(Clock::stepped(0)));
    let mut bs = boards(&mut p, 4);
    let t = run(&mut p, &mut bs, T0_US, 5, true);
    p.calibration.result = Some(Calibration {
        heading_rad: 0.0,
        mountings: Segment::ALL.iter().map(|s| (*s, UnitQuaternion::identity())).collect(),
        residuals: vec![],
    });
    run(&mut p, &mut bs, t, 1, true);
    engage_both(&mut p);
    run(&mut p, &mut bs, t + 10_000, 10, true);
    for s in p.latency.summaries() {
        assert!(s.count > 0, "{s:?}");
        // `run` stamps each datagram 1 ms before its tick.
        let expected_us = if matches!(s.stage, Stage::ArrivalToCommand | Stage::OldestSampleAge) { 1_000 } else { 0 };
        assert_eq!((s.p50_us, s.max_us), (expected_us, expected_us), "{s:?}");
    }
    // A tick without a new sample (every board late) commands from old samples: no arrival of
    // its own to time.
    // Its samples' age is timed: the last datagrams came 1 ms before the tick at t + 110 ms.
    let commands = p.latency.summary(Stage::ArrivalToCommand).count;
    let aged = p.latency.summary(Stage::OldestSampleAge).count;
    let t = run(&mut p, &mut bs, t + 110_000, 1, false);
    assert!(p.teleop.engaged(0), "still engaged: the data is 11 ms old");
    assert_eq!(p.latency.summary(Stage::ArrivalToCommand).count, commands);
    let age = p.latency.summary(Stage::OldestSampleAge);
    // HdrHistogram's 3 significant digits: exact to 0.1 %.
    assert_eq!(age.count, aged + 2, "{age:?}");
    assert!(age.max_us.abs_diff(11_000) <= 11, "{age:?}");
    // One board's datagram new, 1 ms before the next tick: arrival → command from it (the last
    // sample), the age from the others' (the oldest sample a command stands on), 21 ms.
    let b = &mut bs[0];
    let bytes = b.imu(t + 8_000);
    p.datagram(&bytes, b.addr, t + 9_000).unwrap();
    p.tick(t + 10_000).unwrap();
    assert!(p.latency.summary(Stage::ArrivalToCommand).count > commands);
    assert_eq!(p.latency.summary(Stage::ArrivalToCommand).max_us, 1_000);
    assert!(p.latency.summary(Stage::OldestSampleAge).max_us.abs_diff(21_000) <= 21);
}

#[test]
fn a_tick_s_samples_are_in_once_every_sensor_of_the_arms_in_use_has_a_new_one() {
    let mut p = pipeline();
    let mut bs = boards(&mut p, 4);
    let t = run(&mut p, &mut bs, T0_US, 3, true);
    assert!(!p.samples_in(), "the last tick used them");
    for (i, b) in bs.iter_mut().enumerate() {
        let bytes = b.imu(t + 8_000);
        p.datagram(&bytes, b.addr, t + 9_000).unwrap();
        assert_eq!(p.samples_in(), i == 6, "after board {i}");
        // A datagram again (its samples taken already) is no new sample.
        p.datagram(&bytes, b.addr, t + 9_000).unwrap();
        assert_eq!(p.samples_in(), i == 6, "after board {i} again");
    }
    p.tick(t + 9_100).unwrap();
    assert!(!p.samples_in());
    // The right arm engaged alone: the torso and the right arm's sensors are enough (its command
    // does not wait for the held left arm's boards); the left ones still count once it engages.
    p.calibration.result = Some(Calibration {
        heading_rad: 0.0,
        mountings: Segment::ALL.iter().map(|s| (*s, UnitQuaternion::identity())).collect(),
        residuals: vec![],
    });
    let t = run(&mut p, &mut bs, t + 9_100, 2, true);
    assert!(p.command(Event::Engage(Side::Right)).changed);
    let mut t = run(&mut p, &mut bs, t, 1, true);
    for engaged_left in [false, true] {
        for (n, i) in [0, 4, 5, 6, 1, 2, 3].into_iter().enumerate() {
            let bytes = bs[i].imu(t + 8_000);
            p.datagram(&bytes, bs[i].addr, t + 9_000).unwrap();
            let want = if engaged_left { n == 6 } else { n >= 3 };
            assert_eq!(p.samples_in(), want, "left engaged {engaged_left}, after board {i} ({:?})", Segment::ALL[i]);
        }
        p.tick(t + 9_100).unwrap();
        t = run(&mut p, &mut bs, t + 10_000, 1, true);
        assert!(p.command(Event::Engage(Side::Left)).ok);
        t = run(&mut p, &mut bs, t, 1, true);
    }
    // A back end with the left arm only: the torso and the left arm's sensors are enough.
    let names = [vec!["left_s0".to_string()], vec![]];
    let left_only = hapsuit_runtime::replay::backend::RecordedRobot::new(vec![], names);
    let params = PipelineParams::new([human(Side::Left), human(Side::Right)], -0.25);
    let mut p = Pipeline::new(params, key(), 42, &urdf(), Box::new(left_only)).unwrap();
    let mut bs = boards(&mut p, 4);
    p.tick(T0_US + 1_000).unwrap();
    for (i, b) in bs.iter_mut().enumerate().take(4) {
        let bytes = b.imu(T0_US + 5_000);
        p.datagram(&bytes, b.addr, T0_US + 6_000).unwrap();
        assert_eq!(p.samples_in(), i == 3, "after board {i} ({:?})", Segment::ALL[i]);
    }
}

/// A pinch board whose heartbeats carry its clutch button.
fn pinch_board(p: &mut Pipeline, side: Side) -> Board {
    let fw = FirmwareVersion { major: 1, minor: 0, patch: 0 };
    let id = haptic_board(side);
    let caps = Capabilities(Capabilities::HAPTIC | Capabilities::CLUTCH_INPUT);
    let link = BoardLink::new(id, fw, caps, 0xFACE + u64::from(id), BoardLinkParams::default());
    let mut b = Board { link, addr: SocketAddr::from(([127, 0, 0, 1], 41_000 + u16::from(id))), history: vec![], window: 1 };
    b.connect(p, T0_US);
    b
}

fn clutch(p: &mut Pipeline, b: &mut Board, down: bool, host_us: i64) {
    let hb = Heartbeat { battery_mv: 3900, inputs: if down { INPUT_CLUTCH } else { 0 }, status: 0, rx_ok: 0, rx_rejected: 0, config_seq: 0 };
    let packet = b.link.outgoing(Payload::Heartbeat(hb), Board::board_us(host_us)).unwrap();
    p.datagram(&Board::encode(&packet), b.addr, host_us).unwrap();
}

#[test]
fn a_pinch_board_s_clutch_button_toggles_its_own_arm_only() {
    let mut p = pipeline();
    let mut bs = boards(&mut p, 2);
    let mut pinch = Side::BOTH.map(|side| pinch_board(&mut p, side));
    p.calibration.result = Some(Calibration {
        heading_rad: 0.0,
        mountings: Segment::ALL.iter().map(|s| (*s, UnitQuaternion::identity())).collect(),
        residuals: vec![],
    });
    let mut t = run(&mut p, &mut bs, T0_US, 5, true);
    let engaged = |p: &Pipeline| Side::BOTH.map(|s| p.engagement.engaged(s));
    // (board, button down) → both arms' engagement after it: a press toggles its side's arm;
    // held down or let go, nothing more happens.
    let steps = [
        (1, true, [false, true]),
        (1, true, [false, true]),
        (1, false, [false, true]),
        (0, true, [true, true]),
        (0, false, [true, true]),
        (1, true, [true, false]),
        (1, false, [true, false]),
        (0, true, [false, false]),
    ];
    for (i, (board, down, after)) in steps.into_iter().enumerate() {
        clutch(&mut p, &mut pinch[board], down, t - 500);
        t = run(&mut p, &mut bs, t, 3, true);
        assert_eq!(engaged(&p), after, "step {i}");
        assert_eq!(Side::BOTH.map(|s| p.teleop.engaged(side_index(s))), after, "step {i}: the mappings follow");
    }
    // An IMU board's clutch input is no arm's clutch.
    clutch(&mut p, &mut bs[1], true, t - 500);
    run(&mut p, &mut bs, t, 3, true);
    assert_eq!(engaged(&p), [false, false]);
}

#[test]
fn an_emergency_stop_during_engagement_stops_the_simulated_robot_at_once_and_keeps_the_grip() {
    let mut p = pipeline();
    let mut bs = boards(&mut p, 2);
    p.calibration.result = Some(Calibration {
        heading_rad: 0.0,
        mountings: Segment::ALL.iter().map(|s| (*s, UnitQuaternion::identity())).collect(),
        residuals: vec![],
    });
    let mut t = run(&mut p, &mut bs, T0_US, 5, true);
    engage_both(&mut p);
    // The fingers pinched: both grippers close to 2 cm's mapping.
    for k in 0..2 {
        p.pinch[k].x_f_m = Some(0.02);
    }
    t = run(&mut p, &mut bs, t, 100, true);
    let closed_m = p.params.finger_map.finger_to_gripper(0.02);
    let state = p.backend.read_state().unwrap();
    for side in Side::BOTH {
        let a = state.arm(side).unwrap();
        assert!(a.enabled && (a.gripper_opening_m - closed_m).abs() < 1e-6, "{side:?}: {a:?}");
    }
    let out = p.command(Event::EmergencyStop);
    assert!(out.ok && out.changed, "{out:?}");
    // In the command itself, before any tick: both arms held, then the robot's own stop.
    assert!(p.backend.read_state().unwrap().arms.iter().all(|(_, a)| !a.enabled), "the robot is stopped");
    assert_eq!(Side::BOTH.map(|s| p.engagement.engaged(s)), [false, false]);
    let stopped = p.backend.read_state().unwrap();
    // The fingers open meanwhile: the grippers must keep their grip; nothing is commanded.
    for k in 0..2 {
        p.pinch[k].x_f_m = Some(0.09);
    }
    t = run(&mut p, &mut bs, t, 50, true);
    let later = p.backend.read_state().unwrap();
    for side in Side::BOTH {
        let (a, b) = (stopped.arm(side).unwrap(), later.arm(side).unwrap());
        assert_eq!(a.q_rad, b.q_rad, "{side:?} held still");
        assert!((b.gripper_opening_m - closed_m).abs() < 1e-6, "{side:?}: the grip is kept");
        assert_eq!(p.engagement.hold(side), Some(HoldReason::EmergencyStop));
    }
    // The stopped robot refuses commands: none reached it (it would be in error).
    assert_eq!(p.engagement.robot_error(), None);
    assert_eq!(p.view.hold, Some(HoldReason::EmergencyStop));
    // Released: the robot is enabled again, the arms wait for the operator.
    assert!(p.command(Event::ReleaseEmergencyStop).changed);
    t = run(&mut p, &mut bs, t, 3, true);
    assert!(p.view.robot_enabled);
    assert_eq!(p.view.hold, Some(HoldReason::AwaitingClutch));
    assert_eq!(Side::BOTH.map(|s| p.engagement.engaged(s)), [false, false]);
    engage_both(&mut p);
    run(&mut p, &mut bs, t, 2, true);
    assert_eq!(p.view.hold, None);
}

#[test]
fn every_sample_reaches_its_filter_once_under_loss_duplication_and_reordering() {
    for (seed, p_loss, p_dup, max_shift) in [(1u64, 0.0, 0.0, 0.0), (2, 0.10, 0.05, 3.0), (3, 0.30, 0.10, 0.0), (4, 0.0, 0.2, 6.0)] {
        let mut rng = SmallRng::seed_from_u64(seed);
        let mut p = pipeline();
        let mut b = Board::new(1, 4);
        b.connect(&mut p, T0_US);
        let mut sent = Vec::new();
        let mut delivered_samples = std::collections::BTreeSet::new();
        let mut bursts = 0;
        for k in 0..1000i64 {
            let bytes = b.imu(T0_US + 10_000 * (k + 1));
            // A burst: 6 packets in a row lost, every 200.
            let burst = k % 200 >= 100 && k % 200 < 106;
            bursts += i32::from(burst);
            if burst || rng.random_bool(p_loss) {
                continue;
            }
            let n = b.history.len();
            for s in &b.history[n.saturating_sub(4)..] {
                delivered_samples.insert(s.t_us);
            }
            for _ in 0..(1 + usize::from(rng.random_bool(p_dup))) {
                sent.push((k as f64 + rng.random_range(0.0..=max_shift), bytes.clone()));
            }
        }
        sent.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut t = T0_US;
        for (_, bytes) in &sent {
            t += 10_000;
            p.datagram(bytes, b.addr, t).unwrap();
            p.tick(t).unwrap();
        }
        let filtered = p.sensors[0].samples;
        // Reordered samples older than the newest one taken are skipped, never filtered twice.
        assert!(filtered <= delivered_samples.len() as u64, "seed {seed}: {filtered} {}", delivered_samples.len());
        if max_shift == 0.0 {
            assert_eq!(filtered, delivered_samples.len() as u64, "seed {seed}: in order, every delivered sample");
        }
        assert!(bursts > 0);
        let stats = p.receiver.boards()[&1].stats.clone().snapshot(t);
        assert_eq!(stats.accepted + stats.duplicated + stats.stale, sent.len() as u64, "seed {seed}: {stats:?}");
    }
}

#[test]
fn bad_packets_are_rejected_and_counted() {
    let mut p = pipeline();
    let mut b = Board::new(2, 1);
    b.connect(&mut p, T0_US);
    let good = b.imu(T0_US + 10_000);
    assert!(matches!(p.datagram(&good, b.addr, T0_US + 10_000).unwrap(), Incoming::Data { .. }));
    // Replayed: the same bytes again.
    assert!(matches!(p.datagram(&good, b.addr, T0_US + 11_000).unwrap(), Incoming::Dropped { .. }));
    let mut corrupt = b.imu(T0_US + 20_000);
    let n = corrupt.len();
    corrupt[n / 2] ^= 0x40;
    assert!(matches!(p.datagram(&corrupt, b.addr, T0_US + 20_000).unwrap(), Incoming::Rejected { kind: RejectKind::BadMac, .. }));
    let truncated = b.imu(T0_US + 30_000);
    assert!(matches!(p.datagram(&truncated[..truncated.len() - 9], b.addr, T0_US + 30_000).unwrap(), Incoming::Rejected { .. }));
    // Forged: a well-formed packet under another key.
    let mut forged = b.imu(T0_US + 40_000);
    let tag_at = forged.len() - 16;
    forged[tag_at..].fill(0xAA);
    assert!(matches!(p.datagram(&forged, b.addr, T0_US + 40_000).unwrap(), Incoming::Rejected { kind: RejectKind::BadMac, .. }));
    p.tick(T0_US + 50_000).unwrap();
    let stats = p.receiver.boards()[&2].stats.clone().snapshot(T0_US + 50_000);
    assert_eq!(stats.rejected.get(RejectKind::BadMac), 2);
    assert_eq!(stats.rejected.total(), 3);
    assert_eq!(stats.duplicated, 1);
    assert_eq!(p.sensors[Segment::Arm(Side::Left, hapsuit_core::arm::segment::Link::UpperArm).index()].samples, 1);
}

#[test]
fn the_threaded_loop_serves_a_board_over_udp_on_a_scaled_clock() {
    use hapsuit_runtime::clock::Clock;
    use hapsuit_runtime::pipeline::run::spawn;
    use hapsuit_runtime::udp::UdpEndpoint;
    use std::sync::atomic::AtomicBool;
    use std::sync::{Arc, Mutex};

    let clock = Clock::scaled(10.0).unwrap();
    let udp = UdpEndpoint::bind(SocketAddr::from(([127, 0, 0, 1], 0)), clock.clone()).unwrap();
    let host = udp.local_addr().unwrap();
    let p = Arc::new(Mutex::new(pipeline()));
    let stop = Arc::new(AtomicBool::new(false));
    let handle = spawn(p.clone(), udp, clock.clone(), None, stop.clone());
    let sock = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    sock.set_read_timeout(Some(std::time::Duration::from_secs(5))).unwrap();
    let mut b = Board::new(1, 2);
    let BoardAction::SendHello(hello) = b.link.poll(Board::board_us(clock.now_us())) else { panic!() };
    sock.send_to(&Board::encode(&hello), host).unwrap();
    let mut buf = [0u8; 512];
    let (n, _) = sock.recv_from(&mut buf).unwrap();
    let welcome = hapsuit_proto::decode(&buf[..n], &key()).unwrap();
    b.link.on_packet(&welcome, Board::board_us(clock.now_us())).unwrap();
    for _ in 0..30 {
        let bytes = b.imu(clock.now_us());
        sock.send_to(&bytes, host).unwrap();
        clock.sleep_us(10_000).unwrap();
    }
    clock.sleep_us(50_000).unwrap();
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    handle.join().unwrap().unwrap();
    let p = p.lock().unwrap();
    assert_eq!(p.sensors[0].samples, 30);
    assert!(p.view.ticks > 0);
    assert_eq!(p.view.hold, Some(HoldReason::NoCalibration));
}

/// A pipeline recording into `run.mcap` of a new folder named for `test`, its boards (packets of
/// `window` samples): (folder, recording, pipeline, boards).
fn recording(test: &str, window: usize) -> (std::path::PathBuf, std::path::PathBuf, Pipeline, Vec<Board>) {
    use hapsuit_runtime::recording::{Recorder, RecorderOptions};
    let dir = std::env::temp_dir().join(format!("hapsuit-live-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.mcap");
    let mut p = pipeline();
    let bs = boards(&mut p, window);
    p.record_to(Recorder::create(&path, RecorderOptions::default()).unwrap(), T0_US, &urdf()).unwrap();
    (dir, path, p, bs)
}

#[test]
fn a_run_is_recorded_packet_by_packet_and_tick_by_tick() {
    use hapsuit_runtime::recording::read_recording;
    let (dir, path, mut p, mut bs) = recording("rec", 3);
    run(&mut p, &mut bs, T0_US, 20, true);
    assert_eq!(p.finish_recording().unwrap().as_deref(), Some(path.as_path()));
    let rec = read_recording(&path).unwrap();
    assert!(rec.complete);
    let count = |topic: &str| rec.messages.iter().filter(|m| m.topic == topic).count();
    assert_eq!(count("/robot_description"), 1);
    assert_eq!(count("/hapsuit/raw_packets"), 7 * 20);
    assert_eq!(count("/imu/torso") as u64, p.sensors[0].samples);
    assert_eq!(count("/tf"), 20);
    assert_eq!(count("/robot/left/joint_states"), 20);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_robot_s_status_is_recorded_when_it_changes_and_read_back_per_tick() {
    use hapsuit_runtime::recording::read_recording;
    use hapsuit_runtime::replay::inputs::RecordedInputs;
    let (dir, path, mut p, mut bs) = recording("status", 2);
    let mut t = run(&mut p, &mut bs, T0_US, 5, true);
    // The simulated robot reads disabled while emergency-stopped.
    p.command(Event::EmergencyStop);
    t = run(&mut p, &mut bs, t, 5, true);
    p.command(Event::ReleaseEmergencyStop);
    run(&mut p, &mut bs, t, 5, true);
    p.finish_recording().unwrap();
    let rec = read_recording(&path).unwrap();
    let status: Vec<String> = rec.messages.iter().filter(|m| m.topic == "/robot/status").map(|m| hapsuit_runtime::recording::decode::string_msg(&m.data).unwrap()).collect();
    let expected = |on: bool| format!(r#"{{"enabled":{on},"error":null}}"#);
    assert_eq!(status, vec![expected(true), expected(false), expected(true)]);
    let inputs = RecordedInputs::from_recording(&path, &rec).unwrap();
    let enabled: Vec<bool> = inputs.robot.iter().map(|t| t.arms.iter().all(|a| a.enabled) && t.error.is_none()).collect();
    assert_eq!(enabled, [[true; 5], [false; 5], [true; 5]].concat());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_board_that_restarts_is_picked_up_again_and_its_filter_starts_over() {
    let mut p = pipeline();
    let mut b = Board::new(1, 4);
    b.connect(&mut p, T0_US);
    let mut t = T0_US;
    for _ in 0..50 {
        t += 10_000;
        let bytes = b.imu(t);
        p.datagram(&bytes, b.addr, t).unwrap();
        p.tick(t).unwrap();
    }
    assert_eq!(p.sensors[0].samples, 50);
    // Silence longer than the link timeout: the board is lost; then it restarts (new nonce, new
    // session, its clock from zero again) and is heard as before.
    for _ in 0..300 {
        t += 10_000;
        p.tick(t).unwrap();
    }
    assert_ne!(p.receiver.boards()[&1].link.state(), hapsuit_proto::LinkState::Connected);
    let mut again = Board::new(1, 4);
    again.link = BoardLink::new(1, FirmwareVersion { major: 1, minor: 0, patch: 0 }, Capabilities(Capabilities::IMU), 0xBEEF, BoardLinkParams::default());
    again.connect(&mut p, t);
    let restart_t = t;
    for _ in 0..20 {
        t += 10_000;
        // Its clock restarted: sample times far below the ones before.
        let bytes = again.imu(t - restart_t + T0_US - 4_000_000);
        p.datagram(&bytes, again.addr, t).unwrap();
        p.tick(t).unwrap();
    }
    assert_eq!(p.receiver.boards()[&1].link.state(), hapsuit_proto::LinkState::Connected);
    assert_eq!(p.receiver.boards()[&1].link.sessions(), 2);
    assert_eq!(p.sensors[0].samples, 70, "every sample of the new session filtered");
}

/// The dashboard's commands (`pipeline::run::apply`) act on the pipeline or say why not (its
/// messages are the dashboard's).
#[test]
fn commands_act_on_the_pipeline_or_say_why_not() {
    let mut p = pipeline();
    let on = apply(&mut p, Command::EmergencyStop(true), 0);
    assert!(on.ok && on.changed);
    assert!(p.estop());
    let again = apply(&mut p, Command::EmergencyStop(true), 0);
    assert!(again.ok && !again.changed, "{again:?}");
    assert!(apply(&mut p, Command::EmergencyStop(false), 0).ok);
    assert!(!p.estop());
    let refused = apply(&mut p, Command::Engage(Side::Left), 0);
    assert_eq!(refused, Reply { ok: false, changed: false, message: "cannot engage the left arm: no calibration yet".into() });
    let no_op = apply(&mut p, Command::Disengage(Side::Right), 0);
    assert_eq!(no_op, Reply { ok: true, changed: false, message: "the right arm is not engaged: nothing to disengage".into() });
    let err = |r: Reply| if r.ok { panic!("{r:?}") } else { r.message };
    assert!(err(apply(&mut p, Command::RetryPose, 0)).starts_with("no refused calibration"));
    assert!(err(apply(&mut p, Command::QuickN, 0)).contains("needs a calibration"));
    let saved = Calibration { heading_rad: 0.4, mountings: vec![(Segment::Torso, UnitQuaternion::identity())], residuals: vec![] };
    assert_eq!(apply(&mut p, Command::LoadCalibration(saved.clone()), 0).message, "calibration loaded (1 of 7 sensors)");
    assert_eq!(p.calibration.result, Some(saved));
    assert_eq!(p.calibration.stage, CalibrationStage::Done);
    assert!(apply(&mut p, Command::QuickN, 5).ok);
    assert_eq!(p.calibration.stage, CalibrationStage::WarmUp { since_us: 5 });
    assert_eq!(err(apply(&mut p, Command::QuickN, 6)), "a calibration is under way");
    assert!(apply(&mut p, Command::CalibrateStart, 10).ok);
    assert_eq!(p.calibration.stage, CalibrationStage::WarmUp { since_us: 10 });
}
