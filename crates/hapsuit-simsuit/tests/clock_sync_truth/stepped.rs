//! The stepped variant: nine boards, each a `BoardLink` on its own [`SimBoardClock`], against the
//! pipeline's receive stage (`Receiver`: handshake, 20 Hz pings, the runtime's `BoardClock`), the
//! network between them the fault proxy's own impairment model (`hapsuit_faultproxy::Channel`,
//! both directions), all on one virtual clock that moves from event to event: no sockets, no
//! threads, so no scheduler in any delay, and the same run every time.
//!
//! What it keeps of the real chain, as the sim-suit and a board's firmware do it:
//! - each board runs a 1 kHz loop: host packets are read at the loop's step, but a ping's t2 is
//!   its arrival (the socket's kernel stamp in `hapsuit sim-suit`, the receive interrupt on a
//!   board); the pong (t3) and every data packet are stamped when they are sent;
//! - a data packet at every 10 ms of the board's own clock (what the IMU and haptic boards send),
//!   Hellos and heartbeats from the board's link;
//! - the host ticks every 10 ms: it queues its pings and Welcomes then and they leave at the
//!   tick (t1 = the departure); a datagram's arrival is the instant it arrives (the host socket's
//!   kernel stamp).
//!
//! The truth is exact: a board reads `SimBoardClock::board_us` of the simulation time, and host
//! time = [`T0_US`] + simulation time.

use std::collections::HashMap;
use std::net::SocketAddr;

use hapsuit_faultproxy::impair::{Channel, Impairment};
use hapsuit_faultproxy::in_flight::InFlight;
use hapsuit_proto::{
    decode, encode_to_array, BoardAction, BoardLink, BoardLinkParams, Capabilities, FirmwareVersion, Heartbeat, ImuPacket, ImuSettings, Packet,
    Payload, Pong, SuitKey, Window,
};
use hapsuit_runtime::receiver::{LinkEvent, Receiver, ReceiverParams};
use hapsuit_simsuit::imu_board::raw_sample;
use hapsuit_simsuit::sim_board_clock::SimBoardClock;
use rand::{RngExt, SeedableRng};
use rand_xorshift::XorShiftRng;

use super::{BoardErrors, Measure};

/// The host clock at simulation time 0 [µs] (a date in 2025, as a live run's Unix time).
const T0_US: i64 = 1_765_000_000_000_000;
const HOST_TICK_US: i64 = 10_000;
/// The boards' loops step every 1 ms, this far after the host's ticks (they share no phase).
const BOARD_LOOP_US: i64 = 1_000;
const BOARD_PHASE_US: i64 = 377;
const DATA_PERIOD_US: u64 = 10_000;
const BOARDS: u8 = 9;

/// A datagram in the network: to or from which board, which way, what.
#[derive(Clone)]
struct Datagram {
    board: usize,
    to_board: bool,
    bytes: Vec<u8>,
}

struct Board {
    clock: SimBoardClock,
    link: BoardLink,
    addr: SocketAddr,
    /// Host datagrams arrived and not yet read: (arrival [µs, host clock], bytes).
    inbox: Vec<(i64, Vec<u8>)>,
    next_data_board_us: u64,
}

impl Board {
    fn board_us(&self, host_us: i64) -> u64 {
        self.clock.board_us((host_us - T0_US) as f64)
    }
}

/// The network: one impairment channel per direction, and the datagrams in flight.
struct Net {
    rng: XorShiftRng,
    to_host: Channel,
    to_board: Channel,
    queue: InFlight<Datagram>,
    delays: Vec<i64>,
}

impl Net {
    fn send(&mut self, now_us: i64, board: usize, to_board: bool, bytes: &[u8]) {
        let channel = if to_board { &mut self.to_board } else { &mut self.to_host };
        channel.deliver(&mut self.rng, now_us, &mut self.delays);
        self.queue.send(now_us, &self.delays, Datagram { board, to_board, bytes: bytes.to_vec() });
    }
}

fn encoded(p: &Packet, key: &SuitKey) -> Vec<u8> {
    let (b, n) = encode_to_array(p, key).expect("the boards' packets encode");
    b[..n].to_vec()
}

