//! `hapsuit._core` teleoperation bindings: the operator's hand pose from the SPEC arm model, the
//! per-arm end-effector mapping with its clutch, the dual-arm safety filter, and the live
//! pipeline's whole teleoperation step (`hapsuit_runtime::pipeline::teleop::Teleop`: mapping, CLIK
//! and safety for both arms) as the offline loop builds it (`build_teleop`, `offline.rs`).

use hapsuit_core::arm::{ArmModel, Side};
use hapsuit_core::mapping::{hand_pose_torso, ArmMapper, DualArmSafety, MappingParams, SafetyParams, SafetyWorkspace};
use hapsuit_core::robot::baxter;
use hapsuit_core::session::{parse_arms_csv, SessionMeta};
use hapsuit_runtime::pipeline::teleop::{ClikMethod, Teleop};
use pyo3::types::PyDict;
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::errors::value_error;
use crate::robot::{joints_from_py, pose_from_py, pose_to_py, PyRobotModel};

/// An arm model of the operator; the shoulder width does not enter shoulder-relative poses.
pub(crate) fn human(upperarm_length_m: f64, forearm_length_m: f64, hand_length_m: f64) -> PyResult<ArmModel> {
    for (name, v) in [("upperarm_length_m", upperarm_length_m), ("forearm_length_m", forearm_length_m), ("hand_length_m", hand_length_m)] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(PyValueError::new_err(format!("{name} must be positive, got {v}")));
        }
    }
    Ok(ArmModel { side: Side::Left, upperarm_length_m, forearm_length_m, hand_length_m, shoulder_width_m: 0.0 })
}

/// The hand pose relative to the shoulder centre in the torso frame (4×4): orientation of SPEC
/// frame 7 from q1..q7, position the wrist centre `wrist_m` plus hand_length/2 along the hand.
#[pyfunction]
fn hand_pose_shoulder_torso<'py>(
    py: Python<'py>,
    upperarm_length_m: f64,
    forearm_length_m: f64,
    hand_length_m: f64,
    wrist_m: [f64; 3],
    q_rad: [f64; 7],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let arm = human(upperarm_length_m, forearm_length_m, hand_length_m)?;
    Ok(pose_to_py(py, &hand_pose_torso(&arm, &Vector3::from(wrist_m), &q_rad)))
}

/// `arms.csv` (read by the core's session reader) as `{side: (t_us (N,) int64, wrist_m (N, 3),
/// q_rad (N, 7))}`, rows in file order; `file` names it in errors.
#[pyfunction]
fn arms_csv_tracks<'py>(py: Python<'py>, data: &[u8], file: &str) -> PyResult<Bound<'py, PyDict>> {
    let rows = parse_arms_csv(data, file).map_err(value_error)?;
    let out = PyDict::new(py);
    for side in [Side::Left, Side::Right] {
        let mine: Vec<_> = rows.iter().filter(|r| r.side == side).collect();
        if mine.is_empty() {
            continue;
        }
        let t: Vec<i64> = mine.iter().map(|r| r.t_us).collect();
        let wrist = Array2::from_shape_fn((mine.len(), 3), |(i, k)| mine[i].wrist_torso_m[k]);
        let q = Array2::from_shape_fn((mine.len(), 7), |(i, k)| mine[i].q_rad[k]);
        out.set_item(side.name(), (PyArray1::from_vec(py, t), wrist.into_pyarray(py), q.into_pyarray(py)))?;
    }
    Ok(out)
}

/// From `session.toml` (the core's reader): the subject's lengths [m] as a dict, and the task
/// phase's (start_us, end_us) or None.
#[pyfunction]
fn session_subject_and_task<'py>(py: Python<'py>, text: &str) -> PyResult<(Bound<'py, PyDict>, Option<(i64, i64)>)> {
    let meta = SessionMeta::parse(text).map_err(value_error)?;
    let s = meta.subject;
    let d = PyDict::new(py);
    d.set_item("upperarm_length_m", s.upperarm_length_m)?;
    d.set_item("forearm_length_m", s.forearm_length_m)?;
    d.set_item("hand_length_m", s.hand_length_m)?;
    d.set_item("shoulder_width_m", s.shoulder_width_m)?;
    Ok((d, meta.phase("task").map(|p| (p.start_us, p.end_us))))
}

