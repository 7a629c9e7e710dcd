//! What the pipeline tells its observer as it runs ([`Observed`]): the recording
//! ([`super::record::observer`]) is written from these alone, so no stage holds recording code.
//! Each is told with its time on the pipeline clock; what is borrowed is the pipeline's own state
//! at that moment (nothing is copied for an observer).

use std::net::SocketAddr;

use hapsuit_core::arm::{Calibration, Side};
use hapsuit_proto::{ImuSample, ImuSettings};
use nalgebra::UnitQuaternion;

use super::calibrate::{CalibrationEvent, CalibrationStage};
use crate::backend::ArmState;

/// An operator's command the pipeline carried out (a refused one is not told).
#[derive(Debug, Clone, Copy)]
pub enum Operator<'a> {
    Engage(Side),
    Disengage(Side),
    Toggle(Side),
    EmergencyStop,
    ReleaseEmergencyStop,
    RetryPose,
    /// The quick N-pose re-calibration started at `t_us`, the calibration now in `stage` (not a
    /// calibration start: it keeps the heading).
    QuickN { t_us: i64, stage: &'a CalibrationStage },
    /// A saved calibration taken into use.
    LoadCalibration(&'a Calibration),
}

/// One thing that happened in the pipeline.
#[derive(Debug, Clone, Copy)]
pub enum Observed<'a> {
    /// A datagram as received, before anything reads it.
    Datagram { from: SocketAddr, bytes: &'a [u8] },
    /// The IMU settings a sensor's packet states (every packet: the observer keeps the changes).
    ImuSettings { sensor: usize, settings: &'a ImuSettings },
    /// A sample that went through sensor `sensor`'s filter, with the estimate after it.
    ImuSample { sensor: usize, sample: &'a ImuSample, q_earth_sensor: &'a UnitQuaternion<f64> },
    Operator(Operator<'a>),
    /// Tick `index` begins; `stage`: the calibration's as the operator's calls since the last tick
    /// left it (a calibration started there shows as a warm-up not seen at the last tick).
    TickStart { index: u64, stage: &'a CalibrationStage },
    /// What the live calibration did in the tick, from stage `before` to `after`.
    Calibration { before: &'a CalibrationStage, after: &'a CalibrationStage, events: &'a [CalibrationEvent], result: Option<&'a Calibration> },
    /// The robot as read at the tick: every arm in use enabled, the back end's error.
    RobotStatus { enabled: bool, error: Option<&'a str> },
    /// The operator is asked for something new.
    Prompt { step: &'static str, attempt: u8, sides: u8, message: Option<&'a str> },
    /// What the tick measured, solved and commanded.
    TickEnd(&'a TickRecord<'a>),
}

/// The end of a tick: the sensors' orientations and each arm's figures.
#[derive(Debug, Clone)]
pub struct TickRecord<'a> {
    /// Per sensor (`Segment::ALL`'s order), its newest estimate.
    pub q_earth_sensor: [Option<UnitQuaternion<f64>>; 7],
    /// Left, right.
    pub arms: [ArmRecord<'a>; 2],
}

/// One side at the end of a tick.
#[derive(Debug, Clone)]
pub struct ArmRecord<'a> {
    pub joint_names: &'a [String],
    /// The robot arm as read at the tick.
    pub measured: &'a ArmState,
    /// A simulated gripper's true contact force (an arm in use, a simulator) [N].
    pub contact_truth_n: Option<f64>,
    /// The operator's joints and wrist (shoulder-relative, torso frame [m]), when solved at this tick.
    pub q_human_rad: Option<&'a [f64; 7]>,
    pub wrist_torso_m: Option<[f64; 3]>,
    /// The joint command sent at this tick (an engaged arm).
    pub command_rad: Option<&'a [f64]>,
    /// The gripper opening commanded at this tick [m].
    pub gripper_command_m: Option<f64>,
    /// The pinch device's haptic signals: force commanded [N], finger opening [m], the gripper's
    /// opening on the finger's scale [m].
    pub haptic: Option<(f64, f64, f64)>,
}
