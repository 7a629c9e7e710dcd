//! The live pipeline: datagrams in ([`Pipeline::datagram`]: receive stage, then each IMU sample
//! through its sensor's filter as it arrives), and a fixed-rate tick ([`Pipeline::tick`]: board
//! links and pings, the live calibration, the online body solver, mapping + CLIK + safety filter to
//! the robot back end, the grippers from the pinch devices and the haptic set-points back to them).
//!
//! Safety: which arm follows the operator and why the others hold is [`Engagement`]'s (the state
//! machine of `engagement.rs`); this file feeds it and carries out its [`Action`]s on the robot.
//! An arm holds (its measured joints are commanded) while a sensor of its chain has an estimate
//! older than `stale_us` (from the tick that sees it: 10 ms at 100 Hz), while it has no
//! calibration, while the robot reports itself disabled or in error, and on an emergency stop
//! (at once, in the command, then the robot's own stop). After a hold an arm moves again only
//! when the operator engages it ([`Pipeline::command`]: the dashboard's `engage`, or the clutch
//! button of its own side's pinch board, a toggle).

use std::net::SocketAddr;
use std::time::Instant;

use hapsuit_core::arm::{ArmModel, Calibration, Pose, Segment, Side};
use hapsuit_core::haptics::{
    BoardMode, BoardSetpoint, CouplingGains, CouplingMethod, FingerGripperMap, FingerHeard, ForceReflection, GripperCommand, HapticsError, HostCoupling, PinchDevice,
    ReflectParams,
};
use hapsuit_core::mapping::hand_pose_torso;
use hapsuit_core::orientation::{build, Method, OrientationError, Params};
use hapsuit_core::robot::RobotError;
use hapsuit_proto::control::INPUT_CLUTCH;
use hapsuit_proto::{CouplingMode, Payload, Setpoint, SuitKey};
use nalgebra::{Isometry3, Vector3};

use super::body::{chain, solve_arm};
use super::engagement::{Action, Engagement, Event, HoldReason, Outcome, RobotFault};
use super::boards::{haptic_board, haptic_side, imu_segment, side_index};
use super::record;
use crate::recording::{Recorder, RecordingError};
use super::calibrate::{LiveCalibration, LiveCalibrationParams, Phase};
use super::prompt::{prompt_now, step_name, Prompter};
use super::sensor::SensorFilter;
use super::teleop::Teleop;
use crate::backend::{ArmState, RobotBackend};
use crate::receiver::{Incoming, Receiver, ReceiverParams};
use crate::stats::{LatencyStats, Stage};

/// The pipeline's settings.
#[derive(Debug, Clone)]
pub struct PipelineParams {
    pub rate_hz: f64,
    /// A needed sensor's data older than this holds the robot [µs]. Default 100 ms.
    pub stale_us: i64,
    pub method: Method,
    pub filter_params: Params,
    pub receiver: ReceiverParams,
    pub calibration: LiveCalibrationParams,
    /// The operator's arms, left then right.
    pub human: [ArmModel; 2],
    pub table_z_m: f64,
    /// Engage at once when the first calibration completes (off by default: every engagement,
    /// the first included, is the operator's, through the clutch; safe by default).
    pub engage_after_calibration: bool,
    pub finger_map: FingerGripperMap,
    /// The coupling with the pinch devices: force reflection (default) or the paper's eq. (17).
    pub haptic_method: CouplingMethod,
    /// Settings of the force reflection.
    pub reflect: ReflectParams,
    /// Gains of eq. (17)'s coupling sent in each set-point (`haptic_method` paper).
    pub coupling_stiffness_n_per_m: f32,
    pub coupling_damping_n_s_per_m: f32,
    pub coupling_force_max_n: f32,
}

impl PipelineParams {
    pub fn new(human: [ArmModel; 2], table_z_m: f64) -> Self {
        Self {
            rate_hz: 100.0,
            stale_us: 100_000,
            method: Method::Hapsuit,
            filter_params: Params::new(),
            receiver: ReceiverParams::default(),
            calibration: LiveCalibrationParams::default(),
            human,
            table_z_m,
            engage_after_calibration: false,
            finger_map: FingerGripperMap::new(0.01, 0.09, 0.0, 0.1).expect("valid default map"),
            haptic_method: CouplingMethod::Reflect,
            reflect: ReflectParams::default(),
            coupling_stiffness_n_per_m: 2000.0,
            coupling_damping_n_s_per_m: 0.3,
            coupling_force_max_n: 10.0,
        }
    }
}

