//! `hapsuit._core` simulated Baxter: arms, grippers, objects (wrapped by
//! `hapsuit.robots.sim.SimRobot`, the RobotBackend).

use std::collections::BTreeMap;

use hapsuit_sim::gripper::GripperParams;
use hapsuit_sim::objects::{pick_and_place_success, SimObject};
use hapsuit_sim::robot_world::{SimBaxter, SimBaxterParams};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::to_py;
use crate::errors::value_error;
use crate::robot::{joints_from_py, pose_to_py};

#[pyclass(name = "SimBaxter", module = "hapsuit._core")]
pub struct PySimBaxter {
    pub(crate) sim: SimBaxter,
}

impl PySimBaxter {
    fn side(&self, side: &str) -> PyResult<usize> {
        self.sim.side_index(side).ok_or_else(|| PyValueError::new_err(format!("no arm '{side}': expected 'left' or 'right'")))
    }
}

#[pymethods]
impl PySimBaxter {
    #[new]
    #[pyo3(signature = (urdf_text, servo_lag_s = SimBaxterParams::default().servo_lag_s, table_z_m = SimBaxterParams::default().table_z_m,
                        gripper_speed_m_s = GripperParams::default().speed_m_s, gripper_max_force_n = GripperParams::default().max_force_n,
                        max_step_s = SimBaxterParams::default().max_step_s))]
    fn new(urdf_text: &str, servo_lag_s: f64, table_z_m: f64, gripper_speed_m_s: f64, gripper_max_force_n: f64, max_step_s: f64) -> PyResult<Self> {
        for (name, v) in [("servo_lag_s", servo_lag_s), ("gripper_speed_m_s", gripper_speed_m_s), ("gripper_max_force_n", gripper_max_force_n), ("max_step_s", max_step_s)] {
            if !(v >= 0.0 && v.is_finite()) || (name != "servo_lag_s" && v == 0.0) {
                return Err(PyValueError::new_err(format!("{name} must be positive, got {v}")));
            }
        }
        let gripper = GripperParams { speed_m_s: gripper_speed_m_s, max_force_n: gripper_max_force_n, ..GripperParams::default() };
        let params = SimBaxterParams { servo_lag_s, table_z_m, gripper, max_step_s, ..SimBaxterParams::default() };
        Ok(Self { sim: SimBaxter::new(urdf_text, params).map_err(value_error)? })
    }

    fn sides(&self) -> Vec<String> {
        self.sim.sides.iter().map(|s| s.name.clone()).collect()
    }

    fn joint_names(&self, side: &str) -> PyResult<Vec<String>> {
        Ok(self.sim.sides[self.side(side)?].model.joint_names().to_vec())
    }

    #[getter]
    fn t_s(&self) -> f64 {
        self.sim.t_s
    }

    #[getter]
    fn table_z_m(&self) -> f64 {
        self.sim.params.table_z_m
    }

    /// Puts a preset object ("tennis_ball"/"ball", "small_plastic_bottle"/"bottle", "glass") on
    /// the table at (x, y) [m, base frame].
    fn add_object(&mut self, name: &str, x_m: f64, y_m: f64) -> PyResult<()> {
        let o = SimObject::preset(name, x_m, y_m, self.sim.params.table_z_m).ok_or_else(|| {
            PyValueError::new_err(format!("unknown object '{name}': expected tennis_ball, small_plastic_bottle or glass"))
        })?;
        self.sim.objects.push(o);
        Ok(())
    }

    /// Each object: name, position [m], width [m], stiffness [N/m], holder side or None.
    fn objects<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.sim
            .objects
            .iter()
            .map(|o| {
                let d = PyDict::new(py);
                d.set_item("name", &o.name)?;
                let p: [f64; 3] = o.pose_base.translation.vector.into();
                d.set_item("position_m", p.to_vec())?;
                d.set_item("width_m", o.width_m)?;
                d.set_item("stiffness_n_per_m", o.stiffness_n_per_m)?;
                d.set_item("held_by", o.held.map(|(i, _)| self.sim.sides[i].name.clone()))?;
                Ok(d)
            })
            .collect()
    }

    /// Advances the world by `dt_s` (in steps of at most max_step_s).
    fn step(&mut self, dt_s: f64) -> PyResult<()> {
        if !(dt_s > 0.0 && dt_s.is_finite()) {
            return Err(PyValueError::new_err(format!("dt_s must be positive and finite, got {dt_s}")));
        }
        self.sim.step(dt_s);
        Ok(())
    }

    /// A joint position command (clamped to the limits); returns whether it was clamped. A
    /// RuntimeError while emergency-stopped.
    fn command_joints(&mut self, side: &str, q_rad: PyReadonlyArray1<'_, f64>) -> PyResult<bool> {
        let i = self.side(side)?;
        let q = joints_from_py(&self.sim.sides[i].model, &q_rad, "q_rad")?;
        self.sim.command_joints(i, &q).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    fn command_gripper(&mut self, side: &str, opening_m: f64) -> PyResult<()> {
        if !opening_m.is_finite() {
            return Err(PyValueError::new_err(format!("opening_m must be finite, got {opening_m}")));
        }
        let i = self.side(side)?;
        self.sim.command_gripper(i, opening_m).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// A gripper opening [m] and holding force [N] (`inf`: the gripper's largest): its drive
    /// stalls where the squeeze reaches that force. A ValueError for a non-finite opening or a
    /// NaN force, a RuntimeError while emergency-stopped.
    fn command_gripper_holding(&mut self, side: &str, opening_m: f64, holding_force_n: f64) -> PyResult<()> {
        if !opening_m.is_finite() || holding_force_n.is_nan() {
            return Err(PyValueError::new_err(format!("opening_m must be finite and holding_force_n a number, got {opening_m} and {holding_force_n}")));
        }
        let i = self.side(side)?;
        self.sim.command_gripper_holding(i, opening_m, holding_force_n).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// The robot's own stop: the arms hold, the grippers keep their grip, commands are refused
    /// until `release_estop()`.
    fn estop(&mut self) {
        self.sim.estop();
    }

    fn release_estop(&mut self) {
        self.sim.release_estop();
    }

    /// Whether it is emergency-stopped.
    #[getter]
    fn stopped(&self) -> bool {
        self.sim.stopped
    }

    fn hold(&mut self, side: &str) -> PyResult<()> {
        let i = self.side(side)?;
        self.sim.sides[i].arm.hold();
        Ok(())
    }

    /// (q [rad], dq [rad/s], q_cmd [rad], gripper opening [m], gripper opening rate [m/s], grip force [N]).
    #[allow(clippy::type_complexity)]
    fn state<'py>(&self, py: Python<'py>, side: &str) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, f64, f64, f64)> {
        let s = &self.sim.sides[self.side(side)?];
        Ok((
            PyArray1::from_slice(py, &s.arm.q_rad),
            PyArray1::from_slice(py, &s.arm.dq_rad_s),
            PyArray1::from_slice(py, &s.arm.q_cmd_rad),
            s.gripper.opening_m,
            s.gripper.opening_rate_m_s,
            s.gripper.force_n,
        ))
    }

    /// The fingertip frame of `side` at its measured joints, 4×4 in the base frame.
    fn fingertip<'py>(&self, py: Python<'py>, side: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(pose_to_py(py, &self.sim.fingertip(self.side(side)?)))
    }
}

