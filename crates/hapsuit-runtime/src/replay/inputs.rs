//! What a replay feeds the pipeline, read from a recording: the run's parameters and URDF, then
//! in file order (the order the live pipeline saw them, since it records each as it handles it)
//! every datagram with its arrival time and source, every operator command and every tick, with the
//! robot's measured state recorded at each tick. A recording cut short (a crash, a kill) ends at
//! its last flushed chunk; the inputs then stop at the last tick whose robot state is complete.

use std::net::SocketAddr;
use std::path::Path;

use hapsuit_core::arm::{Calibration, Segment, SensorResidual, Side};
use hapsuit_core::session::CalibrationFile;
use nalgebra::{Quaternion, UnitQuaternion};

use crate::backend::ArmState;
use crate::pipeline::run::Command;
use crate::pipeline::record::{EVENTS_TOPIC, GRIPPER_TOPICS, PARAMS_TOPIC, RAW_TOPIC, ROBOT_STATUS_TOPIC, ROBOT_TOPICS, TICK_TOPIC};
use crate::recording::{decode, Recording};

use super::params::{from_json, RecordedRun};
use super::ReplayError;

/// One thing the live pipeline handled.
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    Datagram { arrival_us: i64, from: SocketAddr, data: Vec<u8> },
    /// An operator's command (`/hapsuit/events`), carried out by `pipeline::run::apply` at `t_us`.
    Command { t_us: i64, command: Command },
    Tick { t_us: i64 },
}

/// The robot's measured state at one tick, left then right (each arm's `enabled` as recorded),
/// and the back end's error then, if it had one (`/robot/status`; recordings made before it have
/// none: enabled, no error).
#[derive(Debug, Clone, PartialEq)]
pub struct TickState {
    pub arms: [ArmState; 2],
    pub error: Option<String>,
}

/// Everything a replay needs from one recording.
#[derive(Debug, Clone)]
pub struct RecordedInputs {
    pub run: RecordedRun,
    /// When the recording began (the parameters' stamp) [µs].
    pub start_us: i64,
    pub urdf: String,
    pub inputs: Vec<Input>,
    /// Per tick, in order.
    pub robot: Vec<TickState>,
    /// Each arm's joint names (from the recorded robot state).
    pub joint_names: [Vec<String>; 2],
    /// Ticks left out at the end (recorded, but their robot state was cut off), and the time of
    /// the first of them [µs]: what was recorded from it on is not replayed.
    pub ticks_cut: usize,
    pub cut_at_us: Option<i64>,
}

fn bad(path: &Path, message: impl Into<String>) -> ReplayError {
    ReplayError::File { path: path.to_path_buf(), message: message.into() }
}

fn empty_arm() -> ArmState {
    ArmState { q_rad: Vec::new(), dq_rad_s: Vec::new(), gripper_opening_m: 0.0, gripper_force_n: 0.0, enabled: true }
}

/// One `/hapsuit/events` message (spec/recording.md), as the recording observer (`pipeline/record/observer.rs`) writes it.
#[derive(serde::Deserialize)]
#[serde(tag = "event", rename_all = "snake_case", deny_unknown_fields)]
enum RecordedEvent {
    Estop { on: bool },
    Engage { side: String },
    Disengage { side: String },
    Toggle { side: String },
    /// Recorded before the commands named their arm.
    Clutch,
    CalibrationStart { t_us: i64 },
    RetryPose,
    QuickN { t_us: i64 },
    LoadCalibration { calibration: serde_json::Value },
}

/// The command of one `/hapsuit/events` message stamped `stamp_us`, and the time it acts at.
fn command(text: &str, stamp_us: i64) -> Result<(i64, Command), String> {
    let side = |name: &str| Side::from_name(name).ok_or_else(|| format!("field side: expected \"left\" or \"right\", found {name:?}"));
    Ok(match super::params::parse_json::<RecordedEvent>(text)? {
        RecordedEvent::Estop { on } => (stamp_us, Command::EmergencyStop(on)),
        RecordedEvent::Engage { side: s } => (stamp_us, Command::Engage(side(&s)?)),
        RecordedEvent::Disengage { side: s } => (stamp_us, Command::Disengage(side(&s)?)),
        RecordedEvent::Toggle { side: s } => (stamp_us, Command::Toggle(side(&s)?)),
        RecordedEvent::Clutch => (stamp_us, Command::LegacyClutch),
        RecordedEvent::CalibrationStart { t_us } => (t_us, Command::CalibrateStart),
        RecordedEvent::RetryPose => (stamp_us, Command::RetryPose),
        RecordedEvent::QuickN { t_us } => (t_us, Command::QuickN),
        RecordedEvent::LoadCalibration { calibration } => {
            (stamp_us, Command::LoadCalibration(recorded_calibration(&calibration).map_err(|e| format!("load_calibration: calibration: {e}"))?))
        }
    })
}