#[derive(Debug)]
pub enum PipelineError {
    Robot(RobotError),
    Backend(crate::backend::BackendError),
    Filter(OrientationError),
    Recording(RecordingError),
    Haptics(HapticsError),
}

impl std::fmt::Display for PipelineError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PipelineError::Robot(e) => write!(f, "robot model: {e}"),
            PipelineError::Backend(e) => write!(f, "robot back end: {e}"),
            PipelineError::Filter(e) => write!(f, "orientation filter: {e}"),
            PipelineError::Recording(e) => write!(f, "recording: {e}"),
            PipelineError::Haptics(e) => write!(f, "haptic coupling: {e}"),
        }
    }
}

impl std::error::Error for PipelineError {}

impl From<RobotError> for PipelineError {
    fn from(e: RobotError) -> Self {
        PipelineError::Robot(e)
    }
}
impl From<RecordingError> for PipelineError {
    fn from(e: RecordingError) -> Self {
        PipelineError::Recording(e)
    }
}
impl From<crate::backend::BackendError> for PipelineError {
    fn from(e: crate::backend::BackendError) -> Self {
        PipelineError::Backend(e)
    }
}

/// A pinch device as the host last heard it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PinchView {
    /// Index–thumb distance [m].
    pub x_f_m: Option<f64>,
    /// Its rate over the newest report's last two samples [m/s].
    pub v_f_m_s: f64,
    pub force_cmd_n: f64,
    pub setpoints_sent: u64,
}

/// Per-tick figures of the newest tick.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TickView {
    pub t_us: i64,
    pub ticks: u64,
    /// Why no arm is driven (`None` while one is): the first reason of the arms in use that
    /// blocks engagement, else [`HoldReason::AwaitingClutch`]. Each arm's own is
    /// [`Engagement::hold`].
    pub hold: Option<HoldReason>,
    pub hold_ticks: u64,
    /// Per side (left, right): the newest wrist position (shoulder-relative, torso) and joints.
    pub wrist_torso_m: [Option<[f64; 3]>; 2],
    pub q_human_rad: [Option<[f64; 7]>; 2],
    pub target_base_m: [Option<[f64; 3]>; 2],
    /// Every arm in use read enabled at this tick.
    pub robot_enabled: bool,
}

pub struct Pipeline {
    pub params: PipelineParams,
    pub receiver: Receiver,
    pub sensors: [SensorFilter; 7],
    pub calibration: LiveCalibration,
    pub teleop: Teleop,
    /// Which arm is engaged, and why the others hold.
    pub engagement: Engagement,
    pub backend: Box<dyn RobotBackend>,
    pub latency: LatencyStats,
    pub pinch: [PinchView; 2],
    pub view: TickView,
    /// The run's MCAP recording, if one is made ([`Pipeline::record_to`]).
    pub recorder: Option<Recorder>,
    /// What a recording needs to replay the run: the receiver's session seed, the key's id, and
    /// each sensor's IMU settings as last recorded; a write error of an operator event.
    session_seed: u32,
    key_id: String,
    recorded_settings: [Option<hapsuit_proto::ImuSettings>; 7],
    recording_error: Option<RecordingError>,
    /// The calibration's phase after the last recorded tick.
    phase_after_tick: Phase,
    robot_joint_names: [Vec<String>; 2],
    /// Newest datagram arrival whose samples a command used, per sensor [µs].
    arrival_us: [i64; 7],
    /// The link session each sensor's samples came in.
    session: [u32; 7],
    /// Per board id: its clutch input is down (each board reports only its own input).
    clutch_down: [bool; 256],
    /// A robot command that failed since the last tick: the robot is in error from that tick on.
    backend_error: Option<String>,
    /// The arms solved at this tick (their chain calibrated and fresh, the robot well).
    solved: [bool; 2],
    /// The robot's status last recorded (enabled, error), to record it when it changes.
    recorded_status: Option<(bool, Option<String>)>,
    measured: [ArmState; 2],
    /// The host's side of each pinch device's coupling.
    coupling: [HostCoupling; 2],
    last_tick_us: Option<i64>,
    /// The back end's arms (left, right): an arm not in use is never read, engaged or commanded.
    in_use: [bool; 2],
    /// What the operator is asked for, sent to the boards that show it.
    prompter: Prompter,
}

