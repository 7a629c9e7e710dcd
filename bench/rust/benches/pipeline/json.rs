//! The benchmark's figures as JSON (`out/bench/pipeline.json`), medians over the runs of each
//! run's p50, p99 and max [µs]: arrival → command and the oldest sample's age, beside the
//! do-nothing floor's, the stages' and the capacity.
//! Arrivals are the kernel's receive timestamps (`hapsuit_runtime::udp`), so socket queueing counts.

use std::collections::BTreeMap;
use std::path::Path;

use hapsuit_runtime::stats::Stage;
use serde::Serialize;

use super::capacity::{cpu_bound_extra, AGE_BOUND_PERIODS};
use super::hist::Percentiles;
use super::report::{med, median, stage, Summary};

#[derive(Serialize)]
struct Floor {
    /// A packet's encoding at the generator → its kernel receive timestamp (loopback UDP).
    transport: Option<Percentiles>,
    /// The kernel's receive timestamp → the loop holding the datagram (socket queue, wake-up).
    stamp_to_read: Option<Percentiles>,
    /// The last board's new datagram → the command, when every board's was in.
    arrival_to_command: Option<Percentiles>,
    /// The newest new datagram → the command at the deadline, a board late.
    arrival_to_deadline_command: Option<Percentiles>,
    /// The oldest of the boards' newest datagrams → the command.
    oldest_sample_age: Option<Percentiles>,
}

#[derive(Serialize)]
struct PipelineJson {
    boards: &'static str,
    runs: usize,
    window_s: f64,
    /// The arrival of the last sample a robot command used (its arm's sensors' new datagrams) →
    /// the command handed to the back end (the pipeline's `ArrivalToCommand`).
    arrival_to_command_us: Option<Percentiles>,
    /// The arrival of the oldest sample a command used → the command (`OldestSampleAge`).
    oldest_sample_age_us: Option<Percentiles>,
    /// The do-nothing receiver with the same event-driven loop, at the same time.
    floor_us: Floor,
    /// Per stage of the pipeline (decode, filter, body, mapping, clik).
    stages_us: BTreeMap<String, Percentiles>,
    /// The largest number of 100 Hz IMU boards one core handled without loss and with the
    /// commands' oldest-sample age p99 within `capacity_age_bound_us` (the suit's 7 included;
    /// median over the runs).
    capacity_boards: Option<f64>,
    capacity_age_bound_us: i64,
    /// The generator fell behind before the pipeline failed in some run: `capacity_boards` is a
    /// lower bound.
    capacity_lower_bound: bool,
    /// The CPU-bound capacity (extra CPU time per extra board over the core's rest), 7 included.
    capacity_cpu_bound_boards: Option<f64>,
    /// The machine's load while the figures were taken (other work shares these cores).
    load: Load,
    /// What ran beside the pipeline in the latency window.
    beside: Beside,
}

#[derive(Serialize)]
struct Beside {
    /// The run was recorded (as `hapsuit demo` records it).
    recording: bool,
    /// The dashboard's reads of the pipeline's state [Hz], or none.
    dashboard_hz: Option<f64>,
    /// Both arms were asked to be engaged; per run, the arms (left, right) engaged throughout.
    both_arms: bool,
    engaged: Vec<[bool; 2]>,
}

#[derive(Serialize)]
struct Load {
    /// /proc/loadavg's 1, 5 and 15 minute averages at the start and at the end of the benchmark.
    average_start: String,
    average_end: String,
    /// The cores the benchmark was allowed.
    cores: usize,
}

pub fn write(summary: &Summary, path: &Path) -> std::io::Result<()> {
    let runs = &summary.runs;
    let stages_us = [(Stage::Decode, "decode"), (Stage::Filter, "filter"), (Stage::Body, "body"), (Stage::Mapping, "mapping"), (Stage::Clik, "clik")]
        .into_iter()
        .filter_map(|(s, name)| Some((name.to_string(), med(runs, |r| stage(r, s))?)))
        .collect();
    let caps: Vec<f64> = runs.iter().map(|r| (r.capacity.unwrap_or(0) + 7) as f64).collect();
    let cpu_caps: Vec<f64> = runs.iter().filter_map(|r| cpu_bound_extra(&r.cap_stages, r.cpu_load?)).map(|c| c + 7.0).collect();
    let json = PipelineJson {
        boards: "7 IMU + 2 haptic boards at 100 Hz, loopback UDP, real time",
        runs: runs.len(),
        window_s: summary.window_s,
        arrival_to_command_us: med(runs, |r| stage(r, Stage::ArrivalToCommand)),
        oldest_sample_age_us: med(runs, |r| stage(r, Stage::OldestSampleAge)),
        floor_us: Floor {
            transport: med(runs, |r| r.floor.transport.percentiles()),
            stamp_to_read: med(runs, |r| r.floor.stamp_to_read.percentiles()),
            arrival_to_command: med(runs, |r| r.floor.arrival_to_command.percentiles()),
            arrival_to_deadline_command: med(runs, |r| r.floor.arrival_to_deadline_command.percentiles()),
            oldest_sample_age: med(runs, |r| r.floor.oldest_sample_age.percentiles()),
        },
        stages_us,
        capacity_boards: (!caps.is_empty()).then(|| median(caps)),
        capacity_age_bound_us: AGE_BOUND_PERIODS * runs.first().map_or(0, |r| r.period_us),
        capacity_lower_bound: runs.iter().any(|r| r.capacity_generator_limited),
        capacity_cpu_bound_boards: (!cpu_caps.is_empty()).then(|| median(cpu_caps)),
        beside: Beside {
            recording: summary.config.record,
            dashboard_hz: summary.config.dashboard_hz,
            both_arms: summary.config.both_arms,
            engaged: runs.iter().map(|r| r.engaged).collect(),
        },
        load: Load { average_start: summary.load_start.clone(), average_end: summary.load_end.clone(), cores: summary.cores.len() },
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(path, serde_json::to_string_pretty(&json).expect("plain data") + "\n")
}
