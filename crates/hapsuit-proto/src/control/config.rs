//! Device configuration, host → board (spec/protocol.md, "Control").

use super::bad;
use crate::bytes::{Reader, Writer};
use crate::error::{EncodeError, Invalid, ProtoError};
use crate::imu::{AccelRange, GyroRange, MagResolution};
use crate::window::MAX_WINDOW;

/// Device configuration, host → board; the board acknowledges through `Heartbeat::config_seq`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Config {
    /// IMU sample rate [Hz], 1..=1000.
    pub imu_rate_hz: u16,
    pub gyro_range: GyroRange,
    pub accel_range: AccelRange,
    pub mag_resolution: MagResolution,
    /// MPU-9250 DLPF_CFG (CONFIG and ACCEL_CONFIG2 A_DLPF_CFG), 0..=7.
    pub dlpf_cfg: u8,
    /// Samples per data packet (the overlapping window), 1..=8.
    pub window: u8,
    /// Haptic state packets per second [Hz], 1..=1000.
    pub haptic_report_hz: u16,
    /// Heartbeat interval [ms], > 0.
    pub heartbeat_interval_ms: u16,
}

pub(crate) const CONFIG_LEN: usize = 11;

impl Config {
    pub(crate) fn validate(&self) -> Result<(), Invalid> {
        if !(1..=1000).contains(&self.imu_rate_hz) {
            return Err(("imu_rate_hz", "1..=1000"));
        }
        if self.dlpf_cfg > 7 {
            return Err(("dlpf_cfg", "0..=7"));
        }
        if !(1..=MAX_WINDOW as u8).contains(&self.window) {
            return Err(("window", "1..=8"));
        }
        if !(1..=1000).contains(&self.haptic_report_hz) {
            return Err(("haptic_report_hz", "1..=1000"));
        }
        if self.heartbeat_interval_ms == 0 {
            return Err(("heartbeat_interval_ms", "> 0"));
        }
        Ok(())
    }
    pub(crate) fn write(&self, w: &mut Writer<'_>) -> Result<(), EncodeError> {
        w.u16(self.imu_rate_hz)?;
        w.u8(self.gyro_range as u8)?;
        w.u8(self.accel_range as u8)?;
        w.u8(self.mag_resolution as u8)?;
        w.u8(self.dlpf_cfg)?;
        w.u8(self.window)?;
        w.u16(self.haptic_report_hz)?;
        w.u16(self.heartbeat_interval_ms)
    }
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, ProtoError> {
        let imu_rate_hz = r.u16()?;
        let gyro_range = GyroRange::from_code(r.u8()?).ok_or(bad(("gyro_range", "0..=3")))?;
        let accel_range = AccelRange::from_code(r.u8()?).ok_or(bad(("accel_range", "0..=3")))?;
        let mag_resolution = MagResolution::from_code(r.u8()?)
            .ok_or(bad(("mag_resolution", "0 (14 bit) or 1 (16 bit)")))?;
        let config = Self {
            imu_rate_hz,
            gyro_range,
            accel_range,
            mag_resolution,
            dlpf_cfg: r.u8()?,
            window: r.u8()?,
            haptic_report_hz: r.u16()?,
            heartbeat_interval_ms: r.u16()?,
        };
        config.validate().map_err(bad)?;
        Ok(config)
    }
}
