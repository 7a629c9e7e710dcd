//! What the operator is shown of the calibration: the step asked and the console's view.

use hapsuit_core::arm::Pose;
use hapsuit_proto::PromptStep;

use super::{CalibrationView, LiveCalibration, CalibrationStage};

impl LiveCalibration {
    /// The step the person is asked for now and its attempt, while calibrating.
    pub fn prompt_step(&self) -> Option<(PromptStep, u32)> {
        match &self.stage {
            CalibrationStage::WarmUp { .. } => Some((PromptStep::WarmUp, 0)),
            CalibrationStage::Capture(c) => Some(([PromptStep::PoseN, PromptStep::PoseT, PromptStep::PoseF][c.index], c.attempt)),
            _ => None,
        }
    }

    pub fn view(&self) -> CalibrationView {
        let (stage, countdown_s, progress, message, attempt) = match &self.stage {
            CalibrationStage::Idle => ("idle", 0.0, 0.0, None, 0),
            CalibrationStage::WarmUp { since_us } => {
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
            CalibrationStage::Capture(c) => {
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
            CalibrationStage::Done => ("done", 0.0, 1.0, self.note.clone(), 0),
            CalibrationStage::Refused(m) => ("refused", 0.0, 0.0, Some(m.clone()), 0),
        };
        let residual_rms_deg =
            self.result.as_ref().map(|c| c.residuals.iter().map(|r| (r.segment, r.rms_deg())).collect()).unwrap_or_default();
        CalibrationView { stage, countdown_s, progress, residual_rms_deg, message, attempt }
    }
}
