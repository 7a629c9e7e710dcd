//! Arm motion capture from Python: simulate a session, process one, evaluate against a truth,
//! and the arm model's forward kinematics and joint angles. Sessions go in and out as text (the
//! caller owns the files and writes them atomically); calibrations as plain dicts.

use hapsuit_core::arm::calibration::Calibration;
use hapsuit_core::arm::evaluation::{compare, error_stats as core_error_stats};
use hapsuit_core::arm::functional::{ArmVectors, GeometryMethod, GirdleModel};
use hapsuit_core::arm::girdle::GirdleRhythm;
use hapsuit_core::arm::process::{process_session, CalibrationSource, ProcessParams, SensorResult};
use hapsuit_core::arm::{joint_angles, Side};
use hapsuit_core::frames::{quat_from_wxyz, quat_to_wxyz};
use hapsuit_core::session::{CalibrationFile, CALIBRATION_FORMAT};
use hapsuit_core::orientation::{Method, Params};
use hapsuit_core::session::{parse_arms_csv, parse_imu_csv, write_arms_csv, SessionMeta};
use hapsuit_sim::imu::ErrorModel;
use hapsuit_sim::recording::{Recording, SimConfig};
use hapsuit_sim::subject::Scenario;
use nalgebra::Vector3;
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};
use serde::Serialize;

use crate::convert::{from_py, to_py, Keyed};
use crate::errors::value_error;

fn side_of(name: &str) -> PyResult<Side> {
    Side::from_name(name).ok_or_else(|| PyValueError::new_err(format!("side must be 'left' or 'right', got '{name}'")))
}

/// `simulate_session`'s dict: the session's texts and the clipped samples per sensor.
#[derive(Serialize)]
struct SimulatedSession<'a> {
    session_toml: String,
    imu_csv: String,
    truth_csv: String,
    saturated: Keyed<usize, &'a str>,
}

/// Simulates a session; returns a dict with the texts of `session.toml`, `imu.csv`, `truth.csv`
/// and the number of clipped samples per sensor.
#[pyfunction]
#[pyo3(signature = (scenario, seed, task_s=30.0, device="paper"))]
fn simulate_session<'py>(py: Python<'py>, scenario: &str, seed: u64, task_s: f64, device: &str) -> PyResult<Bound<'py, PyDict>> {
    let scenario: Scenario = scenario.parse().map_err(PyValueError::new_err)?;
    let errors = ErrorModel::by_name(device).ok_or_else(|| PyValueError::new_err(format!("unknown device settings '{device}' (expected paper or wide)")))?;
    if !(task_s > 0.0 && task_s.is_finite()) {
        return Err(PyValueError::new_err(format!("the task's duration must be positive, got {task_s} s")));
    }
    let rec = py.detach(|| Recording::simulate(&SimConfig { scenario, seed, task_s, errors }));
    let view = SimulatedSession {
        session_toml: rec.session_toml(),
        imu_csv: rec.imu_csv(),
        truth_csv: rec.truth_csv(),
        saturated: Keyed(rec.body.sensors.iter().zip(&rec.saturated).map(|(s, n)| (s.name.as_str(), *n)).collect()),
    };
    Ok(to_py(py, &view)?.cast_into::<PyDict>()?)
}

/// A calibration as a dict: spec/session.md's `calibration.json` (hapsuit-core's `CalibrationFile`):
/// format, heading_rad, mountings {segment: [w, x, y, z]} and residuals.
pub(crate) fn calibration_dict<'py>(py: Python<'py>, c: &Calibration) -> PyResult<Bound<'py, PyDict>> {
    Ok(to_py(py, &CalibrationFile::new(c))?.cast_into::<PyDict>()?)
}

/// A saved calibration from its dict (keys it does not know, such as `sensors` and `method`,
/// ignored); its residuals are not kept (spec/session.md: a saved calibration has none).
pub(crate) fn calibration_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Calibration> {
    let file: CalibrationFile = from_py(d.as_any(), "calibration")?;
    let mut c = file.to_calibration().map_err(|e| PyValueError::new_err(format!("calibration: {e}")))?;
    c.residuals.clear();
    Ok(c)
}

