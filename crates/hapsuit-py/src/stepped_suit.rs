//! `hapsuit._core.SteppedSuit`: the suit worn by an operator whose motion comes from the caller
//! one tick at a time (the study's closed-loop operator, python/hapsuit/study/), played on the
//! wire protocol into an in-process live pipeline on a stepped clock with a Python robot back end
//! (e.g. `MujocoRobot`). Each 10 ms step: the caller's body state (both arms' joint angles, the
//! trunk still) → each sensor's pose on the subject's body (hapsuit-sim's `SubjectBody`: its
//! segment lengths and sensor mountings drawn from the seed) → the IMU signals by finite
//! differences over the last three steps (the rate over the last step, the acceleration at the
//! step before: 5–10 ms behind the pose) with the MPU-9250's errors when asked → raw IMU packets;
//! the two pinch boards (hapsuit-simsuit's `HapticBoard`: the device and the finger, its 1 kHz
//! coupling loop) squeezed toward the caller's finger intent, with the clutch button in their
//! heartbeats; the host's pings answered and its set-points followed; then the pipeline's tick.
//! No sockets, no threads, no wall clock.

use std::net::SocketAddr;

use hapsuit_core::arm::Side;
use hapsuit_proto::{
    decode, encode_to_array, AccelRange, BoardAction, BoardLink, BoardLinkParams, Capabilities, FirmwareVersion, GyroRange, Heartbeat, ImuPacket,
    ImuSettings, Packet, Payload, Pong, SuitKey, Window,
};
use hapsuit_runtime::pipeline::boards::{haptic_board, imu_board};
use hapsuit_runtime::pipeline::{Pipeline, PipelineParams};
use hapsuit_runtime::recording::markers::SceneShapes;
use hapsuit_runtime::recording::{Recorder, RecorderOptions};
use hapsuit_sim::imu::exact::{EarthField, ExactSample};
use hapsuit_sim::imu::mpu9250::{ErrorModel, SensorErrors};
use hapsuit_sim::pinch::{PinchParams, SimPinch};
use hapsuit_sim::robot_world::SimBaxterParams;
use hapsuit_sim::subject::body::BodyState;
use hapsuit_sim::subject::SubjectBody;
use hapsuit_simsuit::sim_board_clock::SimBoardClock;
use hapsuit_simsuit::haptic_board::{HapticBoard, LOOP_PERIOD_US};
use hapsuit_simsuit::imu_board::raw_sample;
use hapsuit_simsuit::world::body_for_seed;
use nalgebra::{UnitQuaternion, Vector3};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand_xorshift::XorShiftRng;

use crate::convert::from_json;
use crate::errors::value_error;
use crate::py_backend::PyBackend;

/// The pipeline clock at the start [µs] (as `hapsuit_simsuit::stepped`'s).
const T0_US: i64 = hapsuit_simsuit::stepped::T0_US;
const TICK_US: i64 = 10_000;
/// Every board's clock: started 1 s before the run, no drift (the clock sync is not under study).
const BOARD_CLOCK: SimBoardClock = SimBoardClock { offset_us: 1e6, drift_ppm: 0.0 };
const FIRMWARE: FirmwareVersion = FirmwareVersion { major: 1, minor: 0, patch: 0 };
/// The finger distance the pinch devices start at [m] (the simulated suit's open hand).
const FINGER_OPEN_M: f64 = hapsuit_simsuit::pick_place::FINGER_OPEN_M;

struct Board {
    link: BoardLink,
    addr: SocketAddr,
    inputs: u8,
}

fn encoded(p: &Packet, key: &SuitKey) -> Vec<u8> {
    let (b, n) = encode_to_array(p, key).expect("the suit's packets encode");
    b[..n].to_vec()
}

#[pyclass(name = "SteppedSuit", module = "hapsuit._core", unsendable)]
pub struct PySteppedSuit {
    pipeline: Pipeline,
    body: SubjectBody,
    key: SuitKey,
    field: EarthField,
    settings: ImuSettings,
    /// The seven IMU boards (in the body's sensor order), then the left and right pinch boards.
    boards: Vec<Board>,
    haptic: [HapticBoard; 2],
    errors: Option<(Vec<SensorErrors>, XorShiftRng)>,
    heading_rad: f64,
    /// Each sensor's pose at the last three steps, newest last.
    poses: Vec<Vec<(UnitQuaternion<f64>, Vector3<f64>)>>,
    step: i64,
    urdf_text: String,
}

