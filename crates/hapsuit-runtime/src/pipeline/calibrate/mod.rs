//! The live calibration, following the person: it prompts for each step of SPEC.md's protocol and
//! moves on when the person has done it, never on a clock.
//! - **Warm-up**: until every sensor's magnetometer calibration is complete ([`MagcalProgress`]:
//!   the offsets the heading needs are learned) and the person has moved for SPEC.md's warm-up
//!   (≥ 20 s of motion, counted while a sensor turns, so a pause does not count), at most
//!   `warm_up_max_s` (then it goes on and says which sensors are not done).
//! - **N-, T-, F-pose**: a pose is captured — the mean orientation of every sensor over a window
//!   of `window_s` — only once the person has moved since the prompt (movement in the warm-up
//!   counts for the N-pose after it; the next pose differs by 90°, so holding one never fits
//!   the next), is still (the core's rest detector, [`LiveCalibrationParams::still_default`]), and holds a pose
//!   that fits the one asked whatever the mountings ([`check_pose`](hapsuit_core::arm::check_pose): each sensor's turn from the
//!   N-pose is the pose's, the F-pose facing the T-pose's heading). While the person moves it
//!   waits. A pose not captured within `pose_timeout_s` of its prompt is asked again (after a
//!   misfit to the N-pose, from the N-pose on), up to `max_attempts` prompts per pose.
//! - Then the core's [`Calibration::from_poses`] (eq. (16)); a pose it refuses is asked again the
//!   same way; past the attempts the calibration is refused with the fit's message, and the
//!   console's retry ([`LiveCalibration::retry_pose`]) asks for that pose afresh.
//!
//! What the operator sees — stage, prompt, countdown, progress, why a pose was not taken,
//! residuals, refusal — is in [`CalibrationView`]; what happened in a tick (the warm-up's end, a
//! pose captured) in [`LiveCalibration::events`], for the recording.
//!
//! The protocol's steps are `steps.rs`'s, what the operator is shown `view.rs`'s, the operations
//! beyond the protocol (retry, quick N-pose, load) `redo.rs`'s.

use hapsuit_core::arm::{Calibration, CalibrationParams, Pose, PoseCheckParams, Segment};
use hapsuit_core::attitude::hapsuit::rest::RestParams;
use hapsuit_core::attitude::hapsuit::HapsuitParams;
use nalgebra::UnitQuaternion;

mod redo;
mod steps;
#[cfg(test)]
mod tests;
mod view;

use super::magcal::MagcalProgress;
use super::sensor::SensorFilter;

/// The live calibration's settings.
#[derive(Debug, Clone, Copy)]
pub struct LiveCalibrationParams {
    /// The warm-up goes on to the N-pose after this long even when a sensor's magnetometer
    /// calibration is not complete [s].
    pub warm_up_max_s: f64,
    /// The warm-up's motion: at least this long with a sensor turning (SPEC.md: ≥ 20 s, so a
    /// session's warm-up serves every method's magnetometer calibration, not only this one's) [s].
    pub warm_up_motion_s: f64,
    /// How long every sensor must be still in a fitting pose for it to be captured [s].
    pub window_s: f64,
    /// When a sensor is still: the core's rest detector (`SensorFilter::still`), with
    /// [`LiveCalibrationParams::still_default`]'s thresholds.
    pub still: RestParams,
    /// A pose not captured this long after its prompt is asked again [s].
    pub pose_timeout_s: f64,
    /// Prompts of one pose before the calibration is refused.
    pub max_attempts: u32,
    pub check: PoseCheckParams,
    pub fit: CalibrationParams,
}

impl Default for LiveCalibrationParams {
    fn default() -> Self {
        Self {
            warm_up_max_s: 120.0,
            warm_up_motion_s: 20.0,
            window_s: 1.0,
            still: Self::still_default(),
            pose_timeout_s: 20.0,
            max_attempts: 3,
            check: PoseCheckParams::default(),
            fit: CalibrationParams::default(),
        }
    }
}

