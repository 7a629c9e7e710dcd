//! What a live run writes to its MCAP recording (crate::recording): the run's parameters and the
//! URDF once at the start; every datagram as received (arrival time, source address); each IMU
//! sample with its estimate (and its magnetometer reading), each board's IMU settings when they
//! change; the operator's commands (emergency stop, clutch, calibration start, pose retry, quick
//! N-pose, calibration loaded) where they happened; per tick its time, the segments' orientations
//! on `/tf`, the operator's joints and wrists, the robot's measured joints and gripper, the
//! commands sent to it and the pinch devices' haptic signals; the live calibration's pose windows
//! and result, and what the operator was prompted for. Enough to replay the run ([`crate::replay`]) and to export it as a session
//! (spec/recording.md). This file has the channels and one function per message; the pipeline's
//! events ([`super::observer::Observed`]) become these messages in [`observer`].
//! Topic and frame names are static: recording a per-sample or per-tick message allocates nothing
//! here (the run's parameters, events and calibration steps are JSON text, written rarely).

pub mod observer;

use std::net::SocketAddr;

use hapsuit_core::arm::{Calibration, Side};
use hapsuit_core::session::CalibrationFile;
use hapsuit_core::frames::quat_to_wxyz;
use hapsuit_proto::{ImuSample, ImuSettings};
use nalgebra::UnitQuaternion;

use super::boards::side_index;
use super::calibrate::{CalibrationEvent, CalibrationStage};
use crate::recording::{FrameTransform, HapticSample, Recorder, RecordingError};

/// Per segment, in the order of `Segment::ALL`.
pub const IMU_TOPICS: [&str; 7] =
    ["/imu/torso", "/imu/left_upperarm", "/imu/left_forearm", "/imu/left_hand", "/imu/right_upperarm", "/imu/right_forearm", "/imu/right_hand"];
pub const SEGMENT_FRAMES: [&str; 7] =
    ["torso_sensor", "left_upperarm_sensor", "left_forearm_sensor", "left_hand_sensor", "right_upperarm_sensor", "right_forearm_sensor", "right_hand_sensor"];
pub const MAG_TOPICS: [&str; 7] = [
    "/imu/torso/mag", "/imu/left_upperarm/mag", "/imu/left_forearm/mag", "/imu/left_hand/mag", "/imu/right_upperarm/mag",
    "/imu/right_forearm/mag", "/imu/right_hand/mag",
];
pub const DEVICE_TOPICS: [&str; 7] = [
    "/imu/torso/device", "/imu/left_upperarm/device", "/imu/left_forearm/device", "/imu/left_hand/device",
    "/imu/right_upperarm/device", "/imu/right_forearm/device", "/imu/right_hand/device",
];
pub const RAW_TOPIC: &str = "/hapsuit/raw_packets";
pub const PARAMS_TOPIC: &str = "/hapsuit/params";
pub const EVENTS_TOPIC: &str = "/hapsuit/events";
pub const TICK_TOPIC: &str = "/hapsuit/tick";
pub const CALIBRATION_TOPIC: &str = "/hapsuit/calibration";
/// The robot's enabled state and back-end error, at the first tick and each tick it changed.
pub const ROBOT_STATUS_TOPIC: &str = "/robot/status";
/// What the pipeline asks of the operator, each time it changes (spec/recording.md).
pub const PROMPT_TOPIC: &str = "/hapsuit/prompts";
pub const HUMAN_TOPICS: [&str; 2] = ["/human/left/joint_states", "/human/right/joint_states"];
pub const WRIST_TOPICS: [&str; 2] = ["/human/left/wrist", "/human/right/wrist"];
const HUMAN_JOINTS: [&str; 7] = ["theta1", "theta2", "theta3", "theta4", "theta5", "theta6", "theta7"];
pub const ROBOT_TOPICS: [&str; 2] = ["/robot/left/joint_states", "/robot/right/joint_states"];
pub const ROBOT_COMMAND_TOPICS: [&str; 2] = ["/robot/left/command", "/robot/right/command"];
pub const GRIPPER_TOPICS: [&str; 2] = ["/robot/left/gripper", "/robot/right/gripper"];
pub const GRIPPER_COMMAND_TOPICS: [&str; 2] = ["/robot/left/gripper_command", "/robot/right/gripper_command"];
pub const GRIPPER_CONTACT_TOPICS: [&str; 2] = ["/sim/left/gripper_contact", "/sim/right/gripper_contact"];
const GRIPPER_JOINT: [&str; 1] = ["gripper"];
const HAPTIC_TOPICS: [&str; 2] = ["/haptic/left", "/haptic/right"];
const EARTH: &str = "earth";
const TORSO: &str = "torso";

