//! The simulation's truth, for the pipeline's summary to compare against: per 10 ms of simulation
//! time, every segment's orientation, both wrists, both arms' joint angles, the finger distances
//! and the protocol phase. Written as CSV (spec/sim-suit.md, "Truth file") row by row as the run
//! makes them (buffered: a long run keeps none in memory) to a temp file, renamed when it ends.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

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
    out: BufWriter<File>,
    part: PathBuf,
    path: PathBuf,
}

impl TruthWriter {
    /// Creates `path.part` and writes the header.
    pub fn create(path: &Path) -> Result<TruthWriter, TruthError> {
        let part = path.with_extension("csv.part");
        let fail = |source| TruthError { path: part.clone(), source };
        let mut out = BufWriter::new(File::create(&part).map_err(fail)?);
        writeln!(out, "{}", header()).map_err(fail)?;
        Ok(TruthWriter { out, part, path: path.to_path_buf() })
    }

    /// Writes one row (buffered).
    pub fn push(&mut self, body: &SubjectBody, row: &TruthRow) -> Result<(), TruthError> {
        writeln!(self.out, "{}", line(body, row)).map_err(|source| TruthError { path: self.part.clone(), source })
    }

    /// Flushes, syncs and renames the file to its name.
    pub fn finish(self) -> Result<(), TruthError> {
        let fail = |source| TruthError { path: self.part.clone(), source };
        self.out.into_inner().map_err(|e| fail(e.into_error()))?.sync_all().map_err(fail)?;
        std::fs::rename(&self.part, &self.path).map_err(|source| TruthError { path: self.path.clone(), source })
    }
}
