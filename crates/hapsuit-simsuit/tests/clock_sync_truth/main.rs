//! The host's clock sync measured against the simulated boards' true clocks (issue 21's bounds):
//! from 10 s after a board connects, |offset error| ≤ 1 ms at every host tick (10 ms), and from
//! 30 s on the drift within 10 ppm of the truth (so of the right sign for any drift beyond 10 ppm),
//! under 30 % loss and 20 ms of jitter in both directions, and without loss.
//!
//! - [`stepped`] (in `make test`): the boards' links on their true clocks, the fault proxy's
//!   impairment model and the pipeline's receive stage on one virtual clock: deterministic,
//!   independent of the machine's load, about a second a run.
//! - [`real_time`] (ignored; `make soak` runs it): `hapsuit sim-suit`'s loop, the fault proxy and
//!   the receive stage on sockets and threads in real time. There the processes' wake-up latencies
//!   are one-way delays too: on a machine loaded many times over its cores they add to one
//!   direction's fastest delay, an asymmetry no two-way method can see, so it measures the
//!   machine as much as the code.
//!
//! The offset error at an instant t: the host time the map gives for the board's true reading at
//! t, minus t. The drift: `ClockMap::board_drift_ppm` (+ when the board's clock runs fast, as
//! `SimBoardClock::drift_ppm`).

use hapsuit_core::timing::ClockMap;
use hapsuit_faultproxy::impair::Impairment;
use hapsuit_simsuit::sim_board_clock::SimBoardClock;

mod real_time;
mod stepped;

/// Issue 21's bounds and from when they hold [µs, ppm, µs].
const MAX_OFFSET_ERROR_US: f64 = 1_000.0;
const OFFSET_FROM_US: i64 = 10_000_000;
const MAX_DRIFT_ERROR_PPM: f64 = 10.0;
const DRIFT_FROM_US: i64 = 30_000_000;

/// One board's errors over a run.
#[derive(Debug, Clone)]
pub struct BoardErrors {
    pub clock: SimBoardClock,
    /// Instants measured from 10 s after the connection.
    pub n: usize,
    pub worst_offset_us: f64,
    /// When (from the connection) [s].
    pub worst_at_s: f64,
    pub mean_offset_us: f64,
    pub worst_drift_ppm: f64,
    pub final_drift_ppm: Option<f64>,
    /// The largest |offset error| in each second from the connection [µs] (for the print).
    pub per_second_us: Vec<f64>,
}

/// Collects one board's errors, instant by instant.
pub struct Measure {
    clock: SimBoardClock,
    connected_us: Option<i64>,
    sum_us: f64,
    e: BoardErrors,
}

impl Measure {
    pub fn new(clock: SimBoardClock) -> Self {
        let e = BoardErrors { clock, n: 0, worst_offset_us: 0.0, worst_at_s: 0.0, mean_offset_us: 0.0, worst_drift_ppm: 0.0, final_drift_ppm: None, per_second_us: Vec::new() };
        Self { clock, connected_us: None, sum_us: 0.0, e }
    }

    pub fn connected(&mut self, host_us: i64) {
        assert!(self.connected_us.is_none(), "the board connected twice");
        self.connected_us = Some(host_us);
    }

    /// The map at host time `host_us`, when the board truly reads `board_us`.
    pub fn at(&mut self, host_us: i64, board_us: u64, map: &ClockMap) {
        let Some(since) = self.connected_us else { return };
        let age_us = host_us - since;
        let err_us = (map.board_to_host_us(board_us) - host_us) as f64;
        let second = (age_us / 1_000_000) as usize;
        if self.e.per_second_us.len() <= second {
            self.e.per_second_us.resize(second + 1, 0.0);
        }
        self.e.per_second_us[second] = self.e.per_second_us[second].max(err_us.abs());
        if age_us >= OFFSET_FROM_US {
            if err_us.abs() > self.e.worst_offset_us {
                self.e.worst_offset_us = err_us.abs();
                self.e.worst_at_s = age_us as f64 * 1e-6;
            }
            self.sum_us += err_us;
            self.e.n += 1;
        }
        if age_us >= DRIFT_FROM_US {
            let drift = map.board_drift_ppm();
            self.e.worst_drift_ppm = self.e.worst_drift_ppm.max((drift - self.clock.drift_ppm).abs());
            self.e.final_drift_ppm = Some(drift);
        }
    }

    pub fn finish(mut self) -> BoardErrors {
        self.e.mean_offset_us = self.sum_us / self.e.n.max(1) as f64;
        self.e
    }
}

/// Prints each board's figures and checks the bounds; `min_instants` from 10 s on.
fn check(what: &str, boards: &[BoardErrors], min_instants: usize) {
    for (k, b) in boards.iter().enumerate() {
        let tail: Vec<String> = b.per_second_us.iter().map(|e| format!("{e:.0}")).collect();
        println!(
            "{what}: board {k}: true drift {:+.1} ppm, estimated {:+.2} ppm at the end, worst drift error {:.2} ppm (from 30 s); worst offset error {:.0} µs at {:.1} s, mean {:+.0} µs ({} instants from 10 s); worst |error| per second [µs]: {}",
            b.clock.drift_ppm,
            b.final_drift_ppm.unwrap_or(f64::NAN),
            b.worst_drift_ppm,
            b.worst_offset_us,
            b.worst_at_s,
            b.mean_offset_us,
            b.n,
            tail.join(" ")
        );
    }
    for (k, b) in boards.iter().enumerate() {
        assert!(b.n >= min_instants, "{what}: board {k}: only {} instants measured", b.n);
        assert!(b.final_drift_ppm.is_some(), "{what}: board {k}: never 30 s connected");
        assert!(b.worst_offset_us <= MAX_OFFSET_ERROR_US, "{what}: board {k}: offset error {} µs at {} s", b.worst_offset_us, b.worst_at_s);
        assert!(b.worst_drift_ppm <= MAX_DRIFT_ERROR_PPM, "{what}: board {k}: drift error {} ppm (true {:+.1})", b.worst_drift_ppm, b.clock.drift_ppm);
    }
}

/// 70 s: 60 s measured from 10 s, 40 s of drift from 30 s, and 10 s of the window sliding.
const STEPPED_S: f64 = 70.0;

#[test]
fn stepped_within_1ms_from_10s_and_10ppm_from_30s_under_30_percent_loss_and_20ms_jitter() {
    let net = Impairment { loss: 0.3, jitter_ms: 20.0, ..Default::default() };
    for seed in [1, 2, 3] {
        check(&format!("seed {seed}, 30 % loss, 20 ms jitter"), &stepped::run(seed, net, STEPPED_S), 5_000);
    }
}

#[test]
fn stepped_within_bounds_without_loss() {
    let jitter = Impairment { jitter_ms: 20.0, ..Default::default() };
    check("no loss, 20 ms jitter", &stepped::run(4, jitter, STEPPED_S), 5_000);
    // No loss and a fixed, symmetric delay: nothing for the estimator to filter, so what is left
    // is the bookkeeping (the truth's instant, µs stamps): a few µs.
    let fixed = Impairment { delay_ms: 0.3, ..Default::default() };
    let boards = stepped::run(5, fixed, STEPPED_S);
    check("no loss, 0.3 ms each way", &boards, 5_000);
    for b in &boards {
        assert!(b.worst_offset_us <= 3.0 && b.worst_drift_ppm <= 0.1, "{b:?}");
    }
}
