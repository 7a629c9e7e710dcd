//! Discovery and handshake: a board's Hello (what it is and can do) and the host's Welcome
//! (spec/protocol.md, "Control").

use super::bad;
use crate::bytes::{Reader, Writer};
use crate::error::{EncodeError, Invalid, ProtoError};

/// What a board can do, announced in its Hello.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Capabilities(pub u32);

impl Capabilities {
    pub const IMU: u32 = 1 << 0;
    pub const HAPTIC: u32 = 1 << 1;
    pub const FORCE_SENSOR: u32 = 1 << 2;
    pub const CLUTCH_INPUT: u32 = 1 << 3;
    pub const BATTERY_SENSE: u32 = 1 << 4;
    /// The board shows the host's [`Prompt`](super::Prompt)s to the operator (a display, LEDs,
    /// a vibration motor); only such boards are sent Prompts.
    pub const PROMPT: u32 = 1 << 5;
    /// Bit names, in bit order (the spec's table and the vectors use these).
    pub const NAMES: [(u32, &'static str); 6] = [
        (Self::IMU, "imu"),
        (Self::HAPTIC, "haptic"),
        (Self::FORCE_SENSOR, "force_sensor"),
        (Self::CLUTCH_INPUT, "clutch_input"),
        (Self::BATTERY_SENSE, "battery_sense"),
        (Self::PROMPT, "prompt"),
    ];
    const KNOWN: u32 = 0x3f;

    pub fn has(self, bit: u32) -> bool {
        self.0 & bit == bit
    }
}

#[cfg(feature = "serde")]
impl serde::Serialize for Capabilities {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(Self::NAMES.iter().filter(|(bit, _)| self.has(*bit)).map(|(_, name)| name))
    }
}

/// The board's firmware version (semantic versioning).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FirmwareVersion {
    pub major: u8,
    pub minor: u8,
    pub patch: u16,
}

/// Discovery: a board without a session announces itself, every 500 ms until welcomed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Hello {
    /// Fresh for every discovery round (never repeated within a boot); the Welcome echoes it.
    pub board_nonce: u64,
    pub firmware: FirmwareVersion,
    pub capabilities: Capabilities,
}

/// The host's answer to a Hello: the header's `session` field carries the new session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Welcome {
    /// The Hello's nonce: a board accepts only the Welcome to its own latest Hello.
    pub board_nonce: u64,
    /// How often the board sends a Heartbeat [ms], > 0.
    pub heartbeat_interval_ms: u16,
    /// Silence from the host after which the board drops the session and says Hello again [ms],
    /// greater than the heartbeat interval.
    pub link_timeout_ms: u16,
}

pub(crate) const HELLO_LEN: usize = 16;
pub(crate) const WELCOME_LEN: usize = 12;

impl Hello {
    pub(crate) fn validate(&self) -> Result<(), Invalid> {
        if self.capabilities.0 & !Capabilities::KNOWN != 0 {
            return Err(("capabilities", "only bits 0..=5"));
        }
        Ok(())
    }
    pub(crate) fn write(&self, w: &mut Writer<'_>) -> Result<(), EncodeError> {
        w.u64(self.board_nonce)?;
        w.u8(self.firmware.major)?;
        w.u8(self.firmware.minor)?;
        w.u16(self.firmware.patch)?;
        w.u32(self.capabilities.0)
    }
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, ProtoError> {
        let hello = Self {
            board_nonce: r.u64()?,
            firmware: FirmwareVersion { major: r.u8()?, minor: r.u8()?, patch: r.u16()? },
            capabilities: Capabilities(r.u32()?),
        };
        hello.validate().map_err(bad)?;
        Ok(hello)
    }
}

impl Welcome {
    pub(crate) fn validate(&self) -> Result<(), Invalid> {
        if self.heartbeat_interval_ms == 0 {
            return Err(("heartbeat_interval_ms", "> 0"));
        }
        if self.link_timeout_ms <= self.heartbeat_interval_ms {
            return Err(("link_timeout_ms", "greater than heartbeat_interval_ms"));
        }
        Ok(())
    }
    pub(crate) fn write(&self, w: &mut Writer<'_>) -> Result<(), EncodeError> {
        w.u64(self.board_nonce)?;
        w.u16(self.heartbeat_interval_ms)?;
        w.u16(self.link_timeout_ms)
    }
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, ProtoError> {
        let welcome =
            Self { board_nonce: r.u64()?, heartbeat_interval_ms: r.u16()?, link_timeout_ms: r.u16()? };
        welcome.validate().map_err(bad)?;
        Ok(welcome)
    }
}
