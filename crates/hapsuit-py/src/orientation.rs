//! `hapsuit._core` orientation bindings: the batch function over numpy arrays, the online filter
//! class, and the methods' names and parameters. Shapes and values are checked in the core (and
//! friendlier, per argument, in `hapsuit/orientation.py`); errors come back as ValueError.

use hapsuit_core::frames::quat_to_wxyz;
use hapsuit_core::orientation::{build, BatchInput, Diagnostics, Estimator, EstimatorState, Method, OrientationEstimator, ParamValue, Params};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyTuple};
use serde::Serialize;

use crate::convert::{from_py, to_py};
use crate::errors::value_error;

/// Keyword arguments as named parameters: bools are switches, other numbers are numbers.
fn params_from(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Params> {
    let mut params = Params::new();
    for (k, v) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let name: String = k.extract()?;
        let value = if v.is_instance_of::<PyBool>() {
            ParamValue::Flag(v.extract()?)
        } else if let Ok(x) = v.extract::<f64>() {
            ParamValue::Number(x)
        } else {
            let ty = v.get_type().name()?;
            return Err(PyValueError::new_err(format!("parameter '{name}': expected a number or True/False, got {ty}")));
        };
        params.set(&name, value);
    }
    Ok(params)
}

fn estimator(method: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Estimator> {
    let method: Method = method.parse().map_err(value_error)?;
    build(method, &params_from(kwargs)?).map_err(value_error)
}

/// An (N, 3) C-contiguous float64 array as rows.
fn rows<'a>(a: &'a PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<&'a [[f64; 3]]> {
    let shape = a.shape();
    if shape[1] != 3 {
        return Err(PyValueError::new_err(format!("{what} must have shape (N, 3), got {shape:?}")));
    }
    let flat = a.as_slice().map_err(|_| PyValueError::new_err(format!("{what} must be C-contiguous")))?;
    // SAFETY: [f64; 3] has the size and alignment of three f64, and flat.len() == 3 * shape[0].
    Ok(unsafe { std::slice::from_raw_parts(flat.as_ptr().cast::<[f64; 3]>(), shape[0]) })
}

/// Three numbers from a float64 numpy array, a list, a tuple or any sequence. The first three
/// are read directly: this runs once per sample from Python, and the generic sequence protocol
/// (which makes a numpy scalar per element of an array) costs more than the filter itself.
#[inline]
fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    if let Ok(l) = obj.cast::<PyList>() {
        if l.len() == 3 {
            return Ok(Vector3::new(l.get_item(0)?.extract()?, l.get_item(1)?.extract()?, l.get_item(2)?.extract()?));
        }
    } else if let Ok(t) = obj.cast::<PyTuple>() {
        if t.len() == 3 {
            return Ok(Vector3::new(t.get_item(0)?.extract()?, t.get_item(1)?.extract()?, t.get_item(2)?.extract()?));
        }
    } else if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        // SAFETY: the three values are copied out at once, with the GIL held, so no Rust
        // borrow of this array can be alive or change it meanwhile.
        if let Ok(&[x, y, z]) = unsafe { a.as_slice() } {
            return Ok(Vector3::new(x, y, z));
        }
    }
    let v: [f64; 3] = obj.extract().map_err(|_| PyValueError::new_err(format!("{what} must be three numbers")))?;
    Ok(Vector3::from(v))
}

/// The orientation `q_earth_sensor` [w, x, y, z] (NWU earth) of every sample, (N, 4) float64.
#[pyfunction]
#[pyo3(signature = (method, gyr_rad_s, acc_m_s2, mag_ut, rate_hz, params=None))]
fn estimate_orientation<'py>(
    py: Python<'py>,
    method: &str,
    gyr_rad_s: PyReadonlyArray2<'py, f64>,
    acc_m_s2: PyReadonlyArray2<'py, f64>,
    mag_ut: Option<PyReadonlyArray2<'py, f64>>,
    rate_hz: f64,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut est = estimator(method, params)?;
    let input = BatchInput {
        gyr_rad_s: rows(&gyr_rad_s, "gyr")?,
        acc_m_s2: rows(&acc_m_s2, "acc")?,
        mag_ut: mag_ut.as_ref().map(|m| rows(m, "mag")).transpose()?,
        dt_s: 1.0 / rate_hz,
    };
    let n = input.check(input.gyr_rad_s.len()).map_err(value_error)?;
    let out = PyArray2::<f64>::zeros(py, [n, 4], false);
    {
        let mut w = out.readwrite();
        let flat = w.as_slice_mut().expect("a new array is contiguous");
        // SAFETY: as in `rows`, for [f64; 4] over a new (n, 4) array.
        let q_out = unsafe { std::slice::from_raw_parts_mut(flat.as_mut_ptr().cast::<[f64; 4]>(), n) };
        est.update_batch(&input, q_out).map_err(value_error)?;
    }
    Ok(out)
}

