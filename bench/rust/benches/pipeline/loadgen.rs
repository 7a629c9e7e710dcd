//! A load generator: boards that speak the real protocol (Hello → Welcome through `BoardLink`,
//! then IMU or haptic packets with their MACs under the suit's key) from one UDP socket, at a
//! given rate per board, spread evenly over the period as independent boards would be (what is
//! due goes out together when the generator wakes: at high rates, bursts of about a millisecond's
//! packets). Each
//! packet's header time is the shared clock just before it is encoded, so a receiver on the same
//! clock reads its transport delay from the packet.
//!
//! [`LoadGen::connect`] makes the handshakes; [`LoadGen::send_for`] sends for a while, answering
//! the host's Pings (keep-alives) as boards do. The data packets due at one wake-up leave in
//! `sendmmsg` calls of up to [`SEND_BATCH`] datagrams: one system call per batch instead of one per
//! packet, so that the generator (on a core shared with the simulated suit) can outrun the
//! receiver it loads; the receiver still gets them one datagram at a time.

use std::collections::VecDeque;
use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::os::fd::AsRawFd;
use std::time::{Duration, Instant};

use hapsuit_proto::{
    decode, encode, BoardAction, BoardLink, BoardLinkParams, Capabilities, FirmwareVersion, HapticSample, HapticState,
    ImuPacket, ImuRawSample, ImuSettings, LoopState, Payload, Pong, SuitKey, Window, MAX_PACKET_LEN,
};
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::pipeline::boards::haptic_side;
use hapsuit_simsuit::imu_board::{raw_sample, IMU_WINDOW};

/// A board at rest in the N-pose: gravity up the sensor's z, a 50 µT field dipping 60°.
const ACC_M_S2: [f64; 3] = [0.0, 0.0, 9.81];
const MAG_UT: [f64; 3] = [25.0, 0.0, -43.3];

struct Board {
    id: u8,
    link: BoardLink,
    imu: VecDeque<ImuRawSample>,
    haptic: VecDeque<HapticSample>,
    sent: u64,
}

/// What a sending spell did.
#[derive(Debug, Clone, Default)]
pub struct SendReport {
    /// Packets sent in the spell (data and Pongs), per board (in the order of the ids given).
    pub sent: Vec<(u8, u64)>,
    /// How far behind its schedule the generator fell at worst [µs] (it then catches up).
    pub max_behind_us: i64,
    /// The real time the schedule took [s] (longer than asked when the generator is too slow).
    pub elapsed_s: f64,
}

pub struct LoadGen {
    socket: UdpSocket,
    host: SocketAddr,
    key: SuitKey,
    clock: Clock,
    boards: Vec<Board>,
    settings: ImuSettings,
}

/// Datagrams per `sendmmsg` call.
const SEND_BATCH: usize = 64;

/// Encoded datagrams waiting for one `sendmmsg`.
struct SendBatch {
    bufs: Vec<[u8; MAX_PACKET_LEN]>,
    lens: Vec<usize>,
}

impl SendBatch {
    fn new() -> Self {
        Self { bufs: vec![[0u8; MAX_PACKET_LEN]; SEND_BATCH], lens: Vec::with_capacity(SEND_BATCH) }
    }

    /// Sends every datagram queued to the socket's connected peer; a full socket buffer drops
    /// the rest of the batch (as WiFi would: the receiver counts them lost).
    fn flush(&mut self, socket: &UdpSocket) -> io::Result<()> {
        let mut iov: Vec<libc::iovec> =
            self.lens.iter().zip(&mut self.bufs).map(|(&len, b)| libc::iovec { iov_base: b.as_mut_ptr().cast(), iov_len: len }).collect();
        // SAFETY: mmsghdr is a plain struct; each points at one iovec above, which outlives the call.
        let mut msgs: Vec<libc::mmsghdr> = iov
            .iter_mut()
            .map(|v| {
                let mut m: libc::mmsghdr = unsafe { std::mem::zeroed() };
                m.msg_hdr.msg_iov = v;
                m.msg_hdr.msg_iovlen = 1;
                m
            })
            .collect();
        let mut done = 0;
        while done < msgs.len() {
            // SAFETY: a valid descriptor, and `msgs[done..]` valid mmsghdrs.
            let n = unsafe { libc::sendmmsg(socket.as_raw_fd(), msgs[done..].as_mut_ptr(), (msgs.len() - done) as libc::c_uint, 0) };
            if n < 0 {
                let e = io::Error::last_os_error();
                match e.kind() {
                    io::ErrorKind::WouldBlock | io::ErrorKind::ConnectionRefused => break,
                    io::ErrorKind::Interrupted => continue,
                    _ => return Err(e),
                }
            }
            done += n as usize;
        }
        self.lens.clear();
        Ok(())
    }
}

const FIRMWARE: FirmwareVersion = FirmwareVersion { major: 0, minor: 1, patch: 0 };

impl LoadGen {
    /// Boards `ids` (haptic boards where the suit's ids say so, IMU boards otherwise) sending to
    /// `host`; `nonce_base` must differ between generators of one run (new boots, new sessions).
    pub fn new(host: SocketAddr, key: SuitKey, clock: Clock, ids: &[u8], nonce_base: u64) -> io::Result<Self> {
        let socket = UdpSocket::bind("127.0.0.1:0")?;
        socket.set_nonblocking(true)?;
        let boards = ids
            .iter()
            .map(|&id| {
                let caps = if haptic_side(id).is_some() { Capabilities::HAPTIC } else { Capabilities::IMU };
                let nonce = nonce_base.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(u64::from(id) << 32);
                Board {
                    id,
                    link: BoardLink::new(id, FIRMWARE, Capabilities(caps), nonce, BoardLinkParams::default()),
                    imu: VecDeque::with_capacity(IMU_WINDOW),
                    haptic: VecDeque::with_capacity(IMU_WINDOW),
                    sent: 0,
                }
            })
            .collect();
        Ok(Self { socket, host, key, clock, boards, settings: ImuSettings::default() })
    }

