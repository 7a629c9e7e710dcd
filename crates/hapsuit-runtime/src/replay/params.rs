//! The run's parameters as the recording holds them (`/hapsuit/params`, JSON, spec/recording.md):
//! every field of [`PipelineParams`] by name, the receiver's session seed (so that a replay hands
//! out the same session ids), the suit key's id (never the key), and how far the pipeline had run
//! when the recording began. Numbers are written shortest-round-trip, so they read back exactly.
//! The parameters' `Debug` text is kept too: a replay compares it with the parameters it rebuilt,
//! which shows a field this file does not know (added since) instead of replaying without it.

use hapsuit_core::arm::{ArmModel, CalibrationParams, PoseCheckParams, Side};
use hapsuit_core::haptics::{CouplingMethod, FingerGripperMap, ReflectParams};
use hapsuit_core::orientation::{ParamValue, Params};
use hapsuit_core::timing::ClockSyncParams;
use hapsuit_proto::{LinkParams, SuitKey};
use serde_json::{json, Value};

use crate::board_clock::BoardClockParams;
use crate::pipeline::calibrate::LiveCalibrationParams;
use crate::pipeline::PipelineParams;
use crate::receiver::ReceiverParams;
use crate::stats::BoardStatsParams;

pub const FORMAT: &str = "hapsuit-run/1";

/// A key's public id: the first 8 bytes of its BLAKE2s MAC (the packets' own) over the text
/// `hapsuit key id`, in hex. It names the key without revealing it
/// (`hashlib.blake2s(b"hapsuit key id", key=key, digest_size=16).hexdigest()[:16]` in Python).
pub fn key_id(key: &SuitKey) -> String {
    hapsuit_proto::mac::tag(key, b"hapsuit key id")[..8].iter().map(|b| format!("{b:02x}")).collect()
}

/// What `/hapsuit/params` holds.
#[derive(Debug, Clone)]
pub struct RecordedRun {
    pub params: PipelineParams,
    pub session_seed: u32,
    pub key_id: String,
    /// Ticks the pipeline had run, and boards it knew, when the recording began (0 and 0 for a
    /// recording that can be replayed from its start).
    pub ticks_before: u64,
    pub boards_before: u64,
    /// `format!("{params:?}")` at recording time.
    pub debug: String,
}

fn arm_json(a: &ArmModel) -> Value {
    json!({"side": a.side.name(), "upperarm_length_m": a.upperarm_length_m, "forearm_length_m": a.forearm_length_m,
           "hand_length_m": a.hand_length_m, "shoulder_width_m": a.shoulder_width_m})
}

/// The JSON text of `/hapsuit/params`.
pub fn to_json(p: &PipelineParams, session_seed: u32, key_id: &str, ticks_before: u64, boards_before: usize) -> String {
    let filter: Vec<Value> = p
        .filter_params
        .iter()
        .map(|(name, v)| match v {
            ParamValue::Number(x) => json!([name, x]),
            ParamValue::Flag(b) => json!([name, b]),
        })
        .collect();
    let r = &p.receiver;
    let (l, c, s) = (&r.link, &r.board_clock, &r.stats);
    let cal = &p.calibration;
    let f = &p.finger_map;
    json!({
        "format": FORMAT,
        "session_seed": session_seed,
        "key_id": key_id,
        "ticks_before": ticks_before,
        "boards_before": boards_before,
        "rate_hz": p.rate_hz,
        "stale_us": p.stale_us,
        "method": p.method.name(),
        "filter_params": filter,
        "receiver": {
            "link": {"timeout_us": l.timeout_us, "keepalive_us": l.keepalive_us,
                     "heartbeat_interval_ms": l.heartbeat_interval_ms, "board_timeout_ms": l.board_timeout_ms},
            "board_clock": {"board_clock_bits": c.board_clock_bits, "ping_interval_us": c.ping_interval_us,
                            "ping_timeout_us": c.ping_timeout_us,
                            "sync": {"window_us": c.sync.window_us, "bucket_us": c.sync.bucket_us,
                                     "min_drift_span_us": c.sync.min_drift_span_us,
                                     "max_drift_ppm": c.sync.max_drift_ppm, "max_round_trip_us": c.sync.max_round_trip_us}},
            "stats": {"sequence_bits": s.sequence_bits, "sequence_window": s.sequence_window, "rate_window_us": s.rate_window_us},
        },
        "calibration": {"warm_up_max_s": cal.warm_up_max_s, "warm_up_motion_s": cal.warm_up_motion_s, "window_s": cal.window_s, "still_rad_s": cal.still_rad_s,
                        "pose_timeout_s": cal.pose_timeout_s, "max_attempts": cal.max_attempts,
                        "pose_tolerance_deg": cal.check.tolerance_deg, "max_pose_misfit_deg": cal.fit.max_pose_misfit_deg},
        "human": [arm_json(&p.human[0]), arm_json(&p.human[1])],
        "table_z_m": p.table_z_m,
        "engage_after_calibration": p.engage_after_calibration,
        "finger_map": {"finger_closed_m": f.finger_closed_m, "finger_open_m": f.finger_open_m,
                       "gripper_closed_m": f.gripper_closed_m, "gripper_open_m": f.gripper_open_m},
        "haptic_method": p.haptic_method.name(),
        "reflect": {"k_local_n_per_m": p.reflect.k_local_n_per_m, "b_local_n_s_per_m": p.reflect.b_local_n_s_per_m,
                    "f_max_n": p.reflect.f_max_n, "hold_n": p.reflect.hold_n, "touch_n": p.reflect.touch_n, "release_n": p.reflect.release_n, "let_go_m": p.reflect.let_go_m, "drift_recovery": p.reflect.drift_recovery},
        "coupling_stiffness_n_per_m": p.coupling_stiffness_n_per_m,
        "coupling_damping_n_s_per_m": p.coupling_damping_n_s_per_m,
        "coupling_force_max_n": p.coupling_force_max_n,
        "debug": format!("{p:?}"),
    })
    .to_string()
}