fn empty_arm() -> ArmState {
    ArmState { q_rad: Vec::with_capacity(8), dq_rad_s: Vec::with_capacity(8), gripper_opening_m: 0.0, gripper_force_n: 0.0, enabled: false }
}

fn us_since(t: Instant) -> i64 {
    t.elapsed().as_micros() as i64
}

impl Pipeline {
    pub fn new(
        params: PipelineParams,
        key: SuitKey,
        session_seed: u32,
        urdf_text: &str,
        backend: Box<dyn RobotBackend>,
    ) -> Result<Self, PipelineError> {
        let key_id = crate::replay::params::key_id(&key);
        // Live, the suit has just been switched on: its magnetometers' offsets are unknown (and
        // may be large), so hapsuit's filter learns them from power-on unless told otherwise.
        let mut filter_params = params.filter_params.clone();
        if params.method == Method::Hapsuit && !filter_params.iter().any(|(n, _)| n == "hard_iron_from_power_on") {
            filter_params.set("hard_iron_from_power_on", true);
        }
        let est = build(params.method, &filter_params).map_err(PipelineError::Filter)?;
        let teleop = Teleop::baxter(urdf_text, &params.human, params.table_z_m, 1.0 / params.rate_hz)?;
        let sides = backend.sides();
        let in_use = Side::BOTH.map(|s| sides.contains(&s));
        // The pinch devices' 1 kHz loop on the device of spec/pinch_device.toml.
        let reflect = ForceReflection::new(params.reflect, PinchDevice::spec().port(1e-3)).map_err(PipelineError::Haptics)?;
        let paper_gains = CouplingGains {
            k_h_n_per_m: f64::from(params.coupling_stiffness_n_per_m),
            b_h_n_s_per_m: f64::from(params.coupling_damping_n_s_per_m),
            f_max_n: f64::from(params.coupling_force_max_n),
        };
        let coupling = HostCoupling::new(params.haptic_method, params.finger_map, paper_gains, reflect);
        Ok(Self {
            in_use,
            engagement: Engagement::new(in_use),
            robot_joint_names: [teleop.arms[0].model.joint_names().to_vec(), teleop.arms[1].model.joint_names().to_vec()],
            receiver: Receiver::new(key, params.receiver.clone(), session_seed),
            sensors: std::array::from_fn(|_| SensorFilter::new(est.clone())),
            calibration: LiveCalibration::new(params.calibration),
            teleop,
            backend,
            latency: LatencyStats::default(),
            pinch: [PinchView::default(); 2],
            view: TickView::default(),
            recorder: None,
            session_seed,
            key_id,
            recorded_settings: [None; 7],
            recording_error: None,
            phase_after_tick: Phase::Idle,
            arrival_us: [i64::MIN; 7],
            session: [0; 7],
            clutch_down: [false; 256],
            backend_error: None,
            solved: [false; 2],
            recorded_status: None,
            measured: [empty_arm(), empty_arm()],
            coupling: [coupling.clone(), coupling],
            last_tick_us: None,
            prompter: Prompter::default(),
            params,
        })
    }

    /// Records the run from now on into `recorder`, starting with the robot's URDF.
    pub fn record_to(&mut self, mut recorder: Recorder, t_us: i64, urdf_text: &str) -> Result<(), PipelineError> {
        let json = crate::replay::params::to_json(&self.params, self.session_seed, &self.key_id, self.view.ticks, self.receiver.boards().len());
        record::params(&mut recorder, t_us, &json)?;
        recorder.robot_description(t_us, urdf_text)?;
        self.recorder = Some(recorder);
        self.recorded_status = None;
        Ok(())
    }

    /// Ends the recording: its final path.
    pub fn finish_recording(&mut self) -> Result<Option<std::path::PathBuf>, PipelineError> {
        Ok(match self.recorder.take() {
            Some(r) => Some(r.finish()?),
            None => None,
        })
    }

    /// Output period [µs].
    pub fn period_us(&self) -> i64 {
        (1e6 / self.params.rate_hz).round() as i64
    }

    pub fn estop(&self) -> bool {
        self.engagement.estop()
    }

