//! Whole packets: header, payload and tag; [`encode`] and [`decode`] (spec/protocol.md, "Packet").

use crate::bytes::{Reader, Writer};
use crate::control::{self, Config, Heartbeat, Hello, Ping, Pong, Prompt, Welcome};
use crate::error::{EncodeError, Invalid, ProtoError};
use crate::haptic::{self, HapticState, Setpoint};
use crate::header::{Header, PacketKind, HEADER_LEN, MAGIC, VERSION};
use crate::imu::{self, ImuPacket};
use crate::key::SuitKey;
use crate::mac::{self, TAG_LEN};
use crate::window::MAX_WINDOW;

/// The longest packet of this version: an IMU packet with 8 samples (279 bytes).
pub const MAX_PACKET_LEN: usize =
    HEADER_LEN + imu::IMU_SETTINGS_LEN + MAX_WINDOW * imu::IMU_SAMPLE_LEN + TAG_LEN;

/// What a packet says, by kind.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(tag = "kind", rename_all = "snake_case"))]
pub enum Payload {
    Hello(Hello),
    Heartbeat(Heartbeat),
    Pong(Pong),
    Imu(ImuPacket),
    Haptic(HapticState),
    Welcome(Welcome),
    Ping(Ping),
    Setpoint(Setpoint),
    Config(Config),
    Prompt(Prompt),
}

impl Payload {
    pub fn kind(&self) -> PacketKind {
        match self {
            Payload::Hello(_) => PacketKind::Hello,
            Payload::Heartbeat(_) => PacketKind::Heartbeat,
            Payload::Pong(_) => PacketKind::Pong,
            Payload::Imu(_) => PacketKind::Imu,
            Payload::Haptic(_) => PacketKind::Haptic,
            Payload::Welcome(_) => PacketKind::Welcome,
            Payload::Ping(_) => PacketKind::Ping,
            Payload::Setpoint(_) => PacketKind::Setpoint,
            Payload::Config(_) => PacketKind::Config,
            Payload::Prompt(_) => PacketKind::Prompt,
        }
    }

    fn validate(&self) -> Result<(), Invalid> {
        match self {
            Payload::Hello(p) => p.validate(),
            Payload::Heartbeat(p) => p.validate(),
            Payload::Imu(p) => p.validate(),
            Payload::Haptic(p) => p.validate(),
            Payload::Welcome(p) => p.validate(),
            Payload::Setpoint(p) => p.validate(),
            Payload::Config(p) => p.validate(),
            Payload::Prompt(p) => p.validate(),
            Payload::Pong(_) | Payload::Ping(_) => Ok(()),
        }
    }

    fn write(&self, w: &mut Writer<'_>) -> Result<(), EncodeError> {
        match self {
            Payload::Hello(p) => p.write(w),
            Payload::Heartbeat(p) => p.write(w),
            Payload::Pong(p) => p.write(w),
            Payload::Imu(p) => p.write(w),
            Payload::Haptic(p) => p.write(w),
            Payload::Welcome(p) => p.write(w),
            Payload::Ping(p) => p.write(w),
            Payload::Setpoint(p) => p.write(w),
            Payload::Config(p) => p.write(w),
            Payload::Prompt(p) => p.write(w),
        }
    }

    fn read(kind: PacketKind, payload: &[u8]) -> Result<Self, ProtoError> {
        let fixed = |len: usize| if payload.len() == len { Ok(()) } else { Err(ProtoError::BadLength) };
        let mut r = Reader::new(payload);
        let p = match kind {
            PacketKind::Hello => fixed(control::HELLO_LEN).and_then(|_| Hello::read(&mut r).map(Payload::Hello)),
            PacketKind::Heartbeat => {
                fixed(control::HEARTBEAT_LEN).and_then(|_| Heartbeat::read(&mut r).map(Payload::Heartbeat))
            }
            PacketKind::Pong => fixed(control::PONG_LEN).and_then(|_| Pong::read(&mut r).map(Payload::Pong)),
            PacketKind::Imu => ImuPacket::read(&mut r, payload.len()).map(Payload::Imu),
            PacketKind::Haptic => HapticState::read(&mut r, payload.len()).map(Payload::Haptic),
            PacketKind::Welcome => {
                fixed(control::WELCOME_LEN).and_then(|_| Welcome::read(&mut r).map(Payload::Welcome))
            }
            PacketKind::Ping => fixed(control::PING_LEN).and_then(|_| Ping::read(&mut r).map(Payload::Ping)),
            PacketKind::Setpoint => {
                fixed(haptic::SETPOINT_LEN).and_then(|_| Setpoint::read(&mut r).map(Payload::Setpoint))
            }
            PacketKind::Config => fixed(control::CONFIG_LEN).and_then(|_| Config::read(&mut r).map(Payload::Config)),
            PacketKind::Prompt => fixed(control::PROMPT_LEN).and_then(|_| Prompt::read(&mut r).map(Payload::Prompt)),
        }?;
        r.finish()?;
        Ok(p)
    }
}

