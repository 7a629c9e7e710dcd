//! One conversion between Rust values and Python's dicts and lists, through the values' serde
//! derives (pythonize): settings read from keyword dicts refuse unknown names with the field list
//! serde gives, and reports become dicts with the Rust fields' names.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Serialize, Serializer};

/// `value` as Python objects (structs and maps → dicts, sequences → lists).
pub fn to_py<'py, T: Serialize + ?Sized>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// (key, value) pairs written as a dict in their order (keys from names: per arm, per stage, per
/// sensor).
pub struct Keyed<V, K = &'static str>(pub Vec<(K, V)>);

impl<V: Serialize, K: Serialize> Serialize for Keyed<V, K> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

/// A `T` from Python objects; `what` names the argument in the error (`to_host: unknown field ...`).
pub fn from_py<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    pythonize::depythonize(obj).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

/// A `T` from JSON text; `what` names the argument in the error (`scene_json: ...`).
pub fn from_json<T: DeserializeOwned>(text: &str, what: &str) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

/// A `T` from an optional settings dict, `T::default()` when there is none.
pub fn from_py_or_default<T: DeserializeOwned + Default>(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<T> {
    obj.map_or_else(|| Ok(T::default()), |o| from_py(o, what))
}
