//! A Python robot back end (any object with the methods of `hapsuit.robots.base.RobotBackend`,
//! e.g. `hapsuit.robots.baxter.BaxterBackend`) behind the runtime's [`RobotBackend`] trait, so the
//! live pipeline drives it like the simulated Baxter. Every call takes the GIL for its duration
//! only; a Python exception becomes a [`BackendError::Failed`] carrying the exception's type and
//! message. The sides and joint names are read once, at construction. The object's own methods must
//! not block (BaxterBackend's only queue targets and copy the newest state), since the pipeline's
//! tick waits for them.

use hapsuit_runtime::backend::{side_from_name, ArmState, BackendError, RobotBackend, RobotState, Side};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The methods a Python back end must have (`hapsuit.robots.base.RobotBackend`'s abstract ones).
const REQUIRED: [&str; 6] = ["sides", "joint_names", "read_state", "command_joints", "command_gripper", "hold"];

pub struct PyBackend {
    obj: Py<PyAny>,
    sides: Vec<Side>,
    /// Indexed by `Side::index`-like order: left, right.
    joint_names: [Option<Vec<String>>; 2],
    /// Whether the object moves a simulated world on (`advance(dt_s)`, as `SimRobot`).
    has_advance: bool,
    /// Whether it has a stop of its own and its release (`estop()`, `release_estop()`,
    /// `hapsuit.robots.base.RobotBackend`'s); without, the trait's defaults.
    has_estop: bool,
    has_release_estop: bool,
    /// Whether it knows a simulated world's objects (`objects()`, as `MujocoRobot`).
    has_objects: bool,
    /// Whether its gripper takes a holding force (`command_gripper_holding(side, opening_m,
    /// holding_force_n)`, `hapsuit.robots.base.RobotBackend`'s); without, the opening alone.
    has_holding: bool,
    /// Whether it knows a simulated gripper's contact truth (`gripper_contact_truth_n(side)`, as
    /// `MujocoRobot`): recorded beside the run for `hapsuit eval haptics`, never controlled by.
    has_contact_truth: bool,
}

fn slot(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

/// A Python exception as a back-end error: `TypeName: message`.
fn failed(py: Python<'_>, e: PyErr) -> BackendError {
    let name = e.get_type(py).name().map(|n| n.to_string()).unwrap_or_else(|_| "Exception".into());
    BackendError::Failed(format!("{name}: {}", e.value(py)))
}

/// A float vector from a numpy array or any sequence of numbers.
fn floats(v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    match v.extract::<PyReadonlyArray1<'_, f64>>() {
        Ok(a) => Ok(a.as_array().to_vec()),
        Err(_) => v.extract::<Vec<f64>>(),
    }
}

fn arm_from_py(a: &Bound<'_, PyAny>, out: &mut ArmState) -> PyResult<()> {
    out.q_rad.clear();
    out.q_rad.extend(floats(&a.getattr("q_rad")?)?);
    out.dq_rad_s.clear();
    out.dq_rad_s.extend(floats(&a.getattr("dq_rad_s")?)?);
    out.gripper_opening_m = a.getattr("gripper_opening_m")?.extract()?;
    out.gripper_force_n = a.getattr("gripper_force_n")?.extract()?;
    out.enabled = match a.getattr("enabled") {
        Ok(e) => e.is_truthy()?,
        Err(_) => true,
    };
    Ok(())
}

impl PyBackend {
    /// Wraps `obj`; a clear `TypeError` if it lacks a back end's methods, the object's own
    /// exception if `sides()` or `joint_names()` fail.
    pub fn new(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let missing: Vec<&str> = REQUIRED.into_iter().filter(|m| !obj.hasattr(*m).unwrap_or(false)).collect();
        if !missing.is_empty() {
            let ty = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "robot: a {ty} is not a robot back end (hapsuit.robots.base.RobotBackend): it lacks {}",
                missing.join(", ")
            )));
        }
        let mut sides = Vec::new();
        let mut joint_names = [None, None];
        for name in obj.call_method0("sides")?.extract::<Vec<String>>()? {
            let side = side_from_name(&name).map_err(crate::errors::value_error)?;
            joint_names[slot(side)] = Some(obj.call_method1("joint_names", (name.as_str(),))?.extract::<Vec<String>>()?);
            sides.push(side);
        }
        Ok(Self {
            has_advance: obj.hasattr("advance")?,
            has_estop: obj.hasattr("estop")?,
            has_release_estop: obj.hasattr("release_estop")?,
            has_objects: obj.hasattr("objects")?,
            has_holding: obj.hasattr("command_gripper_holding")?,
            has_contact_truth: obj.hasattr("gripper_contact_truth_n")?,
            obj: obj.clone().unbind(),
            sides,
            joint_names,
        })
    }

    /// `obj.name()`, its exception as the error.
    fn call0(&self, name: &str) -> Result<(), BackendError> {
        Python::attach(|py| self.obj.bind(py).call_method0(name).map(drop).map_err(|e| failed(py, e)))
    }

    fn check(&self, side: Side) -> Result<(), BackendError> {
        if self.sides.contains(&side) {
            Ok(())
        } else {
            Err(BackendError::NoSuchArm(side))
        }
    }
}

impl RobotBackend for PyBackend {
    fn sides(&self) -> Vec<Side> {
        self.sides.clone()
    }

    fn joint_names(&self, side: Side) -> Result<Vec<String>, BackendError> {
        self.joint_names[slot(side)].clone().ok_or(BackendError::NoSuchArm(side))
    }

