//! The pipeline's loop on its own thread, for real or scaled time: it reads datagrams from the
//! UDP endpoint as they arrive, runs [`Pipeline::tick`] as soon as the samples of a tick are in
//! (or at the tick's deadline, [`TickSchedule`]), and then sends what the receiver queued
//! (Welcomes, Pings, set-points). The
//! pipeline sits behind a mutex so that the operator's side (dashboard snapshot, e-stop, clutch)
//! reaches it between datagrams; [`apply`] carries out the operator's [`Command`]s.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use hapsuit_core::arm::{Calibration, Segment, Side};
use hapsuit_proto::MAX_PACKET_LEN;

use super::engagement::Event;
use super::live::{Pipeline, PipelineError};
use super::schedule::TickSchedule;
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

/// Runs until `end_us` on the pipeline clock, `stop` is set, or the clock stops: each datagram
/// in as it arrives, a tick as soon as the samples it needs are in, or at its deadline
/// ([`TickSchedule`]).
pub fn run_loop(
    pipeline: &Mutex<Pipeline>,
    udp: &mut UdpEndpoint,
    clock: &Clock,
    end_us: Option<i64>,
    stop: &AtomicBool,
) -> Result<(), RunError> {
    let period_us = pipeline.lock().expect("pipeline lock").period_us();
    let mut schedule = TickSchedule::new(clock.now_us() + period_us, period_us);
    let mut buf = [0u8; MAX_PACKET_LEN + 1];
    while !stop.load(Ordering::Relaxed) && !clock.is_stopped() && end_us.is_none_or(|e| schedule.deadline_us() <= e) {
        let now = clock.now_us();
        let deadline_us = schedule.deadline_us();
        if now < deadline_us {
            let wait = clock.to_real(deadline_us - now).min(Duration::from_millis(20));
            if let Some(a) = udp.recv_timeout(&mut buf, wait)? {
                let mut p = pipeline.lock().expect("pipeline lock");
                p.datagram(&buf[..a.len], a.from, a.arrival_us)?;
                if p.samples_in() {
                    // The tick's time is when its last sample is in, never before the last tick's.
                    let t_us = clock.now_us().max(p.view.t_us + 1).min(deadline_us);
                    tick(&mut p, udp, t_us)?;
                    schedule.ticked(t_us, true);
                }
            }
            continue;
        }
        // At the deadline (or after a stall, the loop behind the clock, deadline by deadline):
        // what arrived meanwhile comes first, or the sensors would look stale to the tick.
        while let Some(a) = udp.try_recv(&mut buf)? {
            pipeline.lock().expect("pipeline lock").datagram(&buf[..a.len], a.from, a.arrival_us)?;
        }
        tick(&mut pipeline.lock().expect("pipeline lock"), udp, deadline_us)?;
        schedule.ticked(deadline_us, false);
    }
    Ok(())
}

/// One tick at `t_us`, then what the receiver queued sent.
fn tick(p: &mut Pipeline, udp: &mut UdpEndpoint, t_us: i64) -> Result<(), RunError> {
    p.tick(t_us)?;
    // A ping's t1 stays the tick it was queued at (the departure reported is the tick's
    // time): the recording does not yet carry each ping's departure, and a replay must see
    // the clock sync the live run saw (replay determinism over the small bias of the tick's
    // work, spec/protocol.md). Recording departures is what would let the socket's time count.
    p.receiver.send_outgoing(|out| udp.send_to(out.data(), out.to).map(|_| t_us))?;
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

/// An operator's command (the dashboard's, spec/dashboard.md), carried out between datagrams.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// The emergency stop on (both arms hold at once, then the robot's own stop) or off (the
    /// arms stay disengaged until engaged).
    EmergencyStop(bool),
    /// Engage one arm (a no-op if engaged).
    Engage(Side),
    /// Disengage one arm: it holds (a no-op if not engaged).
    Disengage(Side),
    /// A clutch button: disengage the arm if engaged, else engage it.
    Toggle(Side),
    /// A clutch press as recorded before commands named their arm (replays only).
    LegacyClutch,
    CalibrateStart,
    /// Redo the pose the calibration refused, keeping the others.
    RetryPose,
    /// Re-calibrate from one N-pose, keeping the heading.
    QuickN,
    /// Use a saved calibration.
    LoadCalibration(Calibration),
}

/// The answer to a command: `ok` false when it was refused, `changed` false when it changed
/// nothing (a second disengage), and a message saying which.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Reply {
    pub ok: bool,
    pub changed: bool,
    pub message: String,
}

impl From<Result<String, String>> for Reply {
    fn from(r: Result<String, String>) -> Self {
        match r {
            Ok(message) => Reply { ok: true, changed: true, message },
            Err(message) => Reply { ok: false, changed: false, message },
        }
    }
}

/// Carries out `cmd` at `now_us`: what was done, or why it was not.
pub fn apply(p: &mut Pipeline, cmd: Command, now_us: i64) -> Reply {
    let event = match cmd {
        Command::EmergencyStop(true) => Event::EmergencyStop,
        Command::EmergencyStop(false) => Event::ReleaseEmergencyStop,
        Command::Engage(side) => Event::Engage(side),
        Command::Disengage(side) => Event::Disengage(side),
        Command::Toggle(side) => Event::Toggle(side),
        Command::LegacyClutch => {
            p.legacy_clutch();
            return Reply { ok: true, changed: true, message: "clutch pressed".into() };
        }
        other => return apply_other(p, other, now_us).into(),
    };
    let o = p.command(event);
    Reply { ok: o.ok, changed: o.changed, message: o.message }
}

/// The commands that are not the engagement's.
fn apply_other(p: &mut Pipeline, cmd: Command, now_us: i64) -> Result<String, String> {
    match cmd {
        Command::EmergencyStop(_) | Command::Engage(_) | Command::Disengage(_) | Command::Toggle(_) | Command::LegacyClutch => {
            unreachable!("apply carries out the engagement's commands")
        }
        Command::CalibrateStart => {
            p.calibration.start(now_us);
            Ok("calibration started".into())
        }
        Command::RetryPose => p.retry_pose().map(|pose| format!("redo the {}-pose: move, then hold it still", pose.name())),
        Command::QuickN => p.quick_n(now_us).map(|()| "quick re-calibration: hold the N-pose still".into()),
        Command::LoadCalibration(c) => {
            let n = c.mountings.len();
            p.load_calibration(c);
            Ok(format!("calibration loaded ({n} of {} sensors)", Segment::ALL.len()))
        }
    }
}
