//! A board's periodic state, its inputs and status bits (spec/protocol.md, "Control").

use super::bad;
use crate::bytes::{Reader, Writer};
use crate::error::{EncodeError, Invalid, ProtoError};

/// Input bit: the clutch button (or foot pedal) is pressed.
pub const INPUT_CLUTCH: u8 = 0x01;
/// Status bits a board reports in its heartbeat.
pub const STATUS_IMU_FAULT: u8 = 0x01;
pub const STATUS_MAG_FAULT: u8 = 0x02;
pub const STATUS_HAPTIC_FAULT: u8 = 0x04;
pub const STATUS_LOW_BATTERY: u8 = 0x08;

/// A board's periodic state, sent every heartbeat interval whether or not it sends data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Heartbeat {
    /// Battery voltage [mV] (0 when the board has no battery sense).
    pub battery_mv: u16,
    /// [`INPUT_CLUTCH`]; other bits zero.
    pub inputs: u8,
    /// `STATUS_*` bits; other bits zero.
    pub status: u8,
    /// Host packets the board accepted, wrapping at 2¹⁶.
    pub rx_ok: u16,
    /// Host packets the board rejected (bad MAC, replayed, wrong session), wrapping at 2¹⁶.
    pub rx_rejected: u16,
    /// Sequence number of the last Config packet the board applied (0: none).
    pub config_seq: u32,
}

impl Heartbeat {
    pub fn clutch_pressed(&self) -> bool {
        self.inputs & INPUT_CLUTCH != 0
    }
}

pub(crate) const HEARTBEAT_LEN: usize = 12;

impl Heartbeat {
    pub(crate) fn validate(&self) -> Result<(), Invalid> {
        if self.inputs & !INPUT_CLUTCH != 0 {
            return Err(("inputs", "only bit 0 (clutch)"));
        }
        if self.status & !0x0f != 0 {
            return Err(("status", "only bits 0..=3"));
        }
        Ok(())
    }
    pub(crate) fn write(&self, w: &mut Writer<'_>) -> Result<(), EncodeError> {
        w.u16(self.battery_mv)?;
        w.u8(self.inputs)?;
        w.u8(self.status)?;
        w.u16(self.rx_ok)?;
        w.u16(self.rx_rejected)?;
        w.u32(self.config_seq)
    }
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, ProtoError> {
        let hb = Self {
            battery_mv: r.u16()?,
            inputs: r.u8()?,
            status: r.u8()?,
            rx_ok: r.u16()?,
            rx_rejected: r.u16()?,
            config_seq: r.u32()?,
        };
        hb.validate().map_err(bad)?;
        Ok(hb)
    }
}
