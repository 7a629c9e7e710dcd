//! The proxy's loop: one socket the boards send to, one socket per board towards the host, one
//! for the attacker; datagrams held in a queue until their delay has passed on the clock. mio's
//! poll wakes the loop when a datagram arrives or the next one is due, so the delays hold to
//! the loop's wake-up latency, not to a polling period.

use std::collections::{HashMap, VecDeque};
use std::io::ErrorKind as IoKind;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use hapsuit_proto::SuitKey;
use hapsuit_runtime::clock::Clock;
use mio::net::UdpSocket;
use mio::{Events, Interest, Poll, Token};
use rand::SeedableRng;
use rand_xorshift::XorShiftRng;

use crate::attack::{self, AttackCounts, Attacks, Kind};
use crate::impair::{Channel, DirectionStats, Impairment};
use crate::in_flight::InFlight;

/// Everything `hapsuit fault-proxy` takes.
#[derive(Debug, Clone)]
pub struct ProxyConfig {
    /// Where the boards send (port 0: any free port; see [`Proxy::listen_addr`]).
    pub listen: SocketAddr,
    /// The host (the pipeline's UDP port).
    pub host: SocketAddr,
    /// Board → host: data, heartbeats, pongs, Hellos.
    pub to_host: Impairment,
    /// Host → board: Welcomes, pings, set-points.
    pub to_board: Impairment,
    pub attacks: Attacks,
    /// The key the attacker tags its forgeries with (not the suit's).
    pub wrong_key: SuitKey,
    /// The proxy stops after this much clock time [s].
    pub duration_s: f64,
    pub seed: u64,
}

/// What another thread may tell a running proxy.
#[derive(Debug, Default)]
pub struct Control {
    /// Stop now.
    pub stop: AtomicBool,
    /// While set, nothing from the boards reaches the host (the data stops; the attacks go on).
    pub blackout: AtomicBool,
}

/// The proxy's account.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ProxyReport {
    pub duration_s: f64,
    pub listen: SocketAddr,
    /// The boards' addresses, in the order first heard.
    pub boards: Vec<SocketAddr>,
    pub to_host: DirectionStats,
    pub to_board: DirectionStats,
    pub attacks: AttackCounts,
}

#[derive(Debug, thiserror::Error)]
pub enum ProxyError {
    #[error("fault proxy: {0}")]
    Config(String),
    #[error("fault proxy: {what}: {source}")]
    Io { what: String, source: std::io::Error },
}

fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> ProxyError {
    let what = what.into();
    move |source| ProxyError::Io { what, source }
}

/// Which socket a queued datagram leaves from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum From {
    Listen,
    Board(usize),
    Attacker,
}

/// A datagram in flight: the socket it leaves from, where to, what.
#[derive(Debug, Clone)]
struct Queued {
    from: From,
    to: SocketAddr,
    bytes: Vec<u8>,
}

const LISTEN: Token = Token(0);
const ATTACKER: Token = Token(1);
/// More boards than this (new source addresses) are not proxied: a bound on the sockets.
const MAX_BOARDS: usize = 64;
/// Board datagrams kept for replays, at most.
const MAX_KEPT: usize = 100_000;

/// A bound proxy, ready to [`Proxy::run`].
pub struct Proxy {
    config: ProxyConfig,
    poll: Poll,
    listen: UdpSocket,
    attacker: UdpSocket,
    upstream: Vec<UdpSocket>,
    boards: Vec<SocketAddr>,
    by_addr: HashMap<SocketAddr, usize>,
    /// Each board's newest datagram (what bit flips and forgeries start from).
    newest: Vec<Option<Vec<u8>>>,
}

/// A non-blocking socket with the pipeline's large receive buffer (a stalled proxy must not lose
/// datagrams the network it stands for did not).
fn bind(addr: SocketAddr) -> std::io::Result<UdpSocket> {
    let socket = hapsuit_runtime::udp::bind_socket(addr)?;
    socket.set_nonblocking(true)?;
    Ok(UdpSocket::from_std(socket))
}

fn local_for(host: SocketAddr) -> SocketAddr {
    if host.ip().is_loopback() { "127.0.0.1:0".parse().expect("an address") } else { "0.0.0.0:0".parse().expect("an address") }
}