/// The paper's count: moved ≥ 50 cm and placed within 5 cm of the target (on the table plane).
#[pyfunction]
fn pick_and_place_succeeded(start_m: [f64; 3], end_m: [f64; 3], target_m: [f64; 3]) -> bool {
    pick_and_place_success(&Vector3::from(start_m), &Vector3::from(end_m), &Vector3::from(target_m))
}

/// The simulated Baxter's defaults (`SimBaxterParams::default()`), the one source Python's
/// `SimRobot` and the commands' options read them from.
fn sim_baxter_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let (p, g) = (SimBaxterParams::default(), GripperParams::default());
    let d = BTreeMap::from([
        ("servo_lag_s", p.servo_lag_s),
        ("table_z_m", p.table_z_m),
        ("max_step_s", p.max_step_s),
        ("gripper_speed_m_s", g.speed_m_s),
        ("gripper_max_force_n", g.max_force_n),
        ("gripper_max_opening_m", g.max_opening_m),
    ]);
    to_py(py, &d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SIM_BAXTER_DEFAULTS", sim_baxter_defaults(m.py())?)?;
    // The simulated gripper's constants, field for field: what the simulated Baxter ROS node's
    // stdlib copy of the gripper is given (`hapsuit.ros.gripper_percent`).
    m.add("SIM_GRIPPER_PARAMS", to_py(m.py(), &GripperParams::default())?)?;
    m.add_class::<PySimBaxter>()?;
    m.add_function(wrap_pyfunction!(pick_and_place_succeeded, m)?)?;
    Ok(())
}
