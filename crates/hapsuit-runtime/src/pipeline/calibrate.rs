//! The live calibration, following the person: it prompts for each step of SPEC.md's protocol and
//! moves on when the person has done it, never on a clock.
//! - **Warm-up**: until every sensor's magnetometer calibration is complete ([`MagcalProgress`]:
//!   the offsets the heading needs are learned) and the person has moved for SPEC.md's warm-up
//!   (≥ 20 s of motion, counted while a sensor turns, so a pause does not count), at most
//!   `warm_up_max_s` (then it goes on and says which sensors are not done).
//! - **N-, T-, F-pose**: a pose is captured — the mean orientation of every sensor over a window
//!   of `window_s` — only once the person has moved since the prompt (movement in the warm-up
//!   counts for the N-pose after it; the next pose differs by 90°, so holding one never fits
//!   the next), is still, and holds a pose
//!   that fits the one asked whatever the mountings ([`check_pose`]: each sensor's turn from the
//!   N-pose is the pose's, the F-pose facing the T-pose's heading). While the person moves it
//!   waits. A pose not captured within `pose_timeout_s` of its prompt is asked again (after a
//!   misfit to the N-pose, from the N-pose on), up to `max_attempts` prompts per pose.
//! - Then the core's [`Calibration::from_poses`] (eq. (16)); a pose it refuses is asked again the
//!   same way; past the attempts the calibration is refused with the fit's message, and the
//!   console's retry ([`LiveCalibration::retry_pose`]) asks for that pose afresh.
//!
//! What the operator sees — phase, prompt, countdown, progress, why a pose was not taken,
//! residuals, refusal — is in [`CalibrationView`]; what happened in a tick (the warm-up's end, a
//! pose captured) in [`LiveCalibration::events`], for the recording.

