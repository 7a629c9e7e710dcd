//! The layout of `/hapsuit/params` (see the parent module: both formats, what each may lack).

use serde::{Deserialize, Serialize};

/// `/hapsuit/params` as written and read.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile {
    pub format: String,
    pub session_seed: u32,
    pub key_id: String,
    pub ticks_before: u64,
    pub boards_before: u64,
    pub rate_hz: f64,
    pub stale_us: i64,
    pub method: String,
    /// The filter's settings in order: `[name, number or true/false]`.
    pub filter_params: Vec<(String, FilterValue)>,
    pub receiver: ReceiverFile,
    pub calibration: LiveCalibrationFile,
    /// Left, then right.
    pub human: [ArmFile; 2],
    pub table_z_m: f64,
    pub engage_after_calibration: bool,
    pub finger_map: FingerMapFile,
    /// Absent in `hapsuit-run/1` recordings from before force reflection.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub haptic_method: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reflect: Option<ReflectFile>,
    pub coupling_stiffness_n_per_m: f32,
    pub coupling_damping_n_s_per_m: f32,
    pub coupling_force_max_n: f32,
    /// `hapsuit-run/1` only: the parameters' `Debug` text (not read).
    #[serde(default, skip_serializing)]
    pub debug: Option<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum FilterValue {
    Flag(bool),
    Number(f64),
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReceiverFile {
    pub link: LinkFile,
    pub board_clock: BoardClockFile,
    pub stats: StatsFile,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkFile {
    pub timeout_us: u64,
    pub keepalive_us: u64,
    pub heartbeat_interval_ms: u16,
    pub board_timeout_ms: u16,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoardClockFile {
    pub board_clock_bits: u32,
    pub ping_interval_us: i64,
    pub ping_timeout_us: i64,
    pub sync: ClockSyncFile,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClockSyncFile {
    pub window_us: i64,
    pub bucket_us: i64,
    pub min_drift_span_us: i64,
    pub max_drift_ppm: f64,
    pub max_round_trip_us: i64,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatsFile {
    pub sequence_bits: u32,
    pub sequence_window: u64,
    pub rate_window_us: i64,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiveCalibrationFile {
    pub warm_up_max_s: f64,
    pub warm_up_motion_s: f64,
    pub window_s: f64,
    /// The stillness detector's rate limit (`RestParams::gyr_max_rad_s`); before the detector
    /// was shared, the whole test.
    pub still_rad_s: f64,
    /// Its other thresholds; absent in recordings from before the detector was shared.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub still_detector: Option<StillFile>,
    pub pose_timeout_s: f64,
    pub max_attempts: u32,
    pub pose_tolerance_deg: f64,
    pub max_pose_misfit_deg: f64,
}

/// `RestParams` but its rate limit (`LiveCalibrationFile::still_rad_s`); `null`: no limit (∞).
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StillFile {
    pub tau_s: f64,
    pub gyr_rad_s: Option<f64>,
    pub acc_m_s2: Option<f64>,
    pub gravity_tol_m_s2: Option<f64>,
    pub min_s: f64,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmFile {
    pub side: String,
    pub upperarm_length_m: f64,
    pub forearm_length_m: f64,
    pub hand_length_m: f64,
    pub shoulder_width_m: f64,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingerMapFile {
    pub finger_closed_m: f64,
    pub finger_open_m: f64,
    pub gripper_closed_m: f64,
    pub gripper_open_m: f64,
}

/// The holding force's settings are absent in `hapsuit-run/1` recordings from before it (which
/// have `model_tau_s`).
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReflectFile {
    pub k_local_n_per_m: f64,
    pub b_local_n_s_per_m: f64,
    pub f_max_n: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_n: Option<f64>,
    pub touch_n: f64,
    pub release_n: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub let_go_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drift_recovery: Option<f64>,
    #[serde(default, skip_serializing)]
    pub model_tau_s: Option<f64>,
}