#[pymethods]
impl PySteppedSuit {
    /// `seed` draws the operator's body (segment lengths, each sensor's place and mounting:
    /// hapsuit-simsuit's `body_for_seed`, the demo's operators) and the sensors' errors;
    /// `sensor_errors`: the MPU-9250 error model (`"paper"` or `"wide"`) or None for exact
    /// readings; `heading_rad`: the operator's heading in the earth frame; `robot`: a Python
    /// robot back end (`hapsuit.robots.base.RobotBackend`, moved on by `advance(dt_s)`).
    #[new]
    #[pyo3(signature = (urdf_text, key, seed, robot, sensor_errors = None, heading_rad = 0.3, method = "hapsuit"))]
    fn new(urdf_text: &str, key: &[u8], seed: u64, robot: Bound<'_, PyAny>, sensor_errors: Option<&str>, heading_rad: f64, method: &str) -> PyResult<Self> {
        let key: [u8; 32] = key.try_into().map_err(|_| PyValueError::new_err(format!("the suit key must be 32 bytes, got {}", key.len())))?;
        let key = SuitKey::from_bytes(key);
        let (body, mut rng) = body_for_seed(seed);
        let errors = match sensor_errors {
            None => None,
            Some(name) => {
                let model = ErrorModel::by_name(name).ok_or_else(|| PyValueError::new_err(format!("unknown sensor error model {name:?} (expected paper or wide)")))?;
                let e = (0..body.sensors.len()).map(|_| SensorErrors::draw(&mut rng, model)).collect();
                Some((e, rng))
            }
        };
        let mut params = PipelineParams::new([body.arm(Side::Left), body.arm(Side::Right)], SimBaxterParams::default().table_z_m);
        params.method = method.parse().map_err(|e| PyValueError::new_err(format!("method: {e}")))?;
        let backend = PyBackend::new(&robot)?;
        let mut pipeline = Pipeline::new(params, key.clone(), 0x5EED ^ seed as u32, urdf_text, Box::new(backend)).map_err(value_error)?;
        let imu_ids = body.sensors.iter().map(|s| (imu_board(s.segment), Capabilities::IMU));
        let haptic_ids = Side::BOTH.into_iter().map(|s| (haptic_board(s), Capabilities::HAPTIC | Capabilities::CLUTCH_INPUT));
        let mut boards: Vec<Board> = imu_ids
            .chain(haptic_ids)
            .map(|(id, caps)| Board {
                link: BoardLink::new(id, FIRMWARE, Capabilities(caps), 77 + u64::from(id), BoardLinkParams::default()),
                addr: SocketAddr::from(([127, 0, 0, 1], 42_000 + u16::from(id))),
                inputs: 0,
            })
            .collect();
        let board_us = BOARD_CLOCK.board_us(0.0);
        for b in &mut boards {
            let BoardAction::SendHello(hello) = b.link.poll(board_us) else { return Err(PyRuntimeError::new_err("a new board link says Hello first")) };
            pipeline.datagram(&encoded(&hello, &key), b.addr, T0_US).map_err(value_error)?;
            let welcome: Vec<_> = pipeline.receiver.take_outgoing().collect();
            let packet = decode(welcome[0].data(), &key).map_err(value_error)?;
            b.link.on_packet(&packet, board_us).map_err(value_error)?;
        }
        pipeline.calibration.start(T0_US);
        let haptic = [0, 1].map(|_| HapticBoard::new(BOARD_CLOCK, SimPinch::new(PinchParams::default(), FINGER_OPEN_M)));
        Ok(Self {
            pipeline,
            body,
            key,
            field: EarthField::new(50.0, 60f64.to_radians()),
            settings: ImuSettings { gyro_range: GyroRange::Dps2000, accel_range: AccelRange::G16, ..Default::default() },
            boards,
            haptic,
            errors,
            heading_rad,
            poses: Vec::new(),
            step: 0,
            urdf_text: urdf_text.to_string(),
        })
    }

    /// The operator's upper arm, forearm, hand and shoulder width [m] (the pipeline is told them,
    /// as a user measures them).
    #[getter]
    fn lengths_m(&self) -> [f64; 4] {
        let s = &self.body.subject;
        [s.upperarm_length_m, s.forearm_length_m, s.hand_length_m, s.shoulder_width_m]
    }