/// The method's offline settings with `params` over them.
fn orientation_params(method: Method, params: Option<&Bound<'_, PyDict>>) -> PyResult<Params> {
    let mut p = ProcessParams::new(method).orientation;
    if let Some(d) = params {
        for (k, v) in d.iter() {
            let name: String = k.extract()?;
            if v.is_instance_of::<PyBool>() {
                p.set(&name, v.extract::<bool>()?);
            } else {
                let x: f64 = v.extract().map_err(|_| PyValueError::new_err(format!("parameter '{name}': expected a number or a bool")))?;
                p.set(&name, x);
            }
        }
    }
    Ok(p)
}

/// The offline steps switched by name (`offline={"smooth": False}`), for ablations.
fn set_offline_steps(p: &mut ProcessParams, offline: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    for (k, v) in offline.into_iter().flat_map(|d| d.iter()) {
        let name: String = k.extract()?;
        let on: bool = v.extract().map_err(|_| PyValueError::new_err(format!("offline step '{name}': expected true or false")))?;
        match name.as_str() {
            "mag_whole_session" => p.mag_whole_session = on,
            "smooth" => p.smooth = on,
            "girdle" if !on => p.functional.girdle = GirdleModel::Fixed,
            "girdle_fit" if !on => p.functional.girdle = GirdleModel::Rhythm(GirdleRhythm::literature()),
            "stated_lengths" => p.functional.stated_lengths = on,
            "girdle" | "girdle_fit" => {}
            _ => return Err(PyValueError::new_err(format!("unknown offline step '{name}'; known: mag_whole_session, smooth, girdle, girdle_fit, stated_lengths"))),
        }
    }
    Ok(())
}

/// The arms' geometry by name (`poses` or `functional`; default `GeometryMethod::OFFLINE_DEFAULT`)
/// and the offline steps switched by name.
pub(crate) fn geometry_params(p: &mut ProcessParams, geometry: Option<&str>, offline: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    if let Some(g) = geometry {
        p.geometry = g.parse::<GeometryMethod>().map_err(PyValueError::new_err)?;
    }
    set_offline_steps(p, offline)
}

/// An arm's functional segment vectors; `girdle_gains` (elevation, protraction, retraction) only
/// when the shoulder centre moves.
#[derive(Serialize)]
struct ArmVectorsView {
    upperarm_sensor_m: Vec<f64>,
    forearm_sensor_m: Vec<f64>,
    residual_rms_m_s2: f64,
    windows: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    girdle_gains: Option<Vec<f64>>,
}

/// Each arm's functional segment vectors keyed by side.
fn arm_vectors_view(vectors: &[ArmVectors]) -> Keyed<ArmVectorsView> {
    Keyed(
        vectors
            .iter()
            .map(|v| {
                let view = ArmVectorsView {
                    upperarm_sensor_m: v.upperarm_sensor_m.as_slice().to_vec(),
                    forearm_sensor_m: v.forearm_sensor_m.as_slice().to_vec(),
                    residual_rms_m_s2: v.fit.residual_rms_m_s2,
                    windows: v.fit.windows,
                    girdle_gains: v.girdle.as_ref().map(|g| vec![g.elevation_per_rad, g.protraction_per_rad, g.retraction_per_rad]),
                };
                (v.side.name(), view)
            })
            .collect(),
    )
}

/// Each arm's functional segment vectors, for the report: {side: {upperarm_sensor_m,
/// forearm_sensor_m, residual_rms_m_s2, windows[, girdle_gains]}}.
pub(crate) fn arm_vectors_dict<'py>(py: Python<'py>, vectors: &[ArmVectors]) -> PyResult<Bound<'py, PyDict>> {
    Ok(to_py(py, &arm_vectors_view(vectors))?.cast_into::<PyDict>()?)
}

/// `process`'s dict but its `tracks` (numpy arrays, added after).
#[derive(Serialize)]
struct ProcessedView<'a> {
    arms_csv: String,
    rows: usize,
    timings: Timings,
    calibration: CalibrationFile,
    geometry: &'static str,
    arm_vectors: Keyed<ArmVectorsView>,
    sensors: Keyed<SensorView, &'a str>,
}

/// Wall-clock time of each stage [s].
#[derive(Serialize)]
struct Timings {
    parse_s: f64,
    process_s: f64,
    write_s: f64,
}

/// One sensor's diagnostics; the magnetometer's figures only when there is an offset (and a
/// whole-session fit), the filter's counts only for the hapsuit method.
#[derive(Serialize)]
struct SensorView {
    segment: String,
    samples: usize,
    gyro_bias_rad_s: Vec<f64>,
    gyro_saturated: usize,
    accel_saturated: usize,
    acc_rejected: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    mag_offset_ut: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mag_cal_converged: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mag_fit: Option<MagFitView>,
    #[serde(flatten)]
    filter: Option<FilterCounts>,
}

