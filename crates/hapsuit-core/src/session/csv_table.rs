//! The CSV reading the session files share (`imu.csv`, `arms.csv`, `truth.csv`): UTF-8 text, a
//! header whose columns are picked by name (others ignored), then rows of comma-separated fields,
//! blank lines skipped. Every error names the file, the line and, where one applies, the column.

use super::error::SessionError;
use super::number::parse_f64;

/// A file's header, with the positions of the columns a reader needs.
pub struct CsvTable<'a, const N: usize> {
    file: &'a str,
    columns: &'static [&'static str; N],
    header: Vec<&'a str>,
    /// `index[k]`: where `columns[k]` is in the header.
    index: [usize; N],
    /// The lines after the header.
    rows: std::str::Split<'a, char>,
}

/// One data row: its fields, addressed by the reader's column number (`columns[k]`).
pub struct CsvRow<'t, 'a, const N: usize> {
    table: &'t CsvTable<'a, N>,
    line: usize,
    fields: &'t [&'a str],
}

impl<'a, const N: usize> CsvTable<'a, N> {
    /// Reads the header of `bytes` (the file `file`) and finds every one of `columns` in it.
    pub fn new(bytes: &'a [u8], file: &'a str, columns: &'static [&'static str; N]) -> Result<Self, SessionError> {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            let line = bytes[..e.valid_up_to()].iter().filter(|b| **b == b'\n').count() + 1;
            SessionError::new(file, Some(line), None, "not UTF-8 text")
        })?;
        let mut rows = text.split('\n');
        let header: Vec<&str> = rows.next().unwrap_or("").trim_end_matches('\r').split(',').map(str::trim).collect();
        let mut index = [0usize; N];
        for (k, col) in columns.iter().enumerate() {
            index[k] = header.iter().position(|h| h == col).ok_or_else(|| {
                SessionError::new(file, Some(1), Some(col), format!("missing from the header (expected {})", columns.join(",")))
            })?;
        }
        Ok(CsvTable { file, columns, header, index, rows })
    }

    /// Where an optional column is in the header, if it is there.
    pub fn optional_column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| *h == name)
    }

    /// Calls `row` on every data row in order (line numbers from 2), after checking its number
    /// of fields against the header's; stops at the first error.
    pub fn for_each_row(&self, mut row: impl FnMut(&CsvRow<'_, 'a, N>) -> Result<(), SessionError>) -> Result<(), SessionError> {
        let mut fields: Vec<&'a str> = Vec::with_capacity(self.header.len());
        for (i, raw) in self.rows.clone().enumerate() {
            let line = i + 2;
            let text = raw.trim_end_matches('\r');
            if text.is_empty() {
                continue;
            }
            fields.clear();
            fields.extend(text.split(','));
            if fields.len() != self.header.len() {
                let message = format!("expected {} fields, found {}", self.header.len(), fields.len());
                return Err(SessionError::new(self.file, Some(line), None, message));
            }
            row(&CsvRow { table: self, line, fields: &fields })?;
        }
        Ok(())
    }
}

impl<const N: usize> CsvRow<'_, '_, N> {
    /// The field of the reader's column `k`.
    pub fn get(&self, k: usize) -> &str {
        self.fields[self.table.index[k]]
    }

    /// The field at header position `at` (for `optional_column`).
    pub fn at(&self, at: usize) -> &str {
        self.fields[at]
    }

    /// An error about column `column` of this row.
    pub fn error(&self, column: &str, message: impl Into<String>) -> SessionError {
        SessionError::new(self.table.file, Some(self.line), Some(column), message)
    }

    /// Column `k` as a finite number.
    pub fn finite(&self, k: usize) -> Result<f64, SessionError> {
        let f = self.get(k);
        match parse_f64(f) {
            Some(v) if v.is_finite() => Ok(v),
            Some(_) => Err(self.error(self.table.columns[k], format!("expected a finite number, found \"{f}\""))),
            None => Err(self.error(self.table.columns[k], format!("expected a number, found \"{f}\""))),
        }
    }

    /// Column `k` parsed as `T` (an integer type), `what` saying what was expected.
    pub fn parsed<T: std::str::FromStr>(&self, k: usize, what: &str) -> Result<T, SessionError> {
        let f = self.get(k);
        f.parse().map_err(|_| self.error(self.table.columns[k], format!("expected {what}, found \"{f}\"")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const COLS: [&str; 2] = ["a", "b"];

    #[test]
    fn columns_by_name_rows_checked_and_errors_located() {
        let t = CsvTable::new(b"x,b,a\r\n1,2,3\n\n4,5,inf\n", "f.csv", &COLS).unwrap();
        assert_eq!(t.optional_column("x"), Some(0));
        let mut seen = Vec::new();
        let e = t
            .for_each_row(|r| {
                seen.push((r.get(0).to_owned(), r.parsed::<i32>(1, "an integer")?));
                r.finite(0).map(drop)
            })
            .unwrap_err();
        assert_eq!(seen, [("3".to_owned(), 2), ("inf".to_owned(), 5)]);
        assert_eq!(e.to_string(), "f.csv line 4, field a: expected a finite number, found \"inf\"");
        let e = CsvTable::new(b"a\n", "f.csv", &COLS).err().unwrap();
        assert_eq!(e.to_string(), "f.csv line 1, field b: missing from the header (expected a,b)");
        let e = CsvTable::new(b"a,b\n1\n", "f.csv", &COLS).unwrap().for_each_row(|_| Ok(())).unwrap_err();
        assert_eq!(e.to_string(), "f.csv line 2: expected 2 fields, found 1");
        let e = CsvTable::new(b"a,b\n1,\xff\n", "f.csv", &COLS).err().unwrap();
        assert_eq!(e.to_string(), "f.csv line 2: not UTF-8 text");
    }
}
