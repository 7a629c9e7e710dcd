//! What the host asks of the operator, shown by the boards that can (spec/protocol.md, "Control").

use super::bad;
use crate::bytes::{Reader, Writer};
use crate::error::{EncodeError, Invalid, ProtoError};
use crate::wire_enum::wire_enum;

wire_enum! {
    /// The step a [`Prompt`] asks of the operator.
    pub enum PromptStep {
        /// Nothing asked (no calibration under way).
        #[default]
        Idle = 0,
        /// Move every segment around (arm circles, wrist turns, turning round): the
        /// magnetometer calibration's warm-up.
        WarmUp = 1,
        /// Hold the N-pose still (then the T-, then the F-pose; SPEC.md's protocol).
        PoseN = 2,
        PoseT = 3,
        PoseF = 4,
        /// Calibrated: the robot waits for the clutch of the arms in `sides`.
        PressClutch = 5,
        /// Teleoperating the arms in `sides`.
        Teleoperate = 6,
        /// The robot holds for a reason the operator cannot clear with the clutch (emergency stop,
        /// no fresh data, a refused calibration waiting for the console): wait.
        Wait = 7,
    }
}

/// Prompt bits for the arms a step concerns.
pub const SIDE_LEFT: u8 = 0x01;
pub const SIDE_RIGHT: u8 = 0x02;

/// What the host asks of the operator now (host → board): sent to every board whose Hello
/// announces [`Capabilities::PROMPT`](super::Capabilities::PROMPT) when it changes and with every
/// keep-alive, so a lost one is repeated; a board acts on a (step, attempt) it has not shown yet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Prompt {
    pub step: PromptStep,
    /// 1 for the first prompt of a step, +1 each time the host asks for it again (a pose not
    /// captured in time, or refused by the fit); 0 for steps that are not attempts.
    pub attempt: u8,
    /// [`SIDE_LEFT`] | [`SIDE_RIGHT`]: the arms the step concerns (clutch, teleoperation).
    pub sides: u8,
}

impl Prompt {
    pub(crate) fn validate(&self) -> Result<(), Invalid> {
        if self.sides & !(SIDE_LEFT | SIDE_RIGHT) != 0 {
            return Err(("sides", "only bits 0 (left) and 1 (right)"));
        }
        Ok(())
    }
    pub(crate) fn write(&self, w: &mut Writer<'_>) -> Result<(), EncodeError> {
        w.u8(self.step as u8)?;
        w.u8(self.attempt)?;
        w.u8(self.sides)?;
        w.u8(0)
    }
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, ProtoError> {
        let step = PromptStep::from_code(r.u8()?).ok_or(bad(("step", "0..=7")))?;
        let prompt = Self { step, attempt: r.u8()?, sides: r.u8()? };
        if r.u8()? != 0 {
            return Err(bad(("reserved", "0")));
        }
        prompt.validate().map_err(bad)?;
        Ok(prompt)
    }
}

pub(crate) const PROMPT_LEN: usize = 4;
