//! The arm pipeline's second half from orientations estimated elsewhere: the three-pose
//! calibration and the body solver of `hapsuit process`, fed with each sensor's q_earth_sensor
//! track from another estimator (the evaluation's reference peer, offline VQF), so that only the
//! orientation estimator differs between the two.

use hapsuit_core::arm::functional::GeometryMethod;
use hapsuit_core::arm::process::{calibrate_and_solve, CalibrationSource, ProcessParams, SensorResult};
use hapsuit_core::frames::quat_from_wxyz;
use hapsuit_core::orientation::Diagnostics;
use hapsuit_core::session::{parse_imu_csv, write_arms_csv, SessionMeta};
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arm::{arm_vectors_dict, calibration_dict, geometry_params};
use crate::errors::value_error;

/// `arms.csv` and the calibration from orientation tracks: `tracks` maps each sensor name of
/// `session.toml` to (t_us [N], q_earth_sensor [N×4, w x y z], NWU earth). `geometry` as in
/// `process` (`functional` needs the session's `imu_csv` bytes, whose accelerations it fits;
/// default `OFFLINE_DEFAULT_GEOMETRY` when they are given, else `poses`); `offline` may switch
/// `girdle` off.
#[pyfunction]
#[pyo3(signature = (session_toml, tracks, rate_hz=100.0, max_pose_misfit_deg=None, imu_csv=None, geometry=None, offline=None))]
#[allow(clippy::too_many_arguments)]
fn arms_from_orientations<'py>(
    py: Python<'py>,
    session_toml: &str,
    tracks: &Bound<'py, PyDict>,
    rate_hz: f64,
    max_pose_misfit_deg: Option<f64>,
    imu_csv: Option<&[u8]>,
    geometry: Option<&str>,
    offline: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(rate_hz > 0.0 && rate_hz <= 1000.0) {
        return Err(PyValueError::new_err(format!("rate_hz must be in (0, 1000], got {rate_hz}")));
    }
    let meta = SessionMeta::parse(session_toml).map_err(value_error)?;
    let mut sensors = Vec::with_capacity(meta.sensors.len());
    for info in &meta.sensors {
        let item = tracks.get_item(&info.name)?.ok_or_else(|| PyValueError::new_err(format!("tracks: no track for sensor '{}'", info.name)))?;
        let (t_us, q): (PyReadonlyArray1<i64>, PyReadonlyArray2<f64>) = item.extract()?;
        let t_us = t_us.as_slice()?.to_vec();
        let flat = q.as_slice().map_err(|_| PyValueError::new_err("q_earth_sensor must be C-contiguous float64"))?;
        if q.shape() != [t_us.len(), 4] {
            return Err(PyValueError::new_err(format!("sensor '{}': q_earth_sensor has shape {:?}, expected ({}, 4)", info.name, q.shape(), t_us.len())));
        }
        let q_earth_sensor = flat.chunks_exact(4).map(|c| quat_from_wxyz([c[0], c[1], c[2], c[3]])).collect();
        sensors.push(SensorResult {
            name: info.name.clone(),
            segment: info.segment,
            t_us,
            q_earth_sensor,
            saturated: Vec::new(),
            gyro_bias_rad_s: [0.0; 3],
            mag_fit: None,
            gyro_saturated: 0,
            accel_saturated: 0,
            diagnostics: Diagnostics::default(),
        });
    }
    let mut p = ProcessParams::default();
    p.solver.rate_hz = rate_hz;
    if let Some(m) = max_pose_misfit_deg {
        p.calibration.max_pose_misfit_deg = m;
    }
    geometry_params(&mut p, geometry, offline)?;
    if imu_csv.is_none() && geometry.is_none() {
        p.geometry = GeometryMethod::Poses;
    }
    let imu = match imu_csv {
        Some(bytes) => parse_imu_csv(bytes, &meta).map_err(value_error)?,
        None if p.geometry == GeometryMethod::Functional => {
            return Err(PyValueError::new_err("the functional geometry needs imu_csv (the accelerations it fits)"))
        }
        None => Vec::new(),
    };
    let out = py.detach(|| calibrate_and_solve(&meta, &imu, sensors, &p, CalibrationSource::Poses)).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("arms_csv", write_arms_csv(&out.rows, &[], &[]))?;
    d.set_item("calibration", calibration_dict(py, &out.calibration)?)?;
    d.set_item("arm_vectors", arm_vectors_dict(py, &out.arm_vectors)?)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(arms_from_orientations, m)?)?;
    Ok(())
}
