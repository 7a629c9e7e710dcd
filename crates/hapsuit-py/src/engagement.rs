//! `hapsuit._core.Engagement`: the live pipeline's safety state machine
//! (`hapsuit_runtime::pipeline::engagement`) on its own, for what drives a robot back end without
//! the live pipeline (a skill played by `hapsuit pbd run`): the operator's `engage`, `disengage`,
//! `toggle` of one arm, the emergency stop and its release in, per-arm holds and the robot
//! commands to carry out out, by the very rules the pipeline keeps.

use hapsuit_core::arm::Side;
use hapsuit_runtime::pipeline::engagement::{Action, Engagement, Event, Outcome};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::pipeline::command_side;

#[pyclass(name = "Engagement", module = "hapsuit._core")]
pub struct PyEngagement {
    state: Engagement,
}

fn side(name: &str) -> PyResult<Side> {
    Side::from_name(name).ok_or_else(|| PyValueError::new_err(format!("side must be 'left' or 'right', got {name:?}")))
}

/// `{"ok", "changed", "message", "actions"}`, each action `(kind, side)`: `("hold", side)`,
/// `("engage", side)`, `("estop", None)`, `("release_estop", None)`, in the order to carry out.
fn outcome<'py>(py: Python<'py>, o: Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("ok", o.ok)?;
    d.set_item("changed", o.changed)?;
    d.set_item("message", o.message)?;
    let actions = PyList::empty(py);
    for a in o.actions {
        let (kind, s) = match a {
            Action::Hold(s) => ("hold", Some(s.name())),
            Action::Engage(s) => ("engage", Some(s.name())),
            Action::EmergencyStop => ("estop", None),
            Action::ReleaseEmergencyStop => ("release_estop", None),
        };
        actions.append((kind, s))?;
    }
    d.set_item("actions", actions)?;
    Ok(d)
}

#[pymethods]
impl PyEngagement {
    /// Both arms disengaged and uncalibrated; `in_use`: (left, right), the arms driven.
    #[new]
    fn new(in_use: (bool, bool)) -> Self {
        Self { state: Engagement::new([in_use.0, in_use.1]) }
    }

    /// An operator command of spec/dashboard.md: `{"name": "estop" | "release_estop"}` or
    /// `{"name": "engage" | "disengage" | "toggle", "side": "left" | "right"}`.
    fn command<'py>(&mut self, py: Python<'py>, cmd: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
        let name: Option<String> = cmd.get_item("name")?.map(|v| v.extract()).transpose()?;
        let event = match name.as_deref() {
            Some("estop") => Ok(Event::EmergencyStop),
            Some("release_estop") => Ok(Event::ReleaseEmergencyStop),
            Some(n @ "engage") => command_side(n, cmd).map(Event::Engage),
            Some(n @ "disengage") => command_side(n, cmd).map(Event::Disengage),
            Some(n @ "toggle") => command_side(n, cmd).map(Event::Toggle),
            Some(other) => Err(format!("command {other:?} is not handled here: estop, release_estop, engage, disengage, toggle")),
            None => Err("a command needs a \"name\"".to_string()),
        };
        match event {
            Ok(e) => outcome(py, self.state.handle(e)),
            Err(message) => outcome(py, Outcome { ok: false, changed: false, message, actions: Vec::new() }),
        }
    }

    /// Whether `side` may be engaged as far as its calibration goes (for a driver with no suit,
    /// such as a skill, its arm is ready as soon as it is in use); the holds it calls for.
    fn set_calibrated<'py>(&mut self, py: Python<'py>, side_name: &str, calibrated: bool) -> PyResult<Bound<'py, PyDict>> {
        let s = side(side_name)?;
        let e = if calibrated { Event::CalibrationDone(s) } else { Event::CalibrationLost(s) };
        outcome(py, self.state.handle(e))
    }

    fn engaged(&self, side_name: &str) -> PyResult<bool> {
        Ok(self.state.engaged(side(side_name)?))
    }

    /// Why `side` holds (the dashboard's words), None while it is engaged.
    fn hold_reason(&self, side_name: &str) -> PyResult<Option<String>> {
        Ok(self.state.hold(side(side_name)?).map(|r| r.describe()))
    }

    #[getter]
    fn estop(&self) -> bool {
        self.state.estop()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEngagement>()
}
