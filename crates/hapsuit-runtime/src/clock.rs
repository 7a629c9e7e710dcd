//! The one time source of the whole pipeline (ARCHITECTURE.md, "Time is an input").
//!
//! Every stage reads the time and sleeps through a [`Clock`], never through `Instant` or
//! `thread::sleep`, so the same code runs
//! - in **real time** (`Clock::real()`),
//! - **scaled** (`Clock::scaled(10.0)`: ten pipeline seconds per real second, so a live test plays
//!   the calibration protocol's minute in six seconds), or
//! - **stepped** (`Clock::stepped(t0)`: time moves only when [`Clock::advance_us`] or
//!   [`Clock::set_us`] is called, e.g. by a test or by a replay that takes the body solver's ticks
//!   from a recording).
//!
//! Time is integer microseconds (`t_us`). Real and scaled clocks start at the Unix time of their
//! creation, so recordings carry real dates. A clock is a cheap handle: clones share one time.
//! [`Clock::stop`] wakes every sleeper with [`ClockStopped`], which is how the pipeline's threads
//! learn to shut down.

use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Returned by a sleep when the clock was stopped: the thread should finish.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the pipeline clock was stopped")]
pub struct ClockStopped;

/// A misuse of the clock.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClockError {
    #[error("only a stepped clock can be advanced or set; this one runs {0}")]
    NotStepped(&'static str),
    #[error("a clock never goes back: asked for {requested_us} µs, it is already {now_us} µs")]
    Backwards { requested_us: i64, now_us: i64 },
    #[error("time scale must be finite and > 0, got {0}")]
    BadScale(f64),
}

#[derive(Debug)]
enum Mode {
    /// Pipeline time = origin + scale · real time elapsed since `origin_instant`.
    Scaled {
        origin_instant: Instant,
        origin_us: i64,
        scale: f64,
    },
    Stepped,
}

#[derive(Debug)]
struct State {
    stepped_now_us: i64,
    stopped: bool,
}

#[derive(Debug)]
struct Inner {
    mode: Mode,
    state: Mutex<State>,
    /// Signalled when stepped time moves or the clock stops.
    changed: Condvar,
}

/// The pipeline's clock; see the module documentation.
#[derive(Debug, Clone)]
pub struct Clock(Arc<Inner>);

fn unix_now_us() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_micros() as i64)
}

impl Clock {
    /// Real time, starting at the current Unix time.
    pub fn real() -> Self {
        Self::scaled(1.0).expect("1 is a valid scale")
    }

