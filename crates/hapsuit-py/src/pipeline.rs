//! `hapsuit._core.LivePipeline`: the live pipeline (hapsuit-runtime) with the simulated Baxter,
//! on its own thread on a UDP port, for `hapsuit run --robot sim`. `snapshot()` is the state the
//! dashboard and the end-of-run summary read; `command()` takes the operator's commands.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use hapsuit_core::arm::{ArmModel, Side};
use hapsuit_proto::SuitKey;
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::pipeline::run::{spawn, RunError};
use hapsuit_runtime::pipeline::sim_backend::SimBackend;
use hapsuit_runtime::pipeline::{Pipeline, PipelineParams};
use hapsuit_runtime::recording::{Recorder, RecorderOptions};
use hapsuit_runtime::stats::Stage;
use hapsuit_runtime::udp::UdpEndpoint;
use hapsuit_sim::objects::{pick_and_place_success, SimObject};
use hapsuit_sim::robot_world::{SimBaxter, SimBaxterParams};
use nalgebra::Vector3;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::value_error;

struct Placement {
    name: String,
    start_m: [f64; 3],
    target_xy_m: Option<[f64; 2]>,
}

#[pyclass(name = "LivePipeline", module = "hapsuit._core")]
pub struct PyLivePipeline {
    pipeline: Arc<Mutex<Pipeline>>,
    clock: Clock,
    udp: Option<UdpEndpoint>,
    port: u16,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<Result<(), RunError>>>,
    placements: Vec<Placement>,
    urdf_text: String,
    recording: Option<std::path::PathBuf>,
}

fn arm(side: Side, lengths: [f64; 4]) -> ArmModel {
    ArmModel { side, upperarm_length_m: lengths[0], forearm_length_m: lengths[1], hand_length_m: lengths[2], shoulder_width_m: lengths[3] }
}

