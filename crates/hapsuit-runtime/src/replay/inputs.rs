//! What a replay feeds the pipeline, read from a recording: the run's parameters and URDF, then
//! in file order (the order the live pipeline saw them, since it records each as it handles it)
//! every datagram with its arrival time and source, every operator event and every tick, with the
//! robot's measured state recorded at each tick. A recording cut short (a crash, a kill) ends at
//! its last flushed chunk; the inputs then stop at the last tick whose robot state is complete.

use std::net::SocketAddr;
use std::path::Path;

use crate::backend::ArmState;
use crate::pipeline::record::{EVENTS_TOPIC, GRIPPER_TOPICS, PARAMS_TOPIC, RAW_TOPIC, ROBOT_TOPICS, TICK_TOPIC};
use crate::recording::{decode, Recording};

use super::params::{from_json, RecordedRun};
use super::ReplayError;

/// An operator's command (`/hapsuit/events`).
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    EmergencyStop(bool),
    Clutch,
    CalibrationStart { t_us: i64 },
}

/// One thing the live pipeline handled.
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    Datagram { arrival_us: i64, from: SocketAddr, data: Vec<u8> },
    Event(Event),
    Tick { t_us: i64 },
}

/// The robot's measured state at one tick, left then right.
pub type TickState = [ArmState; 2];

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
    /// Ticks left out at the end (recorded, but their robot state was cut off).
    pub ticks_cut: usize,
}

fn bad(path: &Path, message: impl Into<String>) -> ReplayError {
    ReplayError::File { path: path.to_path_buf(), message: message.into() }
}

fn empty_arm() -> ArmState {
    ArmState { q_rad: Vec::new(), dq_rad_s: Vec::new(), gripper_opening_m: 0.0, gripper_force_n: 0.0, enabled: true }
}

/// The event of one `/hapsuit/events` message.
fn event(text: &str) -> Result<Event, String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    match v.get("event").and_then(|e| e.as_str()) {
        Some("estop") => v.get("on").and_then(|b| b.as_bool()).map(Event::EmergencyStop).ok_or_else(|| "estop: field on: expected true or false".into()),
        Some("clutch") => Ok(Event::Clutch),
        Some("calibration_start") => {
            v.get("t_us").and_then(|t| t.as_i64()).map(|t_us| Event::CalibrationStart { t_us }).ok_or_else(|| "calibration_start: field t_us: expected an integer".into())
        }
        other => Err(format!("field event: expected estop, clutch or calibration_start, found {other:?}")),
    }
}

impl RecordedInputs {
    /// Reads them from `rec` (the recording at `path`, named in errors).
    pub fn from_recording(path: &Path, rec: &Recording) -> Result<Self, ReplayError> {
        let mut run = None;
        let mut urdf = None;
        let mut inputs = Vec::new();
        let mut robot: Vec<([Option<ArmState>; 2], [bool; 2])> = Vec::new();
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
                inputs.push(Input::Event(event(&text).map_err(|e| bad(path, format!("message {i} on {EVENTS_TOPIC}: {e}")))?));
            } else if topic == TICK_TOPIC {
                let (t_us, index, _) = decode::tick(&m.data).map_err(at)?;
                // Ticks are numbered on from those the pipeline had run when the recording began.
                let expected = run.as_ref().map_or(0, |r: &RecordedRun| r.ticks_before) + robot.len() as u64;
                if index != expected {
                    return Err(bad(path, format!("message {i} on {TICK_TOPIC}: tick {index} where tick {expected} was expected (a tick is missing)")));
                }
                inputs.push(Input::Tick { t_us });
                robot.push(([None, None], [false; 2]));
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
        let complete = robot.iter().take_while(|(arms, grip)| arms.iter().all(Option::is_some) && grip.iter().all(|g| *g)).count();
        let ticks_cut = robot.len() - complete;
        if ticks_cut > 0 {
            // Drop everything from the first tick without its state on.
            let mut seen = 0;
            let end = inputs.iter().position(|x| {
                seen += usize::from(matches!(x, Input::Tick { .. }));
                seen > complete
            });
            inputs.truncate(end.unwrap_or(inputs.len()));
        }
        let robot = robot.into_iter().take(complete).map(|(arms, _)| arms.map(|a| a.expect("complete"))).collect();
        Ok(Self { run, start_us, urdf, inputs, robot, joint_names, ticks_cut })
    }
}
