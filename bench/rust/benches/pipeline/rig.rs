//! The system under test: the live pipeline (`hapsuit_runtime::pipeline`, its own `run_loop` on
//! its UDP endpoint, real time, the thread pinned to the pipeline's core) commanding the simulated
//! Baxter, fed by the simulated suit (`hapsuit_simsuit::run`: 7 IMU boards and 2 haptic boards
//! at 100 Hz, real packets with MACs, from one socket per board, on the load cores) going through
//! the calibration protocol and then the pick-and-place task. As `hapsuit demo` (with
//! [`Extras`]: its recording, to an MCAP file as `LivePipeline.record` makes it, and a reader of
//! the pipeline's state at the dashboard's rate, see [`dashboard_reader`]), or the pipeline alone.

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use hapsuit_core::arm::{ArmModel, Side};
use hapsuit_proto::SuitKey;
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::pipeline::run::run_loop;
use hapsuit_simsuit::sim_backend::SimBackend;
use hapsuit_runtime::pipeline::{Event, HoldReason, Pipeline, PipelineParams};
use hapsuit_runtime::recording::{Recorder, RecorderOptions};
use hapsuit_runtime::udp::UdpEndpoint;
use hapsuit_sim::imu::mpu9250::ErrorModel;
use hapsuit_sim::objects::SimObject;
use hapsuit_sim::robot_world::{SimBaxter, SimBaxterParams};
use hapsuit_faultproxy::impair::Impairment;
use hapsuit_simsuit::scene::Scene;
use hapsuit_simsuit::world::{body_for_seed, WorldConfig};
use hapsuit_simsuit::SuitConfig;

use super::affinity::Placement;

pub const URDF: &str = include_str!("../../../../assets/robots/baxter/baxter.urdf");
const SCENE: &str = include_str!("../../../../assets/scenes/pick_place.toml");
pub const KEY: [u8; 32] = *b"hapsuit pipeline benchmark key!!";

/// Per board: (accepted, lost) so far.
pub type BoardCounts = BTreeMap<u8, (u64, u64)>;

/// What runs beside the pipeline, as in `hapsuit demo`.
#[derive(Clone, Debug)]
pub struct Extras {
    /// The run recorded to this file (`NAME.mcap`), as `LivePipeline.record` does.
    pub recording: Option<std::path::PathBuf>,
    /// The dashboard's reads of the pipeline's state at this rate [Hz] (`dashboard_reader`).
    pub dashboard_hz: Option<f64>,
}