/// A JSON object's fields by path, with errors that name the path.
struct Fields<'a> {
    v: &'a Value,
    path: String,
}

impl<'a> Fields<'a> {
    fn get(&self, key: &str) -> Result<Fields<'a>, String> {
        let path = if self.path.is_empty() { key.to_string() } else { format!("{}.{key}", self.path) };
        match self.v.get(key) {
            Some(v) => Ok(Fields { v, path }),
            None => Err(format!("field {path}: missing")),
        }
    }
    fn f64(&self, key: &str) -> Result<f64, String> {
        let f = self.get(key)?;
        f.v.as_f64().ok_or_else(|| format!("field {}: expected a number, found {}", f.path, f.v))
    }
    fn u64(&self, key: &str) -> Result<u64, String> {
        let f = self.get(key)?;
        f.v.as_u64().ok_or_else(|| format!("field {}: expected an unsigned integer, found {}", f.path, f.v))
    }
    fn i64(&self, key: &str) -> Result<i64, String> {
        let f = self.get(key)?;
        f.v.as_i64().ok_or_else(|| format!("field {}: expected an integer, found {}", f.path, f.v))
    }
    fn narrow<T: TryFrom<u64>>(&self, key: &str) -> Result<T, String> {
        let v = self.u64(key)?;
        T::try_from(v).map_err(|_| format!("field {}.{key}: {v} is out of range", self.path))
    }
    fn bool(&self, key: &str) -> Result<bool, String> {
        let f = self.get(key)?;
        f.v.as_bool().ok_or_else(|| format!("field {}: expected true or false, found {}", f.path, f.v))
    }
    fn str(&self, key: &str) -> Result<&'a str, String> {
        let f = self.get(key)?;
        f.v.as_str().ok_or_else(|| format!("field {}: expected a string, found {}", f.path, f.v))
    }
    fn array(&self, key: &str) -> Result<Vec<Fields<'a>>, String> {
        let f = self.get(key)?;
        let items = f.v.as_array().ok_or_else(|| format!("field {}: expected an array", f.path))?;
        Ok(items.iter().enumerate().map(|(i, v)| Fields { v, path: format!("{}[{i}]", f.path) }).collect())
    }
}

fn arm_from(f: &Fields) -> Result<ArmModel, String> {
    let side = f.str("side")?;
    Ok(ArmModel {
        side: Side::from_name(side).ok_or_else(|| format!("field {}.side: expected \"left\" or \"right\", found {side:?}", f.path))?,
        upperarm_length_m: f.f64("upperarm_length_m")?,
        forearm_length_m: f.f64("forearm_length_m")?,
        hand_length_m: f.f64("hand_length_m")?,
        shoulder_width_m: f.f64("shoulder_width_m")?,
    })
}

fn filter_params(f: &Fields) -> Result<Params, String> {
    let mut out = Params::new();
    for item in f.array("filter_params")? {
        let pair = item.v.as_array().filter(|a| a.len() == 2);
        let bad = || format!("field {}: expected [name, number or true/false]", item.path);
        let pair = pair.ok_or_else(bad)?;
        let name = pair[0].as_str().ok_or_else(bad)?;
        match (&pair[1].as_f64(), &pair[1].as_bool()) {
            (Some(x), _) => out.set(name, *x),
            (_, Some(b)) => out.set(name, *b),
            _ => return Err(bad()),
        };
    }
    Ok(out)
}

