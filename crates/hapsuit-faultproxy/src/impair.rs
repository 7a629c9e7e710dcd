//! One direction's network: per datagram, how many copies arrive and after what delay. The one
//! impairment model: the proxy's both ways, and the simulated suit's own sender side
//! (`hapsuit sim-suit --loss ...`, hapsuit-simsuit's run loop).

use rand::RngExt;
use serde::{Deserialize, Serialize};

/// A direction's impairments (all off by default; a settings map names only the fields it changes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Impairment {
    /// Probability that a datagram is lost on its own (iid).
    pub loss: f64,
    /// Bursts: the Gilbert–Elliott channel goes from good to bad at this rate [1/s of clock
    /// time] and stays bad `burst_ms`; everything sent while bad is lost.
    pub burst_per_s: f64,
    pub burst_ms: f64,
    /// Every datagram's fixed delay [ms].
    pub delay_ms: f64,
    /// Plus a delay uniform in [0, jitter_ms] [ms] (datagrams may overtake each other).
    pub jitter_ms: f64,
    /// Probability that a datagram is held back another `reorder_ms`, so later ones overtake it.
    pub reorder: f64,
    pub reorder_ms: f64,
    /// Probability that a datagram arrives twice (the copy up to `jitter_ms` + 0.1 ms later).
    pub duplicate: f64,
}

impl Default for Impairment {
    fn default() -> Self {
        Self { loss: 0.0, burst_per_s: 0.0, burst_ms: 200.0, delay_ms: 0.0, jitter_ms: 0.0, reorder: 0.0, reorder_ms: 25.0, duplicate: 0.0 }
    }
}

impl Impairment {
    /// Checks the ranges: probabilities in [0, 1], rates and times finite and ≥ 0.
    pub fn validate(&self, direction: &str) -> Result<(), String> {
        for (name, p) in [("loss", self.loss), ("reorder", self.reorder), ("duplicate", self.duplicate)] {
            if !(0.0..=1.0).contains(&p) {
                return Err(format!("{direction} {name}: expected a probability in [0, 1], got {p}"));
            }
        }
        for (name, v) in [("burst_per_s", self.burst_per_s), ("burst_ms", self.burst_ms), ("delay_ms", self.delay_ms), ("jitter_ms", self.jitter_ms), ("reorder_ms", self.reorder_ms)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{direction} {name}: expected a finite number >= 0, got {v}"));
            }
        }
        Ok(())
    }
}

/// What one direction did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct DirectionStats {
    pub received: u64,
    /// Copies sent on (duplicates included).
    pub forwarded: u64,
    pub lost: u64,
    pub lost_in_bursts: u64,
    pub duplicated: u64,
    pub reordered: u64,
    /// Dropped while forwarding was stopped ([`crate::Control::blackout`]).
    pub blacked_out: u64,
}

/// One direction's channel state.
#[derive(Debug, Clone)]
pub struct Channel {
    pub params: Impairment,
    bad_until_us: i64,
    last_us: Option<i64>,
    pub stats: DirectionStats,
}

impl Channel {
    pub fn new(params: Impairment) -> Self {
        Self { params, bad_until_us: i64::MIN, last_us: None, stats: DirectionStats::default() }
    }

    /// The delays [µs] of the copies of a datagram that arrived at `now_us` (none: lost).
    pub fn deliver<R: rand::Rng>(&mut self, rng: &mut R, now_us: i64, out: &mut Vec<i64>) {
        out.clear();
        let p = self.params;
        self.stats.received += 1;
        // Good → bad with probability rate·dt since the last datagram (the chain's time step).
        let dt_s = self.last_us.map_or(0.0, |last| (now_us - last).max(0) as f64 * 1e-6);
        self.last_us = Some(now_us);
        if now_us >= self.bad_until_us && rng.random::<f64>() < p.burst_per_s * dt_s {
            self.bad_until_us = now_us + (p.burst_ms * 1e3) as i64;
        }
        if now_us < self.bad_until_us {
            self.stats.lost += 1;
            self.stats.lost_in_bursts += 1;
            return;
        }
        if rng.random::<f64>() < p.loss {
            self.stats.lost += 1;
            return;
        }
        let jitter_us = p.jitter_ms * 1e3;
        let mut first = p.delay_ms * 1e3 + rng.random::<f64>() * jitter_us;
        if rng.random::<f64>() < p.reorder {
            self.stats.reordered += 1;
            first += p.reorder_ms * 1e3;
        }
        out.push(first as i64);
        if rng.random::<f64>() < p.duplicate {
            self.stats.duplicated += 1;
            out.push((first + rng.random::<f64>() * jitter_us + 100.0) as i64);
        }
        self.stats.forwarded += out.len() as u64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn rates_and_bursts_match_the_settings() {
        let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(5);
        let mut ch = Channel::new(Impairment { loss: 0.3, duplicate: 0.05, reorder: 0.02, jitter_ms: 20.0, delay_ms: 1.0, ..Default::default() });
        let (n, mut out, mut delays) = (100_000, Vec::new(), Vec::new());
        for k in 0..n {
            ch.deliver(&mut rng, k * 10_000, &mut out);
            delays.extend_from_slice(&out);
        }
        let s = ch.stats;
        assert!((s.lost as f64 / n as f64 - 0.3).abs() < 0.005, "{s:?}");
        assert!((s.duplicated as f64 / (n as u64 - s.lost) as f64 - 0.05).abs() < 0.004, "{s:?}");
        assert!((s.reordered as f64 / (n as u64 - s.lost) as f64 - 0.02).abs() < 0.003, "{s:?}");
        assert_eq!(s.forwarded, n as u64 - s.lost + s.duplicated);
        assert!(delays.iter().all(|d| (1_000..=1_000 + 20_000 + 25_000 + 20_100).contains(d)));
        let mean_ms = delays.iter().filter(|d| **d <= 21_000).sum::<i64>() as f64 / delays.iter().filter(|d| **d <= 21_000).count() as f64 / 1e3;
        assert!((mean_ms - 11.0).abs() < 0.3, "mean delay {mean_ms} ms");
        // 200 ms bursts at 0.5/s lose about 10 % of a 100 Hz stream, in runs of 20.
        let mut burst = Channel::new(Impairment { burst_per_s: 0.5, burst_ms: 200.0, ..Default::default() });
        let (mut run, mut runs) = (0, Vec::new());
        for k in 0..n {
            burst.deliver(&mut rng, k * 10_000, &mut out);
            if out.is_empty() { run += 1 } else if run > 0 { runs.push(run); run = 0 }
        }
        let f = burst.stats.lost_in_bursts as f64 / n as f64;
        assert!((f - 0.5 * 0.2 / (1.0 + 0.5 * 0.2)).abs() < 0.02, "{f}");
        assert!(!runs.is_empty() && runs.iter().all(|r| r % 20 == 0), "every burst loses 200 ms (two may follow each other)");
    }
}
