//! The benchmark's tables: medians over the runs of each run's p50 and p99, the peer's, their
//! ratios, each board's loss, and the capacity with its criterion.

use hapsuit_runtime::stats::{Stage, StageSummary};

use super::capacity::{cpu_bound_extra, StageResult, AGE_BOUND_PERIODS};
use super::floor::FloorReport;
use super::affinity::Placement;
use super::hist::Percentiles;

pub struct Run {
    /// The pipeline's tick period [µs].
    pub period_us: i64,
    pub engaged_after_s: f64,
    /// Arms engaged (left, right) in the latency window.
    pub engaged: [bool; 2],
    /// Ticks of the latency window in which the robot held (stale data after a stall, or
    /// awaiting the clutch after one): no body, mapping, CLIK or command in them.
    pub held_ticks: u64,
    /// The recording's size [bytes], when the run was recorded.
    pub recorded: Option<u64>,
    /// The dashboard reader's (reads, longest hold of the pipeline's lock [µs]), when it ran.
    pub dashboard: Option<(u64, u64)>,
    /// The pipeline thread's CPU time over real time in the latency window.
    pub cpu_load: Option<f64>,
    pub stages: Vec<StageSummary>,
    /// (id, name, accepted, lost) over the latency window.
    pub boards: Vec<(u8, String, u64, u64)>,
    pub floor: FloorReport,
    pub cap_stages: Vec<StageResult>,
    /// Largest passing extra load [100 Hz boards].
    pub capacity: Option<usize>,
    pub capacity_generator_limited: bool,
}

pub struct Summary {
    pub runs: Vec<Run>,
    pub config: super::Config,
    pub cores: Vec<usize>,
    pub pipe: Placement,
    pub load: Placement,
    /// Whether the benchmark ran in its own scheduling group at the nice value.
    pub own_group: bool,
    pub load_start: String,
    pub load_end: String,
    pub window_s: f64,
    pub stage_s: f64,
}

pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

/// Median p50, p99 and max over runs of `f(run)`.
pub fn med(runs: &[Run], f: impl Fn(&Run) -> Option<Percentiles>) -> Option<Percentiles> {
    let v: Vec<Percentiles> = runs.iter().filter_map(f).collect();
    (!v.is_empty()).then(|| Percentiles {
        p50: median(v.iter().map(|x| x.p50).collect()),
        p99: median(v.iter().map(|x| x.p99).collect()),
        max: median(v.iter().map(|x| x.max).collect()),
    })
}

pub fn stage(r: &Run, s: Stage) -> Option<Percentiles> {
    r.stages.iter().find(|x| x.stage == s).filter(|x| x.count > 0).map(|x| Percentiles { p50: x.p50_us as f64, p99: x.p99_us as f64, max: x.max_us as f64 })
}

fn row(name: &str, v: Option<Percentiles>, count: Option<f64>) {
    match v {
        Some(p) => println!("  {name:<58} {:>8.0} {:>8.0} {:>8.0} {:>10}", p.p50, p.p99, p.max, count.map_or(String::new(), |c| format!("{c:.0}"))),
        None => println!("  {name:<58} {:>8} {:>8} {:>8}", "-", "-", "-"),
    }
}

fn ratio(a: Option<Percentiles>, b: Option<Percentiles>) -> String {
    match (a, b) {
        (Some(a), Some(b)) => format!("p50 ×{:.2}, p99 ×{:.2}", a.p50 / b.p50.max(1.0), a.p99 / b.p99.max(1.0)),
        _ => "-".into(),
    }
}