    /// An operator's command ([`Event::Engage`], `Disengage`, `Toggle` of one arm,
    /// `EmergencyStop`, `ReleaseEmergencyStop`), carried out at once: the holds and the robot's
    /// stop reach the back end before this returns; an engagement takes the operator's hand at
    /// the next tick. Recorded unless refused.
    pub fn command(&mut self, event: Event) -> Outcome {
        let record = match &event {
            Event::Engage(s) => serde_json::json!({"event": "engage", "side": s.name()}),
            Event::Disengage(s) => serde_json::json!({"event": "disengage", "side": s.name()}),
            Event::Toggle(s) => serde_json::json!({"event": "toggle", "side": s.name()}),
            Event::EmergencyStop => serde_json::json!({"event": "estop", "on": true}),
            Event::ReleaseEmergencyStop => serde_json::json!({"event": "estop", "on": false}),
            other => unreachable!("{other:?} is the pipeline's own event, not an operator's command"),
        };
        let outcome = self.engage_event(event);
        if outcome.ok {
            self.record_event(record);
        }
        outcome
    }

    /// `event` through the state machine and its actions carried out, not recorded (a pinch
    /// board's clutch press: its datagram is the record).
    fn engage_event(&mut self, event: Event) -> Outcome {
        let mut outcome = self.engagement.handle(event);
        if let Err(e) = self.carry_out(&outcome.actions) {
            outcome.message = format!("{}; but the robot back end failed: {e}", outcome.message);
        }
        outcome
    }

    /// A clutch press as recorded before the commands named their arm (`{"event": "clutch"}`):
    /// it toggled every arm in use that could be toggled. Replays of such recordings only.
    pub fn legacy_clutch(&mut self) {
        for side in Side::BOTH {
            if self.engagement.engaged(side) || self.engagement.blocked(side).is_none() {
                self.command(Event::Toggle(side));
            }
        }
    }

