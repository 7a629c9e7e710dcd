//! The run's parameters as the recording holds them (`/hapsuit/params`, JSON, spec/recording.md):
//! every field of [`PipelineParams`] by name, the receiver's session seed (so that a replay hands
//! out the same session ids), the suit key's id (never the key), and how far the pipeline had run
//! when the recording began. Numbers are written shortest-round-trip, so they read back exactly.
//!
//! The file's layout is [`RunFile`] (serde; unknown fields refused, errors name the field's path).
//! It is apart from the parameters' own types so that a renamed field does not silently change
//! the format: the conversions destructure every parameter struct without `..`, so a field added
//! to one does not compile until the file holds it. A field added to the file must read older
//! files (an `Option`, and what runs before it did when absent, as [`RecordedRun::defaulted`]
//! says) or come with a new format version.
//!
//! Versions: `hapsuit-run/2` (written); `hapsuit-run/1` (read) is the same with the parameters'
//! `Debug` text in `debug` (ignored), and, in recordings from before force reflection, no
//! `haptic_method` and `reflect` (the paper's coupling, the default reflection), and from before
//! the gripper's holding force, `reflect.model_tau_s` instead of `hold_n`, `let_go_m` and
//! `drift_recovery` (their defaults). Either format, from before the live calibration's
//! stillness was the core's rest detector, has `calibration.still_rad_s` without
//! `calibration.still_detector` (the detector's other thresholds: their defaults).

use hapsuit_core::arm::{ArmModel, CalibrationParams, PoseCheckParams, Side};
use hapsuit_core::attitude::hapsuit::rest::RestParams;
use hapsuit_core::haptics::{CouplingMethod, FingerGripperMap, ReflectParams};
use hapsuit_core::orientation::{ParamValue, Params};
use hapsuit_core::timing::ClockSyncParams;
use hapsuit_proto::{LinkParams, SuitKey};
use serde::Deserialize;

use crate::board_clock::BoardClockParams;
use crate::pipeline::calibrate::LiveCalibrationParams;
use crate::pipeline::PipelineParams;
use crate::receiver::ReceiverParams;
use crate::stats::BoardStatsParams;

mod file;
pub use file::*;

/// The format written.
pub const FORMAT: &str = "hapsuit-run/2";
/// The format of recordings made before 2026-12-20 (issue 16): read.
pub const FORMAT_V1: &str = "hapsuit-run/1";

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
    /// The settings an older recording does not hold, taken as their defaults (empty for one
    /// that holds every setting).
    pub defaulted: Vec<&'static str>,
}

