//! `arms.csv`, the processed session (SPEC.md): `t_us,side,wx,wy,wz,q1,...,q7`, one row per output
//! instant and arm, plus hapsuit's `flags` column (spec/session.md). The reader picks columns by
//! their header names and ignores the others, so it also reads `truth.csv`.

use std::fmt::Write;

use super::error::SessionError;
use super::csv_table::CsvTable;
use super::number::write_fixed;
use crate::arm::segment::Side;

pub const COLUMNS: [&str; 12] = ["t_us", "side", "wx", "wy", "wz", "q1", "q2", "q3", "q4", "q5", "q6", "q7"];
pub const FLAGS_COLUMN: &str = "flags";

/// One arm at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmRow {
    pub t_us: i64,
    pub side: Side,
    /// The wrist centre relative to the shoulder centre, torso frame [m].
    pub wrist_torso_m: [f64; 3],
    /// θ1..θ7 [rad].
    pub q_rad: [f64; 7],
    /// Bit set of `arm::body_solver::FLAG_*` (0 when the file has no `flags` column).
    pub flags: u32,
}

/// Writes `arms.csv` with the `flags` column and, after it, any extra columns: `extra_header`
/// names them and `extra` holds `extra_header.len()` values per row, row after row.
pub fn write_arms_csv(rows: &[ArmRow], extra_header: &[String], extra: &[f64]) -> String {
    assert_eq!(extra.len(), rows.len() * extra_header.len(), "extra values per row");
    let mut out = String::with_capacity(rows.len() * (120 + 10 * extra_header.len()));
    out.push_str(&COLUMNS.join(","));
    out.push(',');
    out.push_str(FLAGS_COLUMN);
    for h in extra_header {
        let _ = write!(out, ",{h}");
    }
    out.push('\n');
    let n = extra_header.len();
    for (i, r) in rows.iter().enumerate() {
        let _ = write!(out, "{},{}", r.t_us, r.side.name());
        for v in r.wrist_torso_m.iter().chain(&r.q_rad) {
            out.push(',');
            write_fixed(&mut out, *v, 6);
        }
        let _ = write!(out, ",{}", r.flags);
        for v in &extra[i * n..(i + 1) * n] {
            out.push(',');
            write_fixed(&mut out, *v, 7);
        }
        out.push('\n');
    }
    out
}

/// Parses `arms.csv` (or any file with its columns); `file` names it in errors.
pub fn parse_arms_csv(bytes: &[u8], file: &str) -> Result<Vec<ArmRow>, SessionError> {
    let table = CsvTable::new(bytes, file, &COLUMNS)?;
    let flags_at = table.optional_column(FLAGS_COLUMN);
    let mut rows = Vec::new();
    table.for_each_row(|r| {
        let t_us = r.parsed::<i64>(0, "an integer [µs]")?;
        let side = Side::from_name(r.get(1)).ok_or_else(|| r.error("side", format!("expected left or right, found \"{}\"", r.get(1))))?;
        let mut q_rad = [0.0; 7];
        for (j, q) in q_rad.iter_mut().enumerate() {
            *q = r.finite(5 + j)?;
        }
        let flags = match flags_at {
            Some(at) => r.at(at).parse::<u32>().map_err(|_| {
                r.error(FLAGS_COLUMN, format!("expected a non-negative integer, found \"{}\"", r.at(at)))
            })?,
            None => 0,
        };
        rows.push(ArmRow { t_us, side, wrist_torso_m: [r.finite(2)?, r.finite(3)?, r.finite(4)?], q_rad, flags });
        Ok(())
    })?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_ignores_extra_columns() {
        let rows = vec![
            ArmRow { t_us: 0, side: Side::Left, wrist_torso_m: [0.1, 0.2, -0.5], q_rad: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, -3.0], flags: 0 },
            ArmRow { t_us: 0, side: Side::Right, wrist_torso_m: [0.0, -0.2, -0.5], q_rad: [0.0; 7], flags: 1 },
        ];
        let text = write_arms_csv(&rows, &["extra_a".to_string()], &[1.0, 2.0]);
        assert!(text.starts_with("t_us,side,wx,wy,wz,q1,q2,q3,q4,q5,q6,q7,flags,extra_a\n"));
        assert_eq!(parse_arms_csv(text.as_bytes(), "arms.csv").unwrap(), rows);
    }

    #[test]
    fn errors_name_the_line_and_field() {
        let text = "t_us,side,wx,wy,wz,q1,q2,q3,q4,q5,q6,q7\n0,left,0,0,0,0,0,0,0,0,0,0\n0,up,0,0,0,0,0,0,0,0,0,0\n";
        let e = parse_arms_csv(text.as_bytes(), "arms.csv").unwrap_err();
        assert!(e.to_string().starts_with("arms.csv line 3, field side: expected left or right"), "{e}");
        let e = parse_arms_csv(b"t_us,side,wx\n", "truth.csv").unwrap_err();
        assert_eq!(e.to_string(), "truth.csv line 1, field wy: missing from the header (expected t_us,side,wx,wy,wz,q1,q2,q3,q4,q5,q6,q7)");
    }
}
