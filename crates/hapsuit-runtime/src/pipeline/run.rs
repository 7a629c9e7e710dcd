//! The pipeline's loop on its own thread, for real or scaled time: between ticks it reads
//! datagrams from the UDP endpoint (waiting at most until the next tick), at each tick it runs
//! [`Pipeline::tick`] and sends what the receiver queued (Welcomes, Pings, set-points). The
//! pipeline sits behind a mutex so that the operator's side (dashboard snapshot, e-stop, clutch)
//! reaches it between datagrams.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use hapsuit_proto::MAX_PACKET_LEN;

use super::live::{Pipeline, PipelineError};
use crate::clock::Clock;
use crate::udp::UdpEndpoint;

/// Why the loop ended early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("UDP: {0}")]
    Io(#[from] std::io::Error),
    #[error("{0}")]
    Pipeline(#[from] PipelineError),
}

/// Runs until `end_us` on the pipeline clock, `stop` is set, or the clock stops.
pub fn run_loop(
    pipeline: &Mutex<Pipeline>,
    udp: &mut UdpEndpoint,
    clock: &Clock,
    end_us: Option<i64>,
    stop: &AtomicBool,
) -> Result<(), RunError> {
    let period_us = pipeline.lock().expect("pipeline lock").period_us();
    let mut next_us = clock.now_us() + period_us;
    let mut buf = [0u8; MAX_PACKET_LEN + 1];
    while !stop.load(Ordering::Relaxed) && !clock.is_stopped() && end_us.is_none_or(|e| next_us <= e) {
        loop {
            let now = clock.now_us();
            if now >= next_us {
                break;
            }
            let wait = clock.to_real(next_us - now).min(Duration::from_millis(20));
            if let Some(a) = udp.recv_timeout(&mut buf, wait)? {
                pipeline.lock().expect("pipeline lock").datagram(&buf[..a.len], a.from, a.arrival_us)?;
            }
        }
        // After a stall (the loop behind the clock) the ticks catch up at once: what arrived
        // meanwhile comes first, or the sensors would look stale to every catching-up tick.
        while let Some(a) = udp.try_recv(&mut buf)? {
            pipeline.lock().expect("pipeline lock").datagram(&buf[..a.len], a.from, a.arrival_us)?;
        }
        let mut p = pipeline.lock().expect("pipeline lock");
        p.tick(next_us)?;
        for out in p.receiver.take_outgoing() {
            udp.send_to(out.data(), out.to)?;
        }
        next_us += period_us;
    }
    Ok(())
}

/// [`run_loop`] on a new thread; set `stop` to end it.
pub fn spawn(
    pipeline: Arc<Mutex<Pipeline>>,
    mut udp: UdpEndpoint,
    clock: Clock,
    end_us: Option<i64>,
    stop: Arc<AtomicBool>,
) -> JoinHandle<Result<(), RunError>> {
    std::thread::spawn(move || run_loop(&pipeline, &mut udp, &clock, end_us, &stop))
}
