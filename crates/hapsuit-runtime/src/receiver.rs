//! The pipeline's first stage: receive → authenticate → decode, and each board's connection.
//!
//! Every datagram goes through [`Receiver::datagram`]: decoded and authenticated under the suit's
//! key (`hapsuit_proto::decode`), then checked by the board's [`HostLink`] (handshake, session,
//! replay window). What the receiver handles itself — Hellos (answered with a Welcome), Pongs
//! (clock synchronisation) and battery levels — it keeps; IMU, haptic and heartbeat packets go
//! on to the pipeline. Everything is counted per board ([`BoardStats`]); packets that name no
//! board the receiver knows are counted apart.
//!
//! [`Receiver::poll`] advances time: boards that fell silent are lost, and each connected board
//! gets its keep-alive Pings (which are also the clock-sync pings). Packets to send queue up in
//! [`Receiver::take_outgoing`], for the caller's socket.

use std::collections::BTreeMap;
use std::net::SocketAddr;

use hapsuit_proto::{
    decode, encode, HostLink, LinkParams, LinkState, Packet, PacketKind, Payload, Ping, ProtoError,
    Received, SuitKey, MAGIC, MAX_PACKET_LEN,
};

use crate::board_clock::{BoardClock, BoardClockParams};
use crate::stats::{BoardStats, BoardStatsParams, RejectCounters, RejectKind, SeqClass};

/// Settings of the receive stage.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReceiverParams {
    pub link: LinkParams,
    pub board_clock: BoardClockParams,
    pub stats: BoardStatsParams,
}

/// One board as the host knows it.
#[derive(Debug, Clone)]
pub struct BoardConnection {
    pub link: HostLink,
    pub clock: BoardClock,
    pub stats: BoardStats,
    /// Where its latest authentic packet came from: packets to it go there.
    pub addr: SocketAddr,
}

/// What became of one datagram.
// `Data` holds the whole decoded packet by value: boxing it would allocate per packet.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Incoming {
    /// An authentic packet of a board's current session, new or late (reordered), for the
    /// pipeline: IMU samples, haptic state, heartbeat (battery, clutch).
    Data {
        board_id: u8,
        packet: Packet,
        arrival_us: i64,
        late: bool,
    },
    /// Authentic, and handled here: a Hello (answered) or a Pong (clock sync).
    Control { board_id: u8, kind: PacketKind },
    /// Authentic but a duplicate or older than the replay window: dropped, counted.
    Dropped { board_id: u8, class: SeqClass },
    /// Refused: not from this suit, malformed, or not of the board's session. `board_id` is the
    /// board the packet claimed to be from, if the receiver knows it.
    Rejected {
        board_id: Option<u8>,
        kind: RejectKind,
    },
}

/// A change in a board's connection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkEvent {
    /// A session began: the first connection (`sessions == 1`) or a reconnection.
    Connected {
        board_id: u8,
        session: u32,
        sessions: u32,
    },
    /// No authentic packet for the link timeout.
    Lost { board_id: u8 },
}

/// An encoded packet to send.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outgoing {
    pub to: SocketAddr,
    pub bytes: [u8; MAX_PACKET_LEN],
    pub len: usize,
    /// (board id, ping id) when this is a clock-sync ping: tell [`Receiver::departed`] when it
    /// leaves.
    pub ping: Option<(u8, u32)>,
}

impl Outgoing {
    pub fn data(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
}

/// Why a packet could not be sent to a board.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SendError {
    #[error("board {0} is not known (it never said Hello)")]
    UnknownBoard(u8),
    #[error("board {board_id}: {source}")]
    Link { board_id: u8, source: ProtoError },
    #[error("board {board_id}: {source}")]
    Encode {
        board_id: u8,
        source: hapsuit_proto::EncodeError,
    },
}

/// The receive stage; see the module documentation.
pub struct Receiver {
    key: SuitKey,
    params: ReceiverParams,
    session_seed: u32,
    boards: BTreeMap<u8, BoardConnection>,
    unattributed: RejectCounters,
    outgoing: Vec<Outgoing>,
    events: Vec<LinkEvent>,
}

/// The board id a datagram claims (byte 4 of a header that starts with the magic), unverified.
fn claimed_board_id(bytes: &[u8]) -> Option<u8> {
    (bytes.len() > 4 && bytes[..2] == MAGIC).then(|| bytes[4])
}

