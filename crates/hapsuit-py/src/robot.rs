//! `hapsuit._core` robot bindings: a chain from URDF text with FK, the Jacobian and both CLIK
//! methods. Poses cross as 4×4 homogeneous numpy arrays (tip in base frame).

use hapsuit_core::clik::{damped_step, paper_step, ClikWorkspace, DampedParams, PAPER_ITERATIONS};
use hapsuit_core::robot::{forward_kinematics, jacobian, ChainData, ChainModel};
use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::to_py;
use crate::errors::value_error;

/// A 4×4 homogeneous transform as a numpy array.
pub fn pose_to_py<'py>(py: Python<'py>, pose: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    let m: Matrix4<f64> = pose.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4).map(|r| (0..4).map(|c| m[(r, c)]).collect()).collect();
    PyArray2::from_vec2(py, &rows).expect("4 rows of 4")
}

/// A 4×4 homogeneous transform from numpy; its rotation block must be a rotation (to 1e-6).
pub fn pose_from_py(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Isometry3<f64>> {
    if a.shape() != [4, 4] {
        return Err(PyValueError::new_err(format!("{what} must be a 4×4 homogeneous transform, got shape {:?}", a.shape())));
    }
    let v = a.as_array();
    let r = Matrix3::from_fn(|i, j| v[[i, j]]);
    if !v.iter().all(|x| x.is_finite()) || (r.transpose() * r - Matrix3::identity()).abs().max() > 1e-6 || r.determinant() < 0.0 {
        return Err(PyValueError::new_err(format!("{what}: the upper-left 3×3 block is not a rotation matrix")));
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&r));
    Ok(Isometry3::from_parts(Translation3::new(v[[0, 3]], v[[1, 3]], v[[2, 3]]), rot))
}

/// A joint vector from numpy, checked against the chain's size and for finite values.
pub fn joints_from_py(model: &ChainModel, q: &PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<Vec<f64>> {
    let q: Vec<f64> = q.as_array().to_vec();
    if q.len() != model.dof() {
        return Err(PyValueError::new_err(format!("{what} has {} values, the chain {}→{} has {} joints", q.len(), model.base(), model.tip(), model.dof())));
    }
    if let Some(i) = q.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what}[{i}] ({}) is not finite", model.joint_names()[i])));
    }
    Ok(q)
}

/// A serial chain from a URDF with its CLIK workspace.
#[pyclass(name = "RobotModel", module = "hapsuit._core")]
pub struct PyRobotModel {
    pub model: ChainModel,
    data: ChainData,
    ws: ClikWorkspace,
}

#[pymethods]
impl PyRobotModel {
    /// The chain from link `base` to link `tip` of the URDF text, plus a tool offset `tool_xyz`
    /// [m] past the tip in the tip's frame.
    #[new]
    #[pyo3(signature = (urdf_text, base = "base", tip = "left_gripper", tool_xyz = [0.0, 0.0, 0.0]))]
    fn new(urdf_text: &str, base: &str, tip: &str, tool_xyz: [f64; 3]) -> PyResult<Self> {
        let tool = Isometry3::translation(tool_xyz[0], tool_xyz[1], tool_xyz[2]);
        let model = ChainModel::from_urdf_str(urdf_text, base, tip, tool).map_err(value_error)?;
        Ok(Self { data: ChainData::new(&model), ws: ClikWorkspace::new(&model), model })
    }

    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    #[getter]
    fn base(&self) -> &str {
        self.model.base()
    }

    #[getter]
    fn tip(&self) -> &str {
        self.model.tip()
    }

    /// (lower, upper, velocity) limits, each (N,) [rad, rad/s].
    fn limits<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let l = self.model.limits();
        (PyArray1::from_slice(py, &l.lower), PyArray1::from_slice(py, &l.upper), PyArray1::from_slice(py, &l.velocity))
    }

    /// The tip's pose in the base frame at `q`, 4×4.
    fn fk<'py>(&mut self, py: Python<'py>, q: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints_from_py(&self.model, &q, "q")?;
        forward_kinematics(&self.model, &mut self.data, &q).map_err(value_error)?;
        Ok(pose_to_py(py, &self.data.tip_base))
    }

    /// The geometric Jacobian at `q`, 6×N, rows (vx, vy, vz, ωx, ωy, ωz) in the base frame.
    fn jacobian<'py>(&mut self, py: Python<'py>, q: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints_from_py(&self.model, &q, "q")?;
        jacobian(&self.model, &mut self.data, &q).map_err(value_error)?;
        let j = &self.data.jacobian_base;
        let rows: Vec<Vec<f64>> = (0..6).map(|r| (0..j.ncols()).map(|c| j[(r, c)]).collect()).collect();
        Ok(PyArray2::from_vec2(py, &rows).expect("6 rows"))
    }

    /// One CLIK step from `q` toward the 4×4 `target`: `method="paper"` (eq. (18), `iterations`
    /// times, no limits) or `"damped"` (the default: damped least squares within position limits
    /// and velocity limits over `dt_s`, null-space pull toward `posture` with `posture_gain`).
    /// Returns (q_new, report dict).
    #[pyo3(signature = (q, target, method = "damped", dt_s = 0.01, iterations = PAPER_ITERATIONS, posture = None, posture_gain = None))]
    #[allow(clippy::too_many_arguments)]
    fn clik<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        target: PyReadonlyArray2<'py, f64>,
        method: &str,
        dt_s: f64,
        iterations: usize,
        posture: Option<PyReadonlyArray1<'py, f64>>,
        posture_gain: Option<f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyAny>)> {
        let mut q = joints_from_py(&self.model, &q, "q")?;
        let target = pose_from_py(&target, "target")?;
        let report = match method {
            "paper" => paper_step(&self.model, &mut self.ws, &mut q, &target, iterations).map_err(value_error)?,
            "damped" => {
                if !(dt_s > 0.0 && dt_s.is_finite()) {
                    return Err(PyValueError::new_err(format!("dt_s must be positive and finite, got {dt_s}")));
                }
                let mut params = DampedParams::new(&self.model, dt_s);
                params.iterations = iterations;
                if let Some(p) = posture {
                    params.posture_rad = joints_from_py(&self.model, &p, "posture")?;
                }
                if let Some(g) = posture_gain {
                    params.posture_gain = g;
                }
                damped_step(&self.model, &params, &mut self.ws, &mut q, &target).map_err(value_error)?
            }
            other => return Err(PyValueError::new_err(format!("unknown CLIK method '{other}': expected 'paper' or 'damped'"))),
        };
        Ok((PyArray1::from_slice(py, &q), to_py(py, &report)?))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobotModel>()?;
    Ok(())
}