/// The whole-session hard-iron fit.
#[derive(Serialize)]
struct MagFitView {
    offset_ut: Vec<f64>,
    field_strength_ut: f64,
    rms_ut: f64,
    spread: f64,
    used: usize,
    trusted: bool,
}

/// The hapsuit filter's counts of samples.
#[derive(Serialize)]
struct FilterCounts {
    acc_saturated_filter: u64,
    mag_disturbed: u64,
    rotation_unknown: u64,
    recovering_samples: u64,
}

fn sensor_view(s: &SensorResult) -> SensorView {
    // The offset removed: the whole-session fit's when trusted, else the fit's (when there is
    // one) and the method's online one on top.
    let online = s.diagnostics.mag_cal.as_ref().map(|m| (m.offset_ut, m.converged)).or_else(|| {
        s.diagnostics.hapsuit.as_ref().and_then(|h| h.hard_iron_offset_ut.map(|o| (o, h.hard_iron_learned)))
    });
    let (mag_offset_ut, mag_cal_converged) = match (&s.mag_fit, online) {
        (Some(f), _) if f.trusted => (Some(f.offset_ut), Some(true)),
        (fit, Some((offset, converged))) => {
            let start = fit.as_ref().map(|f| f.offset_ut).unwrap_or_else(Vector3::zeros);
            (Some(start + Vector3::from(offset)), Some(converged))
        }
        _ => (None, None),
    };
    SensorView {
        segment: s.segment.name(),
        samples: s.t_us.len(),
        gyro_bias_rad_s: s.gyro_bias_rad_s.to_vec(),
        gyro_saturated: s.gyro_saturated,
        accel_saturated: s.accel_saturated,
        acc_rejected: s.diagnostics.acc_rejected,
        mag_offset_ut: mag_offset_ut.map(|o| o.as_slice().to_vec()),
        mag_cal_converged,
        mag_fit: s.mag_fit.as_ref().map(|f| MagFitView {
            offset_ut: f.offset_ut.as_slice().to_vec(),
            field_strength_ut: f.field_strength_ut,
            rms_ut: f.rms_ut,
            spread: f.spread,
            used: f.used,
            trusted: f.trusted,
        }),
        filter: s.diagnostics.hapsuit.as_ref().map(|h| FilterCounts {
            acc_saturated_filter: h.acc_saturated,
            mag_disturbed: h.mag_disturbed,
            rotation_unknown: h.rotation_unknown,
            recovering_samples: h.recovering_samples,
        }),
    }
}