    /// The robot commands of a transition: holds and the robot's stop now, engagements at the
    /// next tick (in `drive`, which has the operator's hand). A failure is also the robot's
    /// error from the next tick on.
    fn carry_out(&mut self, actions: &[Action]) -> Result<(), crate::backend::BackendError> {
        let mut first_error = None;
        for action in actions {
            let result = match *action {
                Action::Hold(side) => {
                    let k = side_index(side);
                    self.teleop.arms[k].mapper.disengage();
                    self.teleop.arms[k].target_base = None;
                    self.backend.hold(Some(side))
                }
                Action::Engage(_) => Ok(()),
                Action::EmergencyStop => self.backend.estop(),
                Action::ReleaseEmergencyStop => self.backend.release_estop(),
            };
            if let Err(e) = result {
                self.backend_error.get_or_insert_with(|| e.to_string());
                first_error.get_or_insert(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    }

    /// Redoes the pose the calibration refused ([`LiveCalibration::retry_pose`]), recorded.
    pub fn retry_pose(&mut self) -> Result<Pose, String> {
        let pose = self.calibration.retry_pose()?;
        self.record_event(serde_json::json!({"event": "retry_pose"}));
        Ok(pose)
    }

    /// Starts the quick N-pose re-calibration at `now_us` ([`LiveCalibration::quick_n`]),
    /// recorded with its time (and not as a calibration start: it keeps the heading).
    pub fn quick_n(&mut self, now_us: i64) -> Result<(), String> {
        self.calibration.quick_n(now_us)?;
        self.phase_after_tick.clone_from(&self.calibration.phase);
        self.record_event(serde_json::json!({"event": "quick_n", "t_us": now_us}));
        Ok(())
    }

    /// Uses `calibration` from now on ([`LiveCalibration::load`]), recorded in full (every
    /// number exactly, so that a replay uses the same).
    pub fn load_calibration(&mut self, calibration: Calibration) {
        self.record_event(serde_json::json!({"event": "load_calibration", "calibration": record::calibration_json(&calibration)}));
        self.calibration.load(calibration);
    }

    /// An operator's command into the recording, stamped with the newest tick's time; a write
    /// error is returned by the next tick.
    fn record_event(&mut self, event: serde_json::Value) {
        if let Some(rec) = &mut self.recorder {
            if let Err(e) = record::event(rec, self.view.t_us, &event) {
                self.recording_error.get_or_insert(e);
            }
        }
    }

    /// One datagram read at `arrival_us` on the pipeline clock.
    pub fn datagram(&mut self, bytes: &[u8], from: SocketAddr, arrival_us: i64) -> Result<Incoming, PipelineError> {
        if let Some(rec) = &mut self.recorder {
            record::raw(rec, arrival_us, from, bytes)?;
        }
        let t0 = Instant::now();
        let incoming = self.receiver.datagram(bytes, from, arrival_us);
        self.latency.record(Stage::Decode, us_since(t0));
        if let Incoming::Data { board_id, packet, arrival_us, .. } = &incoming {
            match &packet.payload {
                Payload::Imu(imu) => {
                    let Some(seg) = imu_segment(*board_id) else { return Ok(incoming) };
                    let t1 = Instant::now();
                    if let (Some(rec), false) = (&mut self.recorder, self.recorded_settings[seg.index()] == Some(imu.settings)) {
                        record::imu_settings(rec, seg.index(), *arrival_us, &imu.settings)?;
                        self.recorded_settings[seg.index()] = Some(imu.settings);
                    }
                    // A new session is a board that restarted: its stream (and clock) starts over.
                    if self.session[seg.index()] != packet.header.session {
                        self.session[seg.index()] = packet.header.session;
                        self.sensors[seg.index()].restart();
                    }
                    self.sensors[seg.index()].set_full_scale(&imu.settings);
                    let newest_board = imu.samples.as_slice().last().map_or(0, |s| s.t_us);
                    let mut used = false;
                    for s in imu.samples_si() {
                        let host = self.receiver.board_to_host_us(*board_id, s.t_us).unwrap_or_else(|| {
                            arrival_us - newest_board.saturating_sub(s.t_us) as i64
                        });
                        let k = seg.index();
                        if self.sensors[k].feed(&s, host) {
                            used = true;
                            if let (Some(rec), Some(e)) = (&mut self.recorder, self.sensors[k].newest) {
                                record::imu_sample(rec, k, host, &s, &e.q_earth_sensor)?;
                            }
                        }
                    }
                    if used {
                        self.arrival_us[seg.index()] = *arrival_us;
                    }
                    self.latency.record(Stage::Filter, us_since(t1));
                }
                Payload::Haptic(h) => {
                    if let (Some(side), Some(s)) = (haptic_side(*board_id), h.samples.as_slice().last()) {
                        let p = &mut self.pinch[side_index(side)];
                        p.x_f_m = Some(f64::from(s.x_f_um) * 1e-6);
                        if let [.., a, b] = h.samples.as_slice() {
                            p.v_f_m_s = f64::from(b.x_f_um - a.x_f_um) / (b.t_us.saturating_sub(a.t_us).max(1) as f64);
                        }
                        p.force_cmd_n = f64::from(s.force_cmd_mn) * 1e-3;
                    }
                }
                Payload::Heartbeat(hb) => {
                    // A pinch board's clutch button toggles its own side's arm, at the press;
                    // other boards have no clutch of an arm (spec/protocol.md).
                    let down = hb.inputs & INPUT_CLUTCH != 0;
                    let pressed = down && !self.clutch_down[usize::from(*board_id)];
                    self.clutch_down[usize::from(*board_id)] = down;
                    if let (true, Some(side)) = (pressed, haptic_side(*board_id)) {
                        self.engage_event(Event::Toggle(side));
                    }
                }
                _ => {}
            }
        }
        Ok(incoming)
    }

    /// What the robot reports at this tick: each arm in use read into `measured` (a read that
    /// fails, or a command that failed since the last tick, is the robot's error), and whether
    /// every arm read enabled.
    fn read_robot(&mut self) -> (Option<RobotFault>, bool) {
        let mut error = self.backend_error.take();
        let mut enabled = true;
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            if self.in_use[k] {
                match self.backend.arm_state_into(side, &mut self.measured[k]) {
                    Ok(()) => enabled &= self.measured[k].enabled,
                    Err(e) => {
                        error.get_or_insert_with(|| e.to_string());
                        enabled = false;
                    }
                }
            }
        }
        let fault = match (error, enabled) {
            (Some(e), _) => Some(RobotFault::Error(e)),
            (None, false) => Some(RobotFault::Disabled),
            (None, true) => None,
        };
        (fault, enabled)
    }

    /// Per side: whether the calibration mounts every sensor of its chain, and the first of them
    /// whose newest estimate is older than `stale_us` at `now_us` (or that has none).
    fn data_conditions(&self, now_us: i64) -> ([bool; 2], [Option<Segment>; 2]) {
        let cal = self.calibration.result.as_ref();
        let calibrated = Side::BOTH.map(|side| cal.is_some_and(|c| chain(side).iter().all(|seg| c.mountings.iter().any(|(s, _)| s == seg))));
        let stale = Side::BOTH.map(|side| {
            chain(side).into_iter().find(|seg| self.sensors[seg.index()].newest.is_none_or(|e| now_us - e.t_us > self.params.stale_us))
        });
        (calibrated, stale)
    }

    /// Why no arm is driven, if none is: the first blocking reason of the arms in use, else
    /// awaiting the clutch.
    fn pipeline_hold(&self) -> Option<HoldReason> {
        let sides = || Side::BOTH.into_iter().filter(|s| self.in_use[side_index(*s)]);
        if sides().any(|s| self.engagement.engaged(s)) {
            return None;
        }
        Some(sides().find_map(|s| self.engagement.blocked(s)).unwrap_or(HoldReason::AwaitingClutch))
    }

    /// One tick at `now_us`.
    pub fn tick(&mut self, now_us: i64) -> Result<(), PipelineError> {
        let dt_s = self.last_tick_us.map_or(1.0 / self.params.rate_hz, |t| ((now_us - t) as f64 * 1e-6).max(1e-6));
        self.last_tick_us = Some(now_us);
        if let Some(e) = self.recording_error.take() {
            return Err(e.into());
        }
        if let Some(rec) = &mut self.recorder {
            // A calibration (re)started since the last tick (`calibration.start` acts only here).
            if let (true, Phase::WarmUp { since_us }) = (self.calibration.phase != self.phase_after_tick, &self.calibration.phase) {
                record::event(rec, now_us, &serde_json::json!({"event": "calibration_start", "t_us": since_us}))?;
            }
            record::tick(rec, now_us, self.view.ticks)?;
        }
        self.receiver.poll(now_us);
        // Board (re)connections show in the sessions of their data (see `datagram`).
        self.receiver.take_events().for_each(drop);
        let had_calibration = self.calibration.result.is_some();
        let phase_before = self.recorder.is_some().then(|| self.calibration.phase.clone());
        self.calibration.tick(now_us, &self.sensors);
        if let (Some(rec), Some(before)) = (&mut self.recorder, &phase_before) {
            record::calibration_step(rec, now_us, before, &self.calibration.phase, &self.calibration.events, self.calibration.result.as_ref())?;
            self.phase_after_tick.clone_from(&self.calibration.phase);
        }
        let (fault, enabled) = self.read_robot();
        if let Some(rec) = &mut self.recorder {
            let error = match &fault {
                Some(RobotFault::Error(e)) => Some(e.clone()),
                _ => None,
            };
            if self.recorded_status.as_ref() != Some(&(enabled, error.clone())) {
                record::robot_status(rec, now_us, enabled, error.as_deref())?;
                self.recorded_status = Some((enabled, error));
            }
        }
        let (calibrated, stale) = self.data_conditions(now_us);
        let actions = self.engagement.observe(calibrated, stale, fault);
        // A hold that fails is the robot's error at the next tick, which holds again.
        let _ = self.carry_out(&actions);
        if !had_calibration && self.calibration.result.is_some() && self.params.engage_after_calibration {
            for side in Side::BOTH {
                self.engage_event(Event::Engage(side));
            }
        }
        self.view.t_us = now_us;
        self.view.ticks += 1;
        self.view.robot_enabled = enabled;
        self.drive(now_us, dt_s)?;
        self.view.hold = self.pipeline_hold();
        self.view.hold_ticks += u64::from(self.view.hold.is_some());
        self.haptics(now_us, dt_s);
        self.prompt(now_us)?;
        self.record_tick(now_us)?;
        self.backend.advance(dt_s);
        Ok(())
    }

    /// What the operator is asked for now ([`super::prompt`]).
    pub fn current_prompt(&self) -> hapsuit_proto::Prompt {
        prompt_now(&self.calibration, Side::BOTH.map(|s| self.engagement.hold(s)))
    }

    /// Sends the prompt to the boards that show it; a change goes into the recording.
    fn prompt(&mut self, now_us: i64) -> Result<(), PipelineError> {
        let p = self.current_prompt();
        if let (true, Some(rec)) = (self.prompter.tick(now_us, p, &mut self.receiver), &mut self.recorder) {
            record::prompt(rec, now_us, step_name(p.step), p.attempt, p.sides, self.calibration.view().message.as_deref())?;
        }
        Ok(())
    }

    fn record_tick(&mut self, now_us: i64) -> Result<(), PipelineError> {
        let gripper_m = [self.gripper_target(0).map(|c| c.opening_m), self.gripper_target(1).map(|c| c.opening_m)];
        let Some(rec) = &mut self.recorder else { return Ok(()) };
        let q: [_; 7] = std::array::from_fn(|k| self.sensors[k].newest.map(|e| e.q_earth_sensor));
        record::sensor_frames(rec, now_us, &q)?;
        // The robot's state first, both arms: a tick cut off before it is left out of a replay
        // whole, so nothing estimated at it may come before.
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let m = &self.measured[k];
            record::robot_arm(rec, side, now_us, &self.robot_joint_names[k], &m.q_rad, &m.dq_rad_s)?;
            record::gripper(rec, side, now_us, m.gripper_opening_m, m.gripper_force_n)?;
            // The simulator's contact truth, for the haptic evaluation only (never an input).
            if let (true, Some(f)) = (self.in_use[k], self.backend.gripper_contact_truth_n(side)) {
                record::gripper_contact(rec, side, now_us, f)?;
            }
        }
        // The operator's arms as solved at this tick (an arm that holds for stale data, no
        // calibration or the robot is not solved, and the view keeps its older values).
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let solved = self.solved[k];
            if let (true, Some(q)) = (solved, &self.view.q_human_rad[k]) {
                record::human_arm(rec, side, now_us, q)?;
            }
            if let (true, Some(p)) = (solved, self.view.wrist_torso_m[k]) {
                record::wrist(rec, side, now_us, p)?;
            }
            let m = &self.measured[k];
            // What `drive` and `haptics` commanded at this tick.
            if self.teleop.engaged(k) {
                record::robot_command(rec, side, now_us, &self.robot_joint_names[k], &self.teleop.arms[k].q_cmd_rad)?;
            }
            if let Some(opening_m) = gripper_m[k] {
                record::gripper_command(rec, side, now_us, opening_m)?;
            }
            if let Some(x_f) = self.pinch[k].x_f_m {
                let x_g = self.params.finger_map.gripper_to_finger(m.gripper_opening_m);
                record::haptic(rec, side, now_us, self.pinch[k].force_cmd_n, x_f, x_g)?;
            }
        }
        Ok(())
    }

