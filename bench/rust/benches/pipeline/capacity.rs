//! Capacity: while the suit's 9 boards drive the engaged pipeline, a load generator adds IMU
//! boards under ids the suit does not use (8..=15, 18..=255: authenticated, decoded, sequenced and
//! counted by the receiver like any board; the 7 segments' filters are the suit's own boards'), in
//! stages of `stage` seconds. Past the 246 ids the extra boards send faster than 100 Hz: the load
//! is counted in 100 Hz board equivalents (the receive path's cost is per packet).
//!
//! A stage passes when no board (the suit's or the generator's) lost a packet — a gap in its
//! sequence numbers or fewer accepted than sent — and the loop kept up with the boards: the
//! oldest sample a command used was at most two periods old at the p99 ([`AGE_BOUND_PERIODS`];
//! the machine's other work preempts the loop now and then, which a maximum would count). Ticks
//! are event-driven, so a loop that falls behind shows as samples waiting in the socket, whose
//! kernel stamps age. The search doubles the load until a stage fails (twice:
//! a failed stage is tried again, as a stall of the machine alone can fail one), then bisects. A stage where the generator could not hold its rate (95 %) says nothing and ends
//! the search.

use std::sync::mpsc;
use std::time::Duration;

use hapsuit_proto::SuitKey;
use hapsuit_runtime::stats::Stage;

use super::affinity::Placement;
use super::loadgen::{LoadGen, SendReport};
use super::rig::{BoardCounts, Rig, KEY};

/// The bound on the commands' oldest-sample age p99 [periods]: a set of the boards' samples
/// spans up to one period (each board on its own phase), and the loop may be one period behind.
pub const AGE_BOUND_PERIODS: i64 = 2;

/// Ids the suit leaves free.
pub fn extra_ids() -> Vec<u8> {
    (8..=15).chain(18..=255).collect()
}

#[derive(Debug, Clone)]
pub struct StageResult {
    /// Extra load in 100 Hz IMU boards.
    pub extra_equiv: usize,
    pub extra_boards: usize,
    pub rate_hz: f64,
    pub lost: u64,
    /// The commands' oldest-sample age, p99 and max [µs] (infinite: no command).
    pub oldest_age_p99_us: f64,
    pub oldest_age_max_us: u64,
    /// The pipeline thread's CPU time over the real time of the stage (1 = the whole core).
    pub cpu_load: Option<f64>,
    pub generator_behind_us: i64,
    pub arrival_to_command_p99_us: u64,
    pub pass: bool,
    /// The generator could not keep its schedule: the stage says nothing about the pipeline.
    pub generator_limited: bool,
}

fn lost_between(before: &BoardCounts, after: &BoardCounts, sent: &[(u8, u64)]) -> u64 {
    let mut lost = 0;
    for (id, &(acc1, lost1)) in after {
        let (acc0, lost0) = before.get(id).copied().unwrap_or((0, 0));
        let gaps = lost1.saturating_sub(lost0);
        let short = sent.iter().find(|(i, _)| i == id).map_or(0, |(_, s)| s.saturating_sub(acc1 - acc0));
        lost += gaps.max(short);
    }
    // A generator board the host never heard lost everything it sent.
    lost + sent.iter().filter(|(id, _)| !after.contains_key(id)).map(|(_, s)| s).sum::<u64>()
}

