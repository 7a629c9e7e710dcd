//! Latency per pipeline stage, from a sample's arrival to the robot command that uses it, as
//! HdrHistogram percentiles (3 significant digits: exact to 0.1 %).

use hdrhistogram::Histogram;

/// The stages of the pipeline whose time is measured, and the whole path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Authenticate and decode a datagram.
    Decode,
    /// Magnetometer calibration and attitude filter of the packet's samples.
    Filter,
    /// The body solver's tick: segment orientations, joint angles, wrist and hand poses.
    Body,
    /// Teleoperation mapping: clutch, scale, workspace.
    Mapping,
    /// Closed-loop inverse kinematics to joint targets.
    Clik,
    /// From the arrival of the last sample a robot command used (the newest datagram of its arm's
    /// sensors that the tick took; a tick with none of them new records nothing) to the command
    /// handed to the robot back end (a robot's own publisher adds its
    /// period's wait on top: Baxter's JointCommand at 100 Hz, up to 10 ms).
    ArrivalToCommand,
    /// From the arrival of the oldest sample a robot command used (the oldest of the newest
    /// datagrams of its arm's sensors, new at this tick or not) to the command handed to the robot
    /// back end: how old the data a command stands on is, every command (a deadline tick's too).
    OldestSampleAge,
}

impl Stage {
    pub const ALL: [Stage; 7] = [
        Stage::Decode,
        Stage::Filter,
        Stage::Body,
        Stage::Mapping,
        Stage::Clik,
        Stage::ArrivalToCommand,
        Stage::OldestSampleAge,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Decode => "decode",
            Stage::Filter => "filter",
            Stage::Body => "body",
            Stage::Mapping => "mapping",
            Stage::Clik => "clik",
            Stage::ArrivalToCommand => "arrival_to_command",
            Stage::OldestSampleAge => "oldest_sample_age",
        }
    }
}

/// Percentiles of one stage [µs].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageSummary {
    pub stage: Stage,
    pub count: u64,
    pub p50_us: u64,
    pub p99_us: u64,
    pub max_us: u64,
}

/// One histogram per [`Stage`]. Values above an hour are counted as an hour.
#[derive(Debug, Clone)]
pub struct LatencyStats {
    histograms: Vec<Histogram<u64>>,
}

impl Default for LatencyStats {
    fn default() -> Self {
        let hist =
            || Histogram::new_with_bounds(1, 3_600_000_000, 3).expect("valid HdrHistogram bounds");
        Self {
            histograms: Stage::ALL.iter().map(|_| hist()).collect(),
        }
    }
}

impl LatencyStats {
    /// One measurement of `stage` [µs]; negative values (clock trouble) count as 0.
    pub fn record(&mut self, stage: Stage, duration_us: i64) {
        self.histograms[stage as usize].saturating_record(duration_us.max(0) as u64);
    }

    pub fn summary(&self, stage: Stage) -> StageSummary {
        let h = &self.histograms[stage as usize];
        StageSummary {
            stage,
            count: h.len(),
            p50_us: h.value_at_quantile(0.50),
            p99_us: h.value_at_quantile(0.99),
            max_us: h.max(),
        }
    }

    /// Every stage's summary, in [`Stage::ALL`]'s order.
    pub fn summaries(&self) -> Vec<StageSummary> {
        Stage::ALL.iter().map(|&s| self.summary(s)).collect()
    }

    /// Forgets every measurement (e.g. after the calibration, to report the task alone).
    pub fn reset(&mut self) {
        self.histograms.iter_mut().for_each(Histogram::reset);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_known_answer() {
        let mut l = LatencyStats::default();
        for us in 1..=1000 {
            l.record(Stage::Clik, us);
        }
        // A heavy tail on the whole path: 98 % at 2 ms, 2 % at 30 ms.
        for k in 0..100 {
            l.record(Stage::ArrivalToCommand, if k < 98 { 2_000 } else { 30_000 });
        }
        let clik = l.summary(Stage::Clik);
        assert_eq!(
            (clik.count, clik.p50_us, clik.p99_us, clik.max_us),
            (1000, 500, 990, 1000)
        );
        let total = l.summary(Stage::ArrivalToCommand);
        assert_eq!(total.p50_us, 2_000);
        assert!(total.p99_us.abs_diff(30_000) <= 30, "{}", total.p99_us);
        assert_eq!(l.summary(Stage::Decode).count, 0);
        l.record(Stage::Decode, -5);
        assert_eq!(l.summary(Stage::Decode).max_us, 0);
        l.reset();
        assert!(l.summaries().iter().all(|s| s.count == 0));
    }
}