use hapsuit_core::arm::calibration::window_mean;
use hapsuit_core::arm::{check_pose, Calibration, CalibrationError, CalibrationParams, Pose, PoseCheckParams, PoseFit, PoseMismatch, PoseWindows, Segment};
use hapsuit_proto::PromptStep;
use nalgebra::UnitQuaternion;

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
    /// A sensor is still below this gyroscope norm [rad/s].
    pub still_rad_s: f64,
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
            still_rad_s: 0.15,
            pose_timeout_s: 20.0,
            max_attempts: 3,
            check: PoseCheckParams::default(),
            fit: CalibrationParams::default(),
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
pub enum Phase {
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
    pub phase: &'static str,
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
    pub phase: Phase,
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
            phase: Phase::Idle,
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
        self.phase = Phase::WarmUp { since_us: now_us };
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
        match self.phase.clone() {
            Phase::WarmUp { since_us } => self.warm_up(now_us, dt_us, since_us, sensors),
            Phase::Capture(c) => self.capture(now_us, sensors, c),
            _ => {}
        }
    }

    /// Sensors still learning their magnetometer offsets.
    fn magcal_waiting(&self, present: &[Segment]) -> Vec<Segment> {
        present.iter().copied().filter(|s| self.magcal_best[s.index()].is_some_and(|p| p < 1.0)).collect()
    }

    fn warm_up(&mut self, now_us: i64, dt_us: i64, since_us: i64, sensors: &[SensorFilter; 7]) {
        let mut present: Vec<Segment> = Segment::ALL.into_iter().filter(|s| sensors[s.index()].newest.is_some()).collect();
        self.present = present.len();
        let quick = self.redo == Some(Redo::QuickN);
        if present.is_empty() && quick {
            // A quick N-pose needs no warm-up: it waits in the N-pose for the mounted sensors.
            present = self.result.iter().flat_map(|c| c.mountings.iter().map(|(s, _)| *s)).collect();
        }
        if present.is_empty() {
            return;
        }
        let turning = present.iter().any(|s| sensors[s.index()].gyr_norm_rad_s >= self.params.still_rad_s);
        self.warm_up_moved |= turning;
        if turning {
            self.motion_us += dt_us;
        }
        let waiting = self.magcal_waiting(&present);
        let over = (now_us - since_us) as f64 * 1e-6 >= self.params.warm_up_max_s;
        let moved_enough = self.motion_us as f64 * 1e-6 >= self.params.warm_up_motion_s;
        if !(quick || (waiting.is_empty() && moved_enough) || over) {
            return;
        }
        if !quick {
            if !waiting.is_empty() {
                let names: Vec<String> = waiting.iter().map(|s| s.name()).collect();
                self.note = Some(format!("magnetometer calibration incomplete after {:.0} s: {}", self.params.warm_up_max_s, names.join(", ")));
            }
            self.events.push(CalibrationEvent::WarmUp { start_us: since_us, end_us: now_us, complete: waiting.is_empty() });
        }
        let per_window = (self.params.window_s * 1000.0) as usize + 16;
        self.window = present.iter().map(|_| Vec::with_capacity(per_window)).collect();
        self.poses = vec![[UnitQuaternion::identity(); 3]; present.len()];
        self.segments = present;
        self.prompt(0, now_us);
        if let (false, Phase::Capture(c)) = (quick, &mut self.phase) {
            // The person moved during the warm-up: it counts as the movement into the N-pose.
            c.moved = self.warm_up_moved;
        }
    }

    /// Asks for pose `index` (its next attempt) from `now_us`; the person must move first.
    fn prompt(&mut self, index: usize, now_us: i64) {
        self.attempts[index] += 1;
        self.window.iter_mut().for_each(Vec::clear);
        self.phase = Phase::Capture(Capture { index, still_since_us: None, moved: false, prompted_us: now_us, attempt: self.attempts[index] });
    }

    /// Whether the sensors now hold pose `index` (the N-pose is the reference: anything still).
    fn fits(&self, index: usize, sensors: &[SensorFilter; 7]) -> Result<PoseFit, PoseMismatch> {
        if index == 0 {
            return Ok(PoseFit { heading_rad: 0.0, worst: None });
        }
        if !self.captured[0] {
            return Err(PoseMismatch::NoReference { segment: self.segments[0] });
        }
        let n: Vec<(Segment, UnitQuaternion<f64>)> = self.segments.iter().zip(&self.poses).map(|(s, q)| (*s, q[0])).collect();
        let now: Vec<(Segment, UnitQuaternion<f64>)> =
            self.segments.iter().filter_map(|s| sensors[s.index()].newest.map(|e| (*s, e.q_earth_sensor))).collect();
        let heading = if index == 2 { self.heading_t_rad } else { None };
        check_pose(Pose::ALL[index], &n, &now, heading, &self.params.check)
    }

    fn capture(&mut self, now_us: i64, sensors: &[SensorFilter; 7], mut c: Capture) {
        let still = self.segments.iter().all(|s| sensors[s.index()].gyr_norm_rad_s < self.params.still_rad_s);
        let fit = (still && c.moved).then(|| self.fits(c.index, sensors));
        match fit {
            Some(Ok(fit)) => {
                for (w, s) in self.window.iter_mut().zip(&self.segments) {
                    if let Some(e) = sensors[s.index()].newest {
                        w.push(e.q_earth_sensor);
                    }
                }
                let since = *c.still_since_us.get_or_insert(now_us);
                if (now_us - since) as f64 * 1e-6 >= self.params.window_s {
                    return self.captured(now_us, c, since, fit);
                }
            }
            Some(Err(e)) => {
                self.window.iter_mut().for_each(Vec::clear);
                c.still_since_us = None;
                self.miss = Some(e.to_string());
            }
            None => {
                self.window.iter_mut().for_each(Vec::clear);
                c.still_since_us = None;
                c.moved |= !still;
                // Moving again: what did not fit before is no longer what is shown.
                if !still {
                    self.miss = None;
                }
            }
        }
        if (now_us - c.prompted_us) as f64 * 1e-6 >= self.params.pose_timeout_s {
            return self.timed_out(now_us, c);
        }
        self.phase = Phase::Capture(c);
    }

    /// Pose `c.index` was not captured in time: asked again (from the N-pose on when it did not
    /// fit the N-pose), or the calibration is refused past the attempts.
    fn timed_out(&mut self, now_us: i64, c: Capture) {
        let pose = Pose::ALL[c.index].name();
        let misfit = self.miss.is_some();
        let why = self.miss.take().unwrap_or_else(|| {
            if c.moved { format!("not held still for {:.1} s", self.params.window_s) } else { "no movement into the pose seen".into() }
        });
        if c.attempt >= self.params.max_attempts {
            self.refused_pose = Some(c.index);
            self.phase = Phase::Refused(format!("the {pose}-pose was not captured in {} prompts of {:.0} s: {why}", c.attempt, self.params.pose_timeout_s));
            return;
        }
        let back_to_n = misfit && c.index > 0 && self.redo.is_none();
        self.again = Some(if back_to_n {
            format!("the {pose}-pose was not taken in {:.0} s ({why}); the N-pose may not have been one: from the N-pose again", self.params.pose_timeout_s)
        } else {
            format!("not taken in {:.0} s: {why}", self.params.pose_timeout_s)
        });
        if back_to_n {
            self.captured = [false; 3];
            self.prompt(0, now_us);
        } else {
            self.prompt(c.index, now_us);
        }
    }

    fn captured(&mut self, now_us: i64, c: Capture, since_us: i64, fit: PoseFit) {
        for (k, w) in self.window.iter_mut().enumerate() {
            self.poses[k][c.index] = window_mean(w).unwrap_or_else(UnitQuaternion::identity);
            w.clear();
        }
        self.captured[c.index] = true;
        if c.index == 1 {
            self.heading_t_rad = Some(fit.heading_rad);
        }
        self.miss = None;
        self.again = None;
        self.events.push(CalibrationEvent::Pose { pose: Pose::ALL[c.index], start_us: since_us, end_us: now_us });
        match self.redo.take() {
            None if c.index < 2 => {
                // The next pose differs by 90° from this one: holding this one never fits it,
                // so no movement need be seen first.
                self.attempts[c.index + 1] += 1;
                self.phase = Phase::Capture(Capture { index: c.index + 1, still_since_us: None, moved: true, prompted_us: now_us, attempt: self.attempts[c.index + 1] });
            }
            Some(Redo::QuickN) => {
                let n_pose: Vec<_> = self.segments.iter().zip(&self.poses).map(|(s, q)| (*s, q[0])).collect();
                self.phase = match &self.result {
                    Some(cal) => {
                        self.result = Some(cal.recalibrate_n_pose(&n_pose));
                        Phase::Done
                    }
                    None => Phase::Refused("the quick N-pose re-calibration needs a calibration to keep the heading of".into()),
                };
            }
            _ => self.fit(now_us),
        }
    }

    /// The three poses through eq. (16); a pose it refuses is asked again while attempts remain.
    fn fit(&mut self, now_us: i64) {
        let windows: Vec<PoseWindows> =
            self.segments.iter().zip(&self.poses).map(|(s, q)| PoseWindows { segment: *s, q_earth_sensor: *q }).collect();
        match Calibration::from_poses(&windows, &self.params.fit) {
            Ok(c) => {
                self.result = Some(c);
                self.phase = Phase::Done;
            }
            Err(e @ CalibrationError::PoseMisfit { pose, .. }) => {
                let index = Pose::ALL.iter().position(|p| *p == pose).expect("a pose of the protocol");
                if self.attempts[index] >= self.params.max_attempts {
                    self.refused_pose = Some(index);
                    self.phase = Phase::Refused(e.to_string());
                } else {
                    self.again = Some(format!("refused by the fit: {e}"));
                    self.redo = Some(Redo::Pose);
                    self.prompt(index, now_us);
                }
            }
            Err(e) => self.phase = Phase::Refused(e.to_string()),
        }
    }

    /// The step the person is asked for now and its attempt, while calibrating.
    pub fn prompt_step(&self) -> Option<(PromptStep, u32)> {
        match &self.phase {
            Phase::WarmUp { .. } => Some((PromptStep::WarmUp, 0)),
            Phase::Capture(c) => Some(([PromptStep::PoseN, PromptStep::PoseT, PromptStep::PoseF][c.index], c.attempt)),
            _ => None,
        }
    }

    pub fn view(&self) -> CalibrationView {
        let (phase, countdown_s, progress, message, attempt) = match &self.phase {
            Phase::Idle => ("idle", 0.0, 0.0, None, 0),
            Phase::WarmUp { since_us } => {
                let left = (self.params.warm_up_max_s - (self.now_us - since_us) as f64 * 1e-6).max(0.0);
                let motion = (self.motion_us as f64 * 1e-6 / self.params.warm_up_motion_s).min(1.0);
                let least = self.magcal_best.iter().flatten().copied().fold(motion, f64::min);
                let msg = if self.present == 0 {
                    "waiting for the suit's sensors".to_string()
                } else {
                    format!("warm-up: move every segment around (arm circles, wrist turns, turn round) — magnetometer calibration {:.0} %", 100.0 * least)
                };
                ("warm_up", left, least, Some(msg), 0)
            }
            Phase::Capture(c) => {
                let held = c.still_since_us.map_or(0.0, |s| (self.now_us - s) as f64 * 1e-6);
                let mut msg = format!("hold the {}-pose still", Pose::ALL[c.index].name());
                if c.attempt > 1 {
                    msg += &format!(" (attempt {})", c.attempt);
                }
                if let Some(m) = self.miss.as_ref().or(self.again.as_ref()) {
                    msg += &format!(": {m}");
                }
                let name = ["n", "t", "f"][c.index];
                (name, (self.params.window_s - held).max(0.0), (held / self.params.window_s).clamp(0.0, 1.0), Some(msg), c.attempt)
            }
            Phase::Done => ("done", 0.0, 1.0, self.note.clone(), 0),
            Phase::Refused(m) => ("refused", 0.0, 0.0, Some(m.clone()), 0),
        };
        let residual_rms_deg =
            self.result.as_ref().map(|c| c.residuals.iter().map(|r| (r.segment, r.rms_deg())).collect()).unwrap_or_default();
        CalibrationView { phase, countdown_s, progress, residual_rms_deg, message, attempt }
    }

    // --- the wizard's operations beyond the protocol (the dashboard's commands) ---

    /// Asks again for the pose the calibration was refused on (by the fit, or not captured in
    /// time), with fresh attempts, keeping the other poses. Returns the pose to hold.
    pub fn retry_pose(&mut self) -> Result<Pose, String> {
        let (true, Some(index)) = (matches!(self.phase, Phase::Refused(_)), self.refused_pose) else {
            return Err("no refused calibration to retry: start the calibration".into());
        };
        self.refused_pose = None;
        self.attempts[index] = 0;
        self.miss = None;
        self.again = None;
        // The fit needs all three poses: a pose never captured is taken as in the protocol.
        self.redo = self.captured.iter().all(|c| *c).then_some(Redo::Pose);
        if !self.captured[0] {
            self.prompt(0, self.now_us);
            return Ok(Pose::N);
        }
        self.prompt(index, self.now_us);
        Ok(Pose::ALL[index])
    }

    /// Starts the quick re-calibration from one N-pose (a strap slipped): the heading is kept and
    /// each sensor's mounting is re-solved ([`Calibration::recalibrate_n_pose`]).
    pub fn quick_n(&mut self, now_us: i64) -> Result<(), String> {
        if self.result.is_none() {
            return Err("the quick N-pose re-calibration needs a calibration (calibrate or load one first)".into());
        }
        if matches!(self.phase, Phase::WarmUp { .. } | Phase::Capture(_)) {
            return Err("a calibration is under way".into());
        }
        self.restart_counts();
        self.redo = Some(Redo::QuickN);
        self.phase = Phase::WarmUp { since_us: now_us };
        Ok(())
    }

    /// Uses a saved calibration from now on (spec/session.md's `calibration.json`).
    pub fn load(&mut self, calibration: Calibration) {
        self.redo = None;
        self.result = Some(calibration);
        self.phase = Phase::Done;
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

#[cfg(test)]
mod tests {
    use super::*;
    use hapsuit_core::arm::model::q_torso_segment_in_pose;
    use hapsuit_core::orientation::{build, Method, Params};
    use nalgebra::Vector3;

    use crate::pipeline::sensor::Estimate;

    /// What the subject shows at one tick.
    #[derive(Clone, Copy, PartialEq)]
    enum Show {
        Pose(Pose),
        Moving,
    }

    /// Sensors showing `show` of a subject facing ψ with mountings X_s; `slip`: the left
    /// forearm's sensor turned on its strap during T-poses.
    fn show(sensors: &mut [SensorFilter; 7], show: Show, psi: f64, x: &[UnitQuaternion<f64>; 7], t_us: i64, slip: bool) {
        for (k, seg) in Segment::ALL.iter().enumerate() {
            let s = &mut sensors[k];
            let (p, gyr) = match show {
                Show::Pose(p) => (p, 0.01),
                Show::Moving => (Pose::N, 1.0),
            };
            s.gyr_norm_rad_s = gyr;
            // The bad case: the left forearm's sensor turned on its strap during the T-pose,
            // 0.5 rad (29°): within the pose gate's 30° (PoseCheckParams::default), so the pose is
            // taken, and beyond the fit's limit in the test that refuses it.
            let turn = if slip && p == Pose::T && k == 2 { UnitQuaternion::from_euler_angles(0.5, 0.0, 0.0) } else { UnitQuaternion::identity() };
            let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi) * q_torso_segment_in_pose(*seg, p) * turn * x[k];
            s.newest = Some(Estimate { t_us, q_earth_sensor: q });
        }
    }

    /// Sensors whose method has no magnetometer calibration (the warm-up needs none).
    fn sensors() -> [SensorFilter; 7] {
        let est = build(Method::Hapsuit, &Params::new().with("hard_iron_enabled", false)).unwrap();
        std::array::from_fn(|_| SensorFilter::new(est.clone()))
    }

    fn mountings() -> [UnitQuaternion<f64>; 7] {
        std::array::from_fn(|k| UnitQuaternion::from_euler_angles(0.2 * k as f64, -0.4, 0.1 * k as f64))
    }

    fn params() -> LiveCalibrationParams {
        LiveCalibrationParams { window_s: 0.3, pose_timeout_s: 2.0, warm_up_motion_s: 0.0, ..Default::default() }
    }

    /// Plays `script` (what is shown, ticks of 10 ms) from `*t`.
    fn play(cal: &mut LiveCalibration, sensors: &mut [SensorFilter; 7], script: &[(Show, usize)], t: &mut i64, x: &[UnitQuaternion<f64>; 7], slip: bool) {
        for &(what, ticks) in script {
            for _ in 0..ticks {
                *t += 10_000;
                show(sensors, what, 1.1, x, *t, slip);
                cal.tick(*t, sensors);
            }
        }
    }

    const PROTOCOL: [(Show, usize); 6] =
        [(Show::Moving, 20), (Show::Pose(Pose::N), 40), (Show::Moving, 20), (Show::Pose(Pose::T), 40), (Show::Moving, 20), (Show::Pose(Pose::F), 40)];

    #[test]
    fn the_protocol_calibrates_and_a_still_moment_before_the_n_prompt_is_not_taken() {
        let (mut s, x) = (sensors(), mountings());
        let mut cal = LiveCalibration::new(params());
        cal.start(0);
        let mut t = 0;
        // Still in the N-pose from the start: without a movement after the prompt it waits.
        play(&mut cal, &mut s, &[(Show::Pose(Pose::N), 100)], &mut t, &x, false);
        assert_eq!(cal.view().phase, "n");
        assert_eq!(cal.prompt_step(), Some((PromptStep::PoseN, 1)));
        play(&mut cal, &mut s, &PROTOCOL, &mut t, &x, false);
        assert_eq!(cal.view().phase, "done", "{:?}", cal.phase);
        let c = cal.result.as_ref().unwrap();
        assert!((c.heading_rad - 1.1).abs() < 1e-6, "{}", c.heading_rad);
        for (k, seg) in Segment::ALL.iter().enumerate() {
            assert!(c.mounting(*seg).unwrap().angle_to(&x[k]) < 1e-6, "{seg}");
        }
        assert_eq!(cal.view().residual_rms_deg.len(), 7);
    }

    #[test]
    fn a_wrong_pose_is_not_taken_and_the_prompt_says_which_sensor() {
        let (mut s, x) = (sensors(), mountings());
        let mut cal = LiveCalibration::new(params());
        cal.start(0);
        let mut t = 0;
        play(&mut cal, &mut s, &PROTOCOL[..3], &mut t, &x, false);
        // The F-pose held (still) when the T-pose is asked: never captured, the prompt says why.
        play(&mut cal, &mut s, &[(Show::Pose(Pose::F), 100)], &mut t, &x, false);
        let v = cal.view();
        assert_eq!(v.phase, "t");
        let msg = v.message.unwrap();
        assert!(msg.starts_with("hold the T-pose still: ") && msg.contains("arm: not the T-pose"), "{msg}");
        // The person moves into the T-pose: taken.
        play(&mut cal, &mut s, &[(Show::Moving, 10), (Show::Pose(Pose::T), 40)], &mut t, &x, false);
        assert_eq!(cal.view().phase, "f");
        // Moving all the time: it waits, then asks again (attempt 2) past the timeout.
        play(&mut cal, &mut s, &[(Show::Moving, 210)], &mut t, &x, false);
        let v = cal.view();
        assert_eq!((v.phase, v.attempt), ("f", 2), "{:?}", cal.phase);
        assert!(v.message.unwrap().contains("not taken in 2 s: not held still"));
        play(&mut cal, &mut s, &[(Show::Pose(Pose::F), 40)], &mut t, &x, false);
        assert_eq!(cal.view().phase, "done", "{:?}", cal.phase);
    }

    #[test]
    fn a_pose_the_fit_refuses_is_asked_again_then_refused_and_retried() {
        let (mut s, mut x) = (sensors(), mountings());
        // The fit's limit tighter than the pose gate's (30°), so a pose the gate takes can be one
        // the fit refuses.
        let fit = CalibrationParams { max_pose_misfit_deg: 20.0 };
        let mut cal = LiveCalibration::new(LiveCalibrationParams { max_attempts: 2, fit, ..params() });
        assert!(cal.retry_pose().is_err(), "nothing to retry before a calibration");
        assert!(cal.quick_n(0).is_err(), "no heading to keep yet");
        cal.start(0);
        let mut t = 0;
        // The left forearm's strap slipped during the T-pose: the fit refuses T and asks again.
        play(&mut cal, &mut s, &PROTOCOL, &mut t, &x, true);
        let v = cal.view();
        assert_eq!((v.phase, v.attempt), ("t", 2), "{:?}", cal.phase);
        assert!(v.message.unwrap().contains("refused by the fit: left_forearm"));
        play(&mut cal, &mut s, &[(Show::Moving, 20), (Show::Pose(Pose::T), 40)], &mut t, &x, true);
        let v = cal.view();
        assert_eq!(v.phase, "refused", "{:?}", cal.phase);
        assert!(v.message.unwrap().starts_with("left_forearm"));
        assert!(cal.result.is_none());
        // The console's retry: T again, N and F kept (never shown again).
        assert_eq!(cal.retry_pose(), Ok(Pose::T));
        assert_eq!(cal.view().phase, "t");
        play(&mut cal, &mut s, &[(Show::Pose(Pose::T), 40)], &mut t, &x, false);
        assert_eq!(cal.view().phase, "t", "a retried pose waits for a movement first");
        play(&mut cal, &mut s, &[(Show::Moving, 20), (Show::Pose(Pose::T), 40)], &mut t, &x, false);
        assert_eq!(cal.view().phase, "done", "{:?}", cal.phase);
        let c = cal.result.clone().unwrap();
        assert!((c.heading_rad - 1.1).abs() < 1e-6, "{}", c.heading_rad);
        assert!(cal.retry_pose().is_err(), "a calibration that fits has nothing to retry");
        for (k, q) in cal.q_torso_sensor(&s).iter().enumerate() {
            let expected = q_torso_segment_in_pose(Segment::ALL[k], Pose::T) * x[k];
            assert!(q.unwrap().angle_to(&expected) < 1e-6, "{}", Segment::ALL[k]);
        }
        // The left forearm's strap slips by 0.4 rad; one N-pose re-solves its mounting, heading kept.
        x[2] = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.4) * x[2];
        cal.quick_n(t).unwrap();
        play(&mut cal, &mut s, &[(Show::Moving, 5), (Show::Pose(Pose::N), 45)], &mut t, &x, false);
        assert_eq!(cal.view().phase, "done", "{:?}", cal.phase);
        let q = cal.result.as_ref().unwrap();
        assert_eq!(q.heading_rad, c.heading_rad);
        for (k, seg) in Segment::ALL.iter().enumerate() {
            assert!(q.mounting(*seg).unwrap().angle_to(&x[k]) < 1e-6, "{seg}");
        }
        let mut fresh = LiveCalibration::new(LiveCalibrationParams::default());
        fresh.load(c.clone());
        assert_eq!(fresh.view().phase, "done");
        assert_eq!(fresh.result, Some(c));
    }

    #[test]
    fn the_warm_up_ends_when_the_magnetometers_are_calibrated_not_on_a_clock() {
        // hapsuit's filter from power-on: no offset learned from these still readings.
        let est = build(Method::Hapsuit, &Params::new().with("hard_iron_from_power_on", true)).unwrap();
        let mut s: [SensorFilter; 7] = std::array::from_fn(|_| SensorFilter::new(est.clone()));
        let mut cal = LiveCalibration::new(LiveCalibrationParams { warm_up_max_s: 30.0, ..params() });
        cal.start(0);
        let x = mountings();
        let mut t = 0;
        play(&mut cal, &mut s, &[(Show::Moving, 2900)], &mut t, &x, false);
        let v = cal.view();
        assert_eq!(v.phase, "warm_up");
        assert!(v.progress < 1.0 && v.message.unwrap().contains("magnetometer calibration"));
        assert!(cal.events.is_empty());
        // At the longest warm-up it goes on, saying which sensors are not done.
        play(&mut cal, &mut s, &[(Show::Moving, 100)], &mut t, &x, false);
        assert_eq!(cal.view().phase, "n");
        play(&mut cal, &mut s, &PROTOCOL, &mut t, &x, false);
        assert_eq!(cal.view().phase, "done");
        assert!(cal.view().message.unwrap().starts_with("magnetometer calibration incomplete after 30 s: torso"));
        // Sensors without magnetometer calibration: the warm-up ends after its motion (0.5 s
        // of turning; a pause does not count).
        let mut s = sensors();
        let mut cal = LiveCalibration::new(LiveCalibrationParams { warm_up_motion_s: 0.5, ..params() });
        cal.start(0);
        let mut t = 0;
        play(&mut cal, &mut s, &[(Show::Moving, 30), (Show::Pose(Pose::N), 100), (Show::Moving, 20)], &mut t, &x, false);
        assert_eq!(cal.view().phase, "warm_up", "0.49 s of turning");
        play(&mut cal, &mut s, &[(Show::Moving, 1)], &mut t, &x, false);
        assert_eq!(cal.view().phase, "n");
        assert_eq!(cal.events, vec![CalibrationEvent::WarmUp { start_us: 0, end_us: 1_510_000, complete: true }]);
    }
}