impl LiveCalibrationParams {
    /// A person holds a pose still when the rate's norm stays below 0.15 rad/s (the raw rate: the
    /// live filters' bias, up to the MPU-9250's 5 °/s, is in it) and the specific force within
    /// the filter's `rest_acc_m_s2` (0.5 m/s²) of gravity (a swing or a bump is not a hold; an
    /// accelerometer's ±3 % scale error passes), both for 0.1 s. As the offline smoother's
    /// restart (`SmoothParams::REST`), without the low-pass tests of the filter's rest
    /// (`HapsuitParams::rest`): a low-pass lags after a move, and with the filter's (τ 0.5 s,
    /// 2 °/s, 0.5 m/s², 1.5 s) each pose was captured 1.6–4 s later on the simulated operator
    /// (seeds 2, 5, 11: calibrated 5–7 s later), for a hold the capture's own window
    /// (`window_s`) asks of the person anyway.
    pub fn still_default() -> RestParams {
        let filter = HapsuitParams::DEFAULT;
        RestParams {
            tau_s: filter.rest_tau_s,
            gyr_rad_s: f64::INFINITY,
            acc_m_s2: f64::INFINITY,
            gyr_max_rad_s: 0.15,
            gravity_tol_m_s2: filter.rest_acc_m_s2,
            min_s: 0.1,
        }
    }
}

/// A pose being captured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capture {
    /// `Pose::ALL[index]`.
    pub index: usize,
    /// Since when every sensor has been still in a fitting pose.
    pub still_since_us: Option<i64>,
    /// The person has moved since the prompt.
    pub moved: bool,
    pub prompted_us: i64,
    /// 1 for the pose's first prompt.
    pub attempt: u32,
}

/// Where the calibration is.
#[derive(Debug, Clone, PartialEq)]
pub enum CalibrationStage {
    /// Not started.
    Idle,
    WarmUp { since_us: i64 },
    Capture(Capture),
    Done,
    Refused(String),
}

/// What the calibration did in a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CalibrationEvent {
    /// The warm-up ended (`complete`: every magnetometer calibration was).
    WarmUp { start_us: i64, end_us: i64, complete: bool },
    /// A pose was captured over this window.
    Pose { pose: Pose, start_us: i64, end_us: i64 },
}

/// What the operator is shown.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationView {
    /// `idle`, `warm_up`, `n`, `t`, `f`, `done`, `refused`.
    pub stage: &'static str,
    /// Warm-up: time left before it goes on anyway; pose: time left of the still window [s].
    pub countdown_s: f64,
    /// Warm-up: the least magnetometer calibration progress (and of the motion asked);
    /// pose: fraction of the window [0, 1].
    pub progress: f64,
    pub residual_rms_deg: Vec<(Segment, f64)>,
    /// The prompt, and why the last try was not taken.
    pub message: Option<String>,
    /// The prompt's attempt (0 outside the poses).
    pub attempt: u32,
}

/// A capture that is not the full protocol: one pose again (after the fit refused it), or the
/// quick N-pose re-calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Redo {
    Pose,
    QuickN,
}

pub struct LiveCalibration {
    pub params: LiveCalibrationParams,
    pub stage: CalibrationStage,
    pub result: Option<Calibration>,
    /// What happened in the newest tick.
    pub events: Vec<CalibrationEvent>,
    segments: Vec<Segment>,
    window: Vec<Vec<UnitQuaternion<f64>>>,
    poses: Vec<[UnitQuaternion<f64>; 3]>,
    /// Which poses have been captured (for the checks against the N-pose).
    captured: [bool; 3],
    /// The heading the T-pose faced (the F-pose must face it too) [rad].
    heading_t_rad: Option<f64>,
    /// Prompts of each pose since the start.
    attempts: [u32; 3],
    /// Why the newest still moment was not taken.
    miss: Option<String>,
    /// Why the pose is asked again.
    again: Option<String>,
    /// A note kept with the result (a warm-up that ended incomplete).
    note: Option<String>,
    /// The pose a refusal asks for again on a retry.
    refused_pose: Option<usize>,
    magcal: MagcalProgress,
    magcal_best: [Option<f64>; 7],
    /// Sensors heard during the warm-up.
    present: usize,
    /// A sensor turned during the warm-up.
    warm_up_moved: bool,
    /// How long a sensor has turned during the warm-up [µs], and the tick before.
    motion_us: i64,
    last_tick_us: Option<i64>,
    now_us: i64,
    redo: Option<Redo>,
}

