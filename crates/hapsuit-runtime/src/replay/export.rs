//! A recording as the files of a `hapsuit-session/1` folder (SPEC.md), from what the live
//! pipeline recorded (no key needed): `session.toml` (the operator's lengths, one sensor per
//! segment that sent samples, each board's device settings, the live calibration's phases),
//! `imu.csv` (every sample each sensor's filter took, at its time on the pipeline clock),
//! `arms.csv` (the live estimates at each tick) and, when the live calibration succeeded,
//! `calibration.json` (spec/session.md). The caller writes them (atomically).
//!
//! Phases: `warmup` the live calibration's warm-up (its start to the N-pose prompt), `N`, `T`, `F` the
//! still windows the live calibration captured, `task` from the end of the F-pose to the last
//! sample.

use std::collections::HashMap;
use std::path::Path;

use hapsuit_core::arm::{Segment, Side};
use hapsuit_core::session::arms_csv::{write_arms_csv, ArmRow};
use hapsuit_core::session::device::DeviceSettings;
use hapsuit_core::session::imu_csv::{write_imu_csv, ImuSeries};
use hapsuit_core::session::meta::{Phase, SensorInfo, SessionMeta, Subject};

use super::inputs::RecordedInputs;
use super::{read, ReplayError};
use crate::pipeline::record::{CALIBRATION_TOPIC, DEVICE_TOPICS, HUMAN_TOPICS, IMU_TOPICS, MAG_TOPICS, WRIST_TOPICS};
use crate::recording::{decode, Recording};

/// The folder's files and what went into them.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionExport {
    pub session_toml: String,
    pub imu_csv: String,
    pub arms_csv: String,
    /// `None` when the live calibration did not complete.
    pub calibration_json: Option<String>,
    /// Samples per sensor (segment name).
    pub samples: Vec<(String, usize)>,
    pub arm_rows: usize,
    pub phases: Vec<Phase>,
    /// The recording was finished (not cut short).
    pub complete: bool,
}

fn bad(path: &Path, message: impl Into<String>) -> ReplayError {
    ReplayError::File { path: path.to_path_buf(), message: message.into() }
}

fn json(path: &Path, i: usize, topic: &str, data: &[u8]) -> Result<serde_json::Value, ReplayError> {
    let text = decode::string_msg(data).map_err(|e| bad(path, format!("message {i} on {topic}: {e}")))?;
    serde_json::from_str(&text).map_err(|e| bad(path, format!("message {i} on {topic}: not JSON: {e}")))
}

fn device(path: &Path, i: usize, topic: &str, v: &serde_json::Value) -> Result<DeviceSettings, ReplayError> {
    let num = |k: &str| v.get(k).and_then(|x| x.as_f64()).ok_or_else(|| bad(path, format!("message {i} on {topic}: field {k}: expected a number")));
    Ok(DeviceSettings { gyro_range_rad_s: num("gyro_range_rad_s")?, accel_range_m_s2: num("accel_range_m_s2")?, mag_lsb_ut: num("mag_lsb_uT")? })
}

/// The calibration's phases, and its result, from the recorded calibration steps and events.
fn phases(path: &Path, rec: &Recording, last_sample_us: i64) -> Result<(Vec<Phase>, Option<serde_json::Value>), ReplayError> {
    let mut poses: Vec<Phase> = Vec::new();
    let mut warm_up: Option<Phase> = None;
    let mut result = None;
    for (i, m) in rec.messages.iter().enumerate().filter(|(_, m)| m.topic == CALIBRATION_TOPIC) {
        let v = json(path, i, &m.topic, &m.data)?;
        match v.get("event").and_then(|e| e.as_str()) {
            Some("pose") => {
                let field = |k: &str| v.get(k).ok_or_else(|| bad(path, format!("message {i} on {CALIBRATION_TOPIC}: field {k}: missing")));
                let name = field("pose")?.as_str().unwrap_or_default().to_string();
                let (start_us, end_us) = (field("start_us")?.as_i64().unwrap_or(0), field("end_us")?.as_i64().unwrap_or(0));
                // A new N-pose begins a new calibration (a retry): forget the last one's poses.
                if name == "N" {
                    poses.clear();
                    result = None;
                }
                // A pose asked again replaces the one before.
                poses.retain(|p| p.name != name);
                poses.push(Phase { name, start_us, end_us });
            }
            Some("warm_up") => {
                let field = |k: &str| v.get(k).and_then(|t| t.as_i64()).ok_or_else(|| bad(path, format!("message {i} on {CALIBRATION_TOPIC}: field {k}: expected an integer")));
                warm_up = Some(Phase { name: "warmup".into(), start_us: field("start_us")?, end_us: field("end_us")? });
            }
            Some("done") => result = v.get("calibration").cloned(),
            _ => {}
        }
    }
    let mut out = Vec::new();
    // The warm-up that ended before the poses (a quick N-pose has none).
    let first_pose = poses.first().map_or(i64::MAX, |p| p.start_us);
    out.extend(warm_up.filter(|w| w.end_us <= first_pose && w.end_us > w.start_us));
    let task_start = poses.iter().find(|p| p.name == "F").map(|p| p.end_us);
    out.extend(poses);
    if let Some(start) = task_start.filter(|&s| last_sample_us > s) {
        out.push(Phase { name: "task".into(), start_us: start, end_us: last_sample_us });
    }
    Ok((out, result))
}

