//! A fault injector between the suit's boards and the host, ours, in userspace on loopback (the
//! machines have no netem): the boards send to the proxy's address, the proxy sends on to the
//! host from one socket per board (so the host sees one address per board, as with real boards)
//! and the host's replies back to each board.
//!
//! - [`impair`]: what the network does to each datagram, per direction: loss (iid, and in bursts
//!   of a two-state Gilbert–Elliott channel), delay, jitter, reordering, duplication.
//! - [`attack`]: what an attacker sends to the host: exact replays, bit flips, the boards'
//!   packets re-tagged under a wrong key from the boards' own addresses, random datagrams and a
//!   flood from another address, each at its own rate.
//! - [`proxy`]: the loop, on the live system's [`hapsuit_runtime::clock::Clock`] (real, scaled
//!   or shared with an in-process suit and pipeline), bounded in time, with its account.

pub mod attack;
pub mod impair;
pub mod in_flight;
pub mod proxy;

pub use attack::{AttackCounts, Attacks};
pub use impair::{DirectionStats, Impairment};
pub use proxy::{run, Control, Proxy, ProxyConfig, ProxyError, ProxyReport};
