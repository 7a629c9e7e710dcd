//! One board's clock as the host sees it: the time-sync pings in flight, the board's wrapping
//! microsecond counter made monotonic, and the estimator of `hapsuit_core::timing` that maps it
//! onto the pipeline clock. (The simulated boards' true clocks, which it is measured against, are
//! `hapsuit_simsuit::sim_board_clock::SimBoardClock`.)
//!
//! The host sends a ping carrying an id at t1 and remembers it; the board answers with the id and
//! its own receive and send times (t2, t3); the pong's arrival time is t4. Every other packet of
//! the board (its header's send time and its arrival) is a board → host bound too
//! ([`BoardClock::board_sent`]). A sample's board stamp becomes pipeline time through
//! [`BoardClock::board_to_host_us`].
//!
//! t1 must be when the ping left: a ping queued at a tick and sent after the tick's work would
//! otherwise carry that work as a host → board delay that no fast datagram escapes, a bias of the
//! offset (half of it) and, as the work per tick changes, of the drift.
//! [`BoardClock::ping_departed`] corrects t1 to the instant the socket took the ping.

use hapsuit_core::timing::{
    unwrap_near, ClockMap, ClockSync, ClockSyncParams, ExchangeRejected, SyncExchange,
};

/// Settings of a board's clock synchronisation.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardClockParams {
    /// How many bits the board's microsecond counter has before it wraps: 64 (never) for the
    /// wire protocol's u64 `t_us`; 32 for a board that sends a raw 32-bit timer.
    pub board_clock_bits: u32,
    /// Time between two pings [µs, pipeline clock] (50 ms: the host → board bound of the clock
    /// sync has only the pings; at 20 Hz a window holds enough fast ones under WiFi's jitter).
    pub ping_interval_us: i64,
    /// A ping with no pong after this long is forgotten [µs] (the estimator rejects round trips
    /// longer than its own limit anyway).
    pub ping_timeout_us: i64,
    pub sync: ClockSyncParams,
}

impl Default for BoardClockParams {
    fn default() -> Self {
        let sync = ClockSyncParams::default();
        Self {
            board_clock_bits: 64,
            ping_interval_us: 50_000,
            ping_timeout_us: sync.max_round_trip_us,
            sync,
        }
    }
}

/// Why a pong was not used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PongError {
    #[error(
        "pong for ping {0}, which is not in flight (answered twice, timed out, or never sent)"
    )]
    UnknownPing(u32),
    #[error(transparent)]
    Rejected(#[from] ExchangeRejected),
}

/// How many pings may be in flight at once.
const IN_FLIGHT: usize = 8;

/// One board's clock; see the module documentation.
#[derive(Debug, Clone)]
pub struct BoardClock {
    params: BoardClockParams,
    sync: ClockSync,
    /// Pings sent and not yet answered: (id, t1 [µs]); a small ring, oldest overwritten.
    in_flight: [Option<(u32, i64)>; IN_FLIGHT],
    next_ping_id: u32,
    next_ping_due_us: i64,
    /// The newest unwrapped board time seen, the reference for unwrapping the next.
    newest_board_us: Option<u64>,
    pongs_used: u64,
    pongs_rejected: u64,
}

impl BoardClock {
    pub fn new(params: BoardClockParams) -> Self {
        Self {
            sync: ClockSync::new(params.sync.clone()),
            params,
            in_flight: [None; IN_FLIGHT],
            next_ping_id: 0,
            next_ping_due_us: i64::MIN,
            newest_board_us: None,
            pongs_used: 0,
            pongs_rejected: 0,
        }
    }

    /// Whether a ping should be sent now.
    pub fn ping_due(&self, now_us: i64) -> bool {
        now_us >= self.next_ping_due_us
    }

    /// Records a ping sent at `now_us` (t1) and returns the id to put in it.
    pub fn ping_sent(&mut self, now_us: i64) -> u32 {
        let id = self.next_ping_id;
        self.next_ping_id = self.next_ping_id.wrapping_add(1);
        self.in_flight[id as usize % IN_FLIGHT] = Some((id, now_us));
        self.next_ping_due_us = now_us + self.params.ping_interval_us;
        id
    }

