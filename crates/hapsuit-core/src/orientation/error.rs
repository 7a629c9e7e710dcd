//! The errors of building and running orientation estimators, each naming what is wrong.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum OrientationError {
    #[error("unknown orientation method '{name}'; known methods: {known}")]
    UnknownMethod { name: String, known: String },
    #[error("method '{method}' has no parameter '{name}'; its parameters: {known}")]
    UnknownParameter { method: &'static str, name: String, known: String },
    #[error("parameter '{name}' of method '{method}': {problem}")]
    BadParameter { method: &'static str, name: String, problem: String },
    #[error("{what} has {got} samples, expected {expected} (as many as the gyroscope)")]
    LengthMismatch { what: &'static str, got: usize, expected: usize },
    #[error("the time step must be positive and finite, got {0} s")]
    BadTimeStep(f64),
    #[error("the state does not fit this estimator: {0}")]
    StateMismatch(String),
}
