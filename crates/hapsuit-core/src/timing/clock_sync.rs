//! Offset and drift of a board's clock relative to the host's, from the one-way delays of both
//! directions (the lower-envelope method of Moon, Skelly & Towsley, "Estimation and removal of
//! clock skew from network delay measurements", INFOCOM 1999, applied to each direction).
//!
//! Jitter and queueing only ever add delay, so the clock is read from the fastest datagrams, the
//! lower envelope of the delays, never from a mean: the principle of NTP's clock filter (the
//! minimum-delay sample, RFC 5905 §10) and of Paxson's calibration of one-way transit times
//! (Paxson, "On calibrating measurements of packet transit times", SIGMETRICS 1998). Measured
//! against the simulated boards' true clocks in `crates/hapsuit-simsuit/tests/clock_sync_truth`
//! (figures in spec/protocol.md, "Clock sync"). A ping sent every 50 ms against 100 data packets
//! a second makes the host → board envelope the sparser one and so the larger share of the
//! offset's error; a drift taken as the mean of both envelopes' slopes was tried and was worse
//! (up to 1.5 ms and 18 ppm in the same stepped runs), so the drift is the dense envelope's.
//!
//! Let θ(x) = board clock − host clock, as a function of the board's time x. Every datagram gives
//! one bound on it:
//! - **host → board** (a ping sent at t1 on the host, received at t2 on the board, reported in
//!   the pong): u = t2 − t1 = θ + d_up ≥ θ, since a delay is never negative;
//! - **board → host** (any authentic board packet stamped t3 by the board when sent, received at
//!   t4 on the host: IMU, haptic, heartbeat, pong): v = t3 − t4 = θ − d_down ≤ θ.
//!
//! So θ lies between the upper envelope of the v points and the lower envelope of the u points.
//! WiFi delays have a long tail, but among many datagrams some are nearly as fast as the network
//! allows: the envelopes are the datagrams that met no queue. Unlike the midpoint of a round
//! trip (NTP's method, which needs one exchange fast in *both* directions at once), each
//! envelope needs only its own direction's fastest datagrams, and the board → host direction has
//! a hundred a second. The method:
//! 1. Points are kept in buckets of board time, the tightest of each bucket (the smallest u, the
//!    largest v), over a sliding window.
//! 2. **Drift**: the slope of the board → host envelope (a hundred points a second, against the
//!    pings' twenty): the edge of the upper convex hull of the v points above their mean board
//!    time (Moon et al.'s linear program: the line below no point that lies closest to all of
//!    them), once they span `min_drift_span_us`; before, 0.
//! 3. **Offset**: with that slope, each envelope's intercept (the largest v − b·x, the smallest
//!    u − b·x), and θ the mean of the two: exact when the fastest datagrams of both directions
//!    take equally long, off by half the difference of the two minimum one-way delays otherwise,
//!    which no two-way method can observe.

mod envelope;
use envelope::{Envelope, Point, Side};

/// One ping/pong round trip. Board times are already unwrapped (see [`super::unwrap_near`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SyncExchange {
    /// t1: the host sent the ping [µs, host clock].
    pub host_send_us: i64,
    /// t2: the board received it [µs, board clock].
    pub board_receive_us: u64,
    /// t3: the board sent the pong [µs, board clock].
    pub board_send_us: u64,
    /// t4: the host received the pong [µs, host clock].
    pub host_receive_us: i64,
}

impl SyncExchange {
    /// δ = (t4 − t1) − (t3 − t2): the time spent on the network, both ways [µs].
    pub fn round_trip_us(&self) -> i64 {
        (self.host_receive_us - self.host_send_us)
            - (self.board_send_us as i64 - self.board_receive_us as i64)
    }

    /// θ = ((t2 − t1) + (t3 − t4)) / 2: board clock minus host clock at this exchange [µs]
    /// (RFC 5905's offset, exact when both one-way delays are equal).
    pub fn offset_us(&self) -> f64 {
        ((self.board_receive_us as f64 - self.host_send_us as f64)
            + (self.board_send_us as f64 - self.host_receive_us as f64))
            / 2.0
    }
}

