//! Time sync: the host's Ping and the board's Pong (spec/protocol.md, "Control").

use crate::bytes::{Reader, Writer};
use crate::error::{EncodeError, ProtoError};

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

pub(crate) const PING_LEN: usize = 4;
pub(crate) const PONG_LEN: usize = 20;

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
