//! The attacker: datagrams to the host that must change nothing there. Each kind at its own rate
//! [datagrams per second of clock time], evenly spaced:
//! - `replay`: an exact copy of a board's datagram `replay_delay_ms` after it was forwarded (one
//!   the host got), from that board's own address (the proxy's socket for it);
//! - `bit_flip`: the newest datagram of a board with one random bit flipped, from its address;
//! - `wrong_key`: the newest datagram of a board with its sequence number moved 1000 ahead and
//!   tagged under another key (a forgery that, if taken, would jump the replay window), from its
//!   address;
//! - `random`: random bytes (half of them behind a well-formed header naming a board) from
//!   another address;
//! - `flood`: Hellos under another key naming the boards' ids, from another address.

use hapsuit_proto::{mac, Capabilities, FirmwareVersion, Header, Hello, Packet, Payload, SuitKey, HEADER_LEN, MAGIC, TAG_LEN, VERSION};
use rand::RngExt;
use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize, Serializer};

/// The attack rates [1/s] (all 0 by default; a settings map names only the ones it changes).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Attacks {
    pub replay_per_s: f64,
    /// How long after the original a replay goes out [ms] (500 when 0).
    pub replay_delay_ms: f64,
    pub bit_flip_per_s: f64,
    pub wrong_key_per_s: f64,
    pub random_per_s: f64,
    pub flood_per_s: f64,
}

/// The kinds, in the order of [`AttackCounts`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Replay,
    BitFlip,
    WrongKey,
    Random,
    Flood,
}

impl Kind {
    pub const ALL: [Kind; 5] = [Kind::Replay, Kind::BitFlip, Kind::WrongKey, Kind::Random, Kind::Flood];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Replay => "replay",
            Kind::BitFlip => "bit_flip",
            Kind::WrongKey => "wrong_key",
            Kind::Random => "random",
            Kind::Flood => "flood",
        }
    }

    /// Whether it is sent from a board's own address (else from the attacker's).
    pub fn from_board(self) -> bool {
        matches!(self, Kind::Replay | Kind::BitFlip | Kind::WrongKey)
    }
}

impl Attacks {
    pub fn rate_per_s(&self, kind: Kind) -> f64 {
        match kind {
            Kind::Replay => self.replay_per_s,
            Kind::BitFlip => self.bit_flip_per_s,
            Kind::WrongKey => self.wrong_key_per_s,
            Kind::Random => self.random_per_s,
            Kind::Flood => self.flood_per_s,
        }
    }

    pub fn replay_delay_us(&self) -> i64 {
        if self.replay_delay_ms > 0.0 { (self.replay_delay_ms * 1e3) as i64 } else { 500_000 }
    }

    pub fn validate(&self) -> Result<(), String> {
        for kind in Kind::ALL {
            let r = self.rate_per_s(kind);
            if !(r.is_finite() && (0.0..=100_000.0).contains(&r)) {
                return Err(format!("{} rate: expected 0 to 100000 per second, got {r}", kind.name()));
            }
        }
        if !(self.replay_delay_ms.is_finite() && self.replay_delay_ms >= 0.0) {
            return Err(format!("replay delay: expected a number >= 0 [ms], got {}", self.replay_delay_ms));
        }
        Ok(())
    }
}

/// Datagrams sent, per kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AttackCounts(pub [u64; 5]);

impl AttackCounts {
    pub fn get(&self, kind: Kind) -> u64 {
        self.0[kind as usize]
    }
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }
}

/// As a map from each kind's name to its count.
impl Serialize for AttackCounts {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(Kind::ALL.len()))?;
        for kind in Kind::ALL {
            map.serialize_entry(kind.name(), &self.get(kind))?;
        }
        map.end()
    }
}

/// `original` with one random bit flipped.
pub fn bit_flip<R: rand::Rng>(rng: &mut R, original: &[u8]) -> Vec<u8> {
    let mut out = original.to_vec();
    if !out.is_empty() {
        let bit = rng.random_range(0..out.len() * 8);
        out[bit / 8] ^= 1 << (bit % 8);
    }
    out
}

/// `original` (a tagged packet) with its sequence number `seq_ahead` further and a tag under
/// `wrong_key`: well formed, the board's own header, but not authentic.
pub fn wrong_key(original: &[u8], seq_ahead: u32, wrong_key: &SuitKey) -> Option<Vec<u8>> {
    if original.len() < HEADER_LEN + TAG_LEN || original[..2] != MAGIC {
        return None;
    }
    let mut out = original.to_vec();
    let body = out.len() - TAG_LEN;
    let seq = u32::from_le_bytes(out[12..16].try_into().ok()?).wrapping_add(seq_ahead);
    out[12..16].copy_from_slice(&seq.to_le_bytes());
    let tag = mac::tag(wrong_key, &out[..body]);
    out[body..].copy_from_slice(&tag);
    Some(out)
}

/// Random bytes, 8 to 200 of them; half behind a header naming `board_id`.
pub fn random<R: rand::Rng>(rng: &mut R, board_id: u8) -> Vec<u8> {
    let len = rng.random_range(8..=200);
    let mut out: Vec<u8> = (0..len).map(|_| rng.random()).collect();
    if rng.random_bool(0.5) && out.len() > 6 {
        out[..2].copy_from_slice(&MAGIC);
        out[2] = VERSION;
        out[4] = board_id;
    }
    out
}

/// A Hello from `board_id` under `wrong_key`.
pub fn forged_hello<R: rand::Rng>(rng: &mut R, board_id: u8, wrong_key: &SuitKey) -> Vec<u8> {
    let hello = Hello { board_nonce: rng.random(), firmware: FirmwareVersion { major: 0, minor: 1, patch: 0 }, capabilities: Capabilities(Capabilities::IMU) };
    let packet = Packet { header: Header { board_id, session: 0, seq: rng.random(), t_us: rng.random() }, payload: Payload::Hello(hello) };
    hapsuit_proto::encode_to_array(&packet, wrong_key).map(|(b, n)| b[..n].to_vec()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use hapsuit_proto::{decode, ErrorKind, Heartbeat};
    use rand::SeedableRng;

    fn authentic(key: &SuitKey) -> Vec<u8> {
        let hb = Heartbeat { battery_mv: 3900, inputs: 0, status: 0, rx_ok: 1, rx_rejected: 0, config_seq: 0 };
        let p = Packet { header: Header { board_id: 3, session: 77, seq: 41, t_us: 123 }, payload: Payload::Heartbeat(hb) };
        let (b, n) = hapsuit_proto::encode_to_array(&p, key).unwrap();
        b[..n].to_vec()
    }

    #[test]
    fn every_forgery_fails_authentication_and_names_its_board() {
        let (key, other) = (SuitKey::from_bytes([1; 32]), SuitKey::from_bytes([2; 32]));
        let original = authentic(&key);
        assert!(decode(&original, &key).is_ok());
        let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(1);
        for _ in 0..200 {
            assert!(decode(&bit_flip(&mut rng, &original), &key).is_err(), "a flipped bit never passes");
            assert!(decode(&random(&mut rng, 3), &key).is_err());
            assert_eq!(decode(&forged_hello(&mut rng, 5, &other), &key).unwrap_err().kind(), ErrorKind::BadMac);
        }
        let forged = wrong_key(&original, 1000, &other).unwrap();
        assert_eq!(decode(&forged, &key).unwrap_err().kind(), ErrorKind::BadMac);
        // Under the wrong key itself it reads back: the same packet, 1000 ahead.
        let p = decode(&forged, &other).unwrap();
        assert_eq!((p.header.board_id, p.header.seq), (3, 1041));
    }
}
