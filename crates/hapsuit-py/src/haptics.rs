//! `hapsuit._core` haptics bindings: the coupling law, the passivity check, a simulated pinch
//! device with its 1 kHz loop, and the haptic evaluation of a run's samples.

use std::collections::BTreeMap;

use hapsuit_core::haptics::{coupling_force, evaluate, CouplingGains, DevicePort, EvalParams, FingerGripperMap, HapticParams, HapticRenderer, HapticTrace};
use hapsuit_sim::pinch::{PinchParams, SimPinch};
use hapsuit_sim::pinch_station::PinchStation;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::to_py;
use crate::errors::value_error;

/// Eq. (17) with gain scale and saturation [N], positive pushing the fingers apart.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn haptic_coupling_force(k_h_n_per_m: f64, b_h_n_s_per_m: f64, f_max_n: f64, gain_scale: f64, x_f_m: f64, v_f_m_s: f64, x_g_m: f64, v_g_m_s: f64) -> f64 {
    let gains = CouplingGains { k_h_n_per_m, b_h_n_s_per_m, f_max_n };
    coupling_force(&gains, gain_scale, x_f_m, v_f_m_s, x_g_m, v_g_m_s)
}

/// Raises ValueError unless b > K_h·T/2 + |B_h|.
#[pyfunction]
fn check_passivity(k_h_n_per_m: f64, b_h_n_s_per_m: f64, device_damping_n_s_per_m: f64, period_s: f64) -> PyResult<()> {
    let port = DevicePort { damping_n_s_per_m: device_damping_n_s_per_m, period_s };
    CouplingGains::new(k_h_n_per_m, b_h_n_s_per_m, f64::MAX, port).map(|_| ()).map_err(value_error)
}

/// The simulated pinch device's loop period [s] (1 kHz) unless told.
pub(crate) const STATION_PERIOD_S: f64 = 0.001;
/// Its finger→gripper map unless told (`FingerGripperMap::DEFAULT`): finger closed, open; gripper closed, open [m].
pub(crate) const STATION_MAP_M: [f64; 4] = [
    FingerGripperMap::DEFAULT.finger_closed_m,
    FingerGripperMap::DEFAULT.finger_open_m,
    FingerGripperMap::DEFAULT.gripper_closed_m,
    FingerGripperMap::DEFAULT.gripper_open_m,
];

/// A simulated pinch device of spec/pinch_device.toml with its loop: the coupling's `gains`
/// (K_h [N/m], B_h [N·s/m], F_max [N], the latter capped at the motor's largest), refused unless
/// passive on the device at `period_s`; the finger→gripper map `map_m` (finger closed, open,
/// gripper closed, open [m]); the finger starting at `x_f0_m`.
pub(crate) fn pinch_station(gains: [f64; 3], ramp_time_s: f64, period_s: f64, map_m: [f64; 4], x_f0_m: f64) -> PyResult<PinchStation> {
    let [k_h_n_per_m, b_h_n_s_per_m, f_max_n] = gains;
    let device = PinchParams::default();
    let port = DevicePort { damping_n_s_per_m: device.damping_n_s_per_m(), period_s };
    let f_max = f_max_n.min(device.max_force_n());
    let gains = CouplingGains::new(k_h_n_per_m, b_h_n_s_per_m, f_max, port).map_err(value_error)?;
    let map = FingerGripperMap::new(map_m[0], map_m[1], map_m[2], map_m[3]).map_err(value_error)?;
    let params = HapticParams::new(gains, period_s, ramp_time_s, map).map_err(value_error)?;
    Ok(PinchStation::new(SimPinch::new(device, x_f0_m), HapticRenderer::new(params)))
}

/// A simulated pinch device (300:1 micromotor, encoder, squeezing finger) with its haptic loop.
#[pyclass(name = "PinchStation", module = "hapsuit._core")]
pub struct PyPinchStation {
    station: PinchStation,
}

