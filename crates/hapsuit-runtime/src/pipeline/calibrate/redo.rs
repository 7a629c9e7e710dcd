//! The wizard's operations beyond the protocol (the dashboard's commands): a refused pose
//! again, the quick N-pose re-calibration, a saved calibration loaded.

use hapsuit_core::arm::{Calibration, Pose};

use super::{LiveCalibration, CalibrationStage, Redo};

impl LiveCalibration {

    /// Asks again for the pose the calibration was refused on (by the fit, or not captured in
    /// time), with fresh attempts, keeping the other poses. Returns the pose to hold.
    pub fn retry_pose(&mut self) -> Result<Pose, String> {
        let (true, Some(index)) = (matches!(self.stage, CalibrationStage::Refused(_)), self.refused_pose) else {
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
        if matches!(self.stage, CalibrationStage::WarmUp { .. } | CalibrationStage::Capture(_)) {
            return Err("a calibration is under way".into());
        }
        self.restart_counts();
        self.redo = Some(Redo::QuickN);
        self.stage = CalibrationStage::WarmUp { since_us: now_us };
        Ok(())
    }

    /// Uses a saved calibration from now on (spec/session.md's `calibration.json`).
    pub fn load(&mut self, calibration: Calibration) {
        self.redo = None;
        self.result = Some(calibration);
        self.stage = CalibrationStage::Done;
    }
}
