//! The peer: a receiver that does nothing with the packets, on the pipeline's own endpoint
//! (`UdpEndpoint`, the same mio wait) and with the pipeline's loop shape — read datagrams until the
//! next 100 Hz tick, then "command" at the tick from the newest arrival of each board of both arms'
//! chains, as the pipeline's arrival→command does. It answers Hellos (through the pipeline's
//! `Receiver`) so that boards connect, and decodes nothing else. What it measures is the floor any
//! receiver with a fixed-rate tick has:
//!
//! - transport: a packet's header time (the generator's clock when it encoded it) to its read;
//! - arrival → tick: a board's newest read to the tick that uses it (the tick's scheduled time,
//!   as the pipeline measures it);
//! - tick wake-up: the tick's scheduled time to when the loop actually runs it.

use std::io;
use std::time::Duration;

use hapsuit_core::arm::Side;
use hapsuit_proto::{PacketKind, SuitKey, HEADER_LEN, MAX_PACKET_LEN};
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::pipeline::body::chain;
use hapsuit_runtime::pipeline::boards::imu_board;
use hapsuit_runtime::receiver::{Receiver, ReceiverParams};
use hapsuit_runtime::udp::UdpEndpoint;

use super::hist::Hist;

#[derive(Default)]
pub struct FloorReport {
    pub transport: Hist,
    pub arrival_to_tick: Hist,
    pub tick_wake: Hist,
    pub datagrams: u64,
}

/// Runs for `duration` of the clock's time; the first `settle` of it is not measured.
pub fn run(udp: &mut UdpEndpoint, clock: &Clock, key: SuitKey, period_us: i64, settle: Duration, duration: Duration) -> io::Result<FloorReport> {
    let ids: Vec<u8> = Side::BOTH.into_iter().flat_map(chain).map(imu_board).collect();
    let mut hello = Receiver::new(key, ReceiverParams::default(), 0x5eed);
    let mut newest = [i64::MIN; 256];
    let mut report = FloorReport::default();
    let mut buf = [0u8; MAX_PACKET_LEN + 1];
    let start_us = clock.now_us();
    let measure_from = start_us + settle.as_micros() as i64;
    let end_us = start_us + duration.as_micros() as i64;
    let mut next_us = start_us + period_us;
    while next_us <= end_us {
        loop {
            let now = clock.now_us();
            if now >= next_us {
                break;
            }
            let wait = clock.to_real(next_us - now).min(Duration::from_millis(20));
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
            newest[usize::from(bytes[4])] = a.arrival_us;
            if a.arrival_us >= measure_from {
                let sent_us = u64::from_le_bytes(bytes[16..24].try_into().expect("8 bytes"));
                report.transport.record(a.arrival_us - sent_us as i64);
                report.datagrams += 1;
            }
        }
        if next_us >= measure_from {
            report.tick_wake.record(clock.now_us() - next_us);
            for &id in &ids {
                let a = newest[usize::from(id)];
                if a != i64::MIN {
                    report.arrival_to_tick.record(next_us - a);
                }
            }
        }
        next_us += period_us;
    }
    Ok(report)
}