/// Tuning of [`ClockSync`]. The defaults suit a board sending at 100 Hz and pinged at 20 Hz.
#[derive(Debug, Clone, PartialEq)]
pub struct ClockSyncParams {
    /// How much board time the fit looks back over [µs] (60 s: long enough for the drift, short
    /// enough that a crystal's drift is constant in it).
    pub window_us: i64,
    /// Each direction keeps the tightest point of each bucket of this much board time [µs]
    /// (100 ms: 600 points per direction in the window).
    pub bucket_us: i64,
    /// The drift is estimated once the board → host points span this much [µs] (5 s: 100 µs of
    /// delay over 5 s is 20 ppm); before, it is taken as 0.
    pub min_drift_span_us: i64,
    /// Drifts beyond this are taken as a bad fit and clamped [ppm] (crystals: ±100; 500).
    pub max_drift_ppm: f64,
    /// Round trips longer than this are rejected outright [µs] (100 ms).
    pub max_round_trip_us: i64,
}

impl Default for ClockSyncParams {
    fn default() -> Self {
        Self {
            window_us: 60_000_000,
            bucket_us: 100_000,
            min_drift_span_us: 5_000_000,
            max_drift_ppm: 500.0,
            max_round_trip_us: 100_000,
        }
    }
}

/// Why an exchange was not used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ExchangeRejected {
    #[error("clock sync: negative round trip {round_trip_us} µs (the board's t3 is before its t2, or the host's t4 before t1)")]
    NegativeRoundTrip { round_trip_us: i64 },
    #[error("clock sync: round trip {round_trip_us} µs is longer than the limit {limit_us} µs")]
    RoundTripTooLong { round_trip_us: i64, limit_us: i64 },
}

/// The current mapping from board time to host time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClockMap {
    /// A board instant of the fit (the newest point's) [µs, board clock].
    pub board_ref_us: u64,
    /// The host instant matching `board_ref_us` [µs, host clock].
    pub host_ref_us: f64,
    /// Host µs per board µs (1 − the board's drift).
    pub rate: f64,
    /// Half the gap between the two envelopes at `board_ref_us` [µs]: half the sum of the two
    /// fastest one-way delays, the bound on the error that asymmetric delays can cause.
    pub asymmetry_bound_us: f64,
    /// How many points (both directions) the fit used.
    pub n_used: usize,
}

impl ClockMap {
    /// The host time [µs] of a board time [µs, unwrapped].
    pub fn board_to_host_us(&self, board_us: u64) -> i64 {
        let d_board = board_us as f64 - self.board_ref_us as f64;
        (self.host_ref_us + self.rate * d_board).round() as i64
    }

    /// The board time [µs, unwrapped] of a host time [µs] (inverse of [`Self::board_to_host_us`]),
    /// e.g. to pick the board-clock reference for unwrapping, or to stamp a set-point for a board.
    pub fn host_to_board_us(&self, host_us: i64) -> u64 {
        let d_host = host_us as f64 - self.host_ref_us;
        (self.board_ref_us as f64 + d_host / self.rate)
            .round()
            .max(0.0) as u64
    }

    /// How fast the board's clock runs relative to the host's [ppm]: +100 when the board gains
    /// 100 µs per second of host time.
    pub fn board_drift_ppm(&self) -> f64 {
        (1.0 / self.rate - 1.0) * 1e6
    }
}

/// The estimator of one board's clock: feed it pongs and the board's other packets, read the map.
#[derive(Debug, Clone)]
pub struct ClockSync {
    params: ClockSyncParams,
    /// Board time is kept relative to the first point's, so that f64 stays exact.
    origin_us: Option<u64>,
    up: Envelope,
    down: Envelope,
    /// Scratch for the hull (allocated once).
    hull: Vec<Point>,
    map: Option<ClockMap>,
}

