//! The peer: a receiver that does nothing with the packets, on the pipeline's own endpoint
//! (`UdpEndpoint`, the same mio wait) and with the pipeline's event-driven loop shape
//! (`hapsuit_runtime::pipeline::run::run_loop`): read datagrams as they arrive, "command" as soon
//! as every IMU board of both arms' chains has a new one since the last command, else at the
//! deadline of the pipeline's own [`TickSchedule`]. It answers Hellos (through the pipeline's
//! `Receiver`) so that boards connect, and decodes nothing else. What it measures is the floor
//! any event-driven receiver on this endpoint has:
//!
//! - transport: a packet's header time (the generator's clock when it encoded it) to its kernel
//!   receive timestamp;
//! - stamp → read: the kernel's receive timestamp to the loop holding the datagram (the socket's
//!   queue and the loop's wake-up);
//! - arrival → command: the last new datagram's kernel stamp to the command (on samples, and at a
//!   deadline apart);
//! - oldest sample age: the oldest of the newest datagrams of the boards to the command.

use std::io;
use std::time::Duration;

use hapsuit_core::arm::Side;
use hapsuit_proto::{PacketKind, SuitKey, HEADER_LEN, MAX_PACKET_LEN};
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::pipeline::body::chain;
use hapsuit_runtime::pipeline::boards::imu_board;
use hapsuit_runtime::pipeline::schedule::TickSchedule;
use hapsuit_runtime::receiver::{Receiver, ReceiverParams};
use hapsuit_runtime::udp::UdpEndpoint;

use super::hist::Hist;

#[derive(Default)]
pub struct FloorReport {
    pub transport: Hist,
    pub stamp_to_read: Hist,
    /// Commands on samples (every board's new one in): the last one's arrival → the command.
    pub arrival_to_command: Hist,
    /// Commands at a deadline (a board late): the newest new arrival → the command.
    pub arrival_to_deadline_command: Hist,
    pub oldest_sample_age: Hist,
    pub datagrams: u64,
}

/// The newest arrival of each board, and whether it is new since the last command.
struct Boards {
    ids: Vec<u8>,
    newest_us: [i64; 256],
    fresh: [bool; 256],
}

impl Boards {
    fn all_in(&self) -> bool {
        self.ids.iter().all(|&id| self.fresh[usize::from(id)])
    }

    /// A command at `now_us`: its figures into `report` (when measured), every board's samples used.
    fn command(&mut self, now_us: i64, on_samples: bool, report: Option<&mut FloorReport>) {
        let last = self.ids.iter().filter(|&&id| self.fresh[usize::from(id)]).map(|&id| self.newest_us[usize::from(id)]).max();
        let oldest = self.ids.iter().map(|&id| self.newest_us[usize::from(id)]).min().filter(|a| *a != i64::MIN);
        if let Some(r) = report {
            if let Some(a) = last {
                if on_samples { &mut r.arrival_to_command } else { &mut r.arrival_to_deadline_command }.record(now_us - a);
            }
            if let Some(a) = oldest {
                r.oldest_sample_age.record(now_us - a);
            }
        }
        self.fresh = [false; 256];
    }
}

/// Runs for `duration` of the clock's time; the first `settle` of it is not measured.
pub fn run(udp: &mut UdpEndpoint, clock: &Clock, key: SuitKey, period_us: i64, settle: Duration, duration: Duration) -> io::Result<FloorReport> {
    let ids: Vec<u8> = Side::BOTH.into_iter().flat_map(chain).map(imu_board).collect();
    let mut boards = Boards { ids, newest_us: [i64::MIN; 256], fresh: [false; 256] };
    let mut hello = Receiver::new(key, ReceiverParams::default(), 0x5eed);
    let mut report = FloorReport::default();
    let mut buf = [0u8; MAX_PACKET_LEN + 1];
    let start_us = clock.now_us();
    let measure_from = start_us + settle.as_micros() as i64;
    let end_us = start_us + duration.as_micros() as i64;
    let mut schedule = TickSchedule::new(start_us + period_us, period_us);
    while schedule.deadline_us() <= end_us {
        let now = clock.now_us();
        let deadline_us = schedule.deadline_us();
        if now >= deadline_us {
            boards.command(now, false, (now >= measure_from).then_some(&mut report));
            schedule.ticked(deadline_us, false);
            continue;
        }
        let wait = clock.to_real(deadline_us - now).min(Duration::from_millis(20));
        let Some(a) = udp.recv_timeout(&mut buf, wait)? else { continue };
        let bytes = &buf[..a.len];
        if bytes.len() < HEADER_LEN {
            continue;
        }
        if bytes[3] == PacketKind::Hello as u8 {
            hello.datagram(bytes, a.from, a.arrival_us);
            for out in hello.take_outgoing() {
                udp.send_to(out.data(), out.to)?;
            }
            continue;
        }
        let id = usize::from(bytes[4]);
        boards.newest_us[id] = a.arrival_us;
        boards.fresh[id] = true;
        let measured = a.arrival_us >= measure_from;
        if measured {
            let sent_us = u64::from_le_bytes(bytes[16..24].try_into().expect("8 bytes"));
            report.transport.record(a.arrival_us - sent_us as i64);
            report.stamp_to_read.record(a.read_us - a.arrival_us);
            report.datagrams += 1;
        }
        if boards.all_in() {
            let now = clock.now_us();
            boards.command(now, true, measured.then_some(&mut report));
            schedule.ticked(now, true);
        }
    }
    Ok(report)
}