    /// The operator's arms solved (each whose chain is calibrated and fresh, with the robot
    /// well), the engagements asked since the last tick taken at the hands now, and every
    /// engaged arm through mapping and CLIK to the robot.
    fn drive(&mut self, now_us: i64, dt_s: f64) -> Result<(), PipelineError> {
        self.solved = Side::BOTH.map(|s| !matches!(self.engagement.blocked(s), Some(r) if r != HoldReason::NotInUse));
        let Some(cal) = self.calibration.result.as_ref().filter(|_| self.solved.iter().any(|s| *s)) else { return Ok(()) };
        let t0 = Instant::now();
        let mut hands: [Option<Isometry3<f64>>; 2] = [None, None];
        for k in (0..2).filter(|k| self.solved[*k]) {
            let arm = &self.params.human[k];
            let row = solve_arm(arm, cal, &self.sensors, now_us);
            self.view.wrist_torso_m[k] = row.as_ref().map(|r| r.wrist_torso_m);
            self.view.q_human_rad[k] = row.as_ref().map(|r| r.q_rad);
            hands[k] = row.map(|r| hand_pose_torso(arm, &Vector3::from(r.wrist_torso_m), &r.q_rad));
        }
        self.latency.record(Stage::Body, us_since(t0));
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            if self.engagement.engaged(side) && !self.teleop.engaged(k) {
                match &hands[k] {
                    Some(h) => self.teleop.engage(k, h, &self.measured[k].q_rad)?,
                    // Not solvable although nothing blocks it (cannot happen with a fresh,
                    // mounted chain): it holds rather than engage later unasked.
                    None => {
                        self.engage_event(Event::Disengage(side));
                    }
                }
            }
        }
        if !(0..2).any(|k| self.teleop.engaged(k)) {
            return Ok(());
        }
        let clock = Instant::now();
        let times = self.teleop.tick(&hands, dt_s, || us_since(clock))?;
        self.latency.record(Stage::Mapping, times.mapping_us);
        self.latency.record(Stage::Clik, times.clik_us);
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            self.view.target_base_m[k] = self.teleop.arms[k].target_base.map(|t| t.translation.vector.into());
            if !self.teleop.engaged(k) {
                continue;
            }
            if let Err(e) = self.backend.command_joints(side, &self.teleop.arms[k].q_cmd_rad) {
                self.backend_error.get_or_insert_with(|| e.to_string());
            }
            for seg in chain(side) {
                let a = self.arrival_us[seg.index()];
                if a != i64::MIN {
                    self.latency.record(Stage::ArrivalToCommand, now_us - a);
                }
            }
        }
        Ok(())
    }

    /// The pinch device of arm `k` as last heard.
    fn finger_heard(&self, k: usize) -> Option<FingerHeard> {
        let p = &self.pinch[k];
        p.x_f_m.map(|x_f_m| FingerHeard { x_f_m, v_f_m_s: p.v_f_m_s, force_n: p.force_cmd_n })
    }

    /// What arm `k`'s gripper is commanded this tick, opening and holding force: from the
    /// operator's finger ([`HostCoupling::gripper_command`]), while the arm is engaged, with a
    /// pinch device reporting (what is commanded is what is recorded). A held arm's gripper keeps
    /// its last command: a carried object is not dropped (and the finger keeps feeling it).
    fn gripper_target(&self, k: usize) -> Option<GripperCommand> {
        self.finger_heard(k).filter(|_| self.teleop.engaged(k)).map(|f| self.coupling[k].gripper_command(&f))
    }

    /// Grippers follow the operator's fingers (while engaged); each connected pinch device gets
    /// the set-point of its coupling ([`HostCoupling::tick`]: eq. (17) to the gripper's opening,
    /// or force reflection of the gripper's force).
    fn haptics(&mut self, now_us: i64, dt_s: f64) {
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let finger = self.finger_heard(k);
            if let Some(cmd) = self.gripper_target(k) {
                if let Err(e) = self.backend.command_gripper_holding(side, cmd.opening_m, cmd.holding_force_n) {
                    self.backend_error.get_or_insert_with(|| e.to_string());
                }
            }
            let m = &self.measured[k];
            let c = self.coupling[k].tick(m.gripper_opening_m, m.gripper_force_n, dt_s, finger.as_ref());
            let id = haptic_board(side);
            let Some(board) = self.receiver.board_mut(id) else { continue };
            let Some(map) = board.clock.map() else { continue };
            let sp = wire_setpoint(&c, map.host_to_board_us(now_us));
            if self.receiver.send(id, Payload::Setpoint(sp), now_us).is_ok() {
                self.pinch[k].setpoints_sent += 1;
            }
        }
    }
}

