//! Control packets: discovery and handshake (Hello, Welcome), heartbeats, configuration and
//! time-sync ping/pong (spec/protocol.md, "Control").

use crate::bytes::{Reader, Writer};
use crate::error::{EncodeError, Invalid, ProtoError};
use crate::imu::{AccelRange, GyroRange, MagResolution};
use crate::window::MAX_WINDOW;
use crate::wire_enum::wire_enum;

fn bad((field, expected): Invalid) -> ProtoError {
    ProtoError::BadField { field, expected }
}

/// What a board can do, announced in its Hello.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Capabilities(pub u32);

impl Capabilities {
    pub const IMU: u32 = 1 << 0;
    pub const HAPTIC: u32 = 1 << 1;
    pub const FORCE_SENSOR: u32 = 1 << 2;
    pub const CLUTCH_INPUT: u32 = 1 << 3;
    pub const BATTERY_SENSE: u32 = 1 << 4;
    /// The board shows the host's [`Prompt`]s to the operator (a display, LEDs, a vibration
    /// motor); only such boards are sent Prompts.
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

/// Time sync, host → board; the header's `t_us` is the host's send time t1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Ping {
    pub ping_id: u32,
}

/// Time sync, board → host; the header's `t_us` is the board's send time t3, and the host notes
/// its arrival time t4: offset = ((t2 − t1) + (t3 − t4)) / 2, round trip = (t4 − t1) − (t3 − t2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Pong {
    pub ping_id: u32,
    /// The Ping's header `t_us` (t1, host clock) [µs].
    pub t_host_ping_us: u64,
    /// Board clock when the Ping arrived (t2) [µs].
    pub t_board_rx_us: u64,
}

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
/// announces [`Capabilities::PROMPT`] when it changes and with every keep-alive, so a lost one
/// is repeated; a board acts on a (step, attempt) it has not shown yet.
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
pub(crate) const HELLO_LEN: usize = 16;
pub(crate) const WELCOME_LEN: usize = 12;
pub(crate) const HEARTBEAT_LEN: usize = 12;
pub(crate) const PING_LEN: usize = 4;
pub(crate) const PONG_LEN: usize = 20;
pub(crate) const CONFIG_LEN: usize = 11;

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

impl Ping {
    pub(crate) fn write(&self, w: &mut Writer<'_>) -> Result<(), EncodeError> {
        w.u32(self.ping_id)
    }
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, ProtoError> {
        Ok(Self { ping_id: r.u32()? })
    }
}

impl Pong {
    pub(crate) fn write(&self, w: &mut Writer<'_>) -> Result<(), EncodeError> {
        w.u32(self.ping_id)?;
        w.u64(self.t_host_ping_us)?;
        w.u64(self.t_board_rx_us)
    }
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, ProtoError> {
        Ok(Self { ping_id: r.u32()?, t_host_ping_us: r.u64()?, t_board_rx_us: r.u64()? })
    }
}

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