    /// The pipeline time of the last step since the start [s].
    #[getter]
    fn t_s(&self) -> f64 {
        (self.step * TICK_US) as f64 * 1e-6
    }

    /// Records the run into `path` (`NAME.mcap`); with `scene_json` (the table's and objects'
    /// shapes as JSON, the dashboard's `scene_objects` layout: `{"table": {...}, "objects": [{name,
    /// shape, radius_m, height_m}]}`) the robot world's objects where it has them, as markers on
    /// `/scene/markers` every 50 ms (hapsuit-runtime's `recording::markers`).
    #[pyo3(signature = (path, scene_json = None))]
    fn record(&mut self, path: std::path::PathBuf, scene_json: Option<&str>) -> PyResult<()> {
        let shapes: Option<SceneShapes> = scene_json.map(|text| from_json(text, "scene_json")).transpose()?;
        let rec = Recorder::create(&path, RecorderOptions::default()).map_err(value_error)?;
        let t_us = T0_US + self.step * TICK_US;
        self.pipeline.record_to(rec, t_us, &self.urdf_text).map_err(value_error)?;
        match shapes {
            Some(shapes) => self.pipeline.record_scene(shapes, t_us).map_err(value_error),
            None => Ok(()),
        }
    }

    /// Ends the recording: its final path (None if none was being made).
    fn finish_recording(&mut self) -> PyResult<Option<std::path::PathBuf>> {
        self.pipeline.finish_recording().map_err(value_error)
    }

    /// One 10 ms step: the operator's arms at `q_left_rad`, `q_right_rad` (θ1..θ7, SPEC.md's arm
    /// model), fingers aiming at `finger_intent_m` [left, right] on the pinch devices, and the
    /// clutch buttons `clutch_down` [left, right], the trunk turned by `trunk_turn_rad` from the
    /// operator's heading (the warm-up's turn on the spot); then the pipeline's tick. Returns what the
    /// operator can tell from the suit and the dashboard: the calibration's `stage`, each arm's
    /// `engaged`, `hold` (why the robot holds, None while driven), each finger's distance
    /// `x_f_m` and the force the pinch device pushes it with `finger_force_n`.
    #[pyo3(signature = (q_left_rad, q_right_rad, finger_intent_m, clutch_down, trunk_turn_rad = 0.0))]
    fn step<'py>(&mut self, py: Python<'py>, q_left_rad: [f64; 7], q_right_rad: [f64; 7], finger_intent_m: [f64; 2], clutch_down: [bool; 2], trunk_turn_rad: f64) -> PyResult<Bound<'py, PyDict>> {
        self.step += 1;
        let t_rel_us = self.step * TICK_US;
        let t_us = T0_US + t_rel_us;
        let state = BodyState {
            trunk_heading_rad: self.heading_rad + trunk_turn_rad,
            trunk_pitch_rad: 0.0,
            trunk_roll_rad: 0.0,
            p_torso_earth_m: Vector3::new(0.0, 0.0, 1.4),
            q_left_rad,
            q_right_rad,
        };
        let now = self.body.sensor_poses(&state);
        if self.poses.is_empty() {
            self.poses = vec![now.clone(), now.clone()];
        }
        self.poses.push(now);
        if self.poses.len() > 3 {
            self.poses.remove(0);
        }
        let board_us = BOARD_CLOCK.board_us(t_rel_us as f64);
        let dt_s = TICK_US as f64 * 1e-6;
        let mut datagrams: Vec<(Vec<u8>, SocketAddr)> = Vec::new();
        for k in 0..self.body.sensors.len() {
            let ((_, p0), (q1, p1), (q2, p2)) = (self.poses[0][k], self.poses[1][k], self.poses[2][k]);
            let specific_force_earth = (p2 - 2.0 * p1 + p0) / (dt_s * dt_s) + Vector3::new(0.0, 0.0, hapsuit_core::frames::GRAVITY_M_S2);
            let exact = ExactSample {
                gyr_rad_s: (q1.inverse() * q2).scaled_axis() / dt_s,
                acc_m_s2: q2.inverse() * specific_force_earth,
                mag_ut: q2.inverse() * self.field.field_earth_ut,
                q_earth_sensor: q2,
            };
            let (gyr, acc, mag) = match &mut self.errors {
                Some((errors, rng)) => errors[k].apply(rng, &exact, t_rel_us as f64 * 1e-6),
                None => (exact.gyr_rad_s.into(), exact.acc_m_s2.into(), exact.mag_ut.into()),
            };
            let sample = raw_sample(&self.settings, board_us, gyr, acc, mag);
            let imu = ImuPacket { settings: self.settings, samples: Window::from_slice(&[sample]).expect("one sample fits") };
            let packet = self.boards[k].link.outgoing(Payload::Imu(imu), board_us).map_err(value_error)?;
            datagrams.push((encoded(&packet, &self.key), self.boards[k].addr));
        }
        // The pinch boards' loops over the step, their state packets and heartbeats.
        for (h, intent_m) in finger_intent_m.into_iter().enumerate() {
            for j in 1..=(TICK_US as u64 / LOOP_PERIOD_US) {
                let t = ((self.step - 1) * TICK_US) as f64 + (j * LOOP_PERIOD_US) as f64;
                if let Some(s) = self.haptic[h].tick(t, intent_m) {
                    let b = &mut self.boards[7 + h];
                    let packet = b.link.outgoing(Payload::Haptic(s), BOARD_CLOCK.board_us(t)).map_err(value_error)?;
                    datagrams.push((encoded(&packet, &self.key), b.addr));
                }
            }
        }
        for (i, b) in self.boards.iter_mut().enumerate() {
            let inputs = if i >= 7 && clutch_down[i - 7] { hapsuit_proto::control::INPUT_CLUTCH } else { 0 };
            let changed = inputs != b.inputs;
            b.inputs = inputs;
            let heartbeat = Heartbeat { battery_mv: 3900, inputs, status: 0, rx_ok: 0, rx_rejected: 0, config_seq: 0 };
            let due = matches!(b.link.poll(board_us), BoardAction::HeartbeatDue);
            if due || changed {
                let packet = b.link.outgoing(Payload::Heartbeat(heartbeat), board_us).map_err(value_error)?;
                datagrams.push((encoded(&packet, &self.key), b.addr));
            }
        }
        for (bytes, addr) in datagrams {
            self.pipeline.datagram(&bytes, addr, t_us - 2_000).map_err(value_error)?;
        }
        self.pipeline.tick(t_us).map_err(value_error)?;
        self.host_packets(board_us, t_us)?;
        let d = PyDict::new(py);
        d.set_item("stage", self.pipeline.calibration.view().stage)?;
        d.set_item("calibrated", self.pipeline.calibration.result.is_some())?;
        d.set_item("hold", self.pipeline.view.hold.map(|h| h.describe()))?;
        d.set_item("engaged", Side::BOTH.map(|s| self.pipeline.engagement.engaged(s)))?;
        d.set_item("x_f_m", [0, 1].map(|h| self.haptic[h].device.x_f_m))?;
        d.set_item("finger_force_n", [0, 1].map(|h| self.haptic[h].device.motor_force_n))?;
        d.set_item("target_base_m", self.pipeline.view.target_base_m)?;
        Ok(d)
    }
}