/// A decoded (or to-be-encoded) packet.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Packet {
    pub header: Header,
    pub payload: Payload,
}

impl Packet {
    pub fn kind(&self) -> PacketKind {
        self.payload.kind()
    }

    /// The header rules that depend on the kind: a Hello has no session yet (0), a Welcome
    /// hands one out (never 0).
    fn validate(&self) -> Result<(), Invalid> {
        match self.payload {
            Payload::Hello(_) if self.header.session != 0 => Err(("session", "0 in a Hello")),
            Payload::Welcome(_) if self.header.session == 0 => Err(("session", "not 0 in a Welcome")),
            _ => self.payload.validate(),
        }
    }
}

/// Writes `packet`, tagged under `key`, into `out`; returns its length. Refuses (rather than
/// writes) a packet that [`decode`] would reject.
pub fn encode(packet: &Packet, key: &SuitKey, out: &mut [u8]) -> Result<usize, EncodeError> {
    packet.validate().map_err(|(field, expected)| EncodeError::BadField { field, expected })?;
    let mut w = Writer::new(out);
    w.bytes(&MAGIC)?;
    w.u8(VERSION)?;
    w.u8(packet.kind() as u8)?;
    w.u8(packet.header.board_id)?;
    w.u8(0)?; // reserved
    w.u16(0)?; // payload_len, written below
    w.u32(packet.header.session)?;
    w.u32(packet.header.seq)?;
    w.u64(packet.header.t_us)?;
    packet.payload.write(&mut w)?;
    let body_len = w.pos();
    let payload_len = u16::try_from(body_len - HEADER_LEN).map_err(|_| EncodeError::BufferTooSmall)?;
    w.bytes(&[0u8; TAG_LEN])?; // room for the tag: fails early when `out` is too small
    out[6..8].copy_from_slice(&payload_len.to_le_bytes());
    let tag = mac::tag(key, &out[..body_len]);
    out[body_len..body_len + TAG_LEN].copy_from_slice(&tag);
    Ok(body_len + TAG_LEN)
}

/// [`encode`] into a fresh buffer of [`MAX_PACKET_LEN`]: returns it and the packet's length.
pub fn encode_to_array(packet: &Packet, key: &SuitKey) -> Result<([u8; MAX_PACKET_LEN], usize), EncodeError> {
    let mut buf = [0u8; MAX_PACKET_LEN];
    let len = encode(packet, key, &mut buf)?;
    Ok((buf, len))
}

/// Checks and reads one datagram. The checks run in this order, so each failure has one name:
/// length ≥ 40 (truncated), magic, version (unknown version), `payload_len` against the length
/// (truncated when short, bad length when long), the tag (bad MAC), then the fields (bad format,
/// bad length). Replays and sessions are the link's business ([`crate::HostLink`]).
pub fn decode(bytes: &[u8], key: &SuitKey) -> Result<Packet, ProtoError> {
    let min = HEADER_LEN + TAG_LEN;
    let header: &[u8; HEADER_LEN] = match bytes.first_chunk() {
        Some(h) if bytes.len() >= min => h,
        _ => return Err(ProtoError::Truncated { len: bytes.len(), needed: min }),
    };
    if header[0..2] != MAGIC {
        return Err(ProtoError::BadMagic);
    }
    if header[2] != VERSION {
        return Err(ProtoError::UnknownVersion { version: header[2] });
    }
    let payload_len = usize::from(u16::from_le_bytes([header[6], header[7]]));
    let needed = min + payload_len;
    if bytes.len() < needed {
        return Err(ProtoError::Truncated { len: bytes.len(), needed });
    }
    if bytes.len() > needed {
        return Err(ProtoError::BadLength);
    }
    let (body, tag) = bytes.split_at(HEADER_LEN + payload_len);
    if !mac::verify(key, body, tag) {
        return Err(ProtoError::BadMac);
    }
    let mut r = Reader::new(header);
    let [_, _, _, kind_byte, board_id, reserved] = r.array::<6>()?;
    let _payload_len = r.u16()?;
    let header = Header { board_id, session: r.u32()?, seq: r.u32()?, t_us: r.u64()? };
    if reserved != 0 {
        return Err(ProtoError::BadField { field: "reserved", expected: "0" });
    }
    let kind = PacketKind::from_byte(kind_byte).ok_or(ProtoError::UnknownKind { kind: kind_byte })?;
    let payload = Payload::read(kind, &body[HEADER_LEN..])?;
    let packet = Packet { header, payload };
    packet.validate().map_err(|(field, expected)| ProtoError::BadField { field, expected })?;
    Ok(packet)
}
