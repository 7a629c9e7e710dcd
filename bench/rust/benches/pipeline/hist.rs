//! Latency histograms of the benchmark's own measurements (the pipeline's stages have theirs in
//! `hapsuit_runtime::stats::LatencyStats`): HdrHistogram, 3 significant digits, in µs.

use hdrhistogram::Histogram;

/// A latency's percentiles [µs], as out/bench/pipeline.json has them.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Percentiles {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

#[derive(Clone)]
pub struct Hist(Histogram<u64>);

impl Default for Hist {
    fn default() -> Self {
        Self(Histogram::new_with_bounds(1, 3_600_000_000, 3).expect("valid HdrHistogram bounds"))
    }
}

impl Hist {
    /// One value [µs]; negative values count as 0.
    pub fn record(&mut self, us: i64) {
        self.0.saturating_record(us.max(0) as u64);
    }

    pub fn count(&self) -> u64 {
        self.0.len()
    }

    /// (p50, p99) [µs], None when empty.
    pub fn p50_p99(&self) -> Option<(f64, f64)> {
        (self.count() > 0).then(|| (self.0.value_at_quantile(0.5) as f64, self.0.value_at_quantile(0.99) as f64))
    }

    /// (p50, p99, max) [µs], None when empty.
    pub fn percentiles(&self) -> Option<Percentiles> {
        self.p50_p99().map(|(p50, p99)| Percentiles { p50, p99, max: self.max() as f64 })
    }

    pub fn max(&self) -> u64 {
        self.0.max()
    }
}
