//! A simulated board's own microsecond clock, the truth: it started `offset_us` before the
//! simulation's time zero and runs `drift_ppm` fast, t_board = offset + t · (1 + drift·10⁻⁶)
//! (drift > 0: the board gains on the host; the same sign as the host's estimate,
//! `hapsuit_core::timing::ClockMap::board_drift_ppm`). The host's estimate of a board's clock is
//! another thing, `hapsuit_runtime::board_clock::BoardClock`; it is measured against this truth
//! (`tests/clock_sync_truth`).

/// One simulated board's true clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimBoardClock {
    pub offset_us: f64,
    pub drift_ppm: f64,
}

impl SimBoardClock {
    /// The board's reading at simulation time `t_us` [µs].
    pub fn board_us(&self, t_us: f64) -> u64 {
        (self.offset_us + t_us * (1.0 + self.drift_ppm * 1e-6)).max(0.0).round() as u64
    }

    /// The simulation time at which the board reads `board_us`.
    pub fn sim_us(&self, board_us: f64) -> f64 {
        (board_us - self.offset_us) / (1.0 + self.drift_ppm * 1e-6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drift_and_offset_round_trip() {
        let c = SimBoardClock { offset_us: 2_500_000.0, drift_ppm: 40.0 };
        assert_eq!(c.board_us(0.0), 2_500_000);
        // 100 s of simulation: 4 ms gained.
        assert_eq!(c.board_us(100e6), 2_500_000 + 100_000_000 + 4_000);
        assert!((c.sim_us(c.board_us(37e6) as f64) - 37e6).abs() < 1.0);
    }
}
