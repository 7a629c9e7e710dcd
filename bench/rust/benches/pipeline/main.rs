//! The live pipeline's speed (issue 5): sample arrival → robot command p50/p99, split by stage,
//! with the suit's 7 IMU boards and 2 haptic boards at 100 Hz on loopback UDP in real time, and
//! the largest number of boards one core handles without loss. Beside it in the same run, the
//! peer: a do-nothing receiver on the same endpoint and loop shape (the floor any fixed-rate
//! receiver has), with ratios. Medians of repeated runs; `make bench-pipeline`.
//!
//! Each run: the simulated suit calibrates the pipeline and presses the clutch (about 40 s), then
//! a latency window, then the capacity search with a load generator, then the floor peer.
//! Settings (environment): HAPSUIT_BENCH_RUNS (3), HAPSUIT_BENCH_WINDOW_S (15),
//! HAPSUIT_BENCH_STAGE_S (3), HAPSUIT_BENCH_FLOOR_S (10), HAPSUIT_BENCH_MAX_BOARDS (16384).

mod affinity;
mod capacity;
mod floor;
mod hist;
mod loadgen;
mod report;
mod rig;
mod timed_backend;

use std::time::Duration;

use hapsuit_core::arm::Segment;
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::pipeline::boards::{haptic_board, imu_board};
use hapsuit_runtime::udp::UdpEndpoint;
use hapsuit_proto::SuitKey;

use affinity::{allowed_cores, pin_current_thread};
use report::{Run, Summary};
use rig::{Rig, KEY};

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

fn one_run(k: usize, window_s: f64, stage_s: f64, floor_s: f64, max_boards: usize, pipe: &[usize], load: &[usize]) -> Result<Run, String> {
    eprintln!("run {k}: simulated suit → live pipeline; waiting for the calibration and the clutch …");
    let rig = Rig::start(1, pipe.to_vec(), load.to_vec())?;
    let (engaged_after_s, engaged) = rig.wait_engaged(Duration::from_secs(90))?;
    std::thread::sleep(Duration::from_secs(1));
    let before = rig.board_counts();
    rig.reset_latency();
    eprintln!("run {k}: engaged (left, right) {engaged:?} after {engaged_after_s:.1} s; measuring latency for {window_s} s");
    let end = std::time::Instant::now() + Duration::from_secs_f64(window_s);
    let (cpu0, wall0) = (rig.pipeline_cpu_s(), std::time::Instant::now());
    let tick_lag = rig.tick_lag_us(|| std::time::Instant::now() >= end)?;
    let cpu_load = rig.pipeline_cpu_s().zip(cpu0).map(|(c1, c0)| (c1 - c0) / wall0.elapsed().as_secs_f64());
    let after = rig.board_counts();
    let (stages, tick_to_command) = {
        let p = rig.pipeline.lock().unwrap();
        (p.latency.summaries(), rig.timing.tick_to_command.lock().unwrap().clone())
    };
    let boards = suit_boards()
        .into_iter()
        .map(|(id, name)| {
            let (a0, l0) = before.get(&id).copied().unwrap_or((0, 0));
            let (a1, l1) = after.get(&id).copied().unwrap_or((0, 0));
            (id, name, a1 - a0, l1 - l0)
        })
        .collect();
    eprintln!("run {k}: capacity search (stages of {stage_s} s)");
    let (cap_stages, capacity, limited) = capacity::search(&rig, 16, max_boards, stage_s, 4, load, |s| {
        eprintln!(
            "  +{:>5} boards' worth ({} ids at {:.0} Hz): lost {}, pipeline CPU {}, tick lag p99 {:.1} ms (max {:.1}), arrival→command p99 {:.1} ms, generator behind ≤ {:.1} ms{}{}",
            s.extra_equiv, s.extra_boards, s.rate_hz, s.lost, s.cpu_load.map_or("-".into(), |c| format!("{:.1} %", 100.0 * c)), s.tick_lag_p99_us / 1e3, s.tick_lag_max_us as f64 / 1e3, s.arrival_to_command_p99_us as f64 / 1e3, s.generator_behind_us as f64 / 1e3,
            if s.pass { "  pass" } else { "  FAIL" },
            if s.generator_limited { " (generator below its rate)" } else { "" }
        )
    })?;
    rig.stop()?;
    eprintln!("run {k}: the do-nothing receiver for {floor_s} s");
    let floor = floor_peer(floor_s, load)?;
    Ok(Run { engaged_after_s, engaged, cpu_load, stages, tick_to_command, tick_lag, boards, floor, cap_stages, capacity, capacity_generator_limited: limited })
}

/// The peer on the pipeline's core: the load generator plays the suit's 9 boards at 100 Hz.
fn floor_peer(seconds: f64, load: &[usize]) -> Result<floor::FloorReport, String> {
    let clock = Clock::real();
    let mut udp = UdpEndpoint::bind("127.0.0.1:0".parse().unwrap(), clock.clone()).map_err(|e| e.to_string())?;
    let addr = udp.local_addr().map_err(|e| e.to_string())?;
    let ids: Vec<u8> = suit_boards().into_iter().map(|(id, _)| id).collect();
    let (c, cores) = (clock.clone(), load.to_vec());
    let generator = std::thread::spawn(move || -> Result<(), String> {
        pin_current_thread(&cores);
        let mut g = loadgen::LoadGen::new(addr, SuitKey::from_bytes(KEY), c, &ids, 0xf100).map_err(|e| e.to_string())?;
        g.connect(Duration::from_secs(5)).map_err(|e| e.to_string())?;
        g.send_for(100.0, Duration::from_secs_f64(seconds + 1.0)).map_err(|e| e.to_string())?;
        Ok(())
    });
    let report = floor::run(&mut udp, &clock, SuitKey::from_bytes(KEY), 10_000, Duration::from_secs(1), Duration::from_secs_f64(seconds));
    generator.join().map_err(|_| "the load generator panicked".to_string())??;
    report.map_err(|e| e.to_string())
}

fn main() {
    let runs = env_f64("HAPSUIT_BENCH_RUNS", 3.0) as usize;
    let window_s = env_f64("HAPSUIT_BENCH_WINDOW_S", 15.0);
    let stage_s = env_f64("HAPSUIT_BENCH_STAGE_S", 3.0);
    let floor_s = env_f64("HAPSUIT_BENCH_FLOOR_S", 10.0);
    let max_boards = env_f64("HAPSUIT_BENCH_MAX_BOARDS", 16384.0) as usize;
    let cores = allowed_cores();
    let (pipe, load) = if cores.len() >= 2 { (cores[..1].to_vec(), cores[1..].to_vec()) } else { (cores.clone(), cores.clone()) };
    // The main thread (the monitor) stays off the pipeline's core.
    pin_current_thread(&load);
    let load_start = load_average();
    let mut done = Vec::new();
    for k in 1..=runs.max(1) {
        match one_run(k, window_s, stage_s, floor_s, max_boards, &pipe, &load) {
            Ok(r) => done.push(r),
            Err(e) => {
                eprintln!("run {k} failed: {e}");
                std::process::exit(1);
            }
        }
    }
    let summary = Summary { runs: done, cores, pipe, load, load_start, load_end: load_average(), window_s, stage_s, floor_s };
    summary.print();
}
