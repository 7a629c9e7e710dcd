//! The recording as an observer of the pipeline ([`super::super::observer::Observed`]): each
//! event into its MCAP channels (the functions of [`super`]), keeping what only the recording
//! needs: the IMU settings and the robot's status last written (written again when they change),
//! and the calibration's stage after the last tick (to see a calibration started between ticks).

use std::path::PathBuf;

use hapsuit_core::arm::Side;
use hapsuit_proto::ImuSettings;

use super::super::calibrate::CalibrationStage;
use super::super::observer::{Observed, Operator, TickRecord};
use crate::recording::markers::{self, SceneShapes};
use crate::recording::{Recorder, RecordingError};

/// The scene's markers are written every this often [µs] (20 Hz: the objects move smoothly in
/// Foxglove at a fifth of the per-tick messages' rate).
pub const SCENE_PERIOD_US: i64 = 50_000;

pub struct RecordingObserver {
    recorder: Recorder,
    settings: [Option<ImuSettings>; 7],
    status: Option<(bool, Option<String>)>,
    stage_after_tick: CalibrationStage,
    /// The robot world's table and objects' shapes, once told (`set_scene`), and when their
    /// markers were last written.
    scene: Option<SceneShapes>,
    scene_written_us: Option<i64>,
}

impl RecordingObserver {
    /// Starts the recording at `t_us` with the run's parameters (`params_json`) and the robot's URDF.
    pub fn start(mut recorder: Recorder, t_us: i64, params_json: &str, urdf_text: &str) -> Result<Self, RecordingError> {
        super::params(&mut recorder, t_us, params_json)?;
        recorder.robot_description(t_us, urdf_text)?;
        Ok(Self { recorder, settings: [None; 7], status: None, stage_after_tick: CalibrationStage::Idle, scene: None, scene_written_us: None })
    }

    /// The shapes of the robot world's table and objects (from whoever knows them: the MuJoCo
    /// back end's caller; the pipeline knows the objects' places, not their shapes): from now on
    /// the objects are recorded as markers every [`SCENE_PERIOD_US`] (`scene_due`, `scene`).
    pub fn set_scene(&mut self, shapes: SceneShapes) {
        self.scene = Some(shapes);
        self.scene_written_us = None;
    }

    /// Whether the scene's markers are due at `t_us` (shapes told, none written for a period).
    pub fn scene_due(&self, t_us: i64) -> bool {
        self.scene.is_some() && self.scene_written_us.is_none_or(|t| t_us - t >= SCENE_PERIOD_US)
    }

    /// The table and `objects` (name, centre [m, base frame], held) as markers at `t_us`
    /// (`recording::markers`); nothing before the shapes are told.
    pub fn scene(&mut self, t_us: i64, objects: &[(String, [f64; 3], bool)]) -> Result<(), RecordingError> {
        let Some(shapes) = &self.scene else { return Ok(()) };
        markers::write_scene(&mut self.recorder, t_us, shapes, objects)?;
        self.scene_written_us = Some(t_us);
        Ok(())
    }

    /// Ends the recording: its final path.
    pub fn finish(self) -> Result<PathBuf, RecordingError> {
        self.recorder.finish()
    }

