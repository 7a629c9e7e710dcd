//! The one error type of session reading: which file, which line, which field, what was expected.

/// Shown as `FILE[ line L][, field F]: MESSAGE`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}{}{}: {message}", line.map(|l| format!(" line {l}")).unwrap_or_default(), field.as_ref().map(|c| format!(", field {c}")).unwrap_or_default())]
pub struct SessionError {
    /// The file's name as the user knows it (`session.toml`, `imu.csv`, ...).
    pub file: String,
    /// 1-based line number, where one applies.
    pub line: Option<usize>,
    /// The field (column or key), where one applies.
    pub field: Option<String>,
    pub message: String,
}

impl SessionError {
    pub fn new(file: &str, line: Option<usize>, field: Option<&str>, message: impl Into<String>) -> Self {
        SessionError { file: file.to_string(), line, field: field.map(str::to_string), message: message.into() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn says_file_line_and_field_where_known() {
        assert_eq!(SessionError::new("imu.csv", Some(3), Some("t_us"), "expected an integer").to_string(), "imu.csv line 3, field t_us: expected an integer");
        assert_eq!(SessionError::new("imu.csv", Some(3), None, "not UTF-8 text").to_string(), "imu.csv line 3: not UTF-8 text");
        assert_eq!(SessionError::new("session.toml", None, Some("format"), "missing").to_string(), "session.toml, field format: missing");
        assert_eq!(SessionError::new("arms.csv", None, None, "empty").to_string(), "arms.csv: empty");
    }
}