impl Summary {
    pub fn print(&self) {
        let runs = &self.runs;
        let n = runs.len();
        println!();
        println!("live pipeline benchmark — 7 IMU + 2 haptic boards at 100 Hz, loopback UDP, real time; {n} run(s), medians");
        println!(
            "cores allowed {:?}: pipeline thread (and the do-nothing receiver) pinned to {:?}; simulated suit, load generator and monitor on {:?}; nice {} (monitor 0){}",
            self.cores, self.pipe.cores, self.load.cores, self.pipe.nice,
            if self.own_group { ", in its own scheduling group at that nice" } else { "" }
        );
        println!("machine load average (1, 5, 15 min) at start {} / at end {} (other work shares these cores)", self.load_start, self.load_end);
        println!(
            "calibration and clutch took {:.1} s (median); latency window {} s after it; arms engaged (left, right): {:?}",
            median(runs.iter().map(|r| r.engaged_after_s).collect()),
            self.window_s,
            runs.iter().map(|r| r.engaged).collect::<Vec<_>>()
        );
        println!(
            "beside the pipeline: recording {}; dashboard reads {}; both arms engaged: {}",
            if self.config.record { format!("on (MB per run: {:?})", runs.iter().map(|r| r.recorded.map(|b| (b as f64 / 1e5).round() / 10.0)).collect::<Vec<_>>()) } else { "off".into() },
            self.config.dashboard_hz.map_or("off".into(), |hz| format!("at {hz} Hz (reads, longest lock hold µs per run: {:?})", runs.iter().map(|r| r.dashboard).collect::<Vec<_>>())),
            if self.config.both_arms { "asked" } else { "not asked (the clutch's arm)" }
        );
        println!();
        println!("  {:<58} {:>8} {:>8} {:>8} {:>10}", "latency [µs]", "p50", "p99", "max", "count/run");
        let count = |s: Stage| Some(median(runs.iter().map(|r| r.stages.iter().find(|x| x.stage == s).map_or(0.0, |x| x.count as f64)).collect()));
        let hist_count = |f: &dyn Fn(&Run) -> u64| Some(median(runs.iter().map(|r| f(r) as f64).collect()));
        for (s, what) in [
            (Stage::Decode, "pipeline: decode (authenticate + decode, per datagram)"),
            (Stage::Filter, "pipeline: filter (per IMU datagram, its samples)"),
            (Stage::Body, "pipeline: body (per tick, both arms)"),
            (Stage::Mapping, "pipeline: mapping (per tick, engaged arms)"),
            (Stage::Clik, "pipeline: CLIK (per tick, engaged arms)"),
        ] {
            row(what, med(runs, |r| stage(r, s)), count(s));
        }
        let a2c = med(runs, |r| stage(r, Stage::ArrivalToCommand));
        let age = med(runs, |r| stage(r, Stage::OldestSampleAge));
        row("pipeline: a tick's last sample's arrival → command", a2c, count(Stage::ArrivalToCommand));
        row("pipeline: oldest sample a command used, its age", age, count(Stage::OldestSampleAge));
        let transport = med(runs, |r| r.floor.transport.percentiles());
        let f_a2c = med(runs, |r| r.floor.arrival_to_command.percentiles());
        let f_age = med(runs, |r| r.floor.oldest_sample_age.percentiles());
        println!("  peer, at the same time on the same cores: a do-nothing receiver (the pipeline's endpoint and event-driven");
        println!("  loop; the suit's 9 boards' packets, sizes and rate from the load generator):");
        row("floor: transport (encode → kernel stamp, loopback UDP)", transport, hist_count(&|r| r.floor.datagrams));
        row("floor: kernel stamp → read (socket queue, wake-up)", med(runs, |r| r.floor.stamp_to_read.percentiles()), hist_count(&|r| r.floor.stamp_to_read.count()));
        row("floor: last sample's arrival → command (all in)", f_a2c, hist_count(&|r| r.floor.arrival_to_command.count()));
        row("floor: newest arrival → command at a deadline (one late)", med(runs, |r| r.floor.arrival_to_deadline_command.percentiles()), hist_count(&|r| r.floor.arrival_to_deadline_command.count()));
        row("floor: oldest sample's age at the command", f_age, hist_count(&|r| r.floor.oldest_sample_age.count()));
        println!();
        println!("  ratios, pipeline / do-nothing floor:");
        println!("    last sample's arrival → command:  {}  (the pipeline's own work and wake-up against a bare receiver's)", ratio(a2c, f_a2c));
        println!("    oldest sample's age:              {}  (set by the boards' phases: the suit's 7 boards have random", ratio(age, f_age));
        println!("      clock offsets, the generator's are evenly spread — not by work)");
        if let (Some(a), Some(tr)) = (a2c, transport) {
            println!("  end to end, sample on the wire → robot command ≈ transport + arrival → command = {:.0} µs p50 (p99 each below {:.0} + {:.0})", tr.p50 + a.p50, tr.p99, a.p99);
        }
        println!(
            "  ticks of the window in which the robot held (stale data after a stall of the machine), per run: {:?}",
            runs.iter().map(|r| r.held_ticks).collect::<Vec<_>>()
        );
        let cpu: Vec<f64> = runs.iter().filter_map(|r| r.cpu_load).collect();
        if !cpu.is_empty() {
            println!("  the pipeline thread's CPU use with the suit's 9 boards: {:.2} % of its core (median)", 100.0 * median(cpu));
        }
        println!();
        println!("  per board over the latency window (sums over the runs):");
        println!("  {:<16} {:>4} {:>10} {:>8} {:>8}", "board", "id", "accepted", "lost", "loss %");
        if let Some(first) = runs.first() {
            for (i, (id, name, _, _)) in first.boards.iter().enumerate() {
                let acc: u64 = runs.iter().map(|r| r.boards[i].2).sum();
                let lost: u64 = runs.iter().map(|r| r.boards[i].3).sum();
                let pct = 100.0 * lost as f64 / (acc + lost).max(1) as f64;
                println!("  {name:<16} {id:>4} {acc:>10} {lost:>8} {pct:>8.2}");
            }
        }
        println!();
        println!("  capacity, one core (the pipeline thread pinned); {} s stages of extra IMU boards' packets on top of the suit's 9 boards.", self.stage_s);
        println!("  criterion: a stage passes when no board lost a packet (no sequence gap, as many accepted as sent) and the loop");
        println!("  kept up: the commands' oldest-sample age p99 ≤ {AGE_BOUND_PERIODS} periods of the pipeline's rate (a set of samples spans");
        println!("  a period, and the loop at most one behind); a failed stage is tried again and fails when both tries do; doubling from 16 extra boards, then bisecting; a stage where the generator");
        println!("  could not hold 95 % of its rate ends the search (marked ?).");
        println!("  extra boards are authenticated, decoded, sequenced and counted like the suit's; only the 7 segments' boards are filtered.");
        for (k, r) in runs.iter().enumerate() {
            let stages: Vec<String> = r.cap_stages.iter().map(|s| format!("{}{}", s.extra_equiv, if s.generator_limited { "?" } else if s.pass { "✓" } else { "✗" })).collect();
            println!(
                "    run {}: {} → largest passing: {}{}",
                k + 1,
                stages.join(" "),
                r.capacity.map_or("none".into(), |c| format!("7 + {c} IMU boards (100 Hz equivalents)")),
                if r.capacity_generator_limited { " (at least: the generator fell behind before the pipeline failed)" } else { "" }
            );
        }
        // A run where not even the first stage passed counts as the suit's 7 alone.
        let caps: Vec<f64> = runs.iter().map(|r| (r.capacity.unwrap_or(0) + 7) as f64).collect();
        if !caps.is_empty() {
            let m = median(caps);
            println!(
                "  largest number of 100 Hz IMU boards one core handles without loss, on this shared machine (median of {}): {:.0}  (×{:.1} the suit's 7)",
                n, m, m / 7.0
            );
        }
        let cpu_caps: Vec<f64> = runs.iter().filter_map(|r| cpu_bound_extra(&r.cap_stages, r.cpu_load?)).map(|c| c + 7.0).collect();
        if !cpu_caps.is_empty() {
            let m = median(cpu_caps);
            println!(
                "  CPU-bound: the pipeline thread's extra CPU time per extra board in the most loaded stage, over the core's rest: {:.0} boards (×{:.0} the suit's 7)",
                m, m / 7.0
            );
            println!("  (what one core would handle were it the pipeline's alone; the stages' CPU use is in the log above)");
        }
    }
}
