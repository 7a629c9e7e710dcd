//! The simulation's truth, for the pipeline's summary to compare against: per 10 ms of simulation
//! time, every segment's orientation, both wrists, both arms' joint angles, the finger distances
//! and the protocol phase. Written as CSV (spec/sim-suit.md, "Truth file") row by row as the run
//! makes them (buffered: a long run keeps none in memory) to a temp file, renamed when it ends.
//! The file is written on a thread of its own: a write that waits for the disk (the kernel
//! throttles writers while much is dirty, seconds on a busy machine) must not stall the boards'
//! loop, or the host hears nothing and drops every board.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Sender};
use std::thread::JoinHandle;

use hapsuit_core::arm::segment::{Segment, Side};
use hapsuit_core::frames::quat_to_wxyz;

use hapsuit_sim::subject::body::sensor_name;
use hapsuit_sim::subject::{BodyState, SubjectBody};

/// One row of truth.
#[derive(Debug, Clone)]
pub struct TruthRow {
    pub t_us: i64,
    pub phase: String,
    pub state: BodyState,
    /// Finger distance x_f of the left and right pinch [m].
    pub x_f_m: [f64; 2],
}

/// The header line.
pub fn header() -> String {
    let mut cols = vec!["t_us".to_string(), "phase".to_string()];
    for segment in Segment::ALL {
        for c in ["qw", "qx", "qy", "qz"] {
            cols.push(format!("{}_{c}", sensor_name(segment)));
        }
    }
    for side in Side::BOTH {
        let s = side.name();
        cols.extend(["wx_m", "wy_m", "wz_m"].map(|c| format!("{s}_{c}")));
        cols.extend((1..=7).map(|j| format!("{s}_q{j}_rad")));
        cols.push(format!("{s}_x_f_m"));
    }
    cols.join(",")
}

/// One CSV line of `row`.
pub fn line(body: &SubjectBody, row: &TruthRow) -> String {
    let mut out = format!("{},{}", row.t_us, row.phase);
    for (q, _) in body.segment_poses(&row.state) {
        for v in quat_to_wxyz(&q) {
            out.push_str(&format!(",{v:.9}"));
        }
    }
    for (i, side) in Side::BOTH.into_iter().enumerate() {
        let q = row.state.q_arm(side);
        let w = body.arm(side).wrist_torso_m(q);
        for v in w.iter().chain(q.iter()) {
            out.push_str(&format!(",{v:.9}"));
        }
        out.push_str(&format!(",{:.9}", row.x_f_m[i]));
    }
    out
}

/// A truth file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("writing {}: {source}", path.display())]
pub struct TruthError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// The truth file being written: the header at once, each row as it is made, through `path.part`
/// (renamed to `path` by [`TruthWriter::finish`], which a stopped run reaches too: Ctrl-C and
/// SIGTERM end `run`'s loop, they do not end the process under it).
pub struct TruthWriter {
    /// The lines to the writing thread (unbounded: while the disk waits, lines queue in memory
    /// rather than the loop waiting).
    lines: Option<Sender<String>>,
    writer: Option<JoinHandle<Result<(), TruthError>>>,
    part: PathBuf,
}

impl TruthWriter {
    /// Creates `path.part`, and the thread that writes the header and every line sent to it, then
    /// flushes, syncs and renames the file when the sending side is gone.
    pub fn create(path: &Path) -> Result<TruthWriter, TruthError> {
        let part = path.with_extension("csv.part");
        let mut out = BufWriter::new(File::create(&part).map_err(|source| TruthError { path: part.clone(), source })?);
        let path = path.to_path_buf();
        let (lines, incoming) = channel::<String>();
        let named = part.clone();
        let writer = std::thread::spawn(move || {
            let fail = |source| TruthError { path: part.clone(), source };
            writeln!(out, "{}", header()).map_err(fail)?;
            for line in incoming {
                writeln!(out, "{line}").map_err(fail)?;
            }
            out.into_inner().map_err(|e| fail(e.into_error()))?.sync_all().map_err(fail)?;
            std::fs::rename(&part, &path).map_err(|source| TruthError { path, source })
        });
        Ok(TruthWriter { lines: Some(lines), writer: Some(writer), part: named })
    }

    /// Hands one row to the writing thread; its error if it failed.
    pub fn push(&mut self, body: &SubjectBody, row: &TruthRow) -> Result<(), TruthError> {
        match &self.lines {
            Some(lines) if lines.send(line(body, row)).is_ok() => Ok(()),
            _ => self.finish_now(),
        }
    }

    /// Waits for every row to be written, the file synced and renamed to its name.
    pub fn finish(mut self) -> Result<(), TruthError> {
        self.finish_now()
    }

    fn finish_now(&mut self) -> Result<(), TruthError> {
        self.lines = None;
        let ended = |why: &str| TruthError { path: self.part.clone(), source: std::io::Error::other(why.to_string()) };
        match self.writer.take() {
            Some(writer) => writer.join().unwrap_or_else(|_| Err(ended("its writer panicked"))),
            None => Err(ended("its writer had already ended")),
        }
    }
}
