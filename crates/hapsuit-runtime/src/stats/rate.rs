//! A board's sample rate, counted on the board's own clock: each sample once, at its own stamp,
//! over a sliding window of board time.
//!
//! Arrival times bunch (a reader or network that stalled, a sender catching up) and a window of
//! arrivals then counts more packets than a second holds: boards sampling at 100 Hz were shown at
//! 109–111 Hz. The samples' stamps are the board's sampling instants, which do not bunch; the IMU
//! packets' windows repeat samples, which count once. So a board sampling at 100 Hz shows 100,
//! however its packets arrive and whether a later window recovered a lost packet's samples.

use std::collections::VecDeque;

/// Counts sample stamps in the window (now − window, now] of board time.
#[derive(Debug, Clone)]
pub struct SampleRate {
    window_us: i64,
    /// The stamps counted, increasing [µs, board clock, unwrapped].
    stamps_us: VecDeque<u64>,
    /// When the newest stamp's packet arrived [µs, pipeline clock].
    newest_arrival_us: Option<i64>,
}

impl SampleRate {
    /// A meter over `window_us` of board time (> 0).
    pub fn new(window_us: i64) -> Self {
        assert!(window_us > 0, "rate window must be > 0");
        Self { window_us, stamps_us: VecDeque::with_capacity(256), newest_arrival_us: None }
    }

    /// A packet's samples, stamped `stamps_us` by the board (any order), arrived at `arrival_us`.
    /// Samples no newer than the newest counted (a window's repeats, a late packet) are not
    /// counted again.
    pub fn samples(&mut self, stamps_us: impl IntoIterator<Item = u64>, arrival_us: i64) {
        let newest = self.stamps_us.back().copied();
        let mut fresh: Vec<u64> = stamps_us.into_iter().filter(|&t| newest.is_none_or(|n| t > n)).collect();
        if !fresh.is_empty() {
            fresh.sort_unstable();
            fresh.dedup();
            self.stamps_us.extend(fresh);
            self.newest_arrival_us = Some(arrival_us);
        }
        let newest = self.stamps_us.back().copied().unwrap_or(0) as i64;
        while self.stamps_us.front().is_some_and(|&t| (t as i64) <= newest - self.window_us) {
            self.stamps_us.pop_front();
        }
    }

    /// Samples per second in the window ending at pipeline time `now_us`: the board's time then
    /// is its newest stamp plus the pipeline time since that packet arrived (a board's drift,
    /// ≤ 100 ppm, is nothing over a second), so a board that falls silent goes to 0.
    pub fn rate_hz(&self, now_us: i64) -> f64 {
        let (Some(&newest), Some(arrival)) = (self.stamps_us.back(), self.newest_arrival_us) else { return 0.0 };
        let board_now = newest as i64 + (now_us - arrival).max(0);
        let n = self.stamps_us.iter().rev().take_while(|&&t| t as i64 > board_now - self.window_us).count();
        n as f64 * 1e6 / self.window_us as f64
    }

    /// The board restarted: its clock began again.
    pub fn restart(&mut self) {
        self.stamps_us.clear();
        self.newest_arrival_us = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 100 Hz, packets of the newest 4 samples, with arrivals bunched: nothing for a stall's
    /// 200 ms, then all at once; later, 10 % lost.
    #[test]
    fn counts_each_sample_once_at_its_stamp_however_the_packets_arrive() {
        let mut m = SampleRate::new(1_000_000);
        let board0 = 5_000_000u64;
        let mut last_arrival = 0;
        for k in 0..500u64 {
            let newest = board0 + k * 10_000;
            let window = (0..4u64).filter(|j| *j <= k).map(|j| newest - j * 10_000);
            // Sent at k·10 ms of host time; from 2.0 s to 2.2 s nothing arrives, then all of it.
            let arrival = if (200..220).contains(&k) { 2_200_000 } else { (k * 10_000) as i64 };
            if k % 10 == 3 && k > 400 {
                continue; // lost: the next packet's window carries the sample again
            }
            m.samples(window, arrival);
            last_arrival = arrival;
            if k == 310 {
                // The second before 3.1 s: the arrivals in it are the stall's 20 and 91 more
                // (a count of arrivals shows 111 Hz); the samples stamped in it are 100.
                assert_eq!(m.rate_hz(arrival), 100.0);
            }
        }
        assert_eq!(m.rate_hz(last_arrival), 100.0, "the windows recover the lost packets' samples");
        // Half a second of silence: half the window is empty; a second, nothing.
        assert_eq!(m.rate_hz(last_arrival + 500_000), 50.0);
        assert_eq!(m.rate_hz(last_arrival + 1_000_000), 0.0);
        m.restart();
        assert_eq!(m.rate_hz(last_arrival), 0.0);
    }
}
