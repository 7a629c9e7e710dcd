//! `hapsuit._core.LivePipeline`: the live pipeline (hapsuit-runtime) with the simulated Baxter or
//! a Python robot back end (`robot=`, through [`PyBackend`]), on its own thread on a UDP port, for
//! `hapsuit run`. `snapshot()` is the state the
//! dashboard and the end-of-run summary read; `command()` takes the operator's commands.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::Duration;

use hapsuit_core::arm::{ArmModel, Side};
use hapsuit_proto::SuitKey;
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::pipeline::boards::suit_boards;
use hapsuit_runtime::pipeline::run::{apply, spawn, Command, Reply, RunError};
use hapsuit_simsuit::sim_backend::SimBackend;
use hapsuit_runtime::pipeline::{Pipeline, PipelineParams};
use hapsuit_runtime::recording::markers::SceneShapes;
use hapsuit_runtime::recording::{Recorder, RecorderOptions};
use hapsuit_runtime::udp::UdpEndpoint;
use hapsuit_sim::objects::SimObject;
use hapsuit_sim::robot_world::{SimBaxter, SimBaxterParams};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;

use crate::arm::{calibration_dict, calibration_from_dict};
use crate::convert::{from_json, to_py};
use crate::errors::value_error;
use crate::py_backend::PyBackend;
use crate::snapshot::{snapshot, Placement};

/// The pipeline's lock, taken without holding the GIL while waiting: the pipeline thread's tick
/// holds the lock and may need the GIL for a Python back end.
fn lock<'a>(py: Python<'_>, pipeline: &'a Mutex<Pipeline>) -> MutexGuard<'a, Pipeline> {
    loop {
        match pipeline.try_lock() {
            Ok(g) => return g,
            Err(std::sync::TryLockError::Poisoned(e)) => return e.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) => py.detach(|| std::thread::sleep(Duration::from_micros(200))),
        }
    }
}

/// The commands `LivePipeline.command` takes.
const COMMANDS: [&str; 9] =
    ["estop", "release_estop", "engage", "disengage", "toggle", "calibrate_start", "calibrate_retry", "recalibrate_n", "load_calibration"];

/// The arm a command names: its `"side"`, `"left"` or `"right"`.
pub(crate) fn command_side(name: &str, cmd: &Bound<'_, PyDict>) -> Result<Side, String> {
    let expected = format!("{name} needs a \"side\": \"left\" or \"right\"");
    match cmd.get_item("side").map_err(|e| e.to_string())? {
        None => Err(expected),
        Some(v) => match v.extract::<String>().ok().as_deref().and_then(Side::from_name) {
            Some(side) => Ok(side),
            None => Err(format!("{expected}, got {v}")),
        },
    }
}

/// `command()`'s answer: `{"type": "reply", "name", "ok", "changed", "message"}`.
#[derive(Serialize)]
struct CommandReply {
    r#type: &'static str,
    name: Option<String>,
    #[serde(flatten)]
    reply: Reply,
}

#[pyclass(name = "LivePipeline", module = "hapsuit._core")]
pub struct PyLivePipeline {
    pipeline: Arc<Mutex<Pipeline>>,
    clock: Clock,
    // Behind mutexes so that every method takes `&self`: a snapshot waiting for the pipeline's
    // lock (without the GIL) must not keep `start`/`stop` from another thread out.
    udp: Mutex<Option<UdpEndpoint>>,
    port: u16,
    stop: Arc<AtomicBool>,
    thread: Mutex<Option<JoinHandle<Result<(), RunError>>>>,
    placements: Vec<Placement>,
    urdf_text: String,
    recording: Mutex<Option<std::path::PathBuf>>,
}

fn arm(side: Side, lengths: [f64; 4]) -> ArmModel {
    ArmModel { side, upperarm_length_m: lengths[0], forearm_length_m: lengths[1], hand_length_m: lengths[2], shoulder_width_m: lengths[3] }
}