    fn read_state(&mut self) -> Result<RobotState, BackendError> {
        Python::attach(|py| {
            let s = self.obj.bind(py).call_method0("read_state").map_err(|e| failed(py, e))?;
            let read = || -> PyResult<RobotState> {
                let t_us: i64 = s.getattr("t_us")?.extract()?;
                let arms_py = s.getattr("arms")?;
                let arms_py = arms_py.cast::<PyDict>()?;
                let mut arms = Vec::new();
                for &side in &self.sides {
                    if let Some(a) = arms_py.get_item(side.name())? {
                        let mut arm = ArmState { q_rad: vec![], dq_rad_s: vec![], gripper_opening_m: 0.0, gripper_force_n: 0.0, enabled: false };
                        arm_from_py(&a, &mut arm)?;
                        arms.push((side, arm));
                    }
                }
                Ok(RobotState { t_us, arms })
            };
            read().map_err(|e| failed(py, e))
        })
    }

    /// One `read_state()` call, this arm's part copied into `out`'s buffers.
    fn arm_state_into(&mut self, side: Side, out: &mut ArmState) -> Result<(), BackendError> {
        self.check(side)?;
        Python::attach(|py| {
            let s = self.obj.bind(py).call_method0("read_state").map_err(|e| failed(py, e))?;
            let mut read = || -> PyResult<bool> {
                match s.getattr("arms")?.cast::<PyDict>()?.get_item(side.name())? {
                    Some(a) => arm_from_py(&a, out).map(|_| true),
                    None => Ok(false),
                }
            };
            match read() {
                Ok(true) => Ok(()),
                Ok(false) => Err(BackendError::NoSuchArm(side)),
                Err(e) => Err(failed(py, e)),
            }
        })
    }

    fn command_joints(&mut self, side: Side, q_rad: &[f64]) -> Result<(), BackendError> {
        self.check(side)?;
        Python::attach(|py| {
            let q = PyArray1::from_slice(py, q_rad);
            self.obj.bind(py).call_method1("command_joints", (side.name(), q)).map(drop).map_err(|e| failed(py, e))
        })
    }

    fn command_gripper(&mut self, side: Side, opening_m: f64) -> Result<(), BackendError> {
        self.check(side)?;
        Python::attach(|py| self.obj.bind(py).call_method1("command_gripper", (side.name(), opening_m)).map(drop).map_err(|e| failed(py, e)))
    }

    /// The object's `command_gripper_holding(side, opening_m, holding_force_n)` (MuJoCo: the
    /// fingers' force limit; Baxter: the gripper's moving and holding force), else its
    /// `command_gripper`.
    fn command_gripper_holding(&mut self, side: Side, opening_m: f64, holding_force_n: f64) -> Result<(), BackendError> {
        if !self.has_holding {
            return self.command_gripper(side, opening_m);
        }
        self.check(side)?;
        Python::attach(|py| {
            self.obj.bind(py).call_method1("command_gripper_holding", (side.name(), opening_m, holding_force_n)).map(drop).map_err(|e| failed(py, e))
        })
    }

    fn hold(&mut self, side: Option<Side>) -> Result<(), BackendError> {
        if let Some(s) = side {
            self.check(s)?;
        }
        Python::attach(|py| self.obj.bind(py).call_method1("hold", (side.map(|s| s.name()),)).map(drop).map_err(|e| failed(py, e)))
    }

    /// The object's `estop()` (Baxter: `/robot/set_super_stop`).
    fn estop(&mut self) -> Result<(), BackendError> {
        if self.has_estop {
            self.call0("estop")
        } else {
            self.hold(None)
        }
    }

    /// The object's `release_estop()` (Baxter: reset the stop, enable).
    fn release_estop(&mut self) -> Result<(), BackendError> {
        if self.has_release_estop {
            self.call0("release_estop")
        } else {
            Ok(())
        }
    }

    /// The object's `objects()`: (name, position [m, base frame], the holding arm's side name or
    /// None) each; a malformed answer is printed and counts as none (the trait cannot fail).
    fn objects(&self) -> Vec<(String, [f64; 3], Option<Side>)> {
        if !self.has_objects {
            return Vec::new();
        }
        Python::attach(|py| {
            let got = self.obj.bind(py).call_method0("objects").and_then(|o| o.extract::<Vec<(String, [f64; 3], Option<String>)>>());
            match got {
                Ok(list) => list.into_iter().map(|(name, p, held)| (name, p, held.as_deref().and_then(Side::from_name))).collect(),
                Err(e) => {
                    e.print(py);
                    Vec::new()
                }
            }
        })
    }

    /// The object's `gripper_contact_truth_n(side)`: a simulated world's true push of the object
    /// on the fingers [N]; a malformed answer is printed and counts as none.
    fn gripper_contact_truth_n(&self, side: Side) -> Option<f64> {
        if !self.has_contact_truth || !self.sides.contains(&side) {
            return None;
        }
        Python::attach(|py| match self.obj.bind(py).call_method1("gripper_contact_truth_n", (side.name(),)).and_then(|f| f.extract::<f64>()) {
            Ok(f) => Some(f),
            Err(e) => {
                e.print(py);
                None
            }
        })
    }

    fn advance(&mut self, dt_s: f64) {
        if self.has_advance {
            // A simulated world's step: the trait's `advance` cannot fail, so a Python error is printed.
            Python::attach(|py| {
                if let Err(e) = self.obj.bind(py).call_method1("advance", (dt_s,)) {
                    e.print(py);
                }
            });
        }
    }
}