    fn now(&self) -> u64 {
        self.clock.now_us().max(0) as u64
    }

    fn send_packet(&self, packet: &hapsuit_proto::Packet) -> io::Result<()> {
        let mut out = [0u8; MAX_PACKET_LEN];
        let len = encode(packet, &self.key, &mut out).map_err(|e| io::Error::other(e.to_string()))?;
        match self.socket.send_to(&out[..len], self.host) {
            // A full socket buffer drops the datagram, as WiFi would: the receiver counts it lost.
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => Ok(()),
            r => r.map(drop),
        }
    }

    /// Reads the host's packets: Welcomes connect boards, Pings are answered with Pongs.
    fn read_host(&mut self) -> io::Result<()> {
        let mut buf = [0u8; 2048];
        loop {
            let n = match self.socket.recv_from(&mut buf) {
                Ok((n, _)) => n,
                Err(e) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::ConnectionRefused) => return Ok(()),
                Err(e) => return Err(e),
            };
            let Ok(packet) = decode(&buf[..n], &self.key) else { continue };
            let now = self.now();
            let Some(b) = self.boards.iter_mut().find(|b| b.id == packet.header.board_id) else { continue };
            if b.link.on_packet(&packet, now).is_err() {
                continue;
            }
            if let Payload::Ping(ping) = packet.payload {
                let pong = Payload::Pong(Pong { ping_id: ping.ping_id, t_host_ping_us: packet.header.t_us, t_board_rx_us: now });
                if let Ok(p) = b.link.outgoing(pong, now) {
                    b.sent += 1;
                    self.send_packet(&p)?;
                }
            }
        }
    }

    /// Says Hello until every board is welcomed or `timeout` passes; the number connected.
    pub fn connect(&mut self, timeout: Duration) -> io::Result<usize> {
        let deadline = Instant::now() + timeout;
        loop {
            self.read_host()?;
            let now = self.now();
            let mut hellos = Vec::new();
            for b in &mut self.boards {
                if let BoardAction::SendHello(h) = b.link.poll(now) {
                    hellos.push(h);
                }
            }
            for h in &hellos {
                self.send_packet(h)?;
            }
            let connected = self.boards.iter().filter(|b| b.link.session().is_some()).count();
            if connected == self.boards.len() || Instant::now() >= deadline {
                return Ok(connected);
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    /// The next data packet of board `i` at board time `now` (its newest sample taken now).
    fn data(&mut self, i: usize, now: u64) -> Option<hapsuit_proto::Packet> {
        let settings = self.settings;
        let b = &mut self.boards[i];
        let payload = if haptic_side(b.id).is_some() {
            if b.haptic.len() == IMU_WINDOW {
                b.haptic.pop_front();
            }
            b.haptic.push_back(HapticSample { t_us: now, x_f_um: 60_000, ..HapticSample::default() });
            let samples = Window::from_slice(b.haptic.make_contiguous())?;
            Payload::Haptic(HapticState { loop_rate_hz: 1000, loop_state: LoopState::Coupling, setpoint_seq: 0, samples })
        } else {
            if b.imu.len() == IMU_WINDOW {
                b.imu.pop_front();
            }
            b.imu.push_back(raw_sample(&settings, now, [0.0; 3], ACC_M_S2, MAG_UT));
            let samples = Window::from_slice(b.imu.make_contiguous())?;
            Payload::Imu(ImuPacket { settings, samples })
        };
        b.link.outgoing(payload, now).ok()
    }

    /// Sends every connected board's packets at `rate_hz` for `duration` of real time, the
    /// boards' phases spread evenly over the period.
    pub fn send_for(&mut self, rate_hz: f64, duration: Duration) -> io::Result<SendReport> {
        let n = self.boards.len().max(1);
        let spacing_us = 1e6 / rate_hz / n as f64;
        let t0 = self.clock.now_us();
        let total = (duration.as_secs_f64() * 1e6 / spacing_us).floor() as u64;
        let mut report = SendReport::default();
        let before: Vec<u64> = self.boards.iter().map(|b| b.sent).collect();
        // The data packets go to the host alone: a connected socket sends them without an address.
        self.socket.connect(self.host)?;
        let mut batch = SendBatch::new();
        let mut j = 0u64;
        while j < total {
            let now = self.clock.now_us();
            let due = |j: u64| t0 + (j as f64 * spacing_us) as i64;
            if due(j) > now {
                // Sleep rather than spin: the generator's core also runs the simulated suit.
                self.read_host()?;
                std::thread::sleep(Duration::from_micros((due(j) - now) as u64));
                continue;
            }
            report.max_behind_us = report.max_behind_us.max(now - due(j));
            while j < total && due(j) <= now {
                let i = (j % n as u64) as usize;
                let t = self.now();
                if let Some(p) = self.data(i, t) {
                    let k = batch.lens.len();
                    batch.lens.push(encode(&p, &self.key, &mut batch.bufs[k]).map_err(|e| io::Error::other(e.to_string()))?);
                    self.boards[i].sent += 1;
                }
                j += 1;
                if batch.lens.len() == SEND_BATCH {
                    batch.flush(&self.socket)?;
                    self.read_host()?;
                }
            }
            batch.flush(&self.socket)?;
        }
        report.elapsed_s = (self.clock.now_us() - t0) as f64 * 1e-6;
        report.sent = self.boards.iter().zip(before).map(|(b, s0)| (b.id, b.sent - s0)).collect();
        Ok(report)
    }
}