/// A loaded calibration as recorded in `/hapsuit/events`: spec/session.md's `calibration.json`
/// (`CalibrationFile`, with its `format`), or, in recordings made before issue 16, the "exact"
/// layout without one ([`HeldCalibrationV0`]); every number as it was held.
fn recorded_calibration(v: &serde_json::Value) -> Result<Calibration, String> {
    let named = |e: serde_path_to_error::Error<serde_json::Error>| format!("field {}: {}", e.path(), e.inner());
    if v.get("format").is_some() {
        let file: CalibrationFile = serde_path_to_error::deserialize(v).map_err(named)?;
        return file.to_calibration();
    }
    let held: HeldCalibrationV0 = serde_path_to_error::deserialize(v).map_err(named)?;
    let mountings = held
        .mountings
        .iter()
        .enumerate()
        .map(|(i, (name, [w, x, y, z]))| {
            let s = Segment::from_name(name).ok_or_else(|| format!("field mountings[{i}]: unknown segment {name:?}"))?;
            // As stored: the quaternion was unit when recorded, and renormalising could change a bit.
            Ok((s, UnitQuaternion::new_unchecked(Quaternion::new(*w, *x, *y, *z))))
        })
        .collect::<Result<_, String>>()?;
    let residuals = held
        .residuals
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let segment = Segment::from_name(&r.segment).ok_or_else(|| format!("field residuals[{i}].segment: unknown segment {:?}", r.segment))?;
            Ok(SensorResidual { segment, pose_deg: r.pose_deg, leave_one_out_deg: r.leave_one_out_deg })
        })
        .collect::<Result<_, String>>()?;
    Ok(Calibration { heading_rad: held.heading_rad, mountings, residuals })
}

/// A loaded calibration in recordings made before issue 16: mountings `[[segment, [w, x, y, z]],
/// ...]` in order, residuals `[{segment, pose_deg, leave_one_out_deg}, ...]`.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct HeldCalibrationV0 {
    heading_rad: f64,
    mountings: Vec<(String, [f64; 4])>,
    residuals: Vec<HeldResidualV0>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct HeldResidualV0 {
    segment: String,
    pose_deg: [f64; 3],
    leave_one_out_deg: [f64; 3],
}