/// Runs `duration_s` of simulation with `net` in both directions; the boards' clocks are drawn
/// from `seed` as the sim-suit draws them (offset up to 5 s, drift up to ±100 ppm), plus the two
/// drifts the dashboard once showed with the wrong sign (±26.2 ppm).
pub fn run(seed: u64, net: Impairment, duration_s: f64) -> Vec<BoardErrors> {
    let key = SuitKey::from_bytes([3; 32]);
    let mut rng = XorShiftRng::seed_from_u64(seed);
    let firmware = FirmwareVersion { major: 0, minor: 1, patch: 0 };
    let mut boards: Vec<Board> = (0..BOARDS)
        .map(|k| {
            let drift_ppm = match k {
                0 => 26.2,
                1 => -26.2,
                2 => 100.0,
                3 => -100.0,
                _ => rng.random_range(-100.0..100.0),
            };
            let clock = SimBoardClock { offset_us: rng.random_range(0.0..5e6), drift_ppm };
            let id = k + 1;
            Board {
                clock,
                link: BoardLink::new(id, firmware, Capabilities(Capabilities::IMU), rng.random(), BoardLinkParams::default()),
                addr: SocketAddr::from(([127, 0, 0, 1], 40_000 + u16::from(id))),
                inbox: Vec::new(),
                next_data_board_us: 0,
            }
        })
        .collect();
    let by_addr: HashMap<SocketAddr, usize> = boards.iter().enumerate().map(|(i, b)| (b.addr, i)).collect();
    let mut net = Net {
        rng: XorShiftRng::seed_from_u64(seed ^ 0x5eed),
        to_host: Channel::new(net),
        to_board: Channel::new(net),
        queue: InFlight::default(),
        delays: Vec::with_capacity(2),
    };
    let mut receiver = Receiver::new(key.clone(), ReceiverParams::default(), 0xC10C ^ seed as u32);
    let mut measures: Vec<Measure> = boards.iter().map(|b| Measure::new(b.clock)).collect();
    let settings = ImuSettings::default();
    let end_us = T0_US + (duration_s * 1e6) as i64;
    let (mut next_tick, mut next_loop) = (T0_US, T0_US + BOARD_PHASE_US);
    loop {
        let next_due = net.queue.next_due_us().unwrap_or(i64::MAX);
        let now = next_tick.min(next_loop).min(next_due);
        if now > end_us {
            break;
        }
        // The network: what arrives now.
        while let Some((due_us, f)) = net.queue.pop_due(now) {
            if f.to_board {
                boards[f.board].inbox.push((due_us, f.bytes));
            } else {
                receiver.datagram(&f.bytes, boards[f.board].addr, due_us);
            }
        }
        if now == next_loop {
            next_loop += BOARD_LOOP_US;
            for (i, b) in boards.iter_mut().enumerate() {
                let board_now = b.board_us(now);
                for (arrival, bytes) in std::mem::take(&mut b.inbox) {
                    let Ok(packet) = decode(&bytes, &key) else { continue };
                    let t2 = b.board_us(arrival);
                    if b.link.on_packet(&packet, t2).is_err() {
                        continue;
                    }
                    if let Payload::Ping(ping) = packet.payload {
                        let pong = Pong { ping_id: ping.ping_id, t_host_ping_us: packet.header.t_us, t_board_rx_us: t2 };
                        if let Ok(p) = b.link.outgoing(Payload::Pong(pong), board_now) {
                            net.send(now, i, false, &encoded(&p, &key));
                        }
                    }
                }
                let packet = match b.link.poll(board_now) {
                    BoardAction::SendHello(hello) => Some(hello),
                    BoardAction::HeartbeatDue => b.link.outgoing(Payload::Heartbeat(Heartbeat::default()), board_now).ok(),
                    BoardAction::Nothing => None,
                };
                if let Some(p) = packet {
                    net.send(now, i, false, &encoded(&p, &key));
                }
                if board_now >= b.next_data_board_us {
                    b.next_data_board_us = (board_now / DATA_PERIOD_US + 1) * DATA_PERIOD_US;
                    let sample = raw_sample(&settings, board_now, [0.0; 3], [0.0, 0.0, 9.81], [20.0, 0.0, -40.0]);
                    let imu = ImuPacket { settings, samples: Window::from_slice(&[sample]).expect("one sample fits") };
                    if let Ok(p) = b.link.outgoing(Payload::Imu(imu), board_now) {
                        net.send(now, i, false, &encoded(&p, &key));
                    }
                }
            }
        }
        if now == next_tick {
            next_tick += HOST_TICK_US;
            receiver.poll(now);
            for e in receiver.take_events() {
                if let LinkEvent::Connected { board_id, sessions, .. } = e {
                    assert_eq!(sessions, 1, "board {board_id} reconnected");
                    measures[usize::from(board_id) - 1].connected(now);
                }
            }
            // Everything queued leaves at the tick: that is each ping's t1.
            let sent: Result<(), ()> = receiver.send_outgoing(|out| {
                net.send(now, by_addr[&out.to], true, out.data());
                Ok(now)
            });
            sent.expect("the virtual network takes every datagram");
            for (&id, board) in receiver.boards() {
                if let Some(map) = board.clock.map() {
                    let k = usize::from(id) - 1;
                    measures[k].at(now, boards[k].board_us(now), map);
                }
            }
        }
    }
    measures.into_iter().map(Measure::finish).collect()
}
