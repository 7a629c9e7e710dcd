//! When the live loop ticks (issue 18): as soon as the samples a tick needs are in (every sensor
//! of the arms in use has a new one, [`super::Pipeline::samples_in`]), so that a sample's arrival
//! → robot command is the computation plus the wait for the last board; else at a deadline, for
//! a board late or lost: half a period after the tick the boards' next packets were due (the
//! suit's boards send one a period, each on its own phase, so the set of one period comes in
//! within it), and from a deadline tick on, one a period (the pipeline's `rate_hz`) until the
//! samples are in again. A loop that fell behind the clock catches up deadline by deadline.

/// The next tick's deadline on the pipeline clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickSchedule {
    period_us: i64,
    deadline_us: i64,
}

impl TickSchedule {
    /// The first tick at the latest at `first_us`; then a tick each `period_us` at the latest.
    pub fn new(first_us: i64, period_us: i64) -> Self {
        Self { period_us, deadline_us: first_us }
    }

    /// The latest time of the next tick [µs].
    pub fn deadline_us(&self) -> i64 {
        self.deadline_us
    }

    /// A tick ran at `t_us` on its samples (`on_samples`) or at the deadline: the next deadline.
    pub fn ticked(&mut self, t_us: i64, on_samples: bool) {
        self.deadline_us = if on_samples { t_us + self.period_us + self.period_us / 2 } else { self.deadline_us + self.period_us };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tick_on_its_samples_waits_a_period_and_a_half_a_deadline_tick_one_period() {
        let mut s = TickSchedule::new(10_000, 10_000);
        assert_eq!(s.deadline_us(), 10_000);
        // The samples in at 4.2 ms: the next set is due a period later, late by at most half one.
        s.ticked(4_200, true);
        assert_eq!(s.deadline_us(), 19_200);
        // A board lost: ticks at the deadline, then every period.
        s.ticked(19_200, false);
        assert_eq!(s.deadline_us(), 29_200);
        s.ticked(29_200, false);
        assert_eq!(s.deadline_us(), 39_200);
        // A loop that fell behind ticks deadline by deadline, each a period on (it catches up).
        s.ticked(55_000, false);
        assert_eq!(s.deadline_us(), 49_200);
        // The samples in again.
        s.ticked(51_000, true);
        assert_eq!(s.deadline_us(), 66_000);
    }
}