/// One arm's end-effector mapping (clutch, congruent scaled mapping, workspace box, rate limits).
#[pyclass(name = "ArmMapper", module = "hapsuit._core")]
pub struct PyArmMapper {
    mapper: ArmMapper,
}

#[pymethods]
impl PyArmMapper {
    /// Defaults from the robot chain (shoulder, reach) and the operator's lengths; `scale`,
    /// `max_speed_m_s`, `max_rate_rad_s` override them.
    #[new]
    #[pyo3(signature = (robot, upperarm_length_m, forearm_length_m, hand_length_m, table_z_m, scale = None, max_speed_m_s = None, max_rate_rad_s = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: PyRef<'_, PyRobotModel>,
        upperarm_length_m: f64,
        forearm_length_m: f64,
        hand_length_m: f64,
        table_z_m: f64,
        scale: Option<f64>,
        max_speed_m_s: Option<f64>,
        max_rate_rad_s: Option<f64>,
    ) -> PyResult<Self> {
        let arm = human(upperarm_length_m, forearm_length_m, hand_length_m)?;
        let mut p = MappingParams::for_arm(&robot.model, &arm, table_z_m);
        for (name, v, slot) in [("scale", scale, &mut p.scale), ("max_speed_m_s", max_speed_m_s, &mut p.max_speed_m_s), ("max_rate_rad_s", max_rate_rad_s, &mut p.max_rate_rad_s)] {
            if let Some(v) = v {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(PyValueError::new_err(format!("{name} must be positive, got {v}")));
                }
                *slot = v;
            }
        }
        Ok(Self { mapper: ArmMapper::new(p) })
    }

    #[getter]
    fn scale(&self) -> f64 {
        self.mapper.params.scale
    }

    #[getter]
    fn shoulder_base_m(&self) -> [f64; 3] {
        self.mapper.params.shoulder_base_m.into()
    }

    #[getter]
    fn engaged(&self) -> bool {
        self.mapper.engaged
    }

    /// (min, max) corners of the workspace box in the base frame [m].
    #[getter]
    fn workspace_base_m(&self) -> ([f64; 3], [f64; 3]) {
        (self.mapper.params.workspace_min_base_m.into(), self.mapper.params.workspace_max_base_m.into())
    }

    /// Engage the clutch: hand pose (4×4, shoulder-relative, torso frame), fingertip pose (4×4, base).
    fn engage(&mut self, hand: PyReadonlyArray2<'_, f64>, tip: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        self.mapper.engage(&pose_from_py(&hand, "hand")?, &pose_from_py(&tip, "tip")?);
        Ok(())
    }

    fn disengage(&mut self) {
        self.mapper.disengage();
    }

    /// (target 4×4 or None before the first engagement, bounded, rate_limited).
    fn update<'py>(&mut self, py: Python<'py>, hand: PyReadonlyArray2<'py, f64>, dt_s: f64) -> PyResult<(Option<Bound<'py, PyArray2<f64>>>, bool, bool)> {
        if !(dt_s > 0.0 && dt_s.is_finite()) {
            return Err(PyValueError::new_err(format!("dt_s must be positive and finite, got {dt_s}")));
        }
        Ok(match self.mapper.update(&pose_from_py(&hand, "hand")?, dt_s) {
            Some(t) => (Some(pose_to_py(py, &t.target_base)), t.bounded, t.rate_limited),
            None => (None, false, false),
        })
    }
}

/// Baxter's two arms (to their fingertip frames), kept apart and above the table.
#[pyclass(name = "DualArmSafety", module = "hapsuit._core")]
pub struct PyDualArmSafety {
    safety: DualArmSafety,
    ws: SafetyWorkspace,
}

#[pymethods]
impl PyDualArmSafety {
    #[new]
    #[pyo3(signature = (urdf_text, table_z_m, min_distance_m = None, min_tool_distance_m = None))]
    fn new(urdf_text: &str, table_z_m: f64, min_distance_m: Option<f64>, min_tool_distance_m: Option<f64>) -> PyResult<Self> {
        let mut params = SafetyParams::new(table_z_m);
        params.min_distance_m = min_distance_m.unwrap_or(params.min_distance_m);
        params.min_tool_distance_m = min_tool_distance_m.unwrap_or(params.min_tool_distance_m);
        let safety = DualArmSafety {
            params,
            left: baxter::arm_chain(urdf_text, "left", true).map_err(value_error)?,
            right: baxter::arm_chain(urdf_text, "right", true).map_err(value_error)?,
        };
        Ok(Self { ws: SafetyWorkspace::new(&safety), safety })
    }