/// A datagram as received at `arrival_us` from `from`.
pub fn raw(rec: &mut Recorder, arrival_us: i64, from: SocketAddr, data: &[u8]) -> Result<(), RecordingError> {
    // `SocketAddr`'s Display (`127.0.0.1:4000`, `[::1]:4000`) is what `parse` reads back.
    let mut source = [0u8; 64];
    let n = {
        use std::io::Write;
        let mut w = &mut source[..];
        let _ = write!(w, "{from}");
        64 - w.len()
    };
    rec.raw_packet(RAW_TOPIC, arrival_us, std::str::from_utf8(&source[..n]).unwrap_or("?"), data)
}

/// One sample fed to sensor `k`'s filter at `t_us`, with the estimate after it; its magnetometer
/// reading, when it has one, on the sensor's `/mag` topic.
pub fn imu_sample(rec: &mut Recorder, k: usize, t_us: i64, s: &ImuSample, q: &UnitQuaternion<f64>) -> Result<(), RecordingError> {
    rec.imu(IMU_TOPICS[k], t_us, SEGMENT_FRAMES[k], Some(quat_to_wxyz(q)), s.gyr_rad_s, s.acc_m_s2)?;
    match s.mag_ut {
        Some(m) if !s.mag_overflow => rec.magnetic_field(MAG_TOPICS[k], t_us, SEGMENT_FRAMES[k], m),
        _ => Ok(()),
    }
}

/// Sensor `k`'s device settings (SPEC.md's `[device.NAME]`), recorded when they change.
pub fn imu_settings(rec: &mut Recorder, k: usize, t_us: i64, s: &ImuSettings) -> Result<(), RecordingError> {
    let text = serde_json::json!({
        "gyro_range_rad_s": s.gyro_range.range_rad_s(),
        "accel_range_m_s2": s.accel_range.range_m_s2(),
        "mag_lsb_uT": s.mag_resolution.ut_per_lsb(),
    });
    rec.text(DEVICE_TOPICS[k], t_us, &text.to_string())
}

/// The run's parameters (JSON, [`crate::replay::params`]).
pub fn params(rec: &mut Recorder, t_us: i64, json: &str) -> Result<(), RecordingError> {
    rec.text(PARAMS_TOPIC, t_us, json)
}

/// An operator's command, where it happened among the datagrams and ticks.
pub fn event(rec: &mut Recorder, t_us: i64, event: &serde_json::Value) -> Result<(), RecordingError> {
    rec.text(EVENTS_TOPIC, t_us, &event.to_string())
}

/// The robot as read at a tick: every arm enabled, the back end's error (`None`: none).
pub fn robot_status(rec: &mut Recorder, t_us: i64, enabled: bool, error: Option<&str>) -> Result<(), RecordingError> {
    rec.text(ROBOT_STATUS_TOPIC, t_us, &serde_json::json!({"enabled": enabled, "error": error}).to_string())
}

/// The start of tick `index` at `t_us`.
pub fn tick(rec: &mut Recorder, t_us: i64, index: u64) -> Result<(), RecordingError> {
    rec.tick(TICK_TOPIC, t_us, index, "")
}

/// What the live calibration did in one tick (from stage `before` to `after` at `t_us`, its
/// `events`): the warm-up's end, a pose captured over its still window, the calibration made, or
/// refused.
pub fn calibration_step(rec: &mut Recorder, t_us: i64, before: &CalibrationStage, after: &CalibrationStage, events: &[CalibrationEvent], result: Option<&Calibration>) -> Result<(), RecordingError> {
    for e in events {
        let e = match e {
            CalibrationEvent::WarmUp { start_us, end_us, complete } => {
                serde_json::json!({"event": "warm_up", "start_us": start_us, "end_us": end_us, "magcal_complete": complete})
            }
            CalibrationEvent::Pose { pose, start_us, end_us } => {
                serde_json::json!({"event": "pose", "pose": pose.name(), "start_us": start_us, "end_us": end_us})
            }
        };
        rec.text(CALIBRATION_TOPIC, t_us, &e.to_string())?;
    }
    let e = match (after, result) {
        (CalibrationStage::Done, Some(c)) if before != after => serde_json::json!({"event": "done", "calibration": calibration_json(c)}),
        (CalibrationStage::Refused(m), _) if before != after => serde_json::json!({"event": "refused", "message": m}),
        _ => return Ok(()),
    };
    rec.text(CALIBRATION_TOPIC, t_us, &e.to_string())
}

/// What the operator is prompted for from `t_us` on (spec/recording.md): step, attempt, arms,
/// and the console's text.
pub fn prompt(rec: &mut Recorder, t_us: i64, step: &str, attempt: u8, sides: u8, message: Option<&str>) -> Result<(), RecordingError> {
    let e = serde_json::json!({"step": step, "attempt": attempt, "sides": sides, "message": message});
    rec.text(PROMPT_TOPIC, t_us, &e.to_string())
}