    /// A pong for ping `id`, stamped by the board with its raw counter at receipt (t2) and send
    /// (t3), arrived at `arrival_us` (t4). Returns the updated mapping.
    pub fn pong_received(
        &mut self,
        id: u32,
        board_receive_raw: u64,
        board_send_raw: u64,
        arrival_us: i64,
    ) -> Result<&ClockMap, PongError> {
        let slot = &mut self.in_flight[id as usize % IN_FLIGHT];
        let host_send_us = match *slot {
            Some((sent_id, t1))
                if sent_id == id && arrival_us - t1 <= self.params.ping_timeout_us =>
            {
                t1
            }
            _ => {
                self.pongs_rejected += 1;
                return Err(PongError::UnknownPing(id));
            }
        };
        *slot = None;
        let exchange = SyncExchange {
            host_send_us,
            board_receive_us: self.unwrap_board_us(board_receive_raw),
            board_send_us: self.unwrap_board_us(board_send_raw),
            host_receive_us: arrival_us,
        };
        match self.sync.add(exchange) {
            Ok(map) => {
                self.pongs_used += 1;
                Ok(map)
            }
            Err(e) => {
                self.pongs_rejected += 1;
                Err(e.into())
            }
        }
    }

    /// The ping `id`, queued at [`Self::ping_sent`], left the host at `now_us`: that is its t1.
    pub fn ping_departed(&mut self, id: u32, now_us: i64) {
        if let Some((sent_id, t1)) = &mut self.in_flight[id as usize % IN_FLIGHT] {
            if *sent_id == id {
                *t1 = (*t1).max(now_us);
            }
        }
    }

    /// An authentic board packet other than a pong, stamped `board_send_raw` by the board when
    /// it sent it (the header's `t_us`), arrived at `arrival_us`: a board → host bound.
    pub fn board_sent(&mut self, board_send_raw: u64, arrival_us: i64) {
        let board_us = self.unwrap_board_us(board_send_raw);
        self.sync.add_board_send(board_us, arrival_us);
    }

    /// A raw board counter reading made monotonic (nearest the newest reading seen).
    pub fn unwrap_board_us(&mut self, raw: u64) -> u64 {
        let bits = self.params.board_clock_bits;
        let value = match self.newest_board_us {
            _ if bits >= 64 => raw,
            Some(reference) => unwrap_near(raw, bits, reference),
            None => raw & ((1u64 << bits) - 1),
        };
        self.newest_board_us = Some(self.newest_board_us.map_or(value, |n| n.max(value)));
        value
    }

    /// The pipeline time [µs] of a raw board stamp, once a pong has been received.
    pub fn board_to_host_us(&mut self, board_raw: u64) -> Option<i64> {
        let board_us = self.unwrap_board_us(board_raw);
        self.sync.map().map(|m| m.board_to_host_us(board_us))
    }

    /// The current mapping, if any pong has been used.
    pub fn map(&self) -> Option<&ClockMap> {
        self.sync.map()
    }

    /// (pongs used, pongs rejected) since creation.
    pub fn pong_counts(&self) -> (u64, u64) {
        (self.pongs_used, self.pongs_rejected)
    }

