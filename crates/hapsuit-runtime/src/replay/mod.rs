//! Replaying a recording (`hapsuit replay`) and exporting it as a session (`hapsuit export`);
//! spec/recording.md says what a recording holds.
//!
//! A replay builds the pipeline again from the recorded parameters (the same receiver session
//! seed, the suit's key checked against the recorded key id), feeds it the recorded datagrams at
//! their recorded arrival times, the operator's events where they happened and the ticks at their
//! recorded times, with the robot's recorded state behind the back-end interface
//! ([`backend::RecordedRobot`]), and records what it estimates into a new recording, which is
//! then compared with the original ([`compare`]). With the recorded method the estimates are the
//! same (the pipeline reads no clock of its own in the estimation path); with another method the
//! comparison shows how far the two methods' estimates differ.
//!
//! - [`params`]: the run's parameters as recorded.
//! - [`inputs`]: what the replay feeds the pipeline, read from a recording.
//! - [`backend`]: the recorded robot.
//! - [`compare`]: two recordings' estimates side by side.
//! - [`run`]: the replay.
//! - [`export`]: a recording as a `hapsuit-session/1` folder's files.

pub mod backend;
pub mod compare;
pub mod export;
pub mod inputs;
pub mod params;
pub mod run;

use std::path::{Path, PathBuf};

pub use compare::{Comparison, Kind, KindDiff};
pub use export::{export, SessionExport};
pub use run::{replay, ReplayOptions, ReplayReport};

/// Why a recording could not be replayed or exported.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file cannot be read as a recording at all (the message names it).
    #[error("{0}")]
    Read(String),
    /// The file, and what is wrong with it or what was expected of it.
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    #[error("{}: replaying it: {source}", path.display())]
    Pipeline { path: PathBuf, source: crate::pipeline::PipelineError },
}

/// Reads the recording at `path`, finished or cut short.
fn read(path: &Path) -> Result<crate::recording::Recording, ReplayError> {
    crate::recording::read_recording(path).map_err(ReplayError::Read)
}