/// A coupling's set-point on the wire, for the instant `t_board_us` on the board's clock.
pub fn wire_setpoint(c: &BoardSetpoint, t_board_us: u64) -> Setpoint {
    Setpoint {
        t_board_us,
        x_g_um: (c.x_g_m * 1e6).round() as i32,
        v_g_um_s: (c.v_g_m_s * 1e6).round() as i32,
        stiffness_n_per_m: c.gains.k_h_n_per_m as f32,
        damping_n_s_per_m: c.gains.b_h_n_s_per_m as f32,
        force_max_n: c.gains.f_max_n as f32,
        mode: match c.mode {
            BoardMode::Free => CouplingMode::Free,
            BoardMode::Couple => CouplingMode::Couple,
            BoardMode::Push => CouplingMode::Push,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::replay::backend::RecordedRobot;

    #[test]
    fn an_arm_not_in_use_gets_no_gripper_command() {
        let urdf = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/baxter/baxter.urdf")).unwrap();
        let arm = |side| ArmModel { side, upperarm_length_m: 0.3, forearm_length_m: 0.25, hand_length_m: 0.18, shoulder_width_m: 0.38 };
        // The back end has the left arm only.
        let left_only = RecordedRobot::new(vec![], [vec!["left_s0".into()], vec![]]);
        let mut p = Pipeline::new(PipelineParams::new([arm(Side::Left), arm(Side::Right)], -0.25), SuitKey::from_bytes([1; 32]), 7, &urdf, Box::new(left_only)).unwrap();
        assert_eq!(p.in_use, [true, false]);
        p.pinch[0].x_f_m = Some(0.03);
        p.pinch[1].x_f_m = Some(0.03);
        let refused = p.command(Event::Engage(Side::Right));
        assert!(!refused.ok && refused.message.contains("not in use"), "{refused:?}");
        assert_eq!(p.gripper_target(0), None, "no gripper moves while its arm holds");
        p.teleop.arms[0].mapper.engaged = true;
        let left = p.gripper_target(0).expect("the engaged left arm follows its finger");
        assert_eq!(left.opening_m, p.params.finger_map.finger_to_gripper(0.03));
        assert_eq!(p.gripper_target(1), None, "the right arm is not in use");
    }
}