/// A calibration as spec/session.md's `calibration.json` (hapsuit-core's `CalibrationFile`: every
/// number as held, read back exactly by `crate::replay::inputs`).
pub fn calibration_json(c: &Calibration) -> serde_json::Value {
    serde_json::to_value(CalibrationFile::new(c)).expect("a calibration serialises")
}


/// One arm's wrist centre relative to its shoulder, torso frame [m].
pub fn wrist(rec: &mut Recorder, side: Side, t_us: i64, p_wrist_torso_m: [f64; 3]) -> Result<(), RecordingError> {
    rec.point(WRIST_TOPICS[side_index(side)], t_us, TORSO, p_wrist_torso_m)
}

/// The joint command sent to one robot arm at a tick.
pub fn robot_command(rec: &mut Recorder, side: Side, t_us: i64, names: &[String], q_rad: &[f64]) -> Result<(), RecordingError> {
    let n = names.len().min(8).min(q_rad.len());
    let refs: [&str; 8] = std::array::from_fn(|i| names.get(i).map_or("", String::as_str));
    rec.joint_state(ROBOT_COMMAND_TOPICS[side_index(side)], t_us, &refs[..n], &q_rad[..n], &[], &[])
}

/// One gripper as measured: opening [m] as the position, grip force [N] as the effort.
pub fn gripper(rec: &mut Recorder, side: Side, t_us: i64, opening_m: f64, force_n: f64) -> Result<(), RecordingError> {
    rec.joint_state(GRIPPER_TOPICS[side_index(side)], t_us, &GRIPPER_JOINT, &[opening_m], &[], &[force_n])
}

/// A simulated gripper's true contact force at a tick [N] (the simulator's truth, beside the
/// gripper's own estimate on `/robot/<side>/gripper`).
pub fn gripper_contact(rec: &mut Recorder, side: Side, t_us: i64, contact_force_n: f64) -> Result<(), RecordingError> {
    rec.joint_state(GRIPPER_CONTACT_TOPICS[side_index(side)], t_us, &GRIPPER_JOINT, &[], &[], &[contact_force_n])
}

/// The gripper opening commanded at a tick [m].
pub fn gripper_command(rec: &mut Recorder, side: Side, t_us: i64, opening_m: f64) -> Result<(), RecordingError> {
    rec.joint_state(GRIPPER_COMMAND_TOPICS[side_index(side)], t_us, &GRIPPER_JOINT, &[opening_m], &[], &[])
}

/// The sensors' orientations in the earth frame at one tick (those that have one).
pub fn sensor_frames(rec: &mut Recorder, t_us: i64, q: &[Option<UnitQuaternion<f64>>; 7]) -> Result<(), RecordingError> {
    let mut tf: [FrameTransform; 7] =
        std::array::from_fn(|_| FrameTransform { parent: EARTH, child: "", p_child_parent_m: [0.0; 3], q_parent_child_wxyz: [1.0, 0.0, 0.0, 0.0] });
    let mut n = 0;
    for (k, q) in q.iter().enumerate() {
        if let Some(q) = q {
            tf[n].child = SEGMENT_FRAMES[k];
            tf[n].q_parent_child_wxyz = quat_to_wxyz(q);
            n += 1;
        }
    }
    if n == 0 {
        return Ok(());
    }
    rec.transforms(t_us, &tf[..n])
}

pub fn human_arm(rec: &mut Recorder, side: Side, t_us: i64, q_rad: &[f64; 7]) -> Result<(), RecordingError> {
    rec.joint_state(HUMAN_TOPICS[side_index(side)], t_us, &HUMAN_JOINTS, q_rad, &[], &[])
}

/// A robot arm's joints; `names` its joint names (at most 8 are recorded).
pub fn robot_arm(rec: &mut Recorder, side: Side, t_us: i64, names: &[String], q_rad: &[f64], dq_rad_s: &[f64]) -> Result<(), RecordingError> {
    let n = names.len().min(8).min(q_rad.len());
    let refs: [&str; 8] = std::array::from_fn(|i| names.get(i).map_or("", String::as_str));
    let dq = &dq_rad_s[..dq_rad_s.len().min(n)];
    rec.joint_state(ROBOT_TOPICS[side_index(side)], t_us, &refs[..n], &q_rad[..n], dq, &[])
}

pub fn haptic(rec: &mut Recorder, side: Side, t_us: i64, force_n: f64, x_f_m: f64, x_g_m: f64) -> Result<(), RecordingError> {
    rec.haptic(HAPTIC_TOPICS[side_index(side)], t_us, &HapticSample { side: side.name(), force_n, x_f_m, x_g_m })
}