impl Proxy {
    pub fn bind(config: ProxyConfig) -> Result<Self, ProxyError> {
        config.to_host.validate("to-host").map_err(ProxyError::Config)?;
        config.to_board.validate("to-board").map_err(ProxyError::Config)?;
        config.attacks.validate().map_err(ProxyError::Config)?;
        if !(config.duration_s.is_finite() && config.duration_s > 0.0) {
            return Err(ProxyError::Config(format!("duration: expected a number of seconds > 0, got {}", config.duration_s)));
        }
        let poll = Poll::new().map_err(io("creating the poll"))?;
        let mut listen = bind(config.listen).map_err(io(format!("binding {}", config.listen)))?;
        let mut attacker = bind(local_for(config.host)).map_err(io("binding the attacker's socket"))?;
        poll.registry().register(&mut listen, LISTEN, Interest::READABLE).map_err(io("poll"))?;
        poll.registry().register(&mut attacker, ATTACKER, Interest::READABLE).map_err(io("poll"))?;
        Ok(Self { config, poll, listen, attacker, upstream: Vec::new(), boards: Vec::new(), by_addr: HashMap::new(), newest: Vec::new() })
    }

    /// The address the boards must send to.
    pub fn listen_addr(&self) -> SocketAddr {
        self.listen.local_addr().expect("a bound socket has an address")
    }

    fn board_index(&mut self, from: SocketAddr) -> Result<Option<usize>, ProxyError> {
        if let Some(&k) = self.by_addr.get(&from) {
            return Ok(Some(k));
        }
        if self.boards.len() >= MAX_BOARDS {
            return Ok(None);
        }
        let k = self.boards.len();
        let mut socket = bind(local_for(self.config.host)).map_err(io(format!("binding a socket for board {from}")))?;
        self.poll.registry().register(&mut socket, Token(2 + k), Interest::READABLE).map_err(io("poll"))?;
        self.upstream.push(socket);
        self.boards.push(from);
        self.newest.push(None);
        self.by_addr.insert(from, k);
        Ok(Some(k))
    }

    fn socket(&self, from: From) -> &UdpSocket {
        match from {
            From::Listen => &self.listen,
            From::Board(k) => &self.upstream[k],
            From::Attacker => &self.attacker,
        }
    }

