//! The live pipeline's speed (issues 5, 18): with event-driven ticks, the arrival of a tick's last
//! sample → robot command p50/p99/max and the age of the oldest sample a command used, split by
//! stage, with the suit's 7 IMU boards and 2 haptic boards at 100 Hz on loopback UDP in real time,
//! and the largest number of boards one core handles without loss. Beside it in the same run, the
//! peer: a do-nothing receiver on the same endpoint and event-driven loop shape (the floor any
//! such receiver has), with ratios. Medians of repeated runs; `make bench-pipeline`; the figures also go
//! to `out/bench/pipeline.json`. Arrivals are the kernel's receive timestamps
//! (`hapsuit_runtime::udp`), so the time a datagram waits in the socket counts.
//!
//! Each run: the simulated suit calibrates the pipeline and presses the clutch (about 45 s), then
//! a latency window with the peer beside it, then the capacity search with a load generator.
//! The done-when configuration of issue 18 by default: both arms engaged (the console engages
//! the one the simulated operator's clutch did not), the run recorded (as `hapsuit demo` records
//! it, to out/bench/pipeline_run<k>.mcap, finished before the capacity search) and the dashboard's
//! reads of the pipeline's state at 30 Hz (`rig::Extras`). HAPSUIT_BENCH_RECORD=0,
//! HAPSUIT_BENCH_DASHBOARD_HZ=0 and HAPSUIT_BENCH_BOTH_ARMS=0 turn each off (the pipeline alone,
//! with the arm the clutch engaged).
//! Settings (environment): HAPSUIT_BENCH_RUNS (3), HAPSUIT_BENCH_WINDOW_S (15),
//! HAPSUIT_BENCH_STAGE_S (3), HAPSUIT_BENCH_MAX_BOARDS (16384),
//! HAPSUIT_BENCH_NICE (−10: the benchmark's own scheduling group and its pipeline, suit and
//! generator threads above the machine's other work, as a deployment would run them; 0 leaves
//! the priorities alone, and so does a machine that does not permit it).

mod affinity;
mod capacity;
mod floor;
mod hist;
mod json;
mod loadgen;
mod report;
mod rig;

use std::time::Duration;

use hapsuit_core::arm::Segment;
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::pipeline::boards::{haptic_board, imu_board};
use hapsuit_runtime::udp::UdpEndpoint;
use hapsuit_proto::SuitKey;

use affinity::{allowed_cores, Placement};
use report::{Run, Summary};
use rig::{Extras, Rig, KEY};

