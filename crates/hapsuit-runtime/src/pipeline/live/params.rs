//! The pipeline's settings ([`PipelineParams`]), its error, and what it shows of the newest tick
//! ([`TickView`], [`PinchView`]).

use hapsuit_core::arm::ArmModel;
use hapsuit_core::haptics::{CouplingGains, CouplingMethod, FingerGripperMap, HapticsError, ReflectParams};
use hapsuit_core::orientation::{Method, OrientationError, Params};
use hapsuit_core::robot::RobotError;

use super::super::calibrate::LiveCalibrationParams;
use super::super::engagement::HoldReason;
use crate::receiver::ReceiverParams;
use crate::recording::RecordingError;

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
    /// Gains of eq. (17)'s coupling sent in each set-point (`haptic_method` paper), as the
    /// set-point carries them (f32); default [`CouplingGains::PAPER`].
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
            finger_map: FingerGripperMap::DEFAULT,
            haptic_method: CouplingMethod::Reflect,
            reflect: ReflectParams::default(),
            coupling_stiffness_n_per_m: CouplingGains::PAPER.k_h_n_per_m as f32,
            coupling_damping_n_s_per_m: CouplingGains::PAPER.b_h_n_s_per_m as f32,
            coupling_force_max_n: CouplingGains::PAPER.f_max_n as f32,
        }
    }
}

/// What stops the pipeline.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error("robot model: {0}")]
    Robot(#[from] RobotError),
    #[error("robot back end: {0}")]
    Backend(#[from] crate::backend::BackendError),
    #[error("orientation filter: {0}")]
    Filter(OrientationError),
    #[error("recording: {0}")]
    Recording(#[from] RecordingError),
    #[error("haptic coupling: {0}")]
    Haptics(HapticsError),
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
    /// [`super::super::Engagement::hold`].
    pub hold: Option<HoldReason>,
    pub hold_ticks: u64,
    /// Per side (left, right): the newest wrist position (shoulder-relative, torso) and joints.
    pub wrist_torso_m: [Option<[f64; 3]>; 2],
    pub q_human_rad: [Option<[f64; 7]>; 2],
    pub target_base_m: [Option<[f64; 3]>; 2],
    /// Every arm in use read enabled at this tick.
    pub robot_enabled: bool,
}