/// Processes a session from the text of `session.toml` and the bytes of `imu.csv` with `method`
/// (default `OFFLINE_DEFAULT_METHOD`) and its offline settings under `params`. `calibration`
/// (a dict as returned) is used as it is, or re-done from the N-pose when `recalibrate_n` is set;
/// without it the session's poses calibrate. Returns `arms_csv`, `calibration`, per-sensor
/// `sensors` diagnostics and `tracks` (per sensor: t_us, q_earth_sensor (N, 4)). `offline`
/// switches the offline steps by name (`mag_whole_session`, `smooth`, `girdle`, `girdle_fit`,
/// `stated_lengths`; all on by default). `geometry`: how the arms' segment vectors are found,
/// `functional` (from the warm-up) or `poses` (the paper's). Errors name the file, line and field.
#[pyfunction]
#[pyo3(signature = (session_toml, imu_csv, method=None, params=None, rate_hz=100.0, calibration=None, recalibrate_n=false, max_pose_misfit_deg=None, offline=None, geometry=None))]
#[allow(clippy::too_many_arguments)]
fn process<'py>(
    py: Python<'py>,
    session_toml: &str,
    imu_csv: &[u8],
    method: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
    rate_hz: f64,
    calibration: Option<&Bound<'py, PyDict>>,
    recalibrate_n: bool,
    max_pose_misfit_deg: Option<f64>,
    offline: Option<&Bound<'py, PyDict>>,
    geometry: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(rate_hz > 0.0 && rate_hz <= 1000.0) {
        return Err(PyValueError::new_err(format!("rate_hz must be in (0, 1000], got {rate_hz}")));
    }
    let meta = SessionMeta::parse(session_toml).map_err(value_error)?;
    let method = method.map(str::parse::<Method>).transpose().map_err(value_error)?.unwrap_or(Method::OFFLINE_DEFAULT);
    let mut p = ProcessParams { orientation: orientation_params(method, params)?, ..ProcessParams::new(method) };
    p.solver.rate_hz = rate_hz;
    if let Some(m) = max_pose_misfit_deg {
        p.calibration.max_pose_misfit_deg = m;
    }
    geometry_params(&mut p, geometry, offline)?;
    let source = match (calibration.map(calibration_from_dict).transpose()?, recalibrate_n) {
        (None, false) => CalibrationSource::Poses,
        (None, true) => return Err(PyValueError::new_err("an N-pose re-calibration needs a saved calibration to keep the heading of")),
        (Some(c), false) => CalibrationSource::Saved(c),
        (Some(c), true) => CalibrationSource::NPose(c),
    };
    // Wall-clock time of each stage, for the benchmark (the core itself has no clock).
    let (out, arms_csv, timings) = py.detach(|| -> Result<_, String> {
        let t0 = std::time::Instant::now();
        let imu = parse_imu_csv(imu_csv, &meta).map_err(|e| e.to_string())?;
        let t1 = std::time::Instant::now();
        let out = process_session(&meta, &imu, &p, source).map_err(|e| e.to_string())?;
        let t2 = std::time::Instant::now();
        let text = write_arms_csv(&out.rows, &[], &[]);
        let t3 = std::time::Instant::now();
        Ok((out, text, [(t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64(), (t3 - t2).as_secs_f64()]))
    }).map_err(PyValueError::new_err)?;
    let view = ProcessedView {
        arms_csv,
        rows: out.rows.len(),
        timings: Timings { parse_s: timings[0], process_s: timings[1], write_s: timings[2] },
        calibration: CalibrationFile::new(&out.calibration),
        geometry: p.geometry.name(),
        arm_vectors: arm_vectors_view(&out.arm_vectors),
        sensors: Keyed(out.sensors.iter().map(|s| (s.name.as_str(), sensor_view(s))).collect()),
    };
    let d = to_py(py, &view)?.cast_into::<PyDict>()?;
    // Each sensor's orientation track (sample instants [µs], [w, x, y, z] sensor to earth), to
    // score against a truth of the boards' orientations; numpy arrays, so set here rather than in
    // the view.
    let tracks = PyDict::new(py);
    for s in &out.sensors {
        let q: Vec<Vec<f64>> = s.q_earth_sensor.iter().map(|q| quat_to_wxyz(q).to_vec()).collect();
        let q = PyArray2::from_vec2(py, &q).map_err(|e| PyValueError::new_err(e.to_string()))?;
        tracks.set_item(&s.name, (s.t_us.clone().into_pyarray(py), q))?;
    }
    d.set_item("tracks", tracks)?;
    Ok(d)
}

/// One arm's figures from `evaluate_arms`, the trace split into lists.
#[derive(Serialize)]
struct ArmAccuracyView {
    side: &'static str,
    samples: usize,
    wrist_rms_m: f64,
    wrist_p95_m: f64,
    wrist_max_m: f64,
    joint_rmse_rad: Vec<f64>,
    joint_samples: usize,
    t_us: Vec<i64>,
    wrist_reference_m: Vec<Vec<f64>>,
    wrist_estimate_m: Vec<Vec<f64>>,
}

/// Compares an `arms.csv` with a reference over [start_us, end_us]: per arm a dict of wrist RMS,
/// p95, max [m], joint RMSE [rad] and the wrist traces (t_us, reference, estimate).
#[pyfunction]
fn evaluate_arms<'py>(py: Python<'py>, estimate_csv: &[u8], reference_csv: &[u8], start_us: i64, end_us: i64) -> PyResult<Bound<'py, PyAny>> {
    let est = parse_arms_csv(estimate_csv, "arms.csv").map_err(value_error)?;
    let reference = parse_arms_csv(reference_csv, "truth.csv").map_err(value_error)?;
    let views: Vec<ArmAccuracyView> = compare(&est, &reference, start_us, end_us)
        .iter()
        .map(|a| ArmAccuracyView {
            side: a.side.name(),
            samples: a.samples,
            wrist_rms_m: a.wrist_rms_m,
            wrist_p95_m: a.wrist_p95_m,
            wrist_max_m: a.wrist_max_m,
            joint_rmse_rad: a.joint_rmse_rad.to_vec(),
            joint_samples: a.joint_samples,
            t_us: a.trace.iter().map(|t| t.0).collect(),
            wrist_reference_m: a.trace.iter().map(|t| t.1.to_vec()).collect(),
            wrist_estimate_m: a.trace.iter().map(|t| t.2.to_vec()).collect(),
        })
        .collect();
    to_py(py, &views)
}