impl RunFile {
    /// The file of a run's parameters (every field: the destructurings fail to compile when a
    /// parameter struct gains one).
    pub fn new(p: &PipelineParams, session_seed: u32, key_id: &str, ticks_before: u64, boards_before: usize) -> RunFile {
        let PipelineParams {
            rate_hz,
            stale_us,
            method,
            filter_params,
            receiver,
            calibration,
            human,
            table_z_m,
            engage_after_calibration,
            finger_map,
            haptic_method,
            reflect,
            coupling_stiffness_n_per_m,
            coupling_damping_n_s_per_m,
            coupling_force_max_n,
        } = p;
        let ReceiverParams { link, board_clock, stats } = receiver;
        let LinkParams { timeout_us, keepalive_us, heartbeat_interval_ms, board_timeout_ms } = *link;
        let BoardClockParams { board_clock_bits, ping_interval_us, ping_timeout_us, sync } = board_clock;
        let ClockSyncParams { window_us, bucket_us, min_drift_span_us, max_drift_ppm, max_round_trip_us } = *sync;
        let BoardStatsParams { sequence_bits, sequence_window, rate_window_us } = *stats;
        let LiveCalibrationParams { warm_up_max_s, warm_up_motion_s, window_s, still, pose_timeout_s, max_attempts, check, fit } = *calibration;
        let RestParams { tau_s, gyr_rad_s, acc_m_s2, gyr_max_rad_s, gravity_tol_m_s2, min_s } = still;
        // JSON has no ∞: a threshold that is no limit is written `null`.
        let limit = |v: f64| v.is_finite().then_some(v);
        let PoseCheckParams { tolerance_deg } = check;
        let CalibrationParams { max_pose_misfit_deg } = fit;
        let arm = |a: &ArmModel| {
            let ArmModel { side, upperarm_length_m, forearm_length_m, hand_length_m, shoulder_width_m } = *a;
            ArmFile { side: side.name().to_string(), upperarm_length_m, forearm_length_m, hand_length_m, shoulder_width_m }
        };
        let FingerGripperMap { finger_closed_m, finger_open_m, gripper_closed_m, gripper_open_m } = *finger_map;
        let ReflectParams { k_local_n_per_m, b_local_n_s_per_m, f_max_n, hold_n, touch_n, release_n, let_go_m, drift_recovery } = *reflect;
        let filter_params = filter_params
            .iter()
            .map(|(name, v)| {
                let v = match v {
                    ParamValue::Number(x) => FilterValue::Number(x),
                    ParamValue::Flag(b) => FilterValue::Flag(b),
                };
                (name.to_string(), v)
            })
            .collect();
        RunFile {
            format: FORMAT.to_string(),
            session_seed,
            key_id: key_id.to_string(),
            ticks_before,
            boards_before: boards_before as u64,
            rate_hz: *rate_hz,
            stale_us: *stale_us,
            method: method.name().to_string(),
            filter_params,
            receiver: ReceiverFile {
                link: LinkFile { timeout_us, keepalive_us, heartbeat_interval_ms, board_timeout_ms },
                board_clock: BoardClockFile {
                    board_clock_bits: *board_clock_bits,
                    ping_interval_us: *ping_interval_us,
                    ping_timeout_us: *ping_timeout_us,
                    sync: ClockSyncFile { window_us, bucket_us, min_drift_span_us, max_drift_ppm, max_round_trip_us },
                },
                stats: StatsFile { sequence_bits, sequence_window, rate_window_us },
            },
            calibration: LiveCalibrationFile {
                warm_up_max_s,
                warm_up_motion_s,
                window_s,
                still_rad_s: gyr_max_rad_s,
                still_detector: Some(StillFile { tau_s, gyr_rad_s: limit(gyr_rad_s), acc_m_s2: limit(acc_m_s2), gravity_tol_m_s2: limit(gravity_tol_m_s2), min_s }),
                pose_timeout_s,
                max_attempts,
                pose_tolerance_deg: tolerance_deg,
                max_pose_misfit_deg,
            },
            human: [arm(&human[0]), arm(&human[1])],
            table_z_m: *table_z_m,
            engage_after_calibration: *engage_after_calibration,
            finger_map: FingerMapFile { finger_closed_m, finger_open_m, gripper_closed_m, gripper_open_m },
            haptic_method: Some(haptic_method.name().to_string()),
            reflect: Some(ReflectFile {
                k_local_n_per_m,
                b_local_n_s_per_m,
                f_max_n,
                hold_n: Some(hold_n),
                touch_n,
                release_n,
                let_go_m: Some(let_go_m),
                drift_recovery: Some(drift_recovery),
                model_tau_s: None,
            }),
            coupling_stiffness_n_per_m: *coupling_stiffness_n_per_m,
            coupling_damping_n_s_per_m: *coupling_damping_n_s_per_m,
            coupling_force_max_n: *coupling_force_max_n,
            debug: None,
        }
    }