    /// Runs until the duration has passed on `clock`, `control.stop` is set or the clock stops.
    pub fn run(mut self, clock: &Clock, control: &Control) -> Result<ProxyReport, ProxyError> {
        let cfg = self.config.clone();
        let mut rng = XorShiftRng::seed_from_u64(cfg.seed);
        let (mut up, mut down) = (Channel::new(cfg.to_host), Channel::new(cfg.to_board));
        let mut queue: InFlight<Queued> = InFlight::default();
        let mut delays = Vec::with_capacity(2);
        let mut kept: VecDeque<(i64, usize, Vec<u8>)> = VecDeque::new();
        let mut counts = AttackCounts::default();
        let start_us = clock.now_us();
        let end_us = start_us + (cfg.duration_s * 1e6) as i64;
        let period_us = |kind: Kind| {
            let r = cfg.attacks.rate_per_s(kind);
            (r > 0.0).then(|| 1e6 / r)
        };
        let mut next_attack: [Option<f64>; 5] = Kind::ALL.map(|k| period_us(k).map(|p| start_us as f64 + p));
        let mut events = Events::with_capacity(256);
        let mut buf = [0u8; 2048];
        let mut next_board = 0usize;
        let replay_delay_us = cfg.attacks.replay_delay_us();
        let keep = cfg.attacks.replay_per_s > 0.0;
        while !control.stop.load(Ordering::Relaxed) && !clock.is_stopped() {
            let now = clock.now_us();
            if now >= end_us {
                break;
            }
            let next_due = queue.next_due_us().unwrap_or(end_us);
            let next_att = next_attack.iter().flatten().fold(f64::INFINITY, |a, b| a.min(*b));
            let wake = (next_due.min(end_us) as f64).min(next_att);
            let wait = clock.to_real((wake - now as f64).max(0.0) as i64).min(Duration::from_millis(5));
            self.poll.poll(&mut events, Some(wait)).or_else(|e| if e.kind() == IoKind::Interrupted { Ok(()) } else { Err(e) }).map_err(io("poll"))?;
            // Board → host.
            loop {
                let (n, from) = match self.listen.recv_from(&mut buf) {
                    Ok(x) => x,
                    Err(e) if e.kind() == IoKind::WouldBlock => break,
                    Err(e) if e.kind() == IoKind::ConnectionRefused => continue,
                    Err(e) => return Err(io("receiving from the boards")(e)),
                };
                let now = clock.now_us();
                let Some(k) = self.board_index(from)? else { continue };
                self.newest[k] = Some(buf[..n].to_vec());
                if control.blackout.load(Ordering::Relaxed) {
                    up.stats.received += 1;
                    up.stats.blacked_out += 1;
                    continue;
                }
                up.deliver(&mut rng, now, &mut delays);
                // Only what the host got is replayed: a replay of a datagram the network lost
                // would be its first copy (late, authentic), not a replay.
                if keep && !delays.is_empty() && kept.len() < MAX_KEPT {
                    kept.push_back((now, k, buf[..n].to_vec()));
                }
                queue.send(now, &delays, Queued { from: From::Board(k), to: cfg.host, bytes: buf[..n].to_vec() });
            }
            // Host → boards.
            for k in 0..self.upstream.len() {
                loop {
                    let n = match self.upstream[k].recv_from(&mut buf) {
                        Ok((n, _)) => n,
                        Err(e) if e.kind() == IoKind::WouldBlock => break,
                        // The host was not listening when a datagram went to it.
                        Err(e) if e.kind() == IoKind::ConnectionRefused => continue,
                        Err(e) => return Err(io("receiving from the host")(e)),
                    };
                    let now = clock.now_us();
                    down.deliver(&mut rng, now, &mut delays);
                    queue.send(now, &delays, Queued { from: From::Listen, to: self.boards[k], bytes: buf[..n].to_vec() });
                }
            }
            while self.attacker.recv_from(&mut buf).is_ok() {}
            // The attacker.
            let now = clock.now_us();
            for (i, kind) in Kind::ALL.into_iter().enumerate() {
                let Some(p) = period_us(kind) else { continue };
                while next_attack[i].is_some_and(|t| t <= now as f64) {
                    next_attack[i] = next_attack[i].map(|t| t + p);
                    if self.boards.is_empty() {
                        continue;
                    }
                    next_board = (next_board + 1) % self.boards.len();
                    let k = next_board;
                    let bytes = match kind {
                        Kind::Replay => {
                            let mut pick = None;
                            while kept.front().is_some_and(|(t, _, _)| *t <= now - replay_delay_us) {
                                pick = kept.pop_front();
                            }
                            pick.map(|(_, k, b)| (k, b))
                        }
                        Kind::BitFlip => self.newest[k].as_ref().map(|b| (k, attack::bit_flip(&mut rng, b))),
                        Kind::WrongKey => self.newest[k].as_ref().and_then(|b| attack::wrong_key(b, 1000, &cfg.wrong_key)).map(|b| (k, b)),
                        Kind::Random | Kind::Flood => {
                            let id = self.newest[k].as_ref().and_then(|b| b.get(4).copied()).unwrap_or(1);
                            let b = if kind == Kind::Random { attack::random(&mut rng, id) } else { attack::forged_hello(&mut rng, id, &cfg.wrong_key) };
                            Some((k, b))
                        }
                    };
                    let Some((k, bytes)) = bytes else { continue };
                    let from = if kind.from_board() { From::Board(k) } else { From::Attacker };
                    counts.0[kind as usize] += 1;
                    queue.push(now, Queued { from, to: cfg.host, bytes });
                }
            }
            // Whatever is due goes out.
            let now = clock.now_us();
            while let Some((_, q)) = queue.pop_due(now) {
                // A refused or full destination loses the datagram, as a network would.
                let _ = self.socket(q.from).send_to(&q.bytes, q.to);
            }
            // Datagrams older than any replay still needs.
            while kept.front().is_some_and(|(t, _, _)| *t < now - 2 * replay_delay_us) {
                kept.pop_front();
            }
        }
        let listen = self.listen_addr();
        Ok(ProxyReport {
            duration_s: (clock.now_us().min(end_us) - start_us) as f64 * 1e-6,
            listen,
            boards: self.boards,
            to_host: up.stats,
            to_board: down.stats,
            attacks: counts,
        })
    }
}

/// Binds and runs a proxy (see [`Proxy`]); `on_bound` is told the listening address first.
pub fn run(config: ProxyConfig, clock: &Clock, control: &Control, on_bound: impl FnOnce(SocketAddr)) -> Result<ProxyReport, ProxyError> {
    let proxy = Proxy::bind(config)?;
    on_bound(proxy.listen_addr());
    proxy.run(clock, control)
}