impl RecordedInputs {
    /// Reads them from `rec` (the recording at `path`, named in errors).
    pub fn from_recording(path: &Path, rec: &Recording) -> Result<Self, ReplayError> {
        let mut run = None;
        let mut urdf = None;
        let mut inputs = Vec::new();
        let mut robot: Vec<([Option<ArmState>; 2], [bool; 2], (bool, Option<String>))> = Vec::new();
        // The robot's status as last recorded: it holds until the next `/robot/status`.
        let mut status: (bool, Option<String>) = (true, None);
        let mut joint_names: [Vec<String>; 2] = [Vec::new(), Vec::new()];
        let mut start_us = 0;
        for (i, m) in rec.messages.iter().enumerate() {
            let at = |e: decode::DecodeError| bad(path, format!("message {i} on {}: {e}", m.topic));
            let topic = m.topic.as_str();
            if topic == PARAMS_TOPIC {
                let text = decode::string_msg(&m.data).map_err(at)?;
                run = Some(from_json(&text).map_err(|e| bad(path, format!("{PARAMS_TOPIC}: {e}")))?);
                start_us = m.t_us;
            } else if topic == "/robot_description" {
                urdf = Some(decode::string_msg(&m.data).map_err(at)?);
            } else if topic == RAW_TOPIC {
                let (arrival_us, source, data) = decode::raw_packet(&m.data).map_err(at)?;
                let from = source.parse().map_err(|_| bad(path, format!("message {i} on {RAW_TOPIC}: source {source:?} is not an address (expected IP:PORT)")))?;
                inputs.push(Input::Datagram { arrival_us, from, data });
            } else if topic == EVENTS_TOPIC {
                let text = decode::string_msg(&m.data).map_err(at)?;
                let (t_us, command) = command(&text, m.t_us).map_err(|e| bad(path, format!("message {i} on {EVENTS_TOPIC}: {e}")))?;
                inputs.push(Input::Command { t_us, command });
            } else if topic == TICK_TOPIC {
                let (t_us, index, _) = decode::tick(&m.data).map_err(at)?;
                // Ticks are numbered on from those the pipeline had run when the recording began.
                let expected = run.as_ref().map_or(0, |r: &RecordedRun| r.ticks_before) + robot.len() as u64;
                if index != expected {
                    return Err(bad(path, format!("message {i} on {TICK_TOPIC}: tick {index} where tick {expected} was expected (a tick is missing)")));
                }
                inputs.push(Input::Tick { t_us });
                robot.push(([None, None], [false; 2], status.clone()));
            } else if topic == ROBOT_STATUS_TOPIC {
                let text = decode::string_msg(&m.data).map_err(at)?;
                let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(path, format!("message {i} on {topic}: not JSON: {e}")))?;
                let enabled = v.get("enabled").and_then(|e| e.as_bool()).ok_or_else(|| bad(path, format!("message {i} on {topic}: field enabled: expected true or false")))?;
                let error = v.get("error").and_then(|e| e.as_str()).map(str::to_string);
                status = (enabled, error);
                let Some(slot) = robot.last_mut() else { return Err(bad(path, format!("message {i} on {topic}: robot status before the first tick"))) };
                slot.2.clone_from(&status);
            } else if let Some(k) = ROBOT_TOPICS.iter().position(|t| *t == topic) {
                let js = decode::joint_state(&m.data).map_err(at)?;
                let Some(slot) = robot.last_mut() else { return Err(bad(path, format!("message {i} on {topic}: robot state before the first tick"))) };
                let arm = slot.0[k].get_or_insert_with(empty_arm);
                arm.q_rad = js.position;
                arm.dq_rad_s = js.velocity;
                if joint_names[k].is_empty() {
                    joint_names[k] = js.names;
                }
            } else if let Some(k) = GRIPPER_TOPICS.iter().position(|t| *t == topic) {
                let js = decode::joint_state(&m.data).map_err(at)?;
                let (Some(&opening), Some(&force)) = (js.position.first(), js.effort.first()) else {
                    return Err(bad(path, format!("message {i} on {topic}: expected the opening as position[0] and the force as effort[0]")));
                };
                let Some(slot) = robot.last_mut() else { return Err(bad(path, format!("message {i} on {topic}: gripper state before the first tick"))) };
                let arm = slot.0[k].get_or_insert_with(empty_arm);
                arm.gripper_opening_m = opening;
                arm.gripper_force_n = force;
                slot.1[k] = true;
            }
        }
        let run = run.ok_or_else(|| bad(path, format!("no {PARAMS_TOPIC} message: not a recording of the live pipeline that can be replayed (recorded before replay support, or not by hapsuit)")))?;
        let urdf = urdf.ok_or_else(|| bad(path, "no /robot_description message (the robot's URDF)"))?;
        // A tick is complete when both arms' joints and grippers were recorded at it.
        let complete = robot.iter().take_while(|(arms, grip, _)| arms.iter().all(Option::is_some) && grip.iter().all(|g| *g)).count();
        let ticks_cut = robot.len() - complete;
        let cut_at_us = (ticks_cut > 0)
            .then(|| inputs.iter().filter_map(|x| if let Input::Tick { t_us } = x { Some(*t_us) } else { None }).nth(complete))
            .flatten();
        if ticks_cut > 0 {
            // Drop everything from the first tick without its state on.
            let mut seen = 0;
            let end = inputs.iter().position(|x| {
                seen += usize::from(matches!(x, Input::Tick { .. }));
                seen > complete
            });
            inputs.truncate(end.unwrap_or(inputs.len()));
        }
        let robot = robot
            .into_iter()
            .take(complete)
            .map(|(arms, _, (enabled, error))| TickState { arms: arms.map(|a| ArmState { enabled, ..a.expect("complete") }), error })
            .collect();
        Ok(Self { run, start_us, urdf, inputs, robot, joint_names, ticks_cut, cut_at_us })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::record::calibration_json;
    use hapsuit_core::arm::segment::Link;
    use nalgebra::Vector3;

