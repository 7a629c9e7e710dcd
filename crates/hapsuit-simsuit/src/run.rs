//! The suit on the wire: one UDP socket per board on 127.0.0.1 (or any local address), each
//! board's `BoardLink` answering the host's handshake and saying Hello again when the host falls
//! silent (a restarted host is picked up), the boards' packets sent through the impaired network,
//! all stepped at 1 kHz of simulation time on the shared [`Clock`] (real, scaled or stepped). The
//! haptic boards (in the operator's hands) show the host's Prompts: the operator acts on them.
//! The boards stamp as firmware does: a host packet with its arrival (the socket's kernel stamp),
//! a board packet when it leaves (spec/sim-suit.md, "Board clocks").

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use hapsuit_proto::{
    decode, encode, BoardAction, BoardLink, BoardLinkParams, Capabilities, FirmwareVersion, Heartbeat, LinkState, Packet, Payload,
    Pong, Received, SuitKey, MAX_PACKET_LEN,
};
use hapsuit_faultproxy::impair::{Channel, DirectionStats, Impairment};
use hapsuit_faultproxy::in_flight::InFlight;
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::udp::UdpEndpoint;

use super::sim_board_clock::SimBoardClock;
use super::haptic_board::LOOP_PERIOD_US;
use super::sight::Window;
use super::truth::{TruthRow, TruthWriter};
use super::world::{ask, World, WorldConfig, HAPTIC_BOARD_NAMES};
use hapsuit_core::arm::Side;
use hapsuit_runtime::pipeline::boards::{haptic_board, imu_board};
use hapsuit_sim::subject::body::sensor_name;

/// Everything `hapsuit sim-suit` takes.
#[derive(Debug, Clone)]
pub struct SuitConfig {
    pub world: WorldConfig,
    pub host: SocketAddr,
    pub key: SuitKey,
    /// Stop after this much simulation time (default: once the operator has done the task, at
    /// most [`MAX_DURATION_S`]) [s].
    pub duration_s: Option<f64>,
    /// The network between each board and the host, board to host (the fault proxy's model).
    pub impairments: Impairment,
    pub truth: Option<PathBuf>,
    /// Where the operator sees the robot, if anyone shows it (sight.rs).
    pub sight: Option<Window>,
}

/// One board's account of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardReport {
    pub name: String,
    pub board_id: u8,
    pub clock: SimBoardClock,
    /// Samples taken (IMU: at 100 Hz; haptic: loop ticks).
    pub samples: u64,
    /// Data packets (IMU or haptic state) handed to the network, and what it did to everything sent.
    pub data_packets: u64,
    pub net: DirectionStats,
    /// Handshakes completed (1 + reconnections).
    pub connections: u64,
    /// Host packets accepted and rejected (bad MAC, format, replay, session).
    pub rx_ok: u64,
    pub rx_rejected: u64,
    pub setpoints: u64,
    pub local_addr: SocketAddr,
}

/// The longest run when no duration is given: a calibration that never completes ends here [s].
pub const MAX_DURATION_S: f64 = 600.0;
/// The run goes on this long after the operator has done the task [s].
const AFTER_TASK_S: f64 = 1.0;

/// The run's account.
#[derive(Debug, Clone, PartialEq)]
pub struct SuitReport {
    pub duration_s: f64,
    pub boards: Vec<BoardReport>,
    /// The largest IK residual of the scripted task, robot space [m].
    pub task_ik_error_m: f64,
    /// (object, grasp, release) in task time (from its start, pauses left out) [s].
    pub grasps: Vec<(String, f64, f64)>,
    /// The suit's clock at its time zero [µs]: board clock = offset + (clock − start)·(1 + drift).
    pub start_us: i64,
    /// When the task began, if it did [s of simulation time].
    pub task_start_s: Option<f64>,
    /// When the operator pressed a clutch [s of simulation time].
    pub clutch_presses_s: Vec<f64>,
    /// The operator finished the task.
    pub task_done: bool,
}

struct Board {
    report: BoardReport,
    link: BoardLink,
    /// Non-blocking, with the kernel's receive stamps: a ping's t2 is when it arrived, not the
    /// loop step that read it (a board stamps it in its receive interrupt).
    socket: UdpEndpoint,
    net: Channel,
    last_state: LinkState,
    last_inputs: u8,
    rx_ok: u16,
    rx_rejected: u16,
}

/// Sends every datagram of `queue` due by simulation time `t_us` from its board's socket.
fn deliver_due(queue: &mut InFlight<(usize, Vec<u8>)>, boards: &mut [Board], t_us: i64, host: SocketAddr) {
    while let Some((_, (board, bytes))) = queue.pop_due(t_us) {
        // A host that is not (yet) listening refuses: the datagram is lost, as on WiFi.
        let _ = boards[board].socket.send_to(&bytes, host);
    }
}

const FIRMWARE: FirmwareVersion = FirmwareVersion { major: 0, minor: 1, patch: 0 };
const BATTERY_MV: u16 = 3900;