    /// `scale` pipeline seconds per real second, starting at the current Unix time.
    pub fn scaled(scale: f64) -> Result<Self, ClockError> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ClockError::BadScale(scale));
        }
        let mode = Mode::Scaled {
            origin_instant: Instant::now(),
            origin_us: unix_now_us(),
            scale,
        };
        Ok(Self::with_mode(mode, 0))
    }

    /// Time that stands at `start_us` until advanced.
    pub fn stepped(start_us: i64) -> Self {
        Self::with_mode(Mode::Stepped, start_us)
    }

    fn with_mode(mode: Mode, stepped_now_us: i64) -> Self {
        Self(Arc::new(Inner {
            mode,
            state: Mutex::new(State {
                stepped_now_us,
                stopped: false,
            }),
            changed: Condvar::new(),
        }))
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // A panic elsewhere while holding this lock leaves the state consistent (two plain fields).
        self.0.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Pipeline seconds per real second; `None` for a stepped clock.
    pub fn scale(&self) -> Option<f64> {
        match self.0.mode {
            Mode::Scaled { scale, .. } => Some(scale),
            Mode::Stepped => None,
        }
    }

    /// The current pipeline time [µs].
    pub fn now_us(&self) -> i64 {
        match self.0.mode {
            Mode::Scaled {
                origin_instant,
                origin_us,
                scale,
            } => {
                let real_ns = origin_instant.elapsed().as_nanos() as f64;
                origin_us + (real_ns * scale / 1000.0) as i64
            }
            Mode::Stepped => self.lock().stepped_now_us,
        }
    }

    /// The real duration a pipeline duration takes on this clock. A stepped clock's time moves
    /// only when told, so waiting in real time for it is pointless: zero.
    pub fn to_real(&self, pipeline_us: i64) -> Duration {
        match self.0.mode {
            Mode::Scaled { scale, .. } => {
                Duration::from_nanos((pipeline_us.max(0) as f64 * 1000.0 / scale) as u64)
            }
            Mode::Stepped => Duration::ZERO,
        }
    }

    /// Sleeps until the pipeline time is at least `t_us`; returns early only if the clock stops.
    pub fn sleep_until_us(&self, t_us: i64) -> Result<(), ClockStopped> {
        let mut state = self.lock();
        loop {
            if state.stopped {
                return Err(ClockStopped);
            }
            match self.0.mode {
                Mode::Stepped => {
                    if state.stepped_now_us >= t_us {
                        return Ok(());
                    }
                    state = self
                        .0
                        .changed
                        .wait(state)
                        .unwrap_or_else(|e| e.into_inner());
                }
                Mode::Scaled { .. } => {
                    let left_us = t_us - self.now_us();
                    if left_us <= 0 {
                        return Ok(());
                    }
                    // Woken early by `stop`; otherwise sleeps the real time left and checks again.
                    let real = self.to_real(left_us).max(Duration::from_micros(1));
                    state = self
                        .0
                        .changed
                        .wait_timeout(state, real)
                        .unwrap_or_else(|e| e.into_inner())
                        .0;
                }
            }
        }
    }

    /// Sleeps for `duration_us` of pipeline time.
    pub fn sleep_us(&self, duration_us: i64) -> Result<(), ClockStopped> {
        self.sleep_until_us(self.now_us() + duration_us)
    }

    /// Moves a stepped clock forward by `duration_us` (≥ 0), waking the sleepers it passes.
    pub fn advance_us(&self, duration_us: i64) -> Result<i64, ClockError> {
        let now = self.now_us();
        self.set_us(now + duration_us)
    }

    /// Sets a stepped clock to `t_us` (never backwards), waking the sleepers it passes.
    pub fn set_us(&self, t_us: i64) -> Result<i64, ClockError> {
        if let Mode::Scaled { scale, .. } = self.0.mode {
            return Err(ClockError::NotStepped(if scale == 1.0 {
                "in real time"
            } else {
                "scaled"
            }));
        }
        let mut state = self.lock();
        if t_us < state.stepped_now_us {
            return Err(ClockError::Backwards {
                requested_us: t_us,
                now_us: state.stepped_now_us,
            });
        }
        state.stepped_now_us = t_us;
        self.0.changed.notify_all();
        Ok(t_us)
    }

    /// Stops the clock for everyone: every sleep, now and later, returns [`ClockStopped`].
    pub fn stop(&self) {
        self.lock().stopped = true;
        self.0.changed.notify_all();
    }

    pub fn is_stopped(&self) -> bool {
        self.lock().stopped
    }
}

/// What a stage times its own computation with (the latency figures of
/// [`crate::stats::LatencyStats`]): a stage never reads `Instant` itself, it is handed a stopwatch.
/// Live, real monotonic time (a computation's duration is real time whatever the pipeline clock's
/// scale); in a test, a [`Clock`] (stepped: every duration is what the test makes it).
#[derive(Debug, Clone)]
pub enum Stopwatch {
    /// Real time since this instant.
    Monotonic(Instant),
    /// The time of this clock.
    Clock(Clock),
}

impl Stopwatch {
    /// Real monotonic time, from now.
    pub fn monotonic() -> Self {
        Self::Monotonic(Instant::now())
    }

    /// The time of `clock` (a stepped clock: durations move only when the clock is moved).
    pub fn on(clock: Clock) -> Self {
        Self::Clock(clock)
    }

    /// Now [ns], from an origin of the stopwatch's own.
    pub fn now_ns(&self) -> i64 {
        match self {
            Self::Monotonic(origin) => origin.elapsed().as_nanos() as i64,
            Self::Clock(clock) => clock.now_us().saturating_mul(1000),
        }
    }

    /// The time since `start_ns` (a reading of [`Stopwatch::now_ns`]) [µs, truncated].
    pub fn us_since(&self, start_ns: i64) -> i64 {
        (self.now_ns() - start_ns) / 1000
    }
}

#[cfg(test)]
mod tests;