/// The pipeline clock as the protocol's u64 µs (it never runs before 1970).
fn proto_time(t_us: i64) -> u64 {
    t_us.max(0) as u64
}

impl Receiver {
    /// `session_seed` must differ between host starts (take it from the OS's randomness), so that
    /// session ids never repeat.
    pub fn new(key: SuitKey, params: ReceiverParams, session_seed: u32) -> Self {
        Self {
            key,
            params,
            session_seed,
            boards: BTreeMap::new(),
            unattributed: RejectCounters::default(),
            outgoing: Vec::new(),
            events: Vec::new(),
        }
    }

    pub fn boards(&self) -> &BTreeMap<u8, BoardConnection> {
        &self.boards
    }

    pub fn board_mut(&mut self, board_id: u8) -> Option<&mut BoardConnection> {
        self.boards.get_mut(&board_id)
    }

    /// Refused packets that named no board the receiver knows.
    pub fn unattributed(&self) -> &RejectCounters {
        &self.unattributed
    }

    /// The packets queued to send, oldest first.
    pub fn take_outgoing(&mut self) -> std::vec::Drain<'_, Outgoing> {
        self.outgoing.drain(..)
    }

    /// The connection changes since the last call.
    pub fn take_events(&mut self) -> std::vec::Drain<'_, LinkEvent> {
        self.events.drain(..)
    }

    /// A board's time stamp [µs, board clock] on the pipeline clock, once its clock is synchronised.
    pub fn board_to_host_us(&mut self, board_id: u8, board_t_us: u64) -> Option<i64> {
        self.boards
            .get_mut(&board_id)?
            .clock
            .board_to_host_us(board_t_us)
    }

    fn reject(&mut self, board_id: Option<u8>, kind: RejectKind) -> Incoming {
        match board_id.and_then(|id| self.boards.get_mut(&id)) {
            Some(board) => board.stats.rejected(kind),
            None => self.unattributed.count(kind),
        }
        Incoming::Rejected {
            board_id: board_id.filter(|id| self.boards.contains_key(id)),
            kind,
        }
    }

    fn queue(
        key: &SuitKey,
        outgoing: &mut Vec<Outgoing>,
        packet: &Packet,
        to: SocketAddr,
    ) -> Result<(), hapsuit_proto::EncodeError> {
        let mut bytes = [0u8; MAX_PACKET_LEN];
        let len = encode(packet, key, &mut bytes)?;
        let ping = match packet.payload {
            Payload::Ping(p) => Some((packet.header.board_id, p.ping_id)),
            _ => None,
        };
        outgoing.push(Outgoing { to, bytes, len, ping });
        Ok(())
    }

    /// One datagram from `from`, read at `arrival_us` on the pipeline clock.
    pub fn datagram(&mut self, bytes: &[u8], from: SocketAddr, arrival_us: i64) -> Incoming {
        let packet = match decode(bytes, &self.key) {
            Ok(p) => p,
            Err(e) => return self.reject(claimed_board_id(bytes), e.kind()),
        };
        let board_id = packet.header.board_id;
        if !packet.kind().is_from_board() {
            return self.reject(Some(board_id), RejectKind::BadFormat);
        }
        let params = &self.params;
        let seed = self.session_seed;
        // Any board with the suit's key is part of the suit: known from its first authentic packet.
        let board = self
            .boards
            .entry(board_id)
            .or_insert_with(|| BoardConnection {
                link: HostLink::new(
                    board_id,
                    params.link,
                    seed ^ u32::from(board_id).wrapping_mul(0x0101_0101),
                ),
                clock: BoardClock::new(params.board_clock.clone()),
                stats: BoardStats::new(&params.stats),
                addr: from,
            });
        let now = proto_time(arrival_us);
        match board.link.on_packet(&packet, now) {
            Ok(Received::Hello { welcome }) => {
                // The Welcome goes to whoever said Hello; a connected board's packets keep going
                // where its session's packets come from (a replayed Hello must not redirect
                // them); its first packet in a new session moves them.
                if board.link.state() != LinkState::Connected {
                    board.addr = from;
                }
                // A Welcome always encodes (the link builds it from valid fields).
                let _ = Self::queue(&self.key, &mut self.outgoing, &welcome, from);
                Incoming::Control {
                    board_id,
                    kind: PacketKind::Hello,
                }
            }
            Ok(Received::Accepted { connected, .. }) => {
                board.addr = from;
                if connected {
                    board.stats.board_restarted();
                    board.clock.board_restarted();
                    self.events.push(LinkEvent::Connected {
                        board_id,
                        session: packet.header.session,
                        sessions: board.link.sessions(),
                    });
                }
                let class =
                    board
                        .stats
                        .packet(u64::from(packet.header.seq), bytes.len(), arrival_us);
                debug_assert!(
                    class.accepted(),
                    "the link accepted what the statistics call {class:?}"
                );
                match packet.payload {
                    Payload::Pong(pong) => {
                        // Rejected pongs are counted by the board clock (unknown id, impossible times).
                        let _ = board.clock.pong_received(
                            pong.ping_id,
                            pong.t_board_rx_us,
                            packet.header.t_us,
                            arrival_us,
                        );
                        Incoming::Control {
                            board_id,
                            kind: PacketKind::Pong,
                        }
                    }
                    payload => {
                        board.clock.board_sent(packet.header.t_us, arrival_us);
                        let clock = &mut board.clock;
                        match &payload {
                            Payload::Imu(imu) => board.stats.data(imu.samples.as_slice().iter().map(|s| clock.unwrap_board_us(s.t_us)), arrival_us),
                            Payload::Haptic(h) => board.stats.data(h.samples.as_slice().iter().map(|s| clock.unwrap_board_us(s.t_us)), arrival_us),
                            _ => {}
                        }
                        if let Payload::Heartbeat(hb) = payload {
                            if hb.battery_mv > 0 {
                                board.stats.battery(f32::from(hb.battery_mv) / 1000.0);
                            }
                        }
                        Incoming::Data {
                            board_id,
                            packet,
                            arrival_us,
                            late: class == SeqClass::Late,
                        }
                    }
                }
            }
            Err(ProtoError::Replayed { .. } | ProtoError::TooOld { .. }) => {
                let class =
                    board
                        .stats
                        .packet(u64::from(packet.header.seq), bytes.len(), arrival_us);
                debug_assert!(
                    !class.accepted(),
                    "the link refused what the statistics call {class:?}"
                );
                Incoming::Dropped { board_id, class }
            }
            Err(e) => self.reject(Some(board_id), e.kind()),
        }
    }

    /// Advances time to `now_us`: loses silent boards, queues keep-alive and clock-sync Pings.
    pub fn poll(&mut self, now_us: i64) {
        let now = proto_time(now_us);
        for (&board_id, board) in self.boards.iter_mut() {
            if board.link.poll(now) {
                self.events.push(LinkEvent::Lost { board_id });
                continue;
            }
            if board.link.state() != LinkState::Connected {
                continue;
            }
            if board.link.keepalive_due(now) || board.clock.ping_due(now_us) {
                let ping_id = board.clock.ping_sent(now_us);
                if let Ok(ping) = board.link.outgoing(Payload::Ping(Ping { ping_id }), now) {
                    let _ = Self::queue(&self.key, &mut self.outgoing, &ping, board.addr);
                }
            }
        }
    }

    /// Sends every queued packet, oldest first, through `send`, which returns the instant it
    /// handed the packet to the socket: a ping's t1 is when it left, not when it was queued.
    pub fn send_outgoing<E>(&mut self, mut send: impl FnMut(&Outgoing) -> Result<i64, E>) -> Result<(), E> {
        let mut result = Ok(());
        for out in &self.outgoing {
            match send(out) {
                Ok(sent_us) => {
                    if let Some((board_id, ping_id)) = out.ping {
                        if let Some(board) = self.boards.get_mut(&board_id) {
                            board.clock.ping_departed(ping_id, sent_us);
                        }
                    }
                }
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
        }
        self.outgoing.clear();
        result
    }

    /// Queues a host-to-board payload (a haptic Setpoint, a Config) for a connected board.
    pub fn send(&mut self, board_id: u8, payload: Payload, now_us: i64) -> Result<(), SendError> {
        let board = self
            .boards
            .get_mut(&board_id)
            .ok_or(SendError::UnknownBoard(board_id))?;
        let packet = board
            .link
            .outgoing(payload, proto_time(now_us))
            .map_err(|source| SendError::Link { board_id, source })?;
        Self::queue(&self.key, &mut self.outgoing, &packet, board.addr)
            .map_err(|source| SendError::Encode { board_id, source })
    }
}