fn env_f64(name: &str, default: f64) -> f64 {
    match std::env::var(name) {
        Ok(v) => v.parse().unwrap_or_else(|_| panic!("{name}={v:?}: expected a number")),
        Err(_) => default,
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg").map_or("unknown".into(), |s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
}

/// The suit's boards and their names.
fn suit_boards() -> Vec<(u8, String)> {
    Segment::ALL
        .iter()
        .map(|&s| (imu_board(s), s.name().to_string()))
        .chain(hapsuit_core::arm::Side::BOTH.into_iter().map(|side| (haptic_board(side), format!("haptic_{}", side.name()))))
        .collect()
}

/// What runs beside the pipeline (`rig::Extras`) and whether both arms are engaged.
#[derive(Clone, Debug)]
pub struct Config {
    pub record: bool,
    pub dashboard_hz: Option<f64>,
    pub both_arms: bool,
}

fn one_run(k: usize, window_s: f64, stage_s: f64, max_boards: usize, pipe: &Placement, load: &Placement, config: &Config) -> Result<Run, String> {
    eprintln!("run {k}: simulated suit → live pipeline; waiting for the calibration and the clutch …");
    let recording = config.record.then(|| std::path::PathBuf::from(format!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../out/bench/pipeline_run{}.mcap"), k)));
    if let Some(dir) = recording.as_ref().and_then(|p| p.parent()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let rig = Rig::start(1, pipe.clone(), load.clone(), &Extras { recording, dashboard_hz: config.dashboard_hz })?;
    let (engaged_after_s, mut engaged) = rig.wait_engaged(Duration::from_secs(90))?;
    if config.both_arms && !engaged.iter().all(|&e| e) {
        eprintln!("run {k}: engaging the other arm from the console");
        rig.engage_both();
        std::thread::sleep(Duration::from_millis(500));
        engaged = rig.engaged();
    }
    std::thread::sleep(Duration::from_secs(1));
    eprintln!("run {k}: engaged (left, right) {engaged:?} after {engaged_after_s:.1} s; measuring latency for {window_s} s, the do-nothing receiver beside it");
    // The peer runs at the same time, on the same cores: the same conditions for both.
    let (p, l) = (pipe.clone(), load.clone());
    let period_us = rig.period_us;
    let peer = std::thread::spawn(move || floor_peer(window_s, period_us, &p, &l));
    std::thread::sleep(Duration::from_secs(1));
    let before = rig.board_counts();
    let held0 = rig.pipeline.lock().unwrap().view.hold_ticks;
    rig.reset_latency();
    let end = std::time::Instant::now() + Duration::from_secs_f64(window_s);
    let (cpu0, wall0) = (rig.pipeline_cpu_s(), std::time::Instant::now());
    rig.wait_until(|| std::time::Instant::now() >= end)?;
    let cpu_load = rig.pipeline_cpu_s().zip(cpu0).map(|(c1, c0)| (c1 - c0) / wall0.elapsed().as_secs_f64());
    let engaged_at_end = rig.engaged();
    let after = rig.board_counts();
    let (stages, held_ticks) = {
        let p = rig.pipeline.lock().unwrap();
        (p.latency.summaries(), p.view.hold_ticks - held0)
    };
    let floor = peer.join().map_err(|_| "the peer panicked".to_string())??;
    let boards = suit_boards()
        .into_iter()
        .map(|(id, name)| {
            let (a0, l0) = before.get(&id).copied().unwrap_or((0, 0));
            let (a1, l1) = after.get(&id).copied().unwrap_or((0, 0));
            (id, name, a1 - a0, l1 - l0)
        })
        .collect();
    let recorded = rig.finish_recording()?;
    if let Some((path, size)) = &recorded {
        eprintln!("run {k}: recorded {} ({:.1} MB)", path.display(), *size as f64 / 1e6);
    }
    eprintln!("run {k}: capacity search (stages of {stage_s} s)");
    let (cap_stages, capacity, limited) = capacity::search(&rig, 16, max_boards, stage_s, 4, load, |s| {
        eprintln!(
            "  +{:>5} boards' worth ({} ids at {:.0} Hz): lost {}, pipeline CPU {}, oldest sample age p99 {:.1} ms (max {:.1}), arrival→command p99 {:.1} ms, generator behind ≤ {:.1} ms{}{}",
            s.extra_equiv, s.extra_boards, s.rate_hz, s.lost, s.cpu_load.map_or("-".into(), |c| format!("{:.1} %", 100.0 * c)), s.oldest_age_p99_us / 1e3, s.oldest_age_max_us as f64 / 1e3, s.arrival_to_command_p99_us as f64 / 1e3, s.generator_behind_us as f64 / 1e3,
            if s.pass { "  pass" } else { "  FAIL" },
            if s.generator_limited { " (generator below its rate)" } else { "" }
        )
    })?;
    let dashboard = rig.stop()?;
    // Both ends of the window: an arm that let go meanwhile (a hold) shows as not engaged.
    let engaged = [engaged[0] && engaged_at_end[0], engaged[1] && engaged_at_end[1]];
    Ok(Run { period_us, engaged_after_s, engaged, held_ticks, recorded: recorded.map(|r| r.1), dashboard, cpu_load, stages, boards, floor, cap_stages, capacity, capacity_generator_limited: limited })
}

/// The peer, placed as the pipeline, for `seconds` after a second's settling: the load generator
/// (placed as the suit) plays the suit's 9 boards at 100 Hz; the receiver's deadlines are the
/// pipeline's, `period_us`.
fn floor_peer(seconds: f64, period_us: i64, pipe: &Placement, load: &Placement) -> Result<floor::FloorReport, String> {
    let clock = Clock::real();
    let mut udp = UdpEndpoint::bind("127.0.0.1:0".parse().unwrap(), clock.clone()).map_err(|e| e.to_string())?;
    let addr = udp.local_addr().map_err(|e| e.to_string())?;
    let ids: Vec<u8> = suit_boards().into_iter().map(|(id, _)| id).collect();
    let (c, at) = (clock.clone(), load.clone());
    let generator = std::thread::spawn(move || -> Result<(), String> {
        at.apply();
        let mut g = loadgen::LoadGen::new(addr, SuitKey::from_bytes(KEY), c, &ids, 0xf100).map_err(|e| e.to_string())?;
        g.connect(Duration::from_secs(5)).map_err(|e| e.to_string())?;
        g.send_for(100.0, Duration::from_secs_f64(seconds + 1.5)).map_err(|e| e.to_string())?;
        Ok(())
    });
    let at = pipe.clone();
    let receiver = std::thread::spawn(move || {
        at.apply();
        floor::run(&mut udp, &clock, SuitKey::from_bytes(KEY), period_us, Duration::from_secs(1), Duration::from_secs_f64(seconds + 1.0)).map_err(|e| e.to_string())
    });
    let report = receiver.join().map_err(|_| "the do-nothing receiver panicked".to_string())?;
    generator.join().map_err(|_| "the load generator panicked".to_string())??;
    report
}

fn main() {
    let runs = env_f64("HAPSUIT_BENCH_RUNS", 3.0) as usize;
    let window_s = env_f64("HAPSUIT_BENCH_WINDOW_S", 15.0);
    let stage_s = env_f64("HAPSUIT_BENCH_STAGE_S", 3.0);
    let max_boards = env_f64("HAPSUIT_BENCH_MAX_BOARDS", 16384.0) as usize;
    let nice = env_f64("HAPSUIT_BENCH_NICE", -10.0) as i32;
    let own_group = nice != 0 && affinity::own_scheduling_group(nice);
    let cores = allowed_cores();
    let (pipe, load) = if cores.len() >= 2 { (cores[..1].to_vec(), cores[1..].to_vec()) } else { (cores.clone(), cores.clone()) };
    let pipe = Placement { cores: pipe, nice };
    let load = Placement { cores: load, nice };
    // Refused without the privilege: then everything runs at the default priority.
    let nice = if (Placement { cores: cores.clone(), nice }).apply() { nice } else { 0 };
    let (pipe, load) = (Placement { nice, ..pipe }, Placement { nice, ..load });
    // The main thread (the monitor) stays off the pipeline's core, at the default priority.
    Placement { cores: load.cores.clone(), nice: 0 }.apply();
    let dashboard_hz = env_f64("HAPSUIT_BENCH_DASHBOARD_HZ", 30.0);
    let config = Config {
        record: env_f64("HAPSUIT_BENCH_RECORD", 1.0) != 0.0,
        dashboard_hz: (dashboard_hz > 0.0).then_some(dashboard_hz),
        both_arms: env_f64("HAPSUIT_BENCH_BOTH_ARMS", 1.0) != 0.0,
    };
    let load_start = load_average();
    let mut done = Vec::new();
    for k in 1..=runs.max(1) {
        match one_run(k, window_s, stage_s, max_boards, &pipe, &load, &config) {
            Ok(r) => done.push(r),
            Err(e) => {
                eprintln!("run {k} failed: {e}");
                std::process::exit(1);
            }
        }
    }
    let summary = Summary { runs: done, config, cores, pipe, load, own_group, load_start, load_end: load_average(), window_s, stage_s };
    summary.print();
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../out/bench/pipeline.json"));
    match json::write(&summary, path) {
        Ok(()) => println!("\nwritten: out/bench/pipeline.json"),
        Err(e) => {
            eprintln!("{}: {e}", path.display());
            std::process::exit(1);
        }
    }
}
