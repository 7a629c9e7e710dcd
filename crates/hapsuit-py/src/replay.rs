//! `hapsuit._core.replay_recording` and `export_recording`: hapsuit-runtime's replay and export of
//! a live run's MCAP recording (`hapsuit replay`, `hapsuit export`), results as plain dicts; and
//! `record_stepped_run`, the simulated subject played into an in-process pipeline on a stepped
//! clock (hapsuit-simsuit's `stepped`), which makes such recordings quickly and reproducibly.

use std::collections::BTreeMap;
use std::path::PathBuf;

use hapsuit_core::orientation::Method;
use hapsuit_proto::SuitKey;
use hapsuit_runtime::replay::{export, replay, KindDiff, ReplayOptions};
use hapsuit_sim::subject::Scenario;
use hapsuit_simsuit::stepped::{run_stepped, SteppedRun};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;

use crate::convert::{to_py, Keyed};
use crate::errors::value_error;

/// Replays the recording at `path` with the suit's 32-byte `key` into the new recording `out`;
/// `method`: None for the recorded one; `progress(done, total)` is called as it goes. Returns the
/// report: methods, counts, whether the recording was complete (and what a cut-short one lost),
/// and per kind of estimate (`sensor_quaternions`, `joint_angles_rad`, `wrist_positions_m`,
/// `robot_commands_rad`) the matched and unmatched counts and the largest and RMS difference.
#[pyfunction]
#[pyo3(signature = (path, key, out, method = None, progress = None))]
fn replay_recording<'py>(
    py: Python<'py>,
    path: PathBuf,
    key: &[u8],
    out: PathBuf,
    method: Option<&str>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let key = suit_key(key)?;
    let method = method.map(|m| m.parse()).transpose().map_err(|e| PyValueError::new_err(format!("method: {e}")))?;
    let mut callback_error = None;
    let mut report_progress = |done: u64, total: u64| {
        if let (Some(cb), None) = (&progress, &callback_error) {
            if let Err(e) = cb.call1((done, total)) {
                callback_error = Some(e);
            }
        }
    };
    let r = replay(&path, key, &ReplayOptions { method, out }, &mut report_progress).map_err(value_error)?;
    if let Some(e) = callback_error {
        return Err(e);
    }
    let view = ReplayView {
        out: None,
        recorded_method: r.recorded_method.name(),
        method: r.method.name(),
        complete: r.complete,
        note: r.note.as_deref(),
        datagrams: r.datagrams,
        ticks: r.ticks,
        params_warning: r.params_warning.as_deref(),
        max_abs: r.comparison.max_abs(),
        kinds: Keyed(r.comparison.kinds.iter().map(|(kind, k)| (kind.name(), k)).collect()),
    };
    let d = to_py(py, &view)?.cast_into::<PyDict>()?;
    d.set_item("out", &r.out)?;
    Ok(d)
}

/// `replay_recording`'s report. `out` is written in its place as a `pathlib.Path` after the
/// conversion (serde has only strings for paths).
#[derive(Serialize)]
struct ReplayView<'a> {
    out: Option<()>,
    recorded_method: &'static str,
    method: &'static str,
    complete: bool,
    note: Option<&'a str>,
    datagrams: u64,
    ticks: u64,
    params_warning: Option<&'a str>,
    max_abs: f64,
    kinds: Keyed<&'a KindDiff>,
}

/// The files of a `hapsuit-session/1` folder made from the recording at `path` (no key needed):
/// `files` {name: text} (`session.toml`, `imu.csv`, `arms.csv`, and `calibration.json` when the
/// live calibration succeeded), `samples` {sensor: count}, `arm_rows`, `phases` [(name, start_us,
/// end_us)], `complete`.
#[pyfunction]
fn export_recording<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let e = export(&path).map_err(value_error)?;
    let mut files = vec![("session.toml", &e.session_toml), ("imu.csv", &e.imu_csv), ("arms.csv", &e.arms_csv)];
    if let Some(c) = &e.calibration_json {
        files.push(("calibration.json", c));
    }
    let view = ExportView {
        files: Keyed(files),
        samples: e.samples.iter().map(|(s, n)| (s.as_str(), *n)).collect(),
        arm_rows: e.arm_rows,
        phases: e.phases.iter().map(|p| (p.name.as_str(), p.start_us, p.end_us)).collect(),
        complete: e.complete,
    };
    to_py(py, &view)
}

/// `export_recording`'s answer.
#[derive(Serialize)]
struct ExportView<'a> {
    files: Keyed<&'a String>,
    samples: BTreeMap<&'a str, usize>,
    arm_rows: usize,
    phases: Vec<(&'a str, i64, i64)>,
    complete: bool,
}

fn suit_key(key: &[u8]) -> PyResult<SuitKey> {
    let key: [u8; 32] = key.try_into().map_err(|_| PyValueError::new_err(format!("the suit key must be 32 bytes, got {}", key.len())))?;
    Ok(SuitKey::from_bytes(key))
}

/// Plays the simulated subject (`seed`, `scenario`, `task_s` of task after the calibration
/// protocol) into an in-process pipeline on a stepped clock, recording to `path` (`NAME.mcap`);
/// `on_tick(tick, ticks)` after each tick. Returns `ticks`, `calibrated_at_s`, `commanded_ticks`
/// (per arm) and `recording` (the finished file).
#[pyfunction]
#[pyo3(signature = (path, key, urdf_text, seed = 5, scenario = "reach", task_s = 12.0, method = "hapsuit", on_tick = None))]
#[allow(clippy::too_many_arguments)]
fn record_stepped_run<'py>(
    py: Python<'py>,
    path: PathBuf,
    key: &[u8],
    urdf_text: String,
    seed: u64,
    scenario: &str,
    task_s: f64,
    method: &str,
    on_tick: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario: Scenario = scenario.parse().map_err(PyValueError::new_err)?;
    let method: Method = method.parse().map_err(|e| PyValueError::new_err(format!("method: {e}")))?;
    if !(task_s.is_finite() && task_s > 0.0) {
        return Err(PyValueError::new_err(format!("task_s: expected a number > 0, got {task_s}")));
    }
    let run = SteppedRun { seed, scenario, task_s, method, key: suit_key(key)?, urdf_text, record: Some(path), commands: vec![], max_pose_misfit_deg: None };
    let mut callback_error = None;
    let mut tick = |done: u64, total: u64| {
        if let (Some(cb), None) = (&on_tick, &callback_error) {
            if let Err(e) = cb.call1((done, total)) {
                callback_error = Some(e);
            }
        }
    };
    let r = run_stepped(&run, &mut tick).map_err(PyValueError::new_err)?;
    if let Some(e) = callback_error {
        return Err(e);
    }
    let view = SteppedView { ticks: r.ticks, calibrated_at_s: r.calibrated_at_s, commanded_ticks: r.commanded_ticks.to_vec(), recording: None };
    let d = to_py(py, &view)?.cast_into::<PyDict>()?;
    d.set_item("recording", r.recording)?;
    Ok(d)
}

/// `record_stepped_run`'s answer (`commanded_ticks` a list, as a `Vec`: serde writes arrays as
/// tuples); `recording` is written in its place as a `pathlib.Path` after the conversion.
#[derive(Serialize)]
struct SteppedView {
    ticks: u64,
    calibrated_at_s: Option<f64>,
    commanded_ticks: Vec<u64>,
    recording: Option<()>,
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(record_stepped_run, m)?)?;
    m.add_function(wrap_pyfunction!(replay_recording, m)?)?;
    m.add_function(wrap_pyfunction!(export_recording, m)?)
}