impl PySteppedSuit {
    /// The host's packets of this tick delivered to the boards: pings answered (the pong reaches
    /// the host 1 ms later, before the next tick), set-points to the pinch boards' loops.
    fn host_packets(&mut self, board_us: u64, t_us: i64) -> PyResult<()> {
        let outgoing: Vec<_> = self.pipeline.receiver.take_outgoing().collect();
        let mut replies = Vec::new();
        for out in outgoing {
            let Some(i) = self.boards.iter().position(|b| b.addr == out.to) else { continue };
            let Ok(packet) = decode(out.data(), &self.key) else { continue };
            let b = &mut self.boards[i];
            if b.link.on_packet(&packet, board_us).is_err() {
                continue;
            }
            match packet.payload {
                Payload::Ping(ping) => {
                    let pong = Pong { ping_id: ping.ping_id, t_host_ping_us: packet.header.t_us, t_board_rx_us: board_us };
                    if let Ok(p) = b.link.outgoing(Payload::Pong(pong), board_us) {
                        replies.push((encoded(&p, &self.key), b.addr));
                    }
                }
                Payload::Setpoint(sp) if i >= 7 => self.haptic[i - 7].on_setpoint(sp, packet.header.seq),
                _ => {}
            }
        }
        for (bytes, addr) in replies {
            self.pipeline.datagram(&bytes, addr, t_us + 1_000).map_err(value_error)?;
        }
        Ok(())
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySteppedSuit>()
}