impl ClockSync {
    /// A fresh estimator. Panics on a window or bucket of zero or less (a programming error).
    pub fn new(params: ClockSyncParams) -> Self {
        assert!(
            params.window_us > 0 && params.bucket_us > 0,
            "ClockSyncParams: window_us and bucket_us must be > 0"
        );
        // The window's buckets, and a few more for reordered points before the oldest is dropped.
        let capacity = (params.window_us / params.bucket_us) as usize + 2;
        Self {
            up: Envelope::new(Side::Above, capacity),
            down: Envelope::new(Side::Below, capacity),
            hull: Vec::with_capacity(capacity),
            origin_us: None,
            map: None,
            params,
        }
    }

    pub fn params(&self) -> &ClockSyncParams {
        &self.params
    }

    /// The current mapping, once a pong has been accepted.
    pub fn map(&self) -> Option<&ClockMap> {
        self.map.as_ref()
    }

    /// How many points (buckets of both directions) are in the window.
    pub fn len(&self) -> usize {
        self.up.buckets.len() + self.down.buckets.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Forgets every point and the map (the board restarted: its clock began again).
    pub fn reset(&mut self) {
        self.up.buckets.clear();
        self.down.buckets.clear();
        self.origin_us = None;
        self.map = None;
    }

    fn point(&mut self, board_us: u64, host_us: i64) -> Point {
        let origin = *self.origin_us.get_or_insert(board_us);
        let x_us = board_us as f64 - origin as f64;
        Point { x_us, y_us: x_us - (host_us as f64 - origin as f64) }
    }

    /// Adds one ping/pong round trip (both directions' bounds) and refits.
    pub fn add(&mut self, exchange: SyncExchange) -> Result<&ClockMap, ExchangeRejected> {
        let round_trip_us = exchange.round_trip_us();
        if round_trip_us < 0 {
            return Err(ExchangeRejected::NegativeRoundTrip { round_trip_us });
        }
        if round_trip_us > self.params.max_round_trip_us {
            return Err(ExchangeRejected::RoundTripTooLong {
                round_trip_us,
                limit_us: self.params.max_round_trip_us,
            });
        }
        let (bucket, window) = (self.params.bucket_us, self.params.window_us);
        let up = self.point(exchange.board_receive_us, exchange.host_send_us);
        let down = self.point(exchange.board_send_us, exchange.host_receive_us);
        self.up.add(up, bucket, window);
        self.down.add(down, bucket, window);
        self.fit();
        Ok(self.map.as_ref().expect("both envelopes have a point"))
    }

    /// Adds one board → host datagram: stamped `board_send_us` by the board (its header's `t_us`,
    /// unwrapped), received at `host_receive_us`. Refits when it completes a bucket.
    pub fn add_board_send(&mut self, board_send_us: u64, host_receive_us: i64) {
        let p = self.point(board_send_us, host_receive_us);
        if self.down.add(p, self.params.bucket_us, self.params.window_us) && !self.up.buckets.is_empty() {
            self.fit();
        }
    }

    /// θ(x) = a + b·x between the two envelopes; see the module documentation.
    fn fit(&mut self) {
        let (Some(origin), Some(newest)) = (self.origin_us, self.down.buckets.back().map(|(_, p)| *p)) else {
            return;
        };
        let max = self.params.max_drift_ppm * 1e-6;
        let b = if self.down.span_us() >= self.params.min_drift_span_us as f64 {
            self.down.hull_slope(&mut self.hull).unwrap_or(0.0).clamp(-max, max)
        } else {
            0.0
        };
        let (Some(a_above), Some(a_below)) = (self.up.intercept(b), self.down.intercept(b)) else {
            return;
        };
        // The newest point's board time (never before the board's zero: a reordered point may
        // lie before the origin, the newest one does not).
        let x_ref = newest.x_us.round().max(-(origin as f64));
        let theta = (a_above + a_below) / 2.0 + b * x_ref;
        // host = board − θ(board): at x_ref, and 1 − b host µs per board µs.
        self.map = Some(ClockMap {
            board_ref_us: (origin as f64 + x_ref) as u64,
            host_ref_us: origin as f64 + x_ref - theta,
            rate: 1.0 - b,
            asymmetry_bound_us: (a_above - a_below).max(0.0) / 2.0,
            n_used: self.len(),
        });
    }
}

#[cfg(test)]
mod tests;