/// One stage with `extra_equiv` extra boards' worth of packets.
pub fn stage(rig: &Rig, extra_equiv: usize, seconds: f64, nonce: u64, load_at: &Placement) -> Result<StageResult, String> {
    let ids = extra_ids();
    let extra_boards = extra_equiv.min(ids.len());
    let rate_hz = if extra_boards == 0 { 100.0 } else { 100.0 * extra_equiv as f64 / extra_boards as f64 };
    let (ready_tx, ready_rx) = mpsc::channel::<usize>();
    let (go_tx, go_rx) = mpsc::channel::<()>();
    let (addr, clock, at) = (rig.addr, rig.clock.clone(), load_at.clone());
    let mine: Vec<u8> = ids[..extra_boards].to_vec();
    let generator = std::thread::spawn(move || -> Result<SendReport, String> {
        at.apply();
        let mut g = LoadGen::new(addr, SuitKey::from_bytes(KEY), clock, &mine, nonce).map_err(|e| e.to_string())?;
        let connected = g.connect(Duration::from_secs(5)).map_err(|e| e.to_string())?;
        ready_tx.send(connected).map_err(|e| e.to_string())?;
        go_rx.recv().map_err(|e| e.to_string())?;
        g.send_for(rate_hz, Duration::from_secs_f64(seconds)).map_err(|e| e.to_string())
    });
    let connected = ready_rx.recv().map_err(|_| "the load generator failed to start".to_string())?;
    if connected < extra_boards {
        return Err(format!("only {connected} of {extra_boards} generated boards connected"));
    }
    let before = rig.board_counts();
    rig.reset_latency();
    let (cpu0, wall0) = (rig.pipeline_cpu_s(), std::time::Instant::now());
    go_tx.send(()).map_err(|e| e.to_string())?;
    rig.wait_until(|| generator.is_finished())?;
    let cpu_load = rig.pipeline_cpu_s().zip(cpu0).map(|(c1, c0)| (c1 - c0) / wall0.elapsed().as_secs_f64());
    let report = generator.join().map_err(|_| "the load generator panicked".to_string())??;
    // Let the last datagrams in before counting.
    std::thread::sleep(Duration::from_millis(300));
    let after = rig.board_counts();
    let lost = lost_between(&before, &after, &report.sent);
    let (a2c, age) = {
        let p = rig.pipeline.lock().unwrap();
        (p.latency.summary(Stage::ArrivalToCommand).p99_us, p.latency.summary(Stage::OldestSampleAge))
    };
    let sent: u64 = report.sent.iter().map(|(_, s)| s).sum();
    let achieved_hz = sent as f64 / report.elapsed_s.max(1e-9) / extra_boards.max(1) as f64;
    let generator_limited = extra_boards > 0 && achieved_hz < 0.95 * rate_hz;
    let oldest_age_p99_us = if age.count == 0 { f64::INFINITY } else { age.p99_us as f64 };
    let pass = lost == 0 && oldest_age_p99_us <= (AGE_BOUND_PERIODS * rig.period_us) as f64;
    Ok(StageResult { extra_equiv, extra_boards, rate_hz, lost, oldest_age_p99_us, oldest_age_max_us: age.max_us, cpu_load, generator_behind_us: report.max_behind_us, arrival_to_command_p99_us: a2c, pass, generator_limited })
}

/// The search: doubling from `first` extra boards, then bisecting `refine` times. Returns every
/// stage and the largest passing extra load (None: not even `first` passed).
pub fn search(rig: &Rig, first: usize, max_equiv: usize, seconds: f64, refine: usize, load_at: &Placement, mut on_stage: impl FnMut(&StageResult)) -> Result<(Vec<StageResult>, Option<usize>, bool), String> {
    let mut stages = Vec::new();
    // A failed stage is tried once more (a stall of the machine alone can fail one): it fails
    // when both tries do.
    let mut run = |n: usize, stages: &mut Vec<StageResult>| -> Result<StageResult, String> {
        let mut r = None;
        for _ in 0..2 {
            let t = stage(rig, n, seconds, stages.len() as u64 + 1, load_at)?;
            on_stage(&t);
            stages.push(t.clone());
            // A failed stage may leave a backlog and unsynchronised clocks: let it drain.
            std::thread::sleep(Duration::from_millis(if t.pass { 200 } else { 1500 }));
            let done = t.pass || t.generator_limited;
            r = Some(t);
            if done {
                break;
            }
        }
        Ok(r.expect("tried"))
    };
    let (mut good, mut bad) = (None::<usize>, None::<usize>);
    let mut n = first;
    let mut limited = false;
    while n <= max_equiv {
        let r = run(n, &mut stages)?;
        if r.generator_limited {
            limited = true;
            break;
        }
        if r.pass {
            good = Some(n);
            n *= 2;
        } else {
            bad = Some(n);
            break;
        }
    }
    if let (Some(_), Some(_)) = (good, bad) {
        for _ in 0..refine {
            let (g, b) = (good.unwrap(), bad.unwrap());
            if b - g <= (g / 16).max(1) {
                break;
            }
            let mid = (g + b) / 2;
            let r = run(mid, &mut stages)?;
            if r.generator_limited {
                limited = true;
                break;
            }
            if r.pass { good = Some(mid) } else { bad = Some(mid) }
        }
    }
    Ok((stages, good, limited))
}

/// The CPU-bound capacity [extra 100 Hz boards]: the pipeline thread's extra CPU use over
/// `base_cpu` (the suit's boards alone, ticks included) in the most loaded stage the generator
/// held, per extra board, extended to the rest of the core. Unlike loss, it does not depend on how
/// often the machine's other work preempts the pipeline. The cost per packet falls with the load
/// (a wake-up serves more datagrams), so the most loaded stage is the one to extend, and the
/// figure errs low.
pub fn cpu_bound_extra(stages: &[StageResult], base_cpu: f64) -> Option<f64> {
    let top = stages.iter().filter(|s| !s.generator_limited && s.extra_equiv > 0 && s.cpu_load.is_some()).max_by_key(|s| s.extra_equiv)?;
    let per_board = (top.cpu_load? - base_cpu) / top.extra_equiv as f64;
    (per_board > 0.0).then(|| (1.0 - base_cpu) / per_board)
}