    /// (arm clearance, table clearance) [m] of the state; negative when a rule is broken.
    fn clearance(&mut self, q_left: PyReadonlyArray1<'_, f64>, q_right: PyReadonlyArray1<'_, f64>) -> PyResult<(f64, f64)> {
        let ql = joints_from_py(&self.safety.left, &q_left, "q_left")?;
        let qr = joints_from_py(&self.safety.right, &q_right, "q_right")?;
        let c = self.safety.clearance(&mut self.ws, &ql, &qr).map_err(value_error)?;
        Ok((c.arms_m, c.table_m))
    }

    /// The step (prev → new) of both arms, shortened if it would break a rule:
    /// (q_left, q_right, shortened).
    fn filter<'py>(
        &mut self,
        py: Python<'py>,
        q_left_prev: PyReadonlyArray1<'py, f64>,
        q_left: PyReadonlyArray1<'py, f64>,
        q_right_prev: PyReadonlyArray1<'py, f64>,
        q_right: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, bool)> {
        let (l, r) = (&self.safety.left, &self.safety.right);
        let lp = joints_from_py(l, &q_left_prev, "q_left_prev")?;
        let mut ql = joints_from_py(l, &q_left, "q_left")?;
        let rp = joints_from_py(r, &q_right_prev, "q_right_prev")?;
        let mut qr = joints_from_py(r, &q_right, "q_right")?;
        let shortened = self.safety.filter(&mut self.ws, &lp, &mut ql, &rp, &mut qr).map_err(value_error)?;
        Ok((PyArray1::from_slice(py, &ql), PyArray1::from_slice(py, &qr), shortened))
    }
}

/// The live pipeline's teleoperation step for Baxter, mapped from an operator of `lengths_m`
/// (upper arm, forearm, hand), with `method` ("damped" or "paper"), the damped CLIK's
/// `posture_gain` and the mapping's `scale` when given (else the core's defaults).
pub(crate) fn build_teleop(urdf_text: &str, lengths_m: [f64; 3], table_z_m: f64, dt_s: f64, method: &str, posture_gain: Option<f64>, scale: Option<f64>) -> PyResult<Teleop> {
    let arm = human(lengths_m[0], lengths_m[1], lengths_m[2])?;
    if !(dt_s > 0.0 && dt_s.is_finite()) {
        return Err(PyValueError::new_err(format!("dt_s must be positive and finite, got {dt_s}")));
    }
    let method = match method {
        "damped" => ClikMethod::Damped,
        "paper" => ClikMethod::Paper,
        other => return Err(PyValueError::new_err(format!("unknown CLIK method '{other}': expected 'paper' or 'damped'"))),
    };
    let mut teleop = Teleop::baxter(urdf_text, &[arm, arm], table_z_m, dt_s).map_err(value_error)?;
    for a in &mut teleop.arms {
        a.method = method;
        if let Some(g) = posture_gain {
            a.clik.posture_gain = g;
        }
        if let Some(v) = scale {
            if !(v > 0.0 && v.is_finite()) {
                return Err(PyValueError::new_err(format!("scale must be positive, got {v}")));
            }
            a.mapper.params.scale = v;
        }
    }
    Ok(teleop)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(hand_pose_shoulder_torso, m)?)?;
    m.add_function(wrap_pyfunction!(arms_csv_tracks, m)?)?;
    m.add_function(wrap_pyfunction!(session_subject_and_task, m)?)?;
    m.add_class::<PyArmMapper>()?;
    m.add_class::<PyDualArmSafety>()?;
    m.add("BAXTER_NEUTRAL_Q_RAD", baxter::NEUTRAL_Q_RAD.to_vec())?;
    m.add("BAXTER_FINGERTIP_PAST_GRIPPER_M", baxter::FINGERTIP_PAST_GRIPPER_M)?;
    Ok(())
}