    #[test]
    fn a_loaded_calibration_reads_back_bit_for_bit_and_a_bad_one_says_where() {
        // w < 0, kept as held; the segments in their order (read back in it, whatever the JSON
        // object's).
        let q = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3) * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 3.0);
        let q = UnitQuaternion::new_unchecked(-q.into_inner());
        assert!(q.w < 0.0);
        let residual = SensorResidual { segment: Segment::Arm(Side::Left, Link::Hand), pose_deg: [0.1, 1.0 / 3.0, 2.5], leave_one_out_deg: [0.7, 0.2, 1e-7] };
        let c = Calibration { heading_rad: 0.1 + 0.2, mountings: vec![(Segment::Torso, q), (Segment::Arm(Side::Left, Link::Hand), UnitQuaternion::identity())], residuals: vec![residual] };
        let event = serde_json::json!({"event": "load_calibration", "calibration": calibration_json(&c)}).to_string();
        assert!(event.contains("\"format\":\"hapsuit-calibration/1\""), "{event}");
        assert_eq!(command(&event, 5), Ok((5, Command::LoadCalibration(c.clone()))));
        // As recorded before issue 16 (no format, mountings as a list): the same, exactly.
        let old = format!(
            r#"{{"event": "load_calibration", "calibration": {{"heading_rad": {}, "mountings": [["torso", [{}, {}, {}, {}]], ["left_hand", [1, 0, 0, 0]]], "residuals": [{{"segment": "left_hand", "pose_deg": [0.1, {}, 2.5], "leave_one_out_deg": [0.7, 0.2, 1e-7]}}]}}}}"#,
            0.1 + 0.2, q.w, q.i, q.j, q.k, 1.0 / 3.0
        );
        assert_eq!(command(&old, 5), Ok((5, Command::LoadCalibration(c))));
        let e = command(r#"{"event": "load_calibration", "calibration": {"heading_rad": 0, "mountings": [["torso", [1, 0, 0]]], "residuals": []}}"#, 5);
        assert_eq!(e, Err("load_calibration: calibration: field mountings[0][1]: invalid length 3, expected an array of length 4".into()));
        let e = command(r#"{"event": "load_calibration", "calibration": {"format": "hapsuit-calibration/1", "heading_rad": 0, "mountings": {"torso": [1, 0, 0]}}}"#, 5);
        assert_eq!(e, Err("load_calibration: calibration: field mountings.torso: expected 4 numbers, found 3".into()));
        assert_eq!(command(r#"{"event": "quick_n"}"#, 5), Err("missing field `t_us`".into()));
        assert_eq!(command(r#"{"event": "quick_n", "t_us": 9}"#, 5), Ok((9, Command::QuickN)));
        assert_eq!(command(r#"{"event": "calibration_start", "t_us": 7}"#, 5), Ok((7, Command::CalibrateStart)));
        assert_eq!(command(r#"{"event": "estop", "on": false}"#, 5), Ok((5, Command::EmergencyStop(false))));
        assert_eq!(command(r#"{"event": "retry_pose"}"#, 5), Ok((5, Command::RetryPose)));
        assert_eq!(command(r#"{"event": "engage", "side": "left"}"#, 5), Ok((5, Command::Engage(Side::Left))));
        assert_eq!(command(r#"{"event": "disengage", "side": "right"}"#, 5), Ok((5, Command::Disengage(Side::Right))));
        assert_eq!(command(r#"{"event": "toggle", "side": "up"}"#, 5), Err("field side: expected \"left\" or \"right\", found \"up\"".into()));
        let e = command(r#"{"event": "jump"}"#, 5).unwrap_err();
        assert!(e.contains("unknown variant `jump`"), "{e}");
        let e = command(r#"{"event": "estop", "on": true, "why": "x"}"#, 5).unwrap_err();
        assert!(e.contains("unknown field `why`"), "{e}");
        assert_eq!(command(r#"{"event": "clutch"}"#, 5), Ok((5, Command::LegacyClutch)));
    }
}