    /// The run it describes; errors name the field.
    pub fn into_run(self) -> Result<RecordedRun, String> {
        let v1 = match self.format.as_str() {
            FORMAT => false,
            FORMAT_V1 => true,
            other => return Err(format!("field format: expected \"{FORMAT}\" or \"{FORMAT_V1}\", found {other:?}")),
        };
        let RunFile { haptic_method, reflect, debug, receiver, calibration, finger_map, human, filter_params, method, .. } = self;
        // What only an older format may leave out, and what only it may have.
        let mut defaulted = Vec::new();
        let mut older = |missing: bool, what: &'static str| -> Result<(), String> {
            match (missing, v1) {
                (false, _) => Ok(()),
                (true, true) => Ok(defaulted.push(what)),
                (true, false) => Err(format!("field {what}: missing")),
            }
        };
        if debug.is_some() && !v1 {
            return Err(format!("field debug: not in {FORMAT}"));
        }
        older(haptic_method.is_none(), "haptic_method")?;
        older(reflect.is_none(), "reflect")?;
        let haptic_method = match haptic_method {
            // Recordings from before force reflection ran the paper's coupling.
            None => CouplingMethod::Paper,
            Some(name) => CouplingMethod::from_name(&name).map_err(|e| format!("field haptic_method: {e}"))?,
        };
        let reflect = match reflect {
            None => ReflectParams::default(),
            Some(r) => {
                if r.model_tau_s.is_some() && !v1 {
                    return Err(format!("field reflect.model_tau_s: not in {FORMAT}"));
                }
                let d = ReflectParams::default();
                let mut since_hold = |v: Option<f64>, what: &'static str, default: f64| -> Result<f64, String> {
                    match (v, r.model_tau_s.is_some()) {
                        (Some(x), false) => Ok(x),
                        (None, true) => {
                            older(true, what)?;
                            Ok(default)
                        }
                        (Some(_), true) => Err(format!("field {what}: not beside reflect.model_tau_s")),
                        (None, false) => Err(format!("field {what}: missing")),
                    }
                };
                ReflectParams {
                    k_local_n_per_m: r.k_local_n_per_m,
                    b_local_n_s_per_m: r.b_local_n_s_per_m,
                    f_max_n: r.f_max_n,
                    hold_n: since_hold(r.hold_n, "reflect.hold_n", d.hold_n)?,
                    touch_n: r.touch_n,
                    release_n: r.release_n,
                    let_go_m: since_hold(r.let_go_m, "reflect.let_go_m", d.let_go_m)?,
                    drift_recovery: since_hold(r.drift_recovery, "reflect.drift_recovery", d.drift_recovery)?,
                }
            }
        };
        // Recordings from before the live calibration's stillness test was the core's rest
        // detector (either format) kept its rate limit alone; their replay takes the detector's
        // other thresholds as the defaults, which moves their pose captures.
        let d = LiveCalibrationParams::still_default();
        let still = match &calibration.still_detector {
            Some(f) => {
                let limit = |v: Option<f64>| v.unwrap_or(f64::INFINITY);
                RestParams { tau_s: f.tau_s, gyr_rad_s: limit(f.gyr_rad_s), acc_m_s2: limit(f.acc_m_s2), gyr_max_rad_s: calibration.still_rad_s, gravity_tol_m_s2: limit(f.gravity_tol_m_s2), min_s: f.min_s }
            }
            None => {
                defaulted.push("calibration.still_detector");
                RestParams { gyr_max_rad_s: calibration.still_rad_s, ..d }
            }
        };
        let mut filter = Params::new();
        for (name, v) in &filter_params {
            match *v {
                FilterValue::Number(x) => filter.set(name, x),
                FilterValue::Flag(b) => filter.set(name, b),
            };
        }
        let arm = |k: usize, a: &ArmFile| -> Result<ArmModel, String> {
            let side = Side::from_name(&a.side).ok_or_else(|| format!("field human[{k}].side: expected \"left\" or \"right\", found {:?}", a.side))?;
            Ok(ArmModel {
                side,
                upperarm_length_m: a.upperarm_length_m,
                forearm_length_m: a.forearm_length_m,
                hand_length_m: a.hand_length_m,
                shoulder_width_m: a.shoulder_width_m,
            })
        };
        let (l, c, s) = (&receiver.link, &receiver.board_clock, &receiver.stats);
        let cal = &calibration;
        let fm = &finger_map;
        let params = PipelineParams {
            rate_hz: self.rate_hz,
            stale_us: self.stale_us,
            method: method.parse().map_err(|e| format!("field method: {e}"))?,
            filter_params: filter,
            receiver: ReceiverParams {
                link: LinkParams { timeout_us: l.timeout_us, keepalive_us: l.keepalive_us, heartbeat_interval_ms: l.heartbeat_interval_ms, board_timeout_ms: l.board_timeout_ms },
                board_clock: BoardClockParams {
                    board_clock_bits: c.board_clock_bits,
                    ping_interval_us: c.ping_interval_us,
                    ping_timeout_us: c.ping_timeout_us,
                    sync: ClockSyncParams {
                        window_us: c.sync.window_us,
                        bucket_us: c.sync.bucket_us,
                        min_drift_span_us: c.sync.min_drift_span_us,
                        max_drift_ppm: c.sync.max_drift_ppm,
                        max_round_trip_us: c.sync.max_round_trip_us,
                    },
                },
                stats: BoardStatsParams { sequence_bits: s.sequence_bits, sequence_window: s.sequence_window, rate_window_us: s.rate_window_us },
            },
            calibration: LiveCalibrationParams {
                warm_up_max_s: cal.warm_up_max_s,
                warm_up_motion_s: cal.warm_up_motion_s,
                window_s: cal.window_s,
                still,
                pose_timeout_s: cal.pose_timeout_s,
                max_attempts: cal.max_attempts,
                check: PoseCheckParams { tolerance_deg: cal.pose_tolerance_deg },
                fit: CalibrationParams { max_pose_misfit_deg: cal.max_pose_misfit_deg },
            },
            human: [arm(0, &human[0])?, arm(1, &human[1])?],
            table_z_m: self.table_z_m,
            engage_after_calibration: self.engage_after_calibration,
            finger_map: FingerGripperMap::new(fm.finger_closed_m, fm.finger_open_m, fm.gripper_closed_m, fm.gripper_open_m).map_err(|e| format!("field finger_map: {e}"))?,
            haptic_method,
            reflect,
            coupling_stiffness_n_per_m: self.coupling_stiffness_n_per_m,
            coupling_damping_n_s_per_m: self.coupling_damping_n_s_per_m,
            coupling_force_max_n: self.coupling_force_max_n,
        };
        Ok(RecordedRun { params, session_seed: self.session_seed, key_id: self.key_id, ticks_before: self.ticks_before, boards_before: self.boards_before, defaulted })
    }
}

