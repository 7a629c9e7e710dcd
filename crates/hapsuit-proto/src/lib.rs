//! hapsuit-proto: the wire protocol between the suit's boards and the host (`spec/protocol.md`).
//!
//! Encode, decode and authenticate packets (keyed BLAKE2s, 16-byte tag, per-suit key), convert
//! IMU readings to SI units in the sensor frame, reject replays with a sliding sequence window, and
//! follow each board's connection (discovery, handshake, heartbeats, timeout, reconnection) with
//! pure state machines: no sockets, no clocks (time is an input), no allocation, no panics on any
//! input. `no_std` without the default `std` feature.
//!
//! Entry points: [`decode`] and [`encode`] for bytes, [`Packet`] and [`Payload`] for their
//! meaning, [`HostLink`] (the host's view of one board) and [`BoardLink`] (a board's view of the
//! host), [`ProtoError::kind`] for the counters a receiver keeps.
//!
//! This file only declares modules and re-exports.
#![cfg_attr(not(any(feature = "std", test)), no_std)]
#![forbid(unsafe_code)]

mod bytes;
pub mod control;
pub mod error;
pub mod haptic;
pub mod header;
pub mod imu;
pub mod key;
pub mod link;
pub mod mac;
#[cfg(feature = "serde")]
pub mod meaning;
pub mod packet;
pub mod replay;
pub mod window;
mod wire_enum;

pub use control::{Capabilities, Config, FirmwareVersion, Heartbeat, Hello, Ping, Pong, Prompt, PromptStep, Welcome};
pub use error::{EncodeError, ErrorKind, ProtoError};
pub use haptic::{CouplingMode, HapticSample, HapticState, LoopState, Setpoint};
pub use header::{Header, PacketKind, HEADER_LEN, MAGIC, VERSION};
pub use imu::{AccelRange, GyroRange, ImuPacket, ImuRawSample, ImuSample, ImuSettings, MagResolution};
pub use key::SuitKey;
pub use link::{BoardAction, BoardLink, BoardLinkParams, HostLink, LinkParams, LinkState, Received};
pub use mac::TAG_LEN;
pub use packet::{decode, encode, encode_to_array, Packet, Payload, MAX_PACKET_LEN};
pub use replay::{ReplayWindow, SeqStatus};
pub use window::{Sample, Window, MAX_WINDOW};