/// The dashboard's hold on the pipeline, in Rust: at `rate_hz` (the dashboard's 30 Hz,
/// python/hapsuit/dashboard/server.py), the pipeline's lock taken and what
/// `LivePipeline.snapshot()` reads under it read (every board's counters and clock map, every
/// sensor's newest estimate, the calibration's view of the sensors). The Python snapshot also
/// builds its dicts under the lock, which this does not: it is the lower bound of that hold.
/// Returns the reads made and the longest hold [µs].
fn dashboard_reader(pipeline: Arc<Mutex<Pipeline>>, clock: Clock, rate_hz: f64, stop: Arc<AtomicBool>) -> (u64, u64) {
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let (mut reads, mut longest_us) = (0u64, 0u64);
    let mut next = Instant::now();
    while !stop.load(Ordering::Relaxed) {
        {
            let now = clock.now_us();
            let mut p = pipeline.lock().unwrap();
            // The hold only: waiting for the lock (while the pipeline ticks) does not delay it.
            let t0 = Instant::now();
            let ids: Vec<u8> = p.receiver.boards().keys().copied().collect();
            for id in ids {
                let b = p.receiver.board_mut(id).expect("listed");
                std::hint::black_box((b.stats.snapshot(now), b.link.state(), b.clock.map().map(|m| m.host_to_board_us(now))));
            }
            std::hint::black_box(p.calibration.q_torso_sensor(&p.sensors));
            std::hint::black_box(p.calibration.magcal());
            for s in &p.sensors {
                std::hint::black_box((s.samples, s.newest.map(|n| n.q_earth_sensor)));
            }
            drop(p);
            longest_us = longest_us.max(t0.elapsed().as_micros() as u64);
            reads += 1;
        }
        next += period;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    (reads, longest_us)
}

pub struct Rig {
    pub pipeline: Arc<Mutex<Pipeline>>,
    pub clock: Clock,
    pub addr: SocketAddr,
    pub period_us: i64,
    /// The pipeline thread's CPU-time clock (`pthread_getcpuclockid`), once it runs.
    cpu_clock: Arc<OnceLock<libc::clockid_t>>,
    stop: Arc<AtomicBool>,
    pipeline_thread: JoinHandle<Result<(), String>>,
    suit_thread: JoinHandle<Result<hapsuit_simsuit::SuitReport, String>>,
    dashboard_thread: Option<JoinHandle<(u64, u64)>>,
}

fn arm(side: Side, s: &hapsuit_core::session::meta::Subject) -> ArmModel {
    ArmModel { side, upperarm_length_m: s.upperarm_length_m, forearm_length_m: s.forearm_length_m, hand_length_m: s.hand_length_m, shoulder_width_m: s.shoulder_width_m }
}

/// The calling thread's CPU-time clock.
fn thread_cpu_clock() -> Option<libc::clockid_t> {
    // SAFETY: pthread_self is always valid; the id is written into a local.
    unsafe {
        let mut id: libc::clockid_t = 0;
        (libc::pthread_getcpuclockid(libc::pthread_self(), &mut id) == 0).then_some(id)
    }
}

impl Rig {
    pub fn start(seed: u64, pipeline_at: Placement, suit_at: Placement, extras: &Extras) -> Result<Rig, String> {
        let clock = Clock::real();
        let subject = body_for_seed(seed).0.subject;
        let scene = Scene::from_toml(SCENE).map_err(|e| e.to_string())?;
        let params = PipelineParams::new([arm(Side::Left, &subject), arm(Side::Right, &subject)], SimBaxterParams::default().table_z_m);
        let period_us = (1e6 / params.rate_hz).round() as i64;
        let mut sim = SimBaxter::new(URDF, SimBaxterParams::default()).map_err(|e| e.to_string())?;
        for o in &scene.objects {
            let [x, y] = o.start_xy_m;
            sim.objects.push(SimObject::preset(&o.name, x, y, sim.params.table_z_m).ok_or(format!("unknown object {}", o.name))?);
        }
        let backend = SimBackend::new(sim);
        let key = SuitKey::from_bytes(KEY);
        let mut pipeline = Pipeline::new(params, key.clone(), seed as u32 ^ 0x5eed, URDF, Box::new(backend)).map_err(|e| e.to_string())?;
        if let Some(path) = &extras.recording {
            let rec = Recorder::create(path, RecorderOptions::default()).map_err(|e| e.to_string())?;
            pipeline.record_to(rec, clock.now_us(), URDF).map_err(|e| e.to_string())?;
        }
        let pipeline = Arc::new(Mutex::new(pipeline));
        let mut udp = UdpEndpoint::bind("127.0.0.1:0".parse().unwrap(), clock.clone()).map_err(|e| e.to_string())?;
        let addr = udp.local_addr().map_err(|e| e.to_string())?;
        let stop = Arc::new(AtomicBool::new(false));
        let cpu_clock = Arc::new(OnceLock::new());
        let pipeline_thread = {
            let (p, c, s, cpu) = (pipeline.clone(), clock.clone(), stop.clone(), cpu_clock.clone());
            std::thread::spawn(move || {
                pipeline_at.apply();
                if let Some(id) = thread_cpu_clock() {
                    let _ = cpu.set(id);
                }
                p.lock().unwrap().calibration.start(c.now_us());
                run_loop(&p, &mut udp, &c, None, &s).map_err(|e| e.to_string())
            })
        };
        let config = SuitConfig {
            world: WorldConfig { seed, scene, urdf_text: URDF.to_string(), errors: ErrorModel::by_name("paper").expect("a model"), clock_offset_max_ms: 5000.0, drift_max_ppm: 50.0 },
            host: addr,
            key,
            // Longer than any benchmark: the boards go on sending (the operator at rest) after the task.
            duration_s: Some(3600.0),
            impairments: Impairment::default(),
            truth: None,
            sight: None,
        };
        // The dashboard's reader runs where the suit does (off the pipeline's core), as the
        // Python process's threads would.
        let suit_at_copy = suit_at.clone();
        let suit_thread = {
            let (c, s) = (clock.clone(), stop.clone());
            std::thread::spawn(move || {
                suit_at.apply();
                hapsuit_simsuit::run(&config, &c, &s)
            })
        };
        let dashboard_thread = extras.dashboard_hz.map(|hz| {
            let (p, c, s, at) = (pipeline.clone(), clock.clone(), stop.clone(), suit_at_copy);
            std::thread::spawn(move || {
                at.apply();
                dashboard_reader(p, c, hz, s)
            })
        });
        Ok(Rig { pipeline, clock, addr, period_us, cpu_clock, stop, pipeline_thread, suit_thread, dashboard_thread })
    }

    fn check_running(&self) -> Result<(), String> {
        if self.pipeline_thread.is_finished() || self.suit_thread.is_finished() {
            return Err("the pipeline or the simulated suit stopped early".into());
        }
        Ok(())
    }

    /// Waits until the pipeline is calibrated and drives the robot with an arm engaged. The
    /// simulated operator presses the clutch about 6 s after the calibration; the console engages
    /// both arms when that did not engage one: a stall of the machine can make the data stale for a
    /// moment (a hold, after which only the operator's engage resumes). Returns the seconds it took and the
    /// arms engaged.
    pub fn wait_engaged(&self, timeout: Duration) -> Result<(f64, [bool; 2]), String> {
        let t0 = Instant::now();
        let mut shown = String::new();
        let mut calibrated_at = None;
        let mut driving_since = None;
        let mut last_press = Instant::now();
        loop {
            self.check_running()?;
            {
                let mut p = self.pipeline.lock().unwrap();
                let v = p.calibration.view();
                let engaged = [p.teleop.engaged(0), p.teleop.engaged(1)];
                let state = format!("calibration {}, {}, engaged {engaged:?}", v.stage, p.view.hold.map_or("driving".into(), |h| h.describe()));
                if state != shown {
                    eprintln!("  {:5.1} s: {state}", t0.elapsed().as_secs_f64());
                    shown = state;
                }
                if p.calibration.result.is_some() {
                    calibrated_at.get_or_insert_with(Instant::now);
                }
                let suit_pressed = calibrated_at.is_some_and(|t| t.elapsed() > Duration::from_secs(10));
                driving_since = if p.view.hold.is_none() { driving_since.or(Some(Instant::now())) } else { None };
                // The suit's press is 0.3 s long: judge 1.5 s after the driving began.
                let settled = driving_since.is_some_and(|t| t.elapsed() > Duration::from_millis(1500));
                if settled && engaged.iter().any(|&e| e) {
                    return Ok((t0.elapsed().as_secs_f64(), engaged));
                }
                let awaiting = p.view.hold == Some(HoldReason::AwaitingClutch) || (settled && !engaged.iter().any(|&e| e));
                if suit_pressed && awaiting && last_press.elapsed() > Duration::from_secs(2) {
                    eprintln!("  engaging both arms from the console");
                    for side in Side::BOTH {
                        p.command(Event::Engage(side));
                    }
                    last_press = Instant::now();
                }
                if t0.elapsed() > timeout {
                    return Err(format!("the pipeline did not engage within {timeout:?}: calibration {} ({:?}), hold {:?}", v.stage, v.message, p.view.hold));
                }
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// CPU time the pipeline thread has used so far [s].
    pub fn pipeline_cpu_s(&self) -> Option<f64> {
        let id = *self.cpu_clock.get()?;
        // SAFETY: a clock id of a live thread (the pipeline's runs until `stop`), a plain struct out.
        unsafe {
            let mut ts: libc::timespec = std::mem::zeroed();
            (libc::clock_gettime(id, &mut ts) == 0).then(|| ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
        }
    }

    /// Every board's (accepted, lost) counters now.
    pub fn board_counts(&self) -> BoardCounts {
        let now = self.clock.now_us();
        let mut p = self.pipeline.lock().unwrap();
        let ids: Vec<u8> = p.receiver.boards().keys().copied().collect();
        ids.into_iter()
            .map(|id| {
                let s = p.receiver.board_mut(id).expect("listed").stats.snapshot(now);
                (id, (s.accepted, s.lost))
            })
            .collect()
    }

    /// Forgets the pipeline's latency figures measured so far.
    pub fn reset_latency(&self) {
        self.pipeline.lock().unwrap().latency.reset();
    }

    /// Waits until `done()` (checked every 5 ms), failing if the pipeline or the suit stopped.
    pub fn wait_until(&self, mut done: impl FnMut() -> bool) -> Result<(), String> {
        while !done() {
            self.check_running()?;
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(())
    }

    /// Ends the recording, if one is made: its file and size [bytes].
    pub fn finish_recording(&self) -> Result<Option<(std::path::PathBuf, u64)>, String> {
        let path = self.pipeline.lock().unwrap().finish_recording().map_err(|e| e.to_string())?;
        Ok(path.map(|p| {
            let size = std::fs::metadata(&p).map_or(0, |m| m.len());
            (p, size)
        }))
    }

    /// Engages the arms not engaged yet from the console (as the dashboard's buttons do).
    pub fn engage_both(&self) {
        let mut p = self.pipeline.lock().unwrap();
        for side in Side::BOTH {
            if !p.engagement.engaged(side) {
                p.command(Event::Engage(side));
            }
        }
    }

    /// Whether each arm (left, right) is engaged.
    pub fn engaged(&self) -> [bool; 2] {
        let p = self.pipeline.lock().unwrap();
        [p.teleop.engaged(0), p.teleop.engaged(1)]
    }

    /// Stops everything (a recording still open is finished); the dashboard reader's (reads,
    /// longest hold [µs]) if it ran.
    pub fn stop(self) -> Result<Option<(u64, u64)>, String> {
        self.stop.store(true, Ordering::Relaxed);
        self.pipeline_thread.join().map_err(|_| "the pipeline thread panicked".to_string())??;
        self.suit_thread.join().map_err(|_| "the simulated suit panicked".to_string())??;
        let dashboard = self.dashboard_thread.map(|t| t.join().map_err(|_| "the dashboard reader panicked".to_string())).transpose()?;
        self.pipeline.lock().unwrap().finish_recording().map_err(|e| e.to_string())?;
        Ok(dashboard)
    }
}
