//! The benchmark's figures as JSON (`out/bench/pipeline.json`), medians over the runs of each
//! run's p50, p99 and max [µs], beside the do-nothing floor's, the stages' and the capacity.
//! Arrivals are the kernel's receive timestamps (`hapsuit_runtime::udp`), so socket queueing counts.

use std::collections::BTreeMap;
use std::path::Path;

use hapsuit_runtime::stats::{Stage, StageSummary};
use serde::Serialize;

use super::capacity::cpu_bound_extra;
use super::hist::Percentiles;
use super::report::{median, Run, Summary};

#[derive(Serialize)]
struct Floor {
    /// A packet's encoding at the generator → its arrival (loopback UDP).
    transport: Option<Percentiles>,
    /// A board's newest arrival → the fixed-rate tick that uses it.
    arrival_to_tick: Option<Percentiles>,
    /// The tick's schedule → the loop awake.
    tick_wake: Option<Percentiles>,
}

#[derive(Serialize)]
struct PipelineJson {
    boards: &'static str,
    runs: usize,
    window_s: f64,
    /// A datagram's arrival → the robot command that used its newest sample, to the tick's
    /// scheduled time (the pipeline's `ArrivalToCommand`, every sample of every command).
    arrival_to_command_us: Option<Percentiles>,
    /// The tick's scheduled time → the command at the robot (wake-up and the tick's work).
    tick_to_command_us: Option<Percentiles>,
    floor_us: Floor,
    /// Per stage of the pipeline (decode, filter, body, mapping, clik).
    stages_us: BTreeMap<String, Percentiles>,
    /// The largest number of 100 Hz IMU boards one core handled without loss (the suit's 7
    /// included; median over the runs).
    capacity_boards: Option<f64>,
    /// The generator fell behind before the pipeline failed in some run: `capacity_boards` is a
    /// lower bound.
    capacity_lower_bound: bool,
    /// The CPU-bound capacity (extra CPU time per extra board over the core's rest), 7 included.
    capacity_cpu_bound_boards: Option<f64>,
    /// The machine's load while the figures were taken (other work shares these cores).
    load: Load,
}

#[derive(Serialize)]
struct Load {
    /// /proc/loadavg's 1, 5 and 15 minute averages at the start and at the end of the benchmark.
    average_start: String,
    average_end: String,
    /// The cores the benchmark was allowed.
    cores: usize,
}

/// Medians over the runs of each of p50, p99, max.
fn med(runs: &[Run], f: impl Fn(&Run) -> Option<Percentiles>) -> Option<Percentiles> {
    let v: Vec<Percentiles> = runs.iter().filter_map(f).collect();
    (!v.is_empty()).then(|| Percentiles {
        p50: median(v.iter().map(|x| x.p50).collect()),
        p99: median(v.iter().map(|x| x.p99).collect()),
        max: median(v.iter().map(|x| x.max).collect()),
    })
}

fn stage(stages: &[StageSummary], s: Stage) -> Option<Percentiles> {
    stages.iter().find(|x| x.stage == s && x.count > 0).map(|x| Percentiles { p50: x.p50_us as f64, p99: x.p99_us as f64, max: x.max_us as f64 })
}

pub fn write(summary: &Summary, path: &Path) -> std::io::Result<()> {
    let runs = &summary.runs;
    let stages_us = [(Stage::Decode, "decode"), (Stage::Filter, "filter"), (Stage::Body, "body"), (Stage::Mapping, "mapping"), (Stage::Clik, "clik")]
        .into_iter()
        .filter_map(|(s, name)| Some((name.to_string(), med(runs, |r| stage(&r.stages, s))?)))
        .collect();
    let caps: Vec<f64> = runs.iter().map(|r| (r.capacity.unwrap_or(0) + 7) as f64).collect();
    let cpu_caps: Vec<f64> = runs.iter().filter_map(|r| cpu_bound_extra(&r.cap_stages, r.cpu_load?)).map(|c| c + 7.0).collect();
    let json = PipelineJson {
        boards: "7 IMU + 2 haptic boards at 100 Hz, loopback UDP, real time",
        runs: runs.len(),
        window_s: summary.window_s,
        arrival_to_command_us: med(runs, |r| stage(&r.stages, Stage::ArrivalToCommand)),
        tick_to_command_us: med(runs, |r| r.tick_to_command.percentiles()),
        floor_us: Floor {
            transport: med(runs, |r| r.floor.transport.percentiles()),
            arrival_to_tick: med(runs, |r| r.floor.arrival_to_tick.percentiles()),
            tick_wake: med(runs, |r| r.floor.tick_wake.percentiles()),
        },
        stages_us,
        capacity_boards: (!caps.is_empty()).then(|| median(caps)),
        capacity_lower_bound: runs.iter().any(|r| r.capacity_generator_limited),
        capacity_cpu_bound_boards: (!cpu_caps.is_empty()).then(|| median(cpu_caps)),
        load: Load { average_start: summary.load_start.clone(), average_end: summary.load_end.clone(), cores: summary.cores.len() },
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(path, serde_json::to_string_pretty(&json).expect("plain data") + "\n")
}
