//! hapsuit-runtime: the live pipeline's machinery. One clock for everything ([`clock`]), the
//! UDP endpoint the boards talk to ([`udp`]), the receive → authenticate → decode stage with each
//! board's connection ([`receiver`]), each board's clock mapped onto the host's
//! ([`board_clock`]), what the operator is shown about every board and stage ([`stats`]), the
//! MCAP recording of a run ([`recording`]), its replay and export ([`replay`]) and the interface
//! every robot back end implements ([`backend`]).
//!
//! This file only declares modules.

pub mod backend;
pub mod board_clock;
pub mod clock;
pub mod pipeline;
pub mod receiver;
pub mod recording;
pub mod replay;
pub mod stats;
pub mod udp;
