//! The 24-byte header every packet starts with (spec/protocol.md, "Header").

/// The first two bytes of every packet: ASCII `HS`.
pub const MAGIC: [u8; 2] = *b"HS";
/// The protocol version this crate speaks (byte 2 of every packet).
pub const VERSION: u8 = 1;
/// Bytes before the payload.
pub const HEADER_LEN: usize = 24;

/// What a packet is, from byte 3. Board→host kinds are below 0x80, host→board kinds have the top bit set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "snake_case"))]
pub enum PacketKind {
    Hello = 0x01,
    Heartbeat = 0x02,
    Pong = 0x03,
    Imu = 0x10,
    Haptic = 0x11,
    Welcome = 0x81,
    Ping = 0x82,
    Setpoint = 0x83,
    Config = 0x84,
    Prompt = 0x85,
}

impl PacketKind {
    pub const ALL: [PacketKind; 10] = [
        PacketKind::Hello,
        PacketKind::Heartbeat,
        PacketKind::Pong,
        PacketKind::Imu,
        PacketKind::Haptic,
        PacketKind::Welcome,
        PacketKind::Ping,
        PacketKind::Setpoint,
        PacketKind::Config,
        PacketKind::Prompt,
    ];

    pub fn from_byte(byte: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|k| *k as u8 == byte)
    }

    /// True for the kinds a board sends to the host.
    pub fn is_from_board(self) -> bool {
        (self as u8) & 0x80 == 0
    }
}

/// The header fields a sender chooses; magic, version, kind and payload length follow from the
/// packet itself and are written by [`crate::encode`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Header {
    /// The board this packet comes from (board→host) or is meant for (host→board).
    pub board_id: u8,
    /// The session the host handed out in its Welcome; 0 in a Hello (no session yet).
    pub session: u32,
    /// The sender's packet counter: +1 for every packet it sends, starting at 1 after boot.
    pub seq: u32,
    /// The sender's clock when it sent the packet [µs]: the board's clock in board→host
    /// packets, the host's clock in host→board packets.
    pub t_us: u64,
}