/// The names of the orientation methods.
#[pyfunction]
fn orientation_methods() -> Vec<&'static str> {
    Method::ALL.iter().map(|m| m.name()).collect()
}

/// `[(name, default, doc), ...]` of a method's parameters.
#[pyfunction]
fn orientation_parameters(py: Python<'_>, method: &str) -> PyResult<Vec<(String, Py<PyAny>, String)>> {
    let method: Method = method.parse().map_err(value_error)?;
    method
        .parameters()
        .iter()
        .map(|p| {
            let default = match p.default {
                ParamValue::Number(x) => x.into_pyobject(py)?.into_any().unbind(),
                ParamValue::Flag(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
            };
            Ok((p.name.to_owned(), default, p.doc.to_owned()))
        })
        .collect()
}

/// One IMU's online orientation estimator: `update(gyr, acc, mag, dt)` per sample.
#[pyclass(name = "OrientationFilter", module = "hapsuit._core")]
pub struct PyOrientationFilter {
    est: Estimator,
    dt_s: Option<f64>,
}

#[pymethods]
impl PyOrientationFilter {
    #[new]
    // The live default: hapsuit's own filter (`Method::LIVE_DEFAULT`).
    #[pyo3(signature = (method = "hapsuit", rate_hz = None, **params))]
    fn new(method: &str, rate_hz: Option<f64>, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        if let Some(r) = rate_hz {
            if !(r > 0.0 && r.is_finite()) {
                return Err(PyValueError::new_err(format!("rate_hz must be positive and finite, got {r}")));
            }
        }
        Ok(Self { est: estimator(method, params)?, dt_s: rate_hz.map(|r| 1.0 / r) })
    }

    /// One sample: gyroscope [rad/s], accelerometer [m/s²], magnetometer [µT] or None, each three
    /// numbers in the sensor frame; `dt` [s] since the previous sample (default 1/rate_hz).
    #[pyo3(signature = (gyr, acc, mag = None, dt = None))]
    fn update(
        &mut self,
        gyr: &Bound<'_, PyAny>,
        acc: &Bound<'_, PyAny>,
        mag: Option<&Bound<'_, PyAny>>,
        dt: Option<f64>,
    ) -> PyResult<()> {
        let dt_s = match dt.or(self.dt_s) {
            Some(d) if d > 0.0 && d.is_finite() => d,
            Some(d) => return Err(PyValueError::new_err(format!("dt must be positive and finite, got {d}"))),
            None => return Err(PyValueError::new_err("dt is needed: this filter was made without rate_hz")),
        };
        let mag = mag.filter(|m| !m.is_none()).map(|m| vec3(m, "mag")).transpose()?;
        self.est.update(&vec3(gyr, "gyr")?, &vec3(acc, "acc")?, mag.as_ref(), dt_s);
        Ok(())
    }

    /// `q_earth_sensor` [w, x, y, z] (w ≥ 0), NWU earth frame.
    #[getter]
    fn quaternion<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &quat_to_wxyz(&self.est.orientation()))
    }

    #[getter]
    fn method(&self) -> &'static str {
        self.est.method().name()
    }

    /// Samples fed so far.
    #[getter]
    fn samples(&self) -> u64 {
        self.est.diagnostics().samples
    }

    /// Samples whose accelerometer reading had no direction (zero or not finite).
    #[getter]
    fn acc_rejected(&self) -> u64 {
        self.est.diagnostics().acc_rejected
    }

    /// Samples whose magnetometer reading was given but had no direction.
    #[getter]
    fn mag_rejected(&self) -> u64 {
        self.est.diagnostics().mag_rejected
    }

    /// The hard-iron offset estimate [µT] (sensor frame), or None without a calibration.
    #[getter]
    fn mag_offset_ut<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        let d = self.est.diagnostics();
        let offset = match (d.mag_cal, d.hapsuit) {
            (Some(c), _) => Some(c.offset_ut),
            (None, Some(h)) => h.hard_iron_offset_ut,
            _ => None,
        };
        offset.map(|o| PyArray1::from_slice(py, &o))
    }

    /// The calibration's state (c_x, c_y, c_z, k) covariance, 4×4, or None.
    #[getter]
    fn mag_cal_covariance<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.est.diagnostics().mag_cal.map(|c| {
            PyArray1::from_slice(py, c.covariance.as_flattened()).reshape([4, 4]).expect("16 values")
        })
    }

    /// The calibration has converged (its estimate is in use); False without a calibration.
    #[getter]
    fn mag_cal_converged(&self) -> bool {
        self.est.diagnostics().mag_cal.is_some_and(|c| c.converged)
    }

    /// The estimator's state (VQF's `getState`): a dict of plain fields, units in their names,
    /// tagged by `method`. A filter of the same method and parameters given it with `set_state`
    /// continues as this one would, to the bit.
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.est.state())
    }

    /// Continues from `state` (a `get_state` dict); one of another method, or with fields
    /// missing or unknown, is refused with a ValueError that names it.
    fn set_state(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let s: EstimatorState = from_py(state, "state")?;
        self.est.set_state(&s).map_err(value_error)
    }

    /// Back to the state it was built in (VQF's `resetState`), its parameters kept.
    fn reset(&mut self) {
        self.est.reset();
    }

    /// Everything above and the calibration's counters, as a dict.
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &DiagnosticsView::from(&self.est.diagnostics()))
    }
}