/// A `T` from JSON text; errors name the field's path (`field receiver.link: missing field
/// `timeout_us``).
pub(crate) fn parse_json<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    serde_path_to_error::deserialize(&mut serde_json::Deserializer::from_str(text)).map_err(|e| {
        let message = e.inner().to_string();
        let message = message.rsplit_once(" at line ").map_or(message.as_str(), |(m, _)| m).to_string();
        match e.path().to_string().as_str() {
            "." => message,
            path => format!("field {path}: {message}"),
        }
    })
}

/// The JSON text of `/hapsuit/params`.
pub fn to_json(p: &PipelineParams, session_seed: u32, key_id: &str, ticks_before: u64, boards_before: usize) -> String {
    serde_json::to_string(&RunFile::new(p, session_seed, key_id, ticks_before, boards_before)).expect("the parameters serialise")
}

/// Reads `/hapsuit/params` (either format); errors name the field and what was expected.
pub fn from_json(text: &str) -> Result<RecordedRun, String> {
    #[derive(Deserialize)]
    struct Format {
        format: Option<String>,
    }
    let format: Format = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    match format.format.as_deref() {
        Some(FORMAT | FORMAT_V1) => {}
        Some(other) => return Err(format!("field format: expected \"{FORMAT}\" or \"{FORMAT_V1}\", found {other:?}")),
        None => return Err(format!("field format: missing (expected \"{FORMAT}\")")),
    }
    let file: RunFile = parse_json(text)?;
    file.into_run()
}

#[cfg(test)]
mod tests;