/// Runs the suit until its duration has passed, `stop` is set or the clock stops.
pub fn run(config: &SuitConfig, clock: &Clock, stop: &AtomicBool) -> Result<SuitReport, String> {
    config.impairments.validate("network")?;
    let mut world = World::new(&config.world).map_err(|e| format!("robot model: {e}"))?;
    let duration_s = config.duration_s.unwrap_or(MAX_DURATION_S);
    let bind: SocketAddr = if config.host.ip().is_loopback() { "127.0.0.1:0".parse().unwrap() } else { "0.0.0.0:0".parse().unwrap() };
    let names: Vec<(String, u8, SimBoardClock, u32)> = (0..7)
        .map(|k| (sensor_name(world.body.sensors[k].segment).to_string(), imu_board(world.body.sensors[k].segment), world.imu[k].clock, Capabilities::IMU | Capabilities::BATTERY_SENSE))
        .chain((0..2).map(|i| (HAPTIC_BOARD_NAMES[i].to_string(), haptic_board(Side::BOTH[i]), world.haptic[i].clock, Capabilities::HAPTIC | Capabilities::CLUTCH_INPUT | Capabilities::BATTERY_SENSE | Capabilities::PROMPT)))
        .collect();
    let mut boards = Vec::new();
    for (name, board_id, bclock, caps) in names {
        let socket = UdpEndpoint::bind(bind, clock.clone()).map_err(|e| format!("binding a UDP socket for board {name}: {e}"))?;
        let local_addr = socket.local_addr().map_err(|e| e.to_string())?;
        let nonce = rand::RngExt::random::<u64>(&mut world.rng);
        boards.push(Board {
            report: BoardReport { name, board_id, clock: bclock, samples: 0, data_packets: 0, net: DirectionStats::default(), connections: 0, rx_ok: 0, rx_rejected: 0, setpoints: 0, local_addr },
            link: BoardLink::new(board_id, FIRMWARE, Capabilities(caps), nonce, BoardLinkParams::default()),
            socket,
            net: Channel::new(config.impairments),
            last_state: LinkState::Disconnected,
            last_inputs: 0,
            rx_ok: 0,
            rx_rejected: 0,
        });
    }
    // The datagrams waiting in the network: (board, bytes).
    let mut queue = InFlight::default();
    // Rows are written as they are made: a run of hours keeps none of them.
    let mut truth = config.truth.as_deref().map(TruthWriter::create).transpose().map_err(|e| e.to_string())?;
    let start_us = clock.now_us();
    let end_us = (duration_s * 1e6) as i64;
    let mut buf = [0u8; 2048];
    let mut delays_us = Vec::new();
    let mut t_us: i64 = 0;
    let mut done_at_us: Option<i64> = None;
    // The host's send time of the newest prompt shown [µs, host clock].
    let mut newest_prompt_us: Option<u64> = None;
    while t_us <= end_us && !stop.load(Ordering::Relaxed) {
        if config.duration_s.is_none() && done_at_us.is_some_and(|d| t_us >= d + (AFTER_TASK_S * 1e6) as i64) {
            break;
        }
        if clock.sleep_until_us(start_us + t_us).is_err() {
            break;
        }
        let t = t_us as f64;
        // The boards' clocks run on the shared clock, not on the loop's steps: a loop that fell
        // behind (a loaded machine) catches up faster than real time, and its boards would time
        // their links and stamp their pongs on that compressed time. Samples keep their instants.
        let link_t = |host_us: i64| (host_us - start_us).max(t_us) as f64;
        // A packet's header time is when it leaves (`send` puts it on the wire at once unless the
        // impaired network holds it): a stamp from the loop's start would carry the loop's work
        // as a board → host delay, and a one-way delay biases the clock sync by half of it.
        let board_now = |b: &Board| b.report.clock.board_us(link_t(clock.now_us()));
        let mut send = |world: &mut World, boards: &mut [Board], queue: &mut InFlight<(usize, Vec<u8>)>, i: usize, packet: Packet| {
            let mut out = [0u8; MAX_PACKET_LEN];
            let Ok(len) = encode(&packet, &config.key, &mut out) else { return };
            boards[i].net.deliver(&mut world.rng, t_us, &mut delays_us);
            queue.send(t_us, &delays_us, (i, out[..len].to_vec()));
            deliver_due(queue, boards, t_us, config.host);
        };
        // Host packets: handshake, pings, set-points.
        for i in 0..boards.len() {
            while let Ok(Some(arrival)) = boards[i].socket.try_recv(&mut buf) {
                let n = arrival.len;
                let b = &mut boards[i];
                // The board's time when the packet arrived: a ping's t2.
                let board_us = b.report.clock.board_us((arrival.arrival_us - start_us).max(0) as f64);
                let accepted = decode(&buf[..n], &config.key).map_err(|_| ()).and_then(|p| b.link.on_packet(&p, board_us).map(|r| (p, r)).map_err(|_| ()));
                let Ok((packet, received)) = accepted else {
                    b.report.rx_rejected += 1;
                    b.rx_rejected = b.rx_rejected.wrapping_add(1);
                    continue;
                };
                b.report.rx_ok += 1;
                b.rx_ok = b.rx_ok.wrapping_add(1);
                if let Received::Accepted { connected: true, .. } = received {
                    b.report.connections += 1;
                }
                let reply = match packet.payload {
                    Payload::Ping(ping) => Some(Payload::Pong(Pong { ping_id: ping.ping_id, t_host_ping_us: packet.header.t_us, t_board_rx_us: board_us })),
                    Payload::Setpoint(sp) if i >= 7 => {
                        world.haptic[i - 7].on_setpoint(sp, packet.header.seq);
                        b.report.setpoints += 1;
                        None
                    }
                    // The operator reads the newest prompt of either hand's board: one sent
                    // before another that was already shown (delayed, reordered, or the other
                    // board's) is stale and ignored, or a late press_clutch would toggle an arm
                    // just engaged.
                    Payload::Prompt(p) if i >= 7 && newest_prompt_us.is_none_or(|t| packet.header.t_us > t) => {
                        newest_prompt_us = Some(packet.header.t_us);
                        world.operator.hear(t * 1e-6, ask(&p));
                        None
                    }
                    _ => None,
                };
                let t3 = board_now(b);
                if let Some(payload) = reply.and_then(|p| b.link.outgoing(p, t3).ok()) {
                    send(&mut world, &mut boards, &mut queue, i, payload);
                }
            }
        }
        if let Some(view) = config.sight.as_ref().and_then(Window::take) {
            world.see(t * 1e-6, &view);
        }
        // Links: Hello until welcomed, a Heartbeat at once when welcomed or the clutch changes,
        // and periodically.
        world.operator.step(t * 1e-6);
        if world.operator.finished() {
            done_at_us.get_or_insert(t_us);
        }
        for i in 0..boards.len() {
            let inputs = world.inputs(i, t * 1e-6);
            let b = &mut boards[i];
            let board_us = board_now(b);
            let heartbeat_now = b.link.state() == LinkState::Connected && (b.last_state != LinkState::Connected || inputs != b.last_inputs);
            b.last_inputs = inputs;
            b.last_state = b.link.state();
            let heartbeat = Heartbeat { battery_mv: BATTERY_MV, inputs, status: 0, rx_ok: b.rx_ok, rx_rejected: b.rx_rejected, config_seq: 0 };
            let packet = match b.link.poll(board_us) {
                BoardAction::SendHello(hello) => Some(hello),
                BoardAction::HeartbeatDue => b.link.outgoing(Payload::Heartbeat(heartbeat), board_us).ok(),
                BoardAction::Nothing if heartbeat_now => b.link.outgoing(Payload::Heartbeat(heartbeat), board_us).ok(),
                BoardAction::Nothing => None,
            };
            if let Some(packet) = packet {
                send(&mut world, &mut boards, &mut queue, i, packet);
            }
        }
        // Sensors and the haptic loops.
        let t_s = t * 1e-6;
        for k in 0..world.imu.len() {
            let (body, timeline, field) = (&world.body, &world.operator.timeline, &world.field);
            let packet = world.imu[k].sample_until(&mut world.rng, t, body, timeline, field);
            let board_us = board_now(&boards[k]);
            if let Some(p) = packet.and_then(|p| boards[k].link.outgoing(Payload::Imu(p), board_us).ok()) {
                boards[k].report.data_packets += 1;
                send(&mut world, &mut boards, &mut queue, k, p);
            }
        }
        let intent = world.finger_intent_m(t_s);
        for h in 0..2 {
            let state = world.haptic[h].tick(t, intent[h]);
            let i = 7 + h;
            let board_us = board_now(&boards[i]);
            if let Some(p) = state.and_then(|s| boards[i].link.outgoing(Payload::Haptic(s), board_us).ok()) {
                boards[i].report.data_packets += 1;
                send(&mut world, &mut boards, &mut queue, i, p);
            }
        }
        if let Some(writer) = truth.as_mut().filter(|_| t_us % 10_000 == 0) {
            let x_f_m = [world.haptic[0].device.x_f_m, world.haptic[1].device.x_f_m];
            let row = TruthRow { t_us, phase: world.phase(t_s), state: world.operator.at(t_s), x_f_m };
            writer.push(&world.body, &row).map_err(|e| e.to_string())?;
        }
        // The network delivers what became due since.
        deliver_due(&mut queue, &mut boards, t_us, config.host);
        t_us += LOOP_PERIOD_US as i64;
    }
    for (k, b) in boards.iter_mut().enumerate() {
        b.report.net = b.net.stats;
        b.report.samples = if k < 7 { world.imu[k].samples_taken } else { world.haptic[k - 7].ticks };
    }
    if let Some(writer) = truth {
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(SuitReport {
        duration_s: t_us.min(end_us) as f64 * 1e-6,
        boards: boards.into_iter().map(|b| b.report).collect(),
        task_ik_error_m: world.task.ik_error_m,
        start_us,
        grasps: world.task.grasps.clone(),
        task_start_s: world.operator.task_start_s,
        clutch_presses_s: world.operator.presses.iter().map(|(t, _)| *t).collect(),
        task_done: world.operator.finished(),
    })
}