/// Reads the recording at `path` and makes the session's files.
pub fn export(path: &Path) -> Result<SessionExport, ReplayError> {
    let rec = read(path)?;
    let inputs = RecordedInputs::from_recording(path, &rec)?;
    let mut series: Vec<ImuSeries> = Segment::ALL.iter().map(|s| ImuSeries::new(&s.name())).collect();
    let mut mags: Vec<HashMap<i64, [f64; 3]>> = vec![HashMap::new(); 7];
    let mut devices: [Option<DeviceSettings>; 7] = [None; 7];
    let mut human: [HashMap<i64, [f64; 7]>; 2] = [HashMap::new(), HashMap::new()];
    let mut wrists: [Vec<(i64, [f64; 3])>; 2] = [Vec::new(), Vec::new()];
    for (i, m) in rec.messages.iter().enumerate() {
        let topic = m.topic.as_str();
        let at = |e: decode::DecodeError| bad(path, format!("message {i} on {topic}: {e}"));
        if let Some(k) = IMU_TOPICS.iter().position(|t| *t == topic) {
            let imu = decode::imu(&m.data).map_err(at)?;
            let s = &mut series[k];
            // One row per sensor and instant: a sample mapped onto an instant already taken is left out.
            if s.t_us.last().is_none_or(|&t| imu.t_us > t) {
                s.push(imu.t_us, imu.gyr_rad_s, imu.acc_m_s2, [f64::NAN; 3]);
            }
        } else if let Some(k) = MAG_TOPICS.iter().position(|t| *t == topic) {
            let (t, b) = decode::magnetic_field(&m.data).map_err(at)?;
            mags[k].insert(t, b);
        } else if let Some(k) = DEVICE_TOPICS.iter().position(|t| *t == topic) {
            if devices[k].is_none() {
                devices[k] = Some(device(path, i, topic, &json(path, i, topic, &m.data)?)?);
            }
        } else if let Some(k) = HUMAN_TOPICS.iter().position(|t| *t == topic) {
            let js = decode::joint_state(&m.data).map_err(at)?;
            let q: [f64; 7] = js.position.as_slice().try_into().map_err(|_| bad(path, format!("message {i} on {topic}: expected 7 joint angles, found {}", js.position.len())))?;
            human[k].insert(js.t_us, q);
        } else if let Some(k) = WRIST_TOPICS.iter().position(|t| *t == topic) {
            wrists[k].push(decode::point_stamped(&m.data).map_err(at)?);
        }
    }
    for (s, m) in series.iter_mut().zip(&mags) {
        for (t, b) in s.t_us.iter().zip(s.mag_ut.iter_mut()) {
            if let Some(v) = m.get(t) {
                *b = *v;
            }
        }
    }
    let used: Vec<usize> = (0..7).filter(|&k| !series[k].is_empty()).collect();
    if used.is_empty() {
        return Err(bad(path, "no IMU samples (/imu/<segment>): nothing to export"));
    }
    let last_sample_us = used.iter().filter_map(|&k| series[k].t_us.last().copied()).max().unwrap_or(0);
    let (phases, calibration) = phases(path, &rec, last_sample_us)?;
    let arm = &inputs.run.params.human[0];
    let meta = SessionMeta {
        subject: Subject {
            upperarm_length_m: arm.upperarm_length_m,
            forearm_length_m: arm.forearm_length_m,
            hand_length_m: arm.hand_length_m,
            shoulder_width_m: arm.shoulder_width_m,
        },
        sensors: used
            .iter()
            .map(|&k| SensorInfo { name: series[k].name.clone(), segment: Segment::ALL[k], device: devices[k].unwrap_or_else(DeviceSettings::paper) })
            .collect(),
        phases: phases.clone(),
    };
    let mut rows: Vec<ArmRow> = Vec::new();
    for (k, side) in Side::BOTH.into_iter().enumerate() {
        for (t_us, w) in &wrists[k] {
            if let Some(q) = human[k].get(t_us) {
                rows.push(ArmRow { t_us: *t_us, side, wrist_torso_m: *w, q_rad: *q, flags: 0 });
            }
        }
    }
    // Time order, left before right at one instant (spec/session.md).
    rows.sort_by_key(|r| (r.t_us, r.side != Side::Left));
    let calibration_json = calibration.map(|mut c| {
        c["method"] = serde_json::json!(inputs.run.params.method.name());
        serde_json::to_string_pretty(&c).expect("JSON values serialise") + "\n"
    });
    let kept: Vec<ImuSeries> = used.iter().map(|&k| series[k].clone()).collect();
    Ok(SessionExport {
        session_toml: meta.to_toml(),
        imu_csv: write_imu_csv(&kept),
        arms_csv: write_arms_csv(&rows, &[], &[]),
        calibration_json,
        samples: kept.iter().map(|s| (s.name.clone(), s.len())).collect(),
        arm_rows: rows.len(),
        phases,
        complete: rec.complete,
    })
}
