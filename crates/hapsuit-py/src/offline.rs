//! `hapsuit._core.teleop_offline`: offline teleoperation of the simulated Baxter
//! (`hapsuit_simsuit::offline::run`, the live pipeline's teleoperation step tick by tick), what
//! `hapsuit teleop SESSION --robot sim` runs; Python only resamples the session at the ticks.

use hapsuit_core::arm::Side;
use hapsuit_simsuit::offline::{self, ArmInput, ArmLog, POSTURE_GAIN, RATE_HZ};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::value_error;
use crate::haptics::{pinch_station, STATION_MAP_M, STATION_PERIOD_S};
use crate::sim_robot::PySimBaxter;
use crate::teleop::{build_teleop, human};

type ArmArrays<'py> = (PyReadonlyArray2<'py, f64>, PyReadonlyArray2<'py, f64>, Option<PyReadonlyArray1<'py, f64>>);

/// One side's (wrist_torso_m (N, 3), q_rad (N, 7), finger intent (N,) or None) as the run's input.
fn arm_input(side: &str, (wrist, q, intent): ArmArrays<'_>, ticks: usize) -> PyResult<ArmInput> {
    let (w, q) = (wrist.as_array(), q.as_array());
    if w.shape() != [ticks, 3] || q.shape() != [ticks, 7] {
        return Err(PyValueError::new_err(format!("{side}: wrist_m must be ({ticks}, 3) and q_rad ({ticks}, 7), got {:?} and {:?}", w.shape(), q.shape())));
    }
    let intent = intent.map(|x| x.as_array().to_vec());
    if intent.as_ref().is_some_and(|x| x.len() != ticks) {
        return Err(PyValueError::new_err(format!("{side}: the finger intent must have {ticks} values")));
    }
    Ok(ArmInput {
        wrist_torso_m: (0..ticks).map(|i| std::array::from_fn(|k| w[(i, k)])).collect(),
        q_rad: (0..ticks).map(|i| std::array::from_fn(|k| q[(i, k)])).collect(),
        finger_intent_m: intent,
    })
}

fn points<'py>(py: Python<'py>, rows: &[[f64; 3]]) -> Bound<'py, numpy::PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), 3), |(i, k)| rows[i][k]).into_pyarray(py)
}

fn log_to_py<'py>(py: Python<'py>, log: &ArmLog) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("target_m", points(py, &log.target_m))?;
    d.set_item("tip_m", points(py, &log.tip_m))?;
    d.set_item("finger_force_n", PyArray1::from_slice(py, &log.finger_force_n))?;
    d.set_item("grip_force_n", PyArray1::from_slice(py, &log.grip_force_n))?;
    d.set_item("limit_hits", log.limit_hits)?;
    d.set_item("bounded", log.bounded)?;
    d.set_item("rate_limited", log.rate_limited)?;
    Ok(d)
}

/// Teleoperates `sim` (a `SimBaxter`) for `ticks` ticks at `OFFLINE_TELEOP_RATE_HZ`: `arms`
/// `{side: (wrist_torso_m (N, 3), q_rad (N, 7) unwrapped, finger intent (N,) or None)}` at the
/// ticks, the operator's lengths [m]; `method` "damped" or "paper", `scale` robot metres per
/// operator metre (default the reach ratio); the pinch devices' coupling gains (refused unless
/// passive) and ramp. `progress(done, total)` after each tick. Returns {"arms": {side: {target_m,
/// tip_m (N, 3), finger_force_n, grip_force_n (N,), limit_hits, bounded, rate_limited}},
/// "safety_shortened", "clamped_commands"}.
#[pyfunction]
#[pyo3(signature = (sim, urdf_text, upperarm_length_m, forearm_length_m, hand_length_m, arms, ticks, k_h_n_per_m, b_h_n_s_per_m, f_max_n, ramp_time_s, method = "damped", scale = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn teleop_offline<'py>(
    py: Python<'py>,
    sim: &Bound<'py, PySimBaxter>,
    urdf_text: &str,
    upperarm_length_m: f64,
    forearm_length_m: f64,
    hand_length_m: f64,
    arms: &Bound<'py, PyDict>,
    ticks: usize,
    k_h_n_per_m: f64,
    b_h_n_s_per_m: f64,
    f_max_n: f64,
    ramp_time_s: f64,
    method: &str,
    scale: Option<f64>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let lengths = [upperarm_length_m, forearm_length_m, hand_length_m];
    let operator = human(lengths[0], lengths[1], lengths[2])?;
    let dt_s = 1.0 / RATE_HZ;
    let mut sim = sim.borrow_mut();
    let mut teleop = build_teleop(urdf_text, lengths, sim.sim.params.table_z_m, dt_s, method, Some(POSTURE_GAIN), scale)?;
    let mut inputs: [Option<ArmInput>; 2] = [None, None];
    let mut stations = [None, None];
    for (key, value) in arms.iter() {
        let side: String = key.extract()?;
        let k = Side::BOTH.iter().position(|s| s.name() == side).ok_or_else(|| PyValueError::new_err(format!("side must be 'left' or 'right', got {side:?}")))?;
        let input = arm_input(&side, value.extract()?, ticks)?;
        if let Some(x) = &input.finger_intent_m {
            let gains = [k_h_n_per_m, b_h_n_s_per_m, f_max_n];
            stations[k] = Some(pinch_station(gains, ramp_time_s, STATION_PERIOD_S, STATION_MAP_M, x[0])?);
        }
        inputs[k] = Some(input);
    }
    let mut callback_error = None;
    let run = offline::run(&mut sim.sim, &mut teleop, &operator, &inputs, &mut stations, ticks, dt_s, |done, total| {
        if let (Some(f), None) = (&progress, &callback_error) {
            callback_error = f.call1((done, total)).err();
        }
    })
    .map_err(value_error)?;
    if let Some(e) = callback_error {
        return Err(e);
    }
    let out = PyDict::new(py);
    let logs = PyDict::new(py);
    for (side, log) in Side::BOTH.iter().zip(&run.arms) {
        if let Some(log) = log {
            logs.set_item(side.name(), log_to_py(py, log)?)?;
        }
    }
    out.set_item("arms", logs)?;
    out.set_item("safety_shortened", run.safety_shortened)?;
    out.set_item("clamped_commands", run.clamped_commands)?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(teleop_offline, m)?)?;
    m.add("OFFLINE_TELEOP_RATE_HZ", RATE_HZ)?;
    Ok(())
}