/// Reads `/hapsuit/params`; errors name the field and what was expected.
pub fn from_json(text: &str) -> Result<RecordedRun, String> {
    let v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let root = Fields { v: &v, path: String::new() };
    let format = root.str("format")?;
    if format != FORMAT {
        return Err(format!("field format: expected \"{FORMAT}\", found {format:?}"));
    }
    let method = root.str("method")?;
    let method = method.parse().map_err(|e| format!("field method: {e}"))?;
    let rec = root.get("receiver")?;
    let (l, c, s) = (rec.get("link")?, rec.get("board_clock")?, rec.get("stats")?);
    let sync = c.get("sync")?;
    let receiver = ReceiverParams {
        link: LinkParams {
            timeout_us: l.u64("timeout_us")?,
            keepalive_us: l.u64("keepalive_us")?,
            heartbeat_interval_ms: l.narrow("heartbeat_interval_ms")?,
            board_timeout_ms: l.narrow("board_timeout_ms")?,
        },
        board_clock: BoardClockParams {
            board_clock_bits: c.narrow("board_clock_bits")?,
            ping_interval_us: c.i64("ping_interval_us")?,
            ping_timeout_us: c.i64("ping_timeout_us")?,
            sync: ClockSyncParams {
                window_us: sync.i64("window_us")?,
                bucket_us: sync.i64("bucket_us")?,
                min_drift_span_us: sync.i64("min_drift_span_us")?,
                max_drift_ppm: sync.f64("max_drift_ppm")?,
                max_round_trip_us: sync.i64("max_round_trip_us")?,
            },
        },
        stats: BoardStatsParams {
            sequence_bits: s.narrow("sequence_bits")?,
            sequence_window: s.u64("sequence_window")?,
            rate_window_us: s.i64("rate_window_us")?,
        },
    };
    let cal = root.get("calibration")?;
    let human = root.array("human")?;
    if human.len() != 2 {
        return Err(format!("field human: expected the left and the right arm, found {} arms", human.len()));
    }
    let fm = root.get("finger_map")?;
    let params = PipelineParams {
        rate_hz: root.f64("rate_hz")?,
        stale_us: root.i64("stale_us")?,
        method,
        filter_params: filter_params(&root)?,
        receiver,
        calibration: LiveCalibrationParams {
            warm_up_max_s: cal.f64("warm_up_max_s")?,
            warm_up_motion_s: cal.f64("warm_up_motion_s")?,
            window_s: cal.f64("window_s")?,
            still_rad_s: cal.f64("still_rad_s")?,
            pose_timeout_s: cal.f64("pose_timeout_s")?,
            max_attempts: cal.narrow("max_attempts")?,
            check: PoseCheckParams { tolerance_deg: cal.f64("pose_tolerance_deg")? },
            fit: CalibrationParams { max_pose_misfit_deg: cal.f64("max_pose_misfit_deg")? },
        },
        human: [arm_from(&human[0])?, arm_from(&human[1])?],
        table_z_m: root.f64("table_z_m")?,
        engage_after_calibration: root.bool("engage_after_calibration")?,
        finger_map: FingerGripperMap::new(fm.f64("finger_closed_m")?, fm.f64("finger_open_m")?, fm.f64("gripper_closed_m")?, fm.f64("gripper_open_m")?)
            .map_err(|e| format!("field finger_map: {e}"))?,
        // Recordings from before force reflection ran the paper's coupling.
        haptic_method: match root.v.get("haptic_method") {
            Some(_) => CouplingMethod::from_name(root.str("haptic_method")?).map_err(|e| format!("field haptic_method: {e}"))?,
            None => CouplingMethod::Paper,
        },
        reflect: match root.v.get("reflect") {
            Some(_) => {
                let r = root.get("reflect")?;
                // Recordings from before the gripper's holding force (a moving wall,
                // `model_tau_s`) have none of its settings: the defaults.
                let d = ReflectParams::default();
                let since_hold = |key: &str, default: f64| if r.v.get("model_tau_s").is_some() { Ok(default) } else { r.f64(key) };
                ReflectParams {
                    k_local_n_per_m: r.f64("k_local_n_per_m")?,
                    b_local_n_s_per_m: r.f64("b_local_n_s_per_m")?,
                    f_max_n: r.f64("f_max_n")?,
                    hold_n: since_hold("hold_n", d.hold_n)?,
                    touch_n: r.f64("touch_n")?,
                    release_n: r.f64("release_n")?,
                    let_go_m: since_hold("let_go_m", d.let_go_m)?,
                    drift_recovery: since_hold("drift_recovery", d.drift_recovery)?,
                }
            }
            None => ReflectParams::default(),
        },
        coupling_stiffness_n_per_m: root.f64("coupling_stiffness_n_per_m")? as f32,
        coupling_damping_n_s_per_m: root.f64("coupling_damping_n_s_per_m")? as f32,
        coupling_force_max_n: root.f64("coupling_force_max_n")? as f32,
    };
    Ok(RecordedRun {
        params,
        session_seed: root.narrow("session_seed")?,
        key_id: root.str("key_id")?.to_string(),
        ticks_before: root.u64("ticks_before")?,
        boards_before: root.u64("boards_before")?,
        debug: root.str("debug")?.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hapsuit_core::orientation::Method;

    fn arm(side: Side, k: f64) -> ArmModel {
        ArmModel { side, upperarm_length_m: 0.3 + k, forearm_length_m: 0.25 - k, hand_length_m: 0.18, shoulder_width_m: 0.38 + k }
    }

    /// Every field, set away from its default, reads back to the same parameters (their `Debug`
    /// text, which holds every field, is equal).
    #[test]
    fn every_field_round_trips_exactly() {
        let mut p = PipelineParams::new([arm(Side::Left, 0.01), arm(Side::Right, 0.1 / 3.0)], -0.2513);
        p.rate_hz = 125.0;
        p.stale_us = 80_000;
        p.method = Method::Paper;
        p.filter_params.set("beta_rad_s", 0.1 / 7.0).set("mag_enabled", false);
        p.receiver.link.timeout_us = 900_000;
        p.receiver.board_clock.ping_interval_us = 150_000;
        p.receiver.board_clock.sync.max_drift_ppm = 123.456;
        p.receiver.stats.rate_window_us = 2_000_000;
        p.calibration.warm_up_max_s = 75.0;
        p.calibration.warm_up_motion_s = 15.0;
        p.calibration.pose_timeout_s = 12.0;
        p.calibration.max_attempts = 5;
        p.calibration.check.tolerance_deg = 20.0;
        p.calibration.still_rad_s = 0.2;
        p.calibration.fit.max_pose_misfit_deg = 12.5;
        p.engage_after_calibration = true;
        p.finger_map = FingerGripperMap::new(0.02, 0.1, 0.001, 0.09).unwrap();
        p.coupling_stiffness_n_per_m = 1500.5;
        p.reflect.hold_n = 3.25;
        p.reflect.let_go_m = 0.003;
        p.reflect.drift_recovery = 0.75;
        let key = SuitKey::from_bytes([9; 32]);
        let text = to_json(&p, 0xDEAD_BEEF, &key_id(&key), 0, 0);
        let back = from_json(&text).unwrap();
        assert_eq!(format!("{:?}", back.params), format!("{p:?}"));
        assert_eq!(back.debug, format!("{p:?}"));
        assert_eq!((back.session_seed, back.key_id.len(), back.ticks_before), (0xDEAD_BEEF, 16, 0));
        assert!(!text.contains(&"09".repeat(32)), "the key itself is never written");
        assert_ne!(key_id(&key), key_id(&SuitKey::from_bytes([8; 32])));
    }

    #[test]
    fn bad_fields_are_named() {
        let p = PipelineParams::new([arm(Side::Left, 0.0), arm(Side::Right, 0.0)], -0.25);
        let text = to_json(&p, 1, "00", 0, 0);
        let broken = text.replace("\"stale_us\":100000", "\"stale_us\":\"soon\"");
        assert_eq!(from_json(&broken).unwrap_err(), "field stale_us: expected an integer, found \"soon\"");
        let mut v: Value = serde_json::from_str(&text).unwrap();
        v["receiver"]["link"].as_object_mut().unwrap().remove("timeout_us");
        assert_eq!(from_json(&v.to_string()).unwrap_err(), "field receiver.link.timeout_us: missing");
        let broken = text.replace(FORMAT, "hapsuit-run/0");
        assert!(from_json(&broken).unwrap_err().starts_with("field format: expected \"hapsuit-run/1\""));
        assert!(from_json("{").unwrap_err().starts_with("not JSON"));
    }

    #[test]
    fn a_recording_from_before_the_holding_force_reads_its_settings_as_the_defaults() {
        let p = PipelineParams::new([arm(Side::Left, 0.0), arm(Side::Right, 0.0)], -0.25);
        let mut v: Value = serde_json::from_str(&to_json(&p, 1, "00", 0, 0)).unwrap();
        let r = v["reflect"].as_object_mut().unwrap();
        for key in ["hold_n", "let_go_m", "drift_recovery"] {
            r.remove(key);
        }
        r.insert("model_tau_s".into(), 0.05.into());
        assert_eq!(from_json(&v.to_string()).unwrap().params.reflect, ReflectParams::default());
        v["reflect"].as_object_mut().unwrap().remove("model_tau_s");
        assert_eq!(from_json(&v.to_string()).unwrap_err(), "field reflect.hold_n: missing");
    }
}