#[pymethods]
impl PyLivePipeline {
    /// `key`: the suit's 32 bytes. `clock_scale`: None for real time. `objects`: (name, x, y,
    /// target (x, y) or None) on the table [m, base frame]. `lengths_m`: the operator's upper arm,
    /// forearm, hand, shoulder width.
    #[new]
    #[pyo3(signature = (urdf_text, key, port = 0, clock_scale = None, objects = vec![], lengths_m = [0.30, 0.25, 0.18, 0.38], method = "hapsuit", host = "0.0.0.0", warm_up_s = None))]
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
        warm_up_s: Option<f64>,
    ) -> PyResult<Self> {
        let key: [u8; 32] = key.try_into().map_err(|_| PyValueError::new_err(format!("the suit key must be 32 bytes, got {}", key.len())))?;
        let clock = match clock_scale {
            None => Clock::real(),
            Some(s) => Clock::scaled(s).map_err(value_error)?,
        };
        let mut params = PipelineParams::new([arm(Side::Left, lengths_m), arm(Side::Right, lengths_m)], SimBaxterParams::default().table_z_m);
        params.method = method.parse().map_err(|e| PyValueError::new_err(format!("method: {e}")))?;
        if let Some(w) = warm_up_s {
            if !(w.is_finite() && w >= 0.0) {
                return Err(PyValueError::new_err(format!("warm_up_s must be finite and >= 0, got {w}")));
            }
            params.calibration.warm_up_s = w;
        }
        let mut sim = SimBaxter::new(urdf_text, SimBaxterParams::default()).map_err(value_error)?;
        let mut placements = Vec::new();
        for (name, x, y, target) in objects {
            let o = SimObject::preset(&name, x, y, sim.params.table_z_m)
                .ok_or_else(|| PyValueError::new_err(format!("unknown object {name:?}: tennis_ball, small_plastic_bottle or glass")))?;
            placements.push(Placement { name, start_m: o.pose_base.translation.vector.into(), target_xy_m: target });
            sim.objects.push(o);
        }
        let addr: SocketAddr = format!("{host}:{port}").parse().map_err(|e| PyValueError::new_err(format!("address {host}:{port}: {e}")))?;
        let udp = UdpEndpoint::bind(addr, clock.clone()).map_err(|e| PyRuntimeError::new_err(format!("cannot listen on UDP {addr}: {e}")))?;
        let port = udp.local_addr().map_err(value_error)?.port();
        let seed = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(1, |d| d.subsec_nanos() ^ d.as_secs() as u32);
        let pipeline = Pipeline::new(params, SuitKey::from_bytes(key), seed, urdf_text, Box::new(SimBackend::new(sim))).map_err(value_error)?;
        Ok(Self {
            pipeline: Arc::new(Mutex::new(pipeline)),
            clock,
            udp: Some(udp),
            port,
            stop: Arc::new(AtomicBool::new(false)),
            thread: None,
            placements,
            urdf_text: urdf_text.to_string(),
            recording: None,
        })
    }

    /// The UDP port the boards send to.
    #[getter]
    fn port(&self) -> u16 {
        self.port
    }

    /// The pipeline clock now [s].
    #[getter]
    fn now_s(&self) -> f64 {
        self.clock.now_us() as f64 * 1e-6
    }

    /// Starts the loop on its thread (and the calibration); it runs `duration_s` of pipeline time
    /// or until `stop()`.
    #[pyo3(signature = (duration_s = None))]
    fn start(&mut self, duration_s: Option<f64>) -> PyResult<()> {
        let udp = self.udp.take().ok_or_else(|| PyRuntimeError::new_err("the pipeline was already started"))?;
        let now = self.clock.now_us();
        self.pipeline.lock().unwrap().calibration.start(now);
        let end = duration_s.map(|d| now + (d * 1e6) as i64);
        self.thread = Some(spawn(self.pipeline.clone(), udp, self.clock.clone(), end, self.stop.clone()));
        Ok(())
    }

    /// Records the run into `path` (`NAME.mcap`; `NAME.mcap.part` while it is written).
    fn record(&mut self, path: std::path::PathBuf) -> PyResult<()> {
        let rec = Recorder::create(&path, RecorderOptions::default()).map_err(value_error)?;
        let now = self.clock.now_us();
        self.pipeline.lock().unwrap().record_to(rec, now, &self.urdf_text).map_err(value_error)?;
        Ok(())
    }

    /// The finished recording's path, after `stop()`.
    #[getter]
    fn recording(&self) -> Option<std::path::PathBuf> {
        self.recording.clone()
    }

    /// Whether the loop is still running.
    fn running(&self) -> bool {
        self.thread.as_ref().is_some_and(|t| !t.is_finished())
    }

    /// Stops the loop and waits for it; raises what ended it early, if anything did.
    fn stop(&mut self, py: Python<'_>) -> PyResult<()> {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let r = py.detach(|| t.join());
            r.map_err(|_| PyRuntimeError::new_err("the pipeline thread panicked"))?.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        }
        if let Some(path) = self.pipeline.lock().unwrap().finish_recording().map_err(value_error)? {
            self.recording = Some(path);
        }
        Ok(())
    }

    /// A command of spec/dashboard.md, `{"type": "command", "name": NAME, ...}`: `estop`,
    /// `release_estop`, `engage`/`disengage` (the clutch), `calibrate_start`/`calibrate_retry`;
    /// answered with `{"type": "reply", "name", "ok", "message"}`.
    fn command<'py>(&self, py: Python<'py>, cmd: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        out.set_item("type", "reply")?;
        let name: Option<String> = cmd.get_item("name")?.map(|v| v.extract()).transpose()?;
        out.set_item("name", name.clone())?;
        let mut p = self.pipeline.lock().unwrap();
        let (ok, message) = match name.as_deref() {
            Some("estop") => (true, { p.emergency_stop(true); "emergency stop: both arms hold".to_string() }),
            Some("release_estop") => (true, { p.emergency_stop(false); "released: engage with the clutch".to_string() }),
            Some("engage" | "disengage") => (true, { p.clutch_press(); "clutch pressed".to_string() }),
            Some("calibrate_start" | "calibrate_retry") => (true, { p.calibration.start(self.clock.now_us()); "calibration started".to_string() }),
            Some(other) => (false, format!("command {other:?} is not handled by this pipeline: estop, release_estop, engage, disengage, calibrate_start, calibrate_retry")),
            None => (false, "a command needs a \"name\"".to_string()),
        };
        out.set_item("ok", ok)?;
        out.set_item("message", message)?;
        Ok(out)
    }

    /// The whole state as plain Python values (see `hapsuit/commands/run.py` for its use).
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let now = self.clock.now_us();
        let mut p = self.pipeline.lock().unwrap();
        let d = PyDict::new(py);
        d.set_item("t_s", now as f64 * 1e-6)?;
        d.set_item("ticks", p.view.ticks)?;
        // The newest tick's time, and each board's clock then (below): the simulation's truth is
        // on the boards' clocks.
        let tick_us = p.view.t_us;
        d.set_item("tick_t_us", tick_us)?;
        d.set_item("hold", p.view.hold.map(|h| h.describe()))?;
        d.set_item("hold_ticks", p.view.hold_ticks)?;
        d.set_item("estop", p.estop())?;
        let boards = PyList::empty(py);
        let ids: Vec<u8> = p.receiver.boards().keys().copied().collect();
        for id in ids {
            let b = p.receiver.board_mut(id).unwrap();
            let s = b.stats.snapshot(now);
            let e = PyDict::new(py);
            e.set_item("id", id)?;
            e.set_item("state", format!("{:?}", b.link.state()).to_lowercase())?;
            e.set_item("rate_hz", s.rate_hz)?;
            e.set_item("accepted", s.accepted)?;
            e.set_item("lost", s.lost)?;
            e.set_item("duplicated", s.duplicated)?;
            e.set_item("late", s.late)?;
            e.set_item("rejected", s.rejected.total())?;
            e.set_item("battery_v", s.battery_v)?;
            e.set_item("last_seen_s", s.last_seen_us.map(|t| t as f64 * 1e-6))?;
            e.set_item("clock_synced", b.clock.map().is_some())?;
            e.set_item("board_us_at_tick", b.clock.map().map(|m| m.host_to_board_us(tick_us)))?;
            boards.append(e)?;
        }
        d.set_item("boards", boards)?;
        let sensors = PyList::empty(py);
        for (k, s) in p.sensors.iter().enumerate() {
            let e = PyDict::new(py);
            e.set_item("segment", hapsuit_core::arm::Segment::ALL[k].name())?;
            e.set_item("samples", s.samples)?;
            e.set_item("q_earth_sensor", s.newest.map(|n| hapsuit_core::frames::quat_to_wxyz(&n.q_earth_sensor)))?;
            e.set_item("age_s", s.newest.map(|n| (now - n.t_us) as f64 * 1e-6))?;
            e.set_item("mag_disturbed", s.mag_disturbed)?;
            e.set_item("mag_norm_ut", s.mag_norm_ut)?;
            sensors.append(e)?;
        }
        d.set_item("sensors", sensors)?;
        let v = p.calibration.view();
        let cal = PyDict::new(py);
        cal.set_item("phase", v.phase)?;
        cal.set_item("countdown_s", v.countdown_s)?;
        cal.set_item("progress", v.progress)?;
        cal.set_item("message", v.message)?;
        cal.set_item("residual_rms_deg", v.residual_rms_deg.iter().map(|(s, r)| (s.name(), *r)).collect::<Vec<_>>())?;
        d.set_item("calibration", cal)?;
        let lat = PyDict::new(py);
        for stage in Stage::ALL {
            let s = p.latency.summary(stage);
            lat.set_item(stage.name(), (s.count, s.p50_us, s.p99_us, s.max_us))?;
        }
        d.set_item("latency_us", lat)?;
        let state = p.backend.read_state().map_err(value_error)?;
        let arms = PyDict::new(py);
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let e = PyDict::new(py);
            let a = &p.teleop.arms[k];
            e.set_item("engaged", a.mapper.engaged)?;
            e.set_item("wrist_torso_m", p.view.wrist_torso_m[k])?;
            e.set_item("q_human_rad", p.view.q_human_rad[k].map(|q| q.to_vec()))?;
            e.set_item("target_base_m", p.view.target_base_m[k])?;
            e.set_item("q_cmd_rad", a.q_cmd_rad.clone())?;
            if let Some(r) = state.arm(side) {
                e.set_item("q_rad", r.q_rad.clone())?;
                e.set_item("gripper_opening_m", r.gripper_opening_m)?;
                e.set_item("gripper_force_n", r.gripper_force_n)?;
            }
            e.set_item("pinch_x_f_m", p.pinch[k].x_f_m)?;
            e.set_item("pinch_force_n", p.pinch[k].force_cmd_n)?;
            e.set_item("setpoints_sent", p.pinch[k].setpoints_sent)?;
            e.set_item("limit_hits", a.limit_hits)?;
            arms.set_item(side.name(), e)?;
        }
        d.set_item("arms", arms)?;
        d.set_item("safety_shortened", p.teleop.safety_shortened)?;
        let objects = PyList::empty(py);
        for (name, pos, held) in p.backend.objects() {
            let e = PyDict::new(py);
            e.set_item("name", &name)?;
            e.set_item("position_m", pos)?;
            e.set_item("held_by", held.map(|s| s.name()))?;
            if let Some(pl) = self.placements.iter().find(|pl| pl.name == name) {
                e.set_item("start_m", pl.start_m)?;
                if let Some([tx, ty]) = pl.target_xy_m {
                    let (end, start) = (Vector3::from(pos), Vector3::from(pl.start_m));
                    let target = Vector3::new(tx, ty, end.z);
                    e.set_item("target_m", [tx, ty])?;
                    e.set_item("placement_error_m", (end.xy() - target.xy()).norm())?;
                    e.set_item("moved_m", (end.xy() - start.xy()).norm())?;
                    e.set_item("success", held.is_none() && pick_and_place_success(&start, &end, &target))?;
                }
            }
            objects.append(e)?;
        }
        d.set_item("objects", objects)?;
        Ok(d)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLivePipeline>()
}
