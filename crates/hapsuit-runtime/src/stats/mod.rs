//! What the operator is shown about the suit: per board, the sample rate, lost, duplicated, late
//! and rejected packets, battery and last contact; per pipeline stage, latency percentiles.
//!
//! - [`sequence`]: classifying sequence numbers (new, late, duplicate, stale), with wrap.
//! - [`rate`]: a board's samples per second, on its own clock, over a sliding window.
//! - [`reject`]: why packets were refused, counted by kind.
//! - [`latency`]: latency histograms per stage, from a sample's arrival to the robot command.
//! - [`board`]: all of it for one board, and its snapshot.

pub mod board;
pub mod latency;
pub mod rate;
pub mod reject;
pub mod sequence;

pub use board::{BoardStats, BoardStatsParams, BoardStatsSnapshot};
pub use latency::{LatencyStats, Stage, StageSummary};
pub use rate::SampleRate;
pub use reject::{RejectCounters, RejectKind};
pub use sequence::{SeqClass, SequenceTracker};