/// `OrientationFilter.diagnostics`: the core's [`Diagnostics`] with its arrays as `Vec`s (lists
/// in Python; serde writes arrays as tuples), the hapsuit filter's fields in the dict's order and
/// without `hard_iron_learned` (its `Serialize` is the state's, for `get_state`).
#[derive(Serialize)]
struct DiagnosticsView {
    samples: u64,
    acc_rejected: u64,
    mag_rejected: u64,
    mag_cal: Option<MagCalView>,
    hapsuit: Option<HapsuitView>,
}

#[derive(Serialize)]
struct MagCalView {
    offset_ut: Vec<f64>,
    field_strength_ut: f64,
    state: Vec<f64>,
    covariance: Vec<Vec<f64>>,
    converged: bool,
    updates: u64,
    skipped_slow: u64,
}

#[derive(Serialize)]
struct HapsuitView {
    rest_samples: u64,
    acc_saturated: u64,
    rotation_unknown: u64,
    recovering_samples: u64,
    recovering: bool,
    mag_disturbed: u64,
    mag_used: u64,
    hard_iron_relearnings: u64,
    last_at_rest: bool,
    last_acc_saturated: bool,
    last_mag_disturbed: bool,
    hard_iron_relearning: bool,
    hard_iron_offset_ut: Option<Vec<f64>>,
    field_strength_ut: f64,
    hard_iron_excitation: f64,
    gyr_bias_rad_s: Vec<f64>,
}

impl From<&Diagnostics> for DiagnosticsView {
    fn from(d: &Diagnostics) -> Self {
        Self {
            samples: d.samples,
            acc_rejected: d.acc_rejected,
            mag_rejected: d.mag_rejected,
            mag_cal: d.mag_cal.as_ref().map(|c| MagCalView {
                offset_ut: c.offset_ut.to_vec(),
                field_strength_ut: c.field_strength_ut,
                state: c.state.to_vec(),
                covariance: c.covariance.iter().map(|r| r.to_vec()).collect(),
                converged: c.converged,
                updates: c.updates,
                skipped_slow: c.skipped_slow,
            }),
            hapsuit: d.hapsuit.as_ref().map(|h| HapsuitView {
                rest_samples: h.rest_samples,
                acc_saturated: h.acc_saturated,
                rotation_unknown: h.rotation_unknown,
                recovering_samples: h.recovering_samples,
                recovering: h.recovering,
                mag_disturbed: h.mag_disturbed,
                mag_used: h.mag_used,
                hard_iron_relearnings: h.hard_iron_relearnings,
                last_at_rest: h.last_at_rest,
                last_acc_saturated: h.last_acc_saturated,
                last_mag_disturbed: h.last_mag_disturbed,
                hard_iron_relearning: h.hard_iron_relearning,
                hard_iron_offset_ut: h.hard_iron_offset_ut.map(|o| o.to_vec()),
                field_strength_ut: h.field_strength_ut,
                hard_iron_excitation: h.hard_iron_excitation,
                gyr_bias_rad_s: h.gyr_bias_rad_s.to_vec(),
            }),
        }
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(estimate_orientation, m)?)?;
    m.add_function(wrap_pyfunction!(orientation_methods, m)?)?;
    m.add_function(wrap_pyfunction!(orientation_parameters, m)?)?;
    m.add_class::<PyOrientationFilter>()?;
    Ok(())
}
