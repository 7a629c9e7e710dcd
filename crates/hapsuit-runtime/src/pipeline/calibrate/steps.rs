//! The protocol's steps: the warm-up's end, a pose's capture (moved, still, fitting), its
//! timeout, and the fit of the three poses (eq. (16)).

use hapsuit_core::arm::calibration::window_mean;
use hapsuit_core::arm::{check_pose, Calibration, CalibrationError, Pose, PoseFit, PoseMismatch, PoseWindows, Segment};
use nalgebra::UnitQuaternion;

use super::super::sensor::SensorFilter;
use super::{CalibrationEvent, Capture, LiveCalibration, CalibrationStage, Redo};

impl LiveCalibration {
    pub(super) fn warm_up(&mut self, now_us: i64, dt_us: i64, since_us: i64, sensors: &[SensorFilter; 7]) {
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
        let turning = present.iter().any(|s| !sensors[s.index()].still);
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
        if let (false, CalibrationStage::Capture(c)) = (quick, &mut self.stage) {
            // The person moved during the warm-up: it counts as the movement into the N-pose.
            c.moved = self.warm_up_moved;
        }
    }

    /// Asks for pose `index` (its next attempt) from `now_us`; the person must move first.
    pub(super) fn prompt(&mut self, index: usize, now_us: i64) {
        self.attempts[index] += 1;
        self.window.iter_mut().for_each(Vec::clear);
        self.stage = CalibrationStage::Capture(Capture { index, still_since_us: None, moved: false, prompted_us: now_us, attempt: self.attempts[index] });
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

    pub(super) fn capture(&mut self, now_us: i64, sensors: &[SensorFilter; 7], mut c: Capture) {
        let still = self.segments.iter().all(|s| sensors[s.index()].still);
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
        self.stage = CalibrationStage::Capture(c);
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
            self.stage = CalibrationStage::Refused(format!("the {pose}-pose was not captured in {} prompts of {:.0} s: {why}", c.attempt, self.params.pose_timeout_s));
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
                self.stage = CalibrationStage::Capture(Capture { index: c.index + 1, still_since_us: None, moved: true, prompted_us: now_us, attempt: self.attempts[c.index + 1] });
            }
            Some(Redo::QuickN) => {
                let n_pose: Vec<_> = self.segments.iter().zip(&self.poses).map(|(s, q)| (*s, q[0])).collect();
                self.stage = match &self.result {
                    Some(cal) => {
                        self.result = Some(cal.recalibrate_n_pose(&n_pose));
                        CalibrationStage::Done
                    }
                    None => CalibrationStage::Refused("the quick N-pose re-calibration needs a calibration to keep the heading of".into()),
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
                self.stage = CalibrationStage::Done;
            }
            Err(e @ CalibrationError::PoseMisfit { pose, .. }) => {
                let index = Pose::ALL.iter().position(|p| *p == pose).expect("a pose of the protocol");
                if self.attempts[index] >= self.params.max_attempts {
                    self.refused_pose = Some(index);
                    self.stage = CalibrationStage::Refused(e.to_string());
                } else {
                    self.again = Some(format!("refused by the fit: {e}"));
                    self.redo = Some(Redo::Pose);
                    self.prompt(index, now_us);
                }
            }
            Err(e) => self.stage = CalibrationStage::Refused(e.to_string()),
        }
    }
}