#[pymethods]
impl PyPinchStation {
    #[new]
    #[pyo3(signature = (k_h_n_per_m = CouplingGains::PAPER.k_h_n_per_m, b_h_n_s_per_m = CouplingGains::PAPER.b_h_n_s_per_m,
                        f_max_n = CouplingGains::PAPER.f_max_n, ramp_time_s = HapticParams::DEFAULT_RAMP_TIME_S, period_s = STATION_PERIOD_S,
                        finger_closed_m = FingerGripperMap::DEFAULT.finger_closed_m, finger_open_m = FingerGripperMap::DEFAULT.finger_open_m,
                        gripper_closed_m = FingerGripperMap::DEFAULT.gripper_closed_m, gripper_open_m = FingerGripperMap::DEFAULT.gripper_open_m,
                        x_f0_m = FingerGripperMap::DEFAULT.finger_open_m))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        k_h_n_per_m: f64,
        b_h_n_s_per_m: f64,
        f_max_n: f64,
        ramp_time_s: f64,
        period_s: f64,
        finger_closed_m: f64,
        finger_open_m: f64,
        gripper_closed_m: f64,
        gripper_open_m: f64,
        x_f0_m: f64,
    ) -> PyResult<Self> {
        Ok(Self { station: pinch_station([k_h_n_per_m, b_h_n_s_per_m, f_max_n], ramp_time_s, period_s, [finger_closed_m, finger_open_m, gripper_closed_m, gripper_open_m], x_f0_m)? })
    }

    /// The finger distance the operator is trying to hold [m].
    #[getter]
    fn get_intent_m(&self) -> f64 {
        self.station.device.intent_m
    }

    #[setter]
    fn set_intent_m(&mut self, x_m: f64) -> PyResult<()> {
        if !x_m.is_finite() {
            return Err(PyValueError::new_err(format!("intent_m must be finite, got {x_m}")));
        }
        self.station.device.intent_m = x_m;
        Ok(())
    }

    #[getter]
    fn x_f_m(&self) -> f64 {
        self.station.device.x_f_m
    }

    #[getter]
    fn energy_to_finger_j(&self) -> f64 {
        self.station.energy_to_finger_j
    }

    #[getter]
    fn encoder_resolution_m(&self) -> f64 {
        self.station.device.params.resolution_m()
    }

    /// Runs `ticks` periods with the gripper at `opening_m` moving at `opening_rate_m_s`; returns
    /// the last tick's output and the largest |force| of the run.
    fn run<'py>(&mut self, py: Python<'py>, ticks: usize, opening_m: f64, opening_rate_m_s: f64) -> PyResult<Bound<'py, PyDict>> {
        let mut max_abs = 0.0f64;
        let mut saturated = false;
        for _ in 0..ticks {
            let out = self.station.tick(opening_m, opening_rate_m_s);
            max_abs = max_abs.max(out.force_n.abs());
            saturated |= out.saturated;
        }
        let d = PyDict::new(py);
        if let Some(out) = self.station.last {
            d.set_item("force_n", out.force_n)?;
            d.set_item("gripper_reference_m", out.gripper_reference_m)?;
            d.set_item("gain_scale", out.gain_scale)?;
        }
        d.set_item("saturated", saturated)?;
        d.set_item("max_abs_force_n", max_abs)?;
        d.set_item("x_f_m", self.station.device.x_f_m)?;
        Ok(d)
    }
}

/// The haptic evaluation (`hapsuit_core::haptics::evaluate`) of one side's samples: per instant
/// t [s], the force rendered F [N], the finger distance x_f [m], the gripper's force estimate [N]
/// and the simulator's contact truth; the lag searched in [min_lag_s, max_lag_s]. A dict of the
/// measures.
#[pyfunction]
#[pyo3(signature = (t_s, force_n, x_f_m, gripper_force_n, contact, deadband_n = 0.2, settle_s = 0.1, min_lag_s = 0.0, max_lag_s = 0.5))]
#[allow(clippy::too_many_arguments)]
fn haptic_evaluate<'py>(
    py: Python<'py>,
    t_s: Vec<f64>,
    force_n: Vec<f64>,
    x_f_m: Vec<f64>,
    gripper_force_n: Vec<f64>,
    contact: Vec<bool>,
    deadband_n: f64,
    settle_s: f64,
    min_lag_s: f64,
    max_lag_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let trace = HapticTrace { t_s: &t_s, force_n: &force_n, x_f_m: &x_f_m, gripper_force_n: &gripper_force_n, contact: &contact };
    let params = EvalParams { deadband_n, settle_s, min_lag_s, max_lag_s, ..EvalParams::default() };
    let m = evaluate(&trace, &params).map_err(value_error)?;
    let d = to_py(py, &m)?.cast_into::<PyDict>()?;
    d.set_item("device_damping_n_s_per_m", params.device_damping_n_s_per_m)?;
    Ok(d)
}

/// The coupling's default gains and ramp (the paper's, `CouplingGains::PAPER`), the one source
/// Python's `HapticSettings` and the commands' options read them from.
fn haptic_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let g = CouplingGains::PAPER;
    let d = BTreeMap::from([
        ("k_h_n_per_m", g.k_h_n_per_m),
        ("b_h_n_s_per_m", g.b_h_n_s_per_m),
        ("f_max_n", g.f_max_n),
        ("ramp_time_s", HapticParams::DEFAULT_RAMP_TIME_S),
    ]);
    to_py(py, &d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("HAPTIC_DEFAULTS", haptic_defaults(m.py())?)?;
    m.add_function(wrap_pyfunction!(haptic_coupling_force, m)?)?;
    m.add_function(wrap_pyfunction!(haptic_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(check_passivity, m)?)?;
    m.add_class::<PyPinchStation>()?;
    Ok(())
}
