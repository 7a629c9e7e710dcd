//! What the operator is asked for now, one [`Prompt`] (spec/protocol.md, "Prompt"): the live
//! calibration's step while it calibrates, then what the robot waits for — the clutch, or
//! nothing the operator can do (an emergency stop, stale data, a refused calibration: wait) —
//! or teleoperation. Sent to every connected board whose Hello announces
//! [`Capabilities::PROMPT`] when it changes and every [`RESEND_US`] (a lost one is repeated);
//! the console and the dashboard show the calibration's own text beside it, and the recording
//! keeps each change.

use hapsuit_proto::control::{SIDE_LEFT, SIDE_RIGHT};
use hapsuit_proto::{Capabilities, LinkState, Payload, Prompt, PromptStep};

use super::calibrate::{LiveCalibration, CalibrationStage};
use super::engagement::HoldReason;
use crate::receiver::Receiver;

/// A prompt is sent again this often while it stands [µs].
pub const RESEND_US: i64 = 250_000;

/// The wire name of a step (as in the test vectors and the recording).
pub fn step_name(step: PromptStep) -> &'static str {
    match step {
        PromptStep::Idle => "idle",
        PromptStep::WarmUp => "warm_up",
        PromptStep::PoseN => "pose_n",
        PromptStep::PoseT => "pose_t",
        PromptStep::PoseF => "pose_f",
        PromptStep::PressClutch => "press_clutch",
        PromptStep::Teleoperate => "teleoperate",
        PromptStep::Wait => "wait",
    }
}

fn mask(arms: [bool; 2]) -> u8 {
    (u8::from(arms[0]) * SIDE_LEFT) | (u8::from(arms[1]) * SIDE_RIGHT)
}

/// The prompt for the calibration's state and why each arm holds (left, right:
/// [`super::engagement::Engagement::hold`], `None` while engaged). Each arm has its own clutch:
/// the prompt names the arms that wait for theirs.
pub fn prompt_now(calibration: &LiveCalibration, holds: [Option<HoldReason>; 2]) -> Prompt {
    if let Some((step, attempt)) = calibration.prompt_step() {
        return Prompt { step, attempt: attempt.min(255) as u8, sides: 0 };
    }
    let arms = |f: fn(Option<HoldReason>) -> bool| mask(holds.map(f));
    let clutch = arms(|h| h == Some(HoldReason::AwaitingClutch));
    let engaged = arms(|h| h.is_none());
    let blocked = arms(|h| h.is_some_and(|r| r.blocks() && r != HoldReason::NotInUse));
    let (step, sides) = match &calibration.stage {
        CalibrationStage::Idle if calibration.result.is_none() => (PromptStep::Idle, 0),
        CalibrationStage::Refused(_) if calibration.result.is_none() => (PromptStep::Wait, 0),
        // Nothing followed and an arm holds for a reason its clutch cannot clear (its data went
        // stale): wait, even if the other arm could be engaged — the operator of the held arm
        // must not read a press_clutch for the other as "teleoperating".
        _ if engaged == 0 && blocked != 0 => (PromptStep::Wait, blocked),
        _ if clutch != 0 => (PromptStep::PressClutch, clutch),
        _ if engaged != 0 => (PromptStep::Teleoperate, engaged),
        _ => (PromptStep::Wait, blocked),
    };
    Prompt { step, attempt: 0, sides }
}

/// Sends the prompt to the boards that show it.
#[derive(Debug, Clone, Default)]
pub struct Prompter {
    current: Option<Prompt>,
    sent_us: i64,
}

impl Prompter {
    /// Sends `prompt` at `now_us` if it changed or is due again; returns whether it changed.
    pub fn tick(&mut self, now_us: i64, prompt: Prompt, receiver: &mut Receiver) -> bool {
        let changed = self.current != Some(prompt);
        if !changed && now_us - self.sent_us < RESEND_US {
            return false;
        }
        self.current = Some(prompt);
        self.sent_us = now_us;
        let ids: Vec<u8> = receiver
            .boards()
            .iter()
            .filter(|(_, b)| b.link.state() == LinkState::Connected && b.link.hello().is_some_and(|h| h.capabilities.has(Capabilities::PROMPT)))
            .map(|(id, _)| *id)
            .collect();
        for id in ids {
            // A board that went away meanwhile is skipped: the next resend reaches it.
            let _ = receiver.send(id, Payload::Prompt(prompt), now_us);
        }
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::calibrate::LiveCalibrationParams;
    use hapsuit_core::arm::{Calibration, Segment};
    use nalgebra::UnitQuaternion;
    use HoldReason::{AwaitingClutch, EmergencyStop, NotInUse, Stale};

    fn calibrated() -> LiveCalibration {
        let mut c = LiveCalibration::new(LiveCalibrationParams::default());
        c.load(Calibration { heading_rad: 0.0, mountings: vec![(Segment::Torso, UnitQuaternion::identity())], residuals: vec![] });
        c
    }

    fn prompt(step: PromptStep, sides: u8) -> Prompt {
        Prompt { step, attempt: 0, sides }
    }

    #[test]
    fn each_arm_is_asked_for_its_own_clutch() {
        let c = calibrated();
        let both = SIDE_LEFT | SIDE_RIGHT;
        assert_eq!(prompt_now(&c, [Some(AwaitingClutch); 2]), prompt(PromptStep::PressClutch, both));
        // One arm engaged, the other waiting: the waiting one is asked for, by name.
        assert_eq!(prompt_now(&c, [Some(AwaitingClutch), None]), prompt(PromptStep::PressClutch, SIDE_LEFT));
        assert_eq!(prompt_now(&c, [None, None]), prompt(PromptStep::Teleoperate, both));
        // An arm not in use is never named.
        assert_eq!(prompt_now(&c, [Some(NotInUse), None]), prompt(PromptStep::Teleoperate, SIDE_RIGHT));
        assert_eq!(prompt_now(&c, [Some(NotInUse), Some(AwaitingClutch)]), prompt(PromptStep::PressClutch, SIDE_RIGHT));
        // Nothing the operator can do: wait, naming the arms that hold.
        assert_eq!(prompt_now(&c, [Some(EmergencyStop); 2]), prompt(PromptStep::Wait, both));
        assert_eq!(prompt_now(&c, [Some(NotInUse), Some(Stale(Segment::ALL[6]))]), prompt(PromptStep::Wait, SIDE_RIGHT));
        // One arm's data stale and nothing engaged: wait, not the other arm's clutch; with the
        // other arm engaged, the stale one is asked for once its data is back.
        assert_eq!(prompt_now(&c, [Some(AwaitingClutch), Some(Stale(Segment::ALL[6]))]), prompt(PromptStep::Wait, SIDE_RIGHT));
        assert_eq!(prompt_now(&c, [None, Some(Stale(Segment::ALL[6]))]), prompt(PromptStep::Teleoperate, SIDE_LEFT));
        // Before any calibration: idle, whatever the arms.
        let fresh = LiveCalibration::new(LiveCalibrationParams::default());
        assert_eq!(prompt_now(&fresh, [Some(AwaitingClutch); 2]), prompt(PromptStep::Idle, 0));
    }
}