#[pymethods]
impl PyLivePipeline {
    /// `key`: the suit's 32 bytes. `clock_scale`: None for real time. `objects`: (name, x, y,
    /// target (x, y) or None) on the table [m, base frame]. `lengths_m`: the operator's upper arm,
    /// forearm, hand, shoulder width. `robot`: `"sim"` (the default, the simulated Baxter, whose
    /// table holds `objects`) or a Python back end (`hapsuit.robots.base.RobotBackend`, e.g.
    /// `BaxterBackend`; then `objects` must be empty: a real robot's table is not modelled).
    /// `max_pose_misfit_deg`: the calibration's limit on a pose's misfit (None: the default).
    #[new]
    #[pyo3(signature = (urdf_text, key, port = 0, clock_scale = None, objects = vec![], lengths_m = [0.30, 0.25, 0.18, 0.38], method = "hapsuit", host = "0.0.0.0", robot = None, max_pose_misfit_deg = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        urdf_text: &str,
        key: &[u8],
        port: u16,
        clock_scale: Option<f64>,
        objects: Vec<(String, f64, f64, Option<[f64; 2]>)>,
        lengths_m: [f64; 4],
        method: &str,
        host: &str,
        robot: Option<Bound<'_, PyAny>>,
        max_pose_misfit_deg: Option<f64>,
    ) -> PyResult<Self> {
        let key: [u8; 32] = key.try_into().map_err(|_| PyValueError::new_err(format!("the suit key must be 32 bytes, got {}", key.len())))?;
        let clock = match clock_scale {
            None => Clock::real(),
            Some(s) => Clock::scaled(s).map_err(value_error)?,
        };
        let mut params = PipelineParams::new([arm(Side::Left, lengths_m), arm(Side::Right, lengths_m)], SimBaxterParams::default().table_z_m);
        params.method = method.parse().map_err(|e| PyValueError::new_err(format!("method: {e}")))?;
        if let Some(m) = max_pose_misfit_deg {
            if !(m.is_finite() && m > 0.0) {
                return Err(PyValueError::new_err(format!("max_pose_misfit_deg must be finite and > 0, got {m}")));
            }
            params.calibration.fit.max_pose_misfit_deg = m;
        }
        let python_robot = match robot {
            Some(r) if r.extract::<String>().ok().as_deref() != Some("sim") => {
                if r.is_instance_of::<pyo3::types::PyString>() {
                    return Err(PyValueError::new_err(format!("robot must be \"sim\" or a robot back end object, got {r}")));
                }
                if !objects.is_empty() {
                    return Err(PyValueError::new_err("objects are for the simulated robot's table (robot=\"sim\"); a Python back end takes none"));
                }
                Some(PyBackend::new(&r)?)
            }
            _ => None,
        };
        let mut placements = Vec::new();
        let backend: Box<dyn hapsuit_runtime::backend::RobotBackend> = match python_robot {
            Some(b) => Box::new(b),
            None => {
                let mut sim = SimBaxter::new(urdf_text, SimBaxterParams::default()).map_err(value_error)?;
                for (name, x, y, target) in objects {
                    let o = SimObject::preset(&name, x, y, sim.params.table_z_m)
                        .ok_or_else(|| PyValueError::new_err(format!("unknown object {name:?}: tennis_ball, small_plastic_bottle or glass")))?;
                    placements.push(Placement { name, start_m: o.pose_base.translation.vector.into(), target_xy_m: target });
                    sim.objects.push(o);
                }
                Box::new(SimBackend::new(sim))
            }
        };
        let addr: SocketAddr = format!("{host}:{port}").parse().map_err(|e| PyValueError::new_err(format!("address {host}:{port}: {e}")))?;
        let udp = UdpEndpoint::bind(addr, clock.clone()).map_err(|e| PyRuntimeError::new_err(format!("cannot listen on UDP {addr}: {e}")))?;
        let port = udp.local_addr().map_err(value_error)?.port();
        let seed = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(1, |d| d.subsec_nanos() ^ d.as_secs() as u32);
        let pipeline = Pipeline::new(params, SuitKey::from_bytes(key), seed, urdf_text, backend).map_err(value_error)?;
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            if let Ok(names) = pipeline.backend.joint_names(side) {
                let model = pipeline.teleop.arms[k].model.joint_names();
                if names != model {
                    return Err(PyValueError::new_err(format!("robot: the back end's {} joints are {names:?}, the URDF's arm has {model:?}", side.name())));
                }
            }
        }
        Ok(Self {
            pipeline: Arc::new(Mutex::new(pipeline)),
            clock,
            udp: Mutex::new(Some(udp)),
            port,
            stop: Arc::new(AtomicBool::new(false)),
            thread: Mutex::new(None),
            placements,
            urdf_text: urdf_text.to_string(),
            recording: Mutex::new(None),
        })
    }

    /// The UDP port the boards send to.
    #[getter]
    fn port(&self) -> u16 {
        self.port
    }

    /// The operator's upper arm, forearm, hand and shoulder width it uses [m] (`lengths_m`).
    #[getter]
    fn lengths_m(&self, py: Python<'_>) -> [f64; 4] {
        let a = lock(py, &self.pipeline).params.human[0];
        [a.upperarm_length_m, a.forearm_length_m, a.hand_length_m, a.shoulder_width_m]
    }

    /// The pipeline clock now [s].
    #[getter]
    fn now_s(&self) -> f64 {
        self.clock.now_us() as f64 * 1e-6
    }

    /// Starts the loop on its thread (and the calibration); it runs `duration_s` of pipeline time
    /// or until `stop()`.
    #[pyo3(signature = (duration_s = None))]
    fn start(&self, py: Python<'_>, duration_s: Option<f64>) -> PyResult<()> {
        let udp = self.udp.lock().unwrap().take().ok_or_else(|| PyRuntimeError::new_err("the pipeline was already started"))?;
        let now = self.clock.now_us();
        lock(py, &self.pipeline).calibration.start(now);
        let end = duration_s.map(|d| now + (d * 1e6) as i64);
        *self.thread.lock().unwrap() = Some(spawn(self.pipeline.clone(), udp, self.clock.clone(), end, self.stop.clone()));
        Ok(())
    }

    /// Records the run into `path` (`NAME.mcap`; `NAME.mcap.part` while it is written); with
    /// `scene_json` (the robot world's table and objects' shapes, the dashboard's `scene_objects`
    /// layout: `{"table": {...}, "objects": [{name, shape, radius_m, height_m}]}`) the back end's
    /// objects where it has them, as markers on `/scene/markers` every 50 ms.
    #[pyo3(signature = (path, scene_json = None))]
    fn record(&self, py: Python<'_>, path: std::path::PathBuf, scene_json: Option<&str>) -> PyResult<()> {
        if lock(py, &self.pipeline).recorder.is_some() {
            return Err(PyRuntimeError::new_err("already recording: stop_recording() first"));
        }
        let shapes: Option<SceneShapes> = scene_json.map(|text| from_json(text, "scene_json")).transpose()?;
        let rec = Recorder::create(&path, RecorderOptions::default()).map_err(value_error)?;
        let now = self.clock.now_us();
        let mut p = lock(py, &self.pipeline);
        p.record_to(rec, now, &self.urdf_text).map_err(value_error)?;
        if let Some(shapes) = shapes {
            p.record_scene(shapes, now).map_err(value_error)?;
        }
        Ok(())
    }

    /// The finished recording's path, after `stop()`.
    #[getter]
    fn recording(&self) -> Option<std::path::PathBuf> {
        self.recording.lock().unwrap().clone()
    }

    /// Whether the loop is still running.
    fn running(&self) -> bool {
        self.thread.lock().unwrap().as_ref().is_some_and(|t| !t.is_finished())
    }

    /// Stops the loop and waits for it; raises what ended it early, if anything did.
    fn stop(&self, py: Python<'_>) -> PyResult<()> {
        self.stop.store(true, Ordering::Relaxed);
        let thread = self.thread.lock().unwrap().take();
        if let Some(t) = thread {
            let r = py.detach(|| t.join());
            r.map_err(|_| PyRuntimeError::new_err("the pipeline thread panicked"))?.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        }
        if let Some(path) = lock(py, &self.pipeline).finish_recording().map_err(value_error)? {
            *self.recording.lock().unwrap() = Some(path);
        }
        Ok(())
    }

    /// A command of spec/dashboard.md, `{"type": "command", "name": NAME, ...}`: `estop`,
    /// `release_estop`, `engage`/`disengage`/`toggle` (with `"side"`: `"left"` or `"right"`,
    /// the one arm it acts on), `calibrate_start`, `calibrate_retry` (redo the refused pose),
    /// `recalibrate_n` (quick N-pose), `load_calibration` (with `"calibration"`: a dict of
    /// spec/session.md's `calibration.json`); answered with `{"type": "reply", "name", "ok",
    /// "changed", "message"}` (`changed` false for a command that changed nothing, such as a
    /// second `disengage`).
    fn command<'py>(&self, py: Python<'py>, cmd: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyAny>> {
        let name: Option<String> = cmd.get_item("name")?.map(|v| v.extract()).transpose()?;
        let parsed = match name.as_deref() {
            Some("estop") => Ok(Command::EmergencyStop(true)),
            Some("release_estop") => Ok(Command::EmergencyStop(false)),
            Some(n @ "engage") => command_side(n, cmd).map(Command::Engage),
            Some(n @ "disengage") => command_side(n, cmd).map(Command::Disengage),
            Some(n @ "toggle") => command_side(n, cmd).map(Command::Toggle),
            Some("calibrate_start") => Ok(Command::CalibrateStart),
            Some("calibrate_retry") => Ok(Command::RetryPose),
            Some("recalibrate_n") => Ok(Command::QuickN),
            Some("load_calibration") => match cmd.get_item("calibration")? {
                Some(c) => Ok(Command::LoadCalibration(calibration_from_dict(c.cast::<PyDict>().map_err(|_| PyValueError::new_err("load_calibration: \"calibration\" must be a dict"))?)?)),
                None => Err("load_calibration needs a \"calibration\" (a dict of calibration.json)".to_string()),
            },
            Some(other) => Err(format!("command {other:?} is not handled by this pipeline: {}", COMMANDS.join(", "))),
            None => Err("a command needs a \"name\"".to_string()),
        };
        let now = self.clock.now_us();
        let reply = match parsed {
            Ok(c) => apply(&mut lock(py, &self.pipeline), c, now),
            Err(message) => Reply { ok: false, changed: false, message },
        };
        to_py(py, &CommandReply { r#type: "reply", name, reply })
    }

    /// The calibration in use, as spec/session.md's `calibration.json` dict (None before one).
    fn calibration<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let c = lock(py, &self.pipeline).calibration.result.clone();
        c.map(|c| calibration_dict(py, &c)).transpose()
    }

    /// Ends the recording now (the run goes on): its final path, None if none was being made.
    fn stop_recording(&self, py: Python<'_>) -> PyResult<Option<std::path::PathBuf>> {
        let path = lock(py, &self.pipeline).finish_recording().map_err(value_error)?;
        if path.is_some() {
            self.recording.lock().unwrap().clone_from(&path);
        }
        Ok(path)
    }

    /// The whole state as plain Python values (see `hapsuit/commands/run.py` for its use).
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let now = self.clock.now_us();
        let s = snapshot(&mut lock(py, &self.pipeline), now, &self.placements);
        to_py(py, &s)
    }
}

/// The suit's boards, (id, name, kind): hapsuit-runtime's table (`pipeline::boards`).
#[pyfunction(name = "suit_boards")]
fn py_suit_boards() -> Vec<(u8, String, &'static str)> {
    suit_boards().map(|(id, role)| (id, role.name(), role.kind())).collect()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLivePipeline>()?;
    m.add_function(wrap_pyfunction!(py_suit_boards, m)?)
}