    /// `what`, which happened at `t_us`, into the recording.
    pub fn observe(&mut self, t_us: i64, what: &Observed) -> Result<(), RecordingError> {
        let rec = &mut self.recorder;
        match *what {
            Observed::Datagram { from, bytes } => super::raw(rec, t_us, from, bytes),
            Observed::ImuSettings { sensor, settings } if self.settings[sensor] != Some(*settings) => {
                super::imu_settings(rec, sensor, t_us, settings)?;
                self.settings[sensor] = Some(*settings);
                Ok(())
            }
            Observed::ImuSettings { .. } => Ok(()),
            Observed::ImuSample { sensor, sample, q_earth_sensor } => super::imu_sample(rec, sensor, t_us, sample, q_earth_sensor),
            Observed::Operator(op) => {
                if let Operator::QuickN { stage, .. } = op {
                    self.stage_after_tick.clone_from(stage);
                }
                super::event(rec, t_us, &operator_json(&op))
            }
            Observed::TickStart { index, stage } => {
                if let (true, CalibrationStage::WarmUp { since_us }) = (*stage != self.stage_after_tick, stage) {
                    super::event(rec, t_us, &serde_json::json!({"event": "calibration_start", "t_us": since_us}))?;
                }
                super::tick(rec, t_us, index)
            }
            Observed::Calibration { before, after, events, result } => {
                super::calibration_step(rec, t_us, before, after, events, result)?;
                self.stage_after_tick.clone_from(after);
                Ok(())
            }
            Observed::RobotStatus { enabled, error } => {
                if self.status.as_ref().is_some_and(|(e, err)| *e == enabled && err.as_deref() == error) {
                    return Ok(());
                }
                super::robot_status(rec, t_us, enabled, error)?;
                self.status = Some((enabled, error.map(str::to_owned)));
                Ok(())
            }
            Observed::Prompt { step, attempt, sides, message } => super::prompt(rec, t_us, step, attempt, sides, message),
            Observed::TickEnd(r) => tick_end(rec, t_us, r),
        }
    }
}

/// An operator's command as `/hapsuit/events` has it (spec/recording.md).
fn operator_json(op: &Operator) -> serde_json::Value {
    match op {
        Operator::Engage(s) => serde_json::json!({"event": "engage", "side": s.name()}),
        Operator::Disengage(s) => serde_json::json!({"event": "disengage", "side": s.name()}),
        Operator::Toggle(s) => serde_json::json!({"event": "toggle", "side": s.name()}),
        Operator::EmergencyStop => serde_json::json!({"event": "estop", "on": true}),
        Operator::ReleaseEmergencyStop => serde_json::json!({"event": "estop", "on": false}),
        Operator::RetryPose => serde_json::json!({"event": "retry_pose"}),
        Operator::QuickN { t_us, .. } => serde_json::json!({"event": "quick_n", "t_us": t_us}),
        Operator::LoadCalibration(c) => serde_json::json!({"event": "load_calibration", "calibration": super::calibration_json(c)}),
    }
}

/// The end of a tick: the sensors' frames; the robot's state first, both arms (a tick cut off
/// before it is left out of a replay whole, so nothing estimated at it may come before); then
/// the operator's arms as solved and what was commanded.
fn tick_end(rec: &mut Recorder, t_us: i64, r: &TickRecord) -> Result<(), RecordingError> {
    super::sensor_frames(rec, t_us, &r.q_earth_sensor)?;
    for (a, side) in r.arms.iter().zip(Side::BOTH) {
        let m = a.measured;
        super::robot_arm(rec, side, t_us, a.joint_names, &m.q_rad, &m.dq_rad_s)?;
        super::gripper(rec, side, t_us, m.gripper_opening_m, m.gripper_force_n)?;
        // The simulator's contact truth, for the haptic evaluation only (never an input).
        if let Some(f) = a.contact_truth_n {
            super::gripper_contact(rec, side, t_us, f)?;
        }
    }
    for (a, side) in r.arms.iter().zip(Side::BOTH) {
        if let Some(q) = a.q_human_rad {
            super::human_arm(rec, side, t_us, q)?;
        }
        if let Some(p) = a.wrist_torso_m {
            super::wrist(rec, side, t_us, p)?;
        }
        if let Some(q) = a.command_rad {
            super::robot_command(rec, side, t_us, a.joint_names, q)?;
        }
        if let Some(opening_m) = a.gripper_command_m {
            super::gripper_command(rec, side, t_us, opening_m)?;
        }
        if let Some((force_n, x_f_m, x_g_m)) = a.haptic {
            super::haptic(rec, side, t_us, force_n, x_f_m, x_g_m)?;
        }
    }
    Ok(())
}