/// The summary of an error series (`hapsuit_core::arm::evaluation::error_stats`, the figures
/// `evaluate_arms` gives): a dict of samples, rms, median, p95 (nearest rank) and max in the
/// errors' unit, or None for no errors.
#[pyfunction]
fn error_stats<'py>(py: Python<'py>, errors: Vec<f64>) -> PyResult<Option<Bound<'py, PyAny>>> {
    core_error_stats(&errors).map(|s| to_py(py, &s)).transpose()
}

/// The phases of a `session.toml` text: [(name, start_us, end_us)], checked as processing does.
#[pyfunction]
fn session_phases(session_toml: &str) -> PyResult<Vec<(String, i64, i64)>> {
    let meta = SessionMeta::parse(session_toml).map_err(value_error)?;
    Ok(meta.phases.into_iter().map(|p| (p.name, p.start_us, p.end_us)).collect())
}

/// Forward kinematics of the arm model: (wrist centre, hand point) relative to the shoulder in
/// the torso frame [m], and each segment's orientation in the torso frame [w, x, y, z]
/// (upper arm, forearm, hand), for joint angles q [rad].
#[pyfunction]
#[pyo3(signature = (q_rad, side, upperarm_length_m, forearm_length_m, hand_length_m=0.18))]
#[allow(clippy::type_complexity)]
fn arm_forward_kinematics(q_rad: [f64; 7], side: &str, upperarm_length_m: f64, forearm_length_m: f64, hand_length_m: f64) -> PyResult<([f64; 3], [f64; 3], Vec<[f64; 4]>)> {
    let arm = hapsuit_core::arm::ArmModel { side: side_of(side)?, upperarm_length_m, forearm_length_m, hand_length_m, shoulder_width_m: 0.0 };
    let segs = hapsuit_core::arm::segment::Link::ALL.iter().map(|l| quat_to_wxyz(&arm.q_torso_segment(*l, &q_rad))).collect();
    Ok((arm.wrist_torso_m(&q_rad).into(), arm.hand_point_torso_m(&q_rad).into(), segs))
}

/// A calibration pose's joint angles [rad] on `side` (SPEC.md: N all 0; T θ1 = ±π/2; F θ3 = π/2).
#[pyfunction]
fn arm_pose_joint_angles(pose: &str, side: &str) -> PyResult<[f64; 7]> {
    let pose = hapsuit_core::arm::Pose::ALL.into_iter().find(|p| p.name() == pose)
        .ok_or_else(|| PyValueError::new_err(format!("pose must be N, T or F, got '{pose}'")))?;
    Ok(pose.joint_angles(side_of(side)?))
}

/// Closed-form joint angles [rad] from the upper arm's, forearm's and hand's orientations in the
/// torso frame [w, x, y, z].
#[pyfunction]
fn arm_joint_angles(q_torso_upperarm: [f64; 4], q_torso_forearm: [f64; 4], q_torso_hand: [f64; 4]) -> [f64; 7] {
    joint_angles(&quat_from_wxyz(q_torso_upperarm), &quat_from_wxyz(q_torso_forearm), &quat_from_wxyz(q_torso_hand))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate_session, m)?)?;
    m.add_function(wrap_pyfunction!(process, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_arms, m)?)?;
    m.add_function(wrap_pyfunction!(error_stats, m)?)?;
    m.add_function(wrap_pyfunction!(session_phases, m)?)?;
    m.add_function(wrap_pyfunction!(arm_forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(arm_joint_angles, m)?)?;
    m.add_function(wrap_pyfunction!(arm_pose_joint_angles, m)?)?;
    m.add("CALIBRATION_FORMAT", CALIBRATION_FORMAT)?;
    m.add("OFFLINE_DEFAULT_METHOD", Method::OFFLINE_DEFAULT.name())?;
    m.add("OFFLINE_DEFAULT_GEOMETRY", GeometryMethod::OFFLINE_DEFAULT.name())?;
    Ok(())
}