impl LiveCalibration {
    pub fn new(params: LiveCalibrationParams) -> Self {
        Self {
            params,
            stage: CalibrationStage::Idle,
            result: None,
            events: Vec::with_capacity(2),
            segments: vec![],
            window: vec![],
            poses: vec![],
            captured: [false; 3],
            heading_t_rad: None,
            attempts: [0; 3],
            miss: None,
            again: None,
            note: None,
            refused_pose: None,
            magcal: MagcalProgress::default(),
            magcal_best: [None; 7],
            present: 0,
            warm_up_moved: false,
            motion_us: 0,
            last_tick_us: None,
            now_us: 0,
            redo: None,
        }
    }

    /// Starts (or restarts) at `now_us` with the warm-up; the calibration so far stays in use
    /// until a new one is made.
    pub fn start(&mut self, now_us: i64) {
        self.redo = None;
        self.restart_counts();
        self.stage = CalibrationStage::WarmUp { since_us: now_us };
    }

    fn restart_counts(&mut self) {
        self.warm_up_moved = false;
        self.motion_us = 0;
        self.attempts = [0; 3];
        self.captured = [false; 3];
        self.heading_t_rad = None;
        self.miss = None;
        self.again = None;
        self.note = None;
        self.refused_pose = None;
    }

    /// The best magnetometer calibration progress each sensor reached (the wizard's bars).
    pub fn magcal(&self) -> [Option<f64>; 7] {
        self.magcal_best
    }

    /// Advances with the sensors (indexed as [`Segment::ALL`]) at `now_us`.
    pub fn tick(&mut self, now_us: i64, sensors: &[SensorFilter; 7]) {
        let dt_us = self.last_tick_us.map_or(0, |t| (now_us - t).max(0));
        self.last_tick_us = Some(now_us);
        self.now_us = now_us;
        self.events.clear();
        self.magcal_best = self.magcal.update(sensors);
        match self.stage.clone() {
            CalibrationStage::WarmUp { since_us } => self.warm_up(now_us, dt_us, since_us, sensors),
            CalibrationStage::Capture(c) => self.capture(now_us, sensors, c),
            _ => {}
        }
    }

    /// Sensors still learning their magnetometer offsets.
    fn magcal_waiting(&self, present: &[Segment]) -> Vec<Segment> {
        present.iter().copied().filter(|s| self.magcal_best[s.index()].is_some_and(|p| p < 1.0)).collect()
    }

    /// Each sensor's orientation in the torso frame T, q_torso_sensor = q_earth_torso⁻¹ ⊗
    /// q_earth_sensor with q_earth_torso from the torso sensor and its mounting (indexed as
    /// [`Segment::ALL`]; None without a calibration, a torso sensor, or an estimate).
    pub fn q_torso_sensor(&self, sensors: &[SensorFilter; 7]) -> [Option<UnitQuaternion<f64>>; 7] {
        let q_earth_torso = self.result.as_ref().and_then(|c| {
            let torso = sensors[Segment::Torso.index()].newest?;
            c.q_earth_segment(Segment::Torso, &torso.q_earth_sensor)
        });
        std::array::from_fn(|k| Some(q_earth_torso?.inverse() * sensors[k].newest?.q_earth_sensor))
    }
}
