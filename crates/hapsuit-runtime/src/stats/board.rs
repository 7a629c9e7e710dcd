//! Everything counted about one board, and the snapshot the dashboard and the summary show.

use super::{SampleRate, RejectCounters, RejectKind, SeqClass, SequenceTracker};

/// Settings of the per-board statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardStatsParams {
    /// Bits of the board's sequence number (the wire protocol's field width).
    pub sequence_bits: u32,
    /// How many sequence numbers below the highest still count as late rather than stale.
    pub sequence_window: u64,
    /// The window of the sample rate [µs of board time] (1 s).
    pub rate_window_us: i64,
}

impl Default for BoardStatsParams {
    fn default() -> Self {
        // The wire protocol's u32 sequence numbers and its 64-wide replay window, so that new,
        // late, duplicate and stale here are exactly its Newer, Late, Replayed and TooOld.
        Self {
            sequence_bits: 32,
            sequence_window: hapsuit_proto::replay::REPLAY_WINDOW as u64,
            rate_window_us: 1_000_000,
        }
    }
}

/// One board's counters.
#[derive(Debug, Clone)]
pub struct BoardStats {
    sequence: SequenceTracker,
    rate: SampleRate,
    rejected: RejectCounters,
    bytes: u64,
    battery_v: Option<f32>,
    last_seen_us: Option<i64>,
}

/// A copy of one board's counters at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardStatsSnapshot {
    /// Samples (IMU, haptic state) per second over the rate window, on the board's clock: each
    /// sample once at its stamp ([`SampleRate`]), so a board sampling at 100 Hz shows 100 however
    /// its packets arrive (the loss is `lost`).
    pub rate_hz: f64,
    pub accepted: u64,
    pub lost: u64,
    pub duplicated: u64,
    pub late: u64,
    pub stale: u64,
    pub rejected: RejectCounters,
    pub bytes: u64,
    pub battery_v: Option<f32>,
    pub last_seen_us: Option<i64>,
    /// How long since the last authentic packet [µs], at the snapshot's instant.
    pub silent_for_us: Option<i64>,
}

impl BoardStats {
    pub fn new(params: &BoardStatsParams) -> Self {
        Self {
            sequence: SequenceTracker::new(params.sequence_bits, params.sequence_window),
            rate: SampleRate::new(params.rate_window_us),
            rejected: RejectCounters::default(),
            bytes: 0,
            battery_v: None,
            last_seen_us: None,
        }
    }

    /// An authentic packet with sequence number `seq_raw`, `len` bytes, arrived at `arrival_us`.
    /// The answer says whether to use its content.
    pub fn packet(&mut self, seq_raw: u64, len: usize, arrival_us: i64) -> SeqClass {
        self.bytes += len as u64;
        self.last_seen_us = Some(arrival_us);
        self.sequence.observe(seq_raw)
    }

    /// The samples of a data packet (IMU or haptic state) that [`Self::packet`] accepted, by
    /// their board stamps [µs, unwrapped], arrived at `arrival_us`.
    pub fn data(&mut self, sample_stamps_us: impl IntoIterator<Item = u64>, arrival_us: i64) {
        self.rate.samples(sample_stamps_us, arrival_us);
    }

    /// A packet that named this board but was refused.
    pub fn rejected(&mut self, kind: RejectKind) {
        self.rejected.count(kind);
    }

    /// The board's battery voltage [V], from its newest status.
    pub fn battery(&mut self, volts: f32) {
        self.battery_v = Some(volts);
    }

    /// The board restarted (new handshake): its sequence numbers begin again.
    pub fn board_restarted(&mut self) {
        self.sequence.restart();
        self.rate.restart();
    }

    pub fn snapshot(&mut self, now_us: i64) -> BoardStatsSnapshot {
        BoardStatsSnapshot {
            rate_hz: self.rate.rate_hz(now_us),
            accepted: self.sequence.accepted(),
            lost: self.sequence.lost(),
            duplicated: self.sequence.duplicated(),
            late: self.sequence.late(),
            stale: self.sequence.stale(),
            rejected: self.rejected.clone(),
            bytes: self.bytes,
            battery_v: self.battery_v,
            last_seen_us: self.last_seen_us,
            silent_for_us: self.last_seen_us.map(|t| now_us - t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_board_at_100_hz_with_losses_duplicates_and_rejections() {
        let mut b = BoardStats::new(&BoardStatsParams::default());
        let mut t = 0i64;
        for seq in 0..200u64 {
            t = seq as i64 * 10_000;
            if seq % 10 == 3 {
                continue; // 10 % lost
            }
            assert!(b.packet(seq, 100, t).accepted());
            // One sample a packet, stamped on a board clock 1 s ahead of the host's.
            b.data([1_000_000 + t as u64], t);
            if seq % 50 == 0 {
                assert_eq!(b.packet(seq, 100, t), SeqClass::Duplicate);
            }
        }
        b.rejected(RejectKind::BadMac);
        b.rejected(RejectKind::Truncated);
        b.battery(3.71);
        let s = b.snapshot(t + 5_000);
        assert_eq!((s.accepted, s.lost, s.duplicated, s.late), (180, 20, 4, 0));
        // The last second of board time holds the samples of seq 100..=199 less the lost: 90
        // (duplicates are not counted).
        assert_eq!(s.rate_hz, 90.0);
        assert_eq!(s.rejected.get(RejectKind::BadMac), 1);
        assert_eq!(s.rejected.total(), 2);
        assert_eq!(s.bytes, 184 * 100);
        assert_eq!(s.battery_v, Some(3.71));
        assert_eq!(
            (s.last_seen_us, s.silent_for_us),
            (Some(1_990_000), Some(5_000))
        );
    }
}
