//! A criterion measurement of the calling thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`) instead
//! of wall time: on a machine shared with other jobs, the time the benchmark spends descheduled
//! is not counted, so figures taken under load stay those of a quiet machine (within the cost
//! other jobs impose through shared caches and cores). Reported in ns like criterion's own.

use criterion::measurement::{Measurement, ValueFormatter, WallTime};

pub struct ThreadCpuTime;

/// Criterion's nanosecond formatting, borrowed from its wall-time measurement.
static NS_FORMAT: WallTime = WallTime;

/// The calling thread's CPU time [ns] since it started.
pub fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid timespec to write to; the clock exists on every Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = u64;

    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, t0: u64) -> u64 {
        thread_cpu_ns() - t0
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        NS_FORMAT.formatter()
    }
}
