//! `hapsuit._core.replay_recording` and `export_recording`: hapsuit-runtime's replay and export of
//! a live run's MCAP recording (`hapsuit replay`, `hapsuit export`), results as plain dicts; and
//! `record_stepped_run`, the simulated subject played into an in-process pipeline on a stepped
//! clock (hapsuit-simsuit's `stepped`), which makes such recordings quickly and reproducibly.

use std::path::PathBuf;

use hapsuit_core::orientation::Method;
use hapsuit_proto::SuitKey;
use hapsuit_runtime::replay::{export, replay, ReplayOptions};
use hapsuit_sim::subject::Scenario;
use hapsuit_simsuit::stepped::{run_stepped, SteppedRun};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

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
    let d = PyDict::new(py);
    d.set_item("out", &r.out)?;
    d.set_item("recorded_method", r.recorded_method.name())?;
    d.set_item("method", r.method.name())?;
    d.set_item("complete", r.complete)?;
    d.set_item("note", &r.note)?;
    d.set_item("datagrams", r.datagrams)?;
    d.set_item("ticks", r.ticks)?;
    d.set_item("params_warning", &r.params_warning)?;
    d.set_item("max_abs", r.comparison.max_abs())?;
    let kinds = PyDict::new(py);
    for (kind, k) in &r.comparison.kinds {
        let e = PyDict::new(py);
        e.set_item("matched", k.matched)?;
        e.set_item("only_recorded", k.only_recorded)?;
        e.set_item("only_replayed", k.only_replayed)?;
        e.set_item("max_abs", k.max_abs)?;
        e.set_item("rms", k.rms)?;
        e.set_item("max_angle_deg", k.max_angle_deg)?;
        kinds.set_item(kind.name(), e)?;
    }
    d.set_item("kinds", kinds)?;
    Ok(d)
}

/// The files of a `hapsuit-session/1` folder made from the recording at `path` (no key needed):
/// `files` {name: text} (`session.toml`, `imu.csv`, `arms.csv`, and `calibration.json` when the
/// live calibration succeeded), `samples` {sensor: count}, `arm_rows`, `phases` [(name, start_us,
/// end_us)], `complete`.
#[pyfunction]
fn export_recording<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let e = export(&path).map_err(value_error)?;
    let d = PyDict::new(py);
    let files = PyDict::new(py);
    files.set_item("session.toml", &e.session_toml)?;
    files.set_item("imu.csv", &e.imu_csv)?;
    files.set_item("arms.csv", &e.arms_csv)?;
    if let Some(c) = &e.calibration_json {
        files.set_item("calibration.json", c)?;
    }
    d.set_item("files", files)?;
    d.set_item("samples", e.samples.iter().cloned().collect::<std::collections::BTreeMap<_, _>>())?;
    d.set_item("arm_rows", e.arm_rows)?;
    d.set_item("phases", e.phases.iter().map(|p| (p.name.clone(), p.start_us, p.end_us)).collect::<Vec<_>>())?;
    d.set_item("complete", e.complete)?;
    Ok(d)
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
    let run = SteppedRun { seed, scenario, task_s, method, key: suit_key(key)?, urdf_text, record: Some(path) };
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
    let d = PyDict::new(py);
    d.set_item("ticks", r.ticks)?;
    d.set_item("calibrated_at_s", r.calibrated_at_s)?;
    d.set_item("commanded_ticks", r.commanded_ticks)?;
    d.set_item("recording", r.recording)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(record_stepped_run, m)?)?;
    m.add_function(wrap_pyfunction!(replay_recording, m)?)?;
    m.add_function(wrap_pyfunction!(export_recording, m)?)
}