    /// The board restarted (a new handshake): its clock began again, so forget everything of it.
    pub fn board_restarted(&mut self) {
        self.sync.reset();
        self.in_flight = [None; IN_FLIGHT];
        self.newest_board_us = None;
        self.next_ping_due_us = i64::MIN;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clock::Clock;

    /// A board whose counter reads `offset + (1 + drift) · t` mod 2^32, answering after 1 ms out,
    /// 50 µs on the board and 1 ms back, with the pipeline on a stepped clock.
    #[test]
    fn pings_on_a_stepped_clock_map_board_stamps_across_the_wrap() {
        let clock = Clock::stepped(1_000_000_000);
        let t0 = clock.now_us();
        let board_raw = |t_us: i64| {
            ((u32::MAX as i64 - 3_000_000) + ((t_us - t0) as f64 * (1.0 + 80e-6)) as i64) as u64
                & 0xffff_ffff
        };
        let mut board = BoardClock::new(BoardClockParams {
            board_clock_bits: 32,
            ..Default::default()
        });
        assert!(board.board_to_host_us(0).is_none());
        let interval = BoardClockParams::default().ping_interval_us;
        for _ in 0..400 {
            let now = clock.now_us();
            assert!(board.ping_due(now));
            let id = board.ping_sent(now);
            assert!(!board.ping_due(now + interval - 1));
            let t2 = board_raw(now + 1000);
            let t3 = board_raw(now + 1050);
            board.pong_received(id, t2, t3, now + 2050).unwrap();
            clock.advance_us(interval).unwrap();
        }
        // 20 s in, well past the wrap at 3 s: a sample stamped now maps to now.
        let now = clock.now_us();
        let mapped = board.board_to_host_us(board_raw(now)).unwrap();
        assert!((mapped - now).abs() <= 5, "mapped {mapped}, truth {now}");
        assert!((board.map().unwrap().board_drift_ppm() - 80.0).abs() < 1.0);
        assert_eq!(board.pong_counts(), (400, 0));
    }

    /// Pings queued at a tick and sent 3 ms later (the tick's work): with t1 the departure, the
    /// map is exact; with the queueing instant it would be 1.5 ms off.
    #[test]
    fn a_pings_t1_is_when_it_left() {
        let mut board = BoardClock::new(BoardClockParams::default());
        let board_us = |host_us: i64| (host_us + 7_000_000) as u64;
        for k in 0..100i64 {
            let queued = k * 50_000;
            let id = board.ping_sent(queued);
            board.ping_departed(id, queued + 3_000);
            let t2 = board_us(queued + 3_000 + 200);
            board.pong_received(id, t2, t2 + 20, queued + 3_000 + 420).unwrap();
        }
        let mapped = board.board_to_host_us(board_us(5_000_000)).unwrap();
        assert!((mapped - 5_000_000).abs() <= 1, "mapped {mapped}");
        // A departure never moves t1 earlier, and another ping's id changes nothing.
        let id = board.ping_sent(10_000_000);
        board.ping_departed(id + 1, 10_009_000);
        board.ping_departed(id, 9_000_000);
        assert_eq!(board.in_flight[id as usize % IN_FLIGHT], Some((id, 10_000_000)));
    }

    #[test]
    fn unknown_duplicate_and_timed_out_pongs_are_refused() {
        let mut board = BoardClock::new(BoardClockParams::default());
        assert_eq!(
            board.pong_received(7, 0, 0, 0).unwrap_err(),
            PongError::UnknownPing(7)
        );
        let id = board.ping_sent(1000);
        board.pong_received(id, 5000, 5010, 1100).unwrap();
        // Answered twice.
        assert_eq!(
            board.pong_received(id, 5000, 5010, 1200).unwrap_err(),
            PongError::UnknownPing(id)
        );
        // Too late.
        let id = board.ping_sent(2000);
        assert_eq!(
            board
                .pong_received(id, 6000, 6010, 2000 + 100_001)
                .unwrap_err(),
            PongError::UnknownPing(id)
        );
        // Impossible timestamps are the estimator's to refuse.
        let id = board.ping_sent(3000);
        assert!(matches!(
            board.pong_received(id, 7000, 7500, 3100),
            Err(PongError::Rejected(_))
        ));
        assert_eq!(board.pong_counts(), (1, 4));
    }

    #[test]
    fn a_restarted_board_starts_afresh() {
        let mut board = BoardClock::new(BoardClockParams {
            board_clock_bits: 32,
            ..Default::default()
        });
        let id = board.ping_sent(0);
        board
            .pong_received(id, 4_000_000_000, 4_000_000_010, 100)
            .unwrap();
        assert!(board.map().is_some());
        board.board_restarted();
        assert!(board.map().is_none() && board.ping_due(1));
        // After the restart, a small counter value is not taken as a wrap past 4e9.
        assert_eq!(board.unwrap_board_us(10), 10);
    }
}
