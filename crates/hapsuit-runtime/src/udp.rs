//! The host's UDP endpoint: one non-blocking socket that receives the boards' datagrams, each
//! stamped with its arrival time on the pipeline [`Clock`], and sends to the boards' addresses.
//!
//! The arrival time is the kernel's: on Linux the socket asks for `SO_TIMESTAMPNS`, the time the
//! datagram entered the host, so time spent queued in the socket (the reader busy or descheduled)
//! counts as the datagram's age. Where the kernel gives none, it is the time it was read.
//!
//! On Linux the endpoint reads the waiting datagrams in batches (`recvmmsg`, one system call for up
//! to 32) and hands them out one at a time; each keeps its own kernel stamp, and its age is taken
//! when it is handed out, so the time read ahead counts as queueing as before.
//!
//! Reading never blocks the caller: [`UdpEndpoint::try_recv`] returns at once, and
//! [`UdpEndpoint::recv_timeout`] waits (through mio's poll, woken as soon as a datagram is there)
//! at most a given real time.

use std::io;
use std::net::SocketAddr;
use std::time::Duration;

#[cfg(target_os = "linux")]
mod kernel_stamp;

use mio::net::UdpSocket;
use mio::{Events, Interest, Poll, Token};

use crate::clock::Clock;

/// The largest datagram accepted; longer ones are cut by the kernel and reported as truncated.
pub const MAX_DATAGRAM: usize = 2048;

/// The receive buffer asked of the kernel [bytes]. Linux's default (~208 KiB) holds only about 100
/// of the suit's datagrams (each costs its buffer's truesize, ~2 KiB, not its ~200 bytes): nine
/// boards fill it within ~100 ms of a stalled reader, so a busy machine lost datagrams the network
/// never lost. 4 MiB holds a stall of seconds; the kernel caps it at `net.core.rmem_max`.
pub const RECV_BUFFER_BYTES: usize = 4 << 20;

/// A std UDP socket bound to `addr` with the receive buffer [`RECV_BUFFER_BYTES`] (or as much of
/// it as the kernel allows), for the pipeline's endpoint and for tests acting as the host.
pub fn bind_socket(addr: SocketAddr) -> io::Result<std::net::UdpSocket> {
    let socket = socket2::Socket::new(socket2::Domain::for_address(addr), socket2::Type::DGRAM, Some(socket2::Protocol::UDP))?;
    socket.set_recv_buffer_size(RECV_BUFFER_BYTES)?;
    socket.bind(&addr.into())?;
    Ok(socket.into())
}

/// A received datagram's envelope; its bytes are in the caller's buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Arrival {
    pub len: usize,
    pub from: SocketAddr,
    /// Pipeline time when it arrived [µs]: the kernel's receive timestamp where there is one
    /// (`kernel_stamped`), else `read_us`.
    pub arrival_us: i64,
    /// Pipeline time when it was read [µs] (≥ `arrival_us`; the difference is socket queueing).
    pub read_us: i64,
    /// `arrival_us` is the kernel's receive timestamp.
    pub kernel_stamped: bool,
    /// Whether it filled the buffer: it may have been longer and cut.
    pub maybe_truncated: bool,
}

/// Counts of the endpoint's traffic.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UdpCounters {
    pub received: u64,
    pub received_bytes: u64,
    pub sent: u64,
    pub sent_bytes: u64,
    /// Sends refused because the socket's buffer was full (the datagram was dropped).
    pub send_dropped: u64,
}

const SOCKET: Token = Token(0);

/// A bound UDP socket; see the module documentation.
pub struct UdpEndpoint {
    socket: UdpSocket,
    poll: Poll,
    events: Events,
    clock: Clock,
    counters: UdpCounters,
    /// Datagrams read ahead, handed out by `try_recv` one at a time.
    #[cfg(target_os = "linux")]
    batch: kernel_stamp::RecvBatch,
}

impl UdpEndpoint {
    /// Binds to `addr` (port 0: any free port) and stamps arrivals with `clock`.
    pub fn bind(addr: SocketAddr, clock: Clock) -> io::Result<Self> {
        let std_socket = bind_socket(addr)?;
        std_socket.set_nonblocking(true)?;
        #[cfg(target_os = "linux")]
        kernel_stamp::enable(&std_socket);
        let mut socket = UdpSocket::from_std(std_socket);
        let poll = Poll::new()?;
        poll.registry()
            .register(&mut socket, SOCKET, Interest::READABLE)?;
        Ok(Self {
            socket,
            poll,
            events: Events::with_capacity(4),
            clock,
            counters: UdpCounters::default(),
            #[cfg(target_os = "linux")]
            batch: kernel_stamp::RecvBatch::default(),
        })
    }

    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    pub fn counters(&self) -> UdpCounters {
        self.counters
    }

    /// The next waiting datagram, if any, without waiting.
    pub fn try_recv(&mut self, buf: &mut [u8]) -> io::Result<Option<Arrival>> {
        #[cfg(target_os = "linux")]
        let received = self.batch.recv_from(&self.socket, buf);
        #[cfg(not(target_os = "linux"))]
        let received = self.socket.recv_from(buf).map(|(len, from)| (len, len == buf.len(), from, None));
        match received {
            Ok((len, maybe_truncated, from, age)) => {
                let read_us = self.clock.now_us();
                // The kernel's stamp is on the real-time clock: its age, on the pipeline clock,
                // back from the read (a stepped clock does not move with real time: no age).
                let age_us = age.zip(self.clock.scale()).map(|(age, scale)| (age.as_secs_f64() * 1e6 * scale).round() as i64);
                self.counters.received += 1;
                self.counters.received_bytes += len as u64;
                Ok(Some(Arrival {
                    len,
                    from,
                    arrival_us: read_us - age_us.unwrap_or(0),
                    read_us,
                    kernel_stamped: age.is_some(),
                    maybe_truncated,
                }))
            }
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => Ok(None),
            // A previous send's ICMP "port unreachable" surfaces here on Linux: not a receive error.
            Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// The next datagram, waiting at most `timeout` of real time for one.
    pub fn recv_timeout(
        &mut self,
        buf: &mut [u8],
        timeout: Duration,
    ) -> io::Result<Option<Arrival>> {
        if let Some(a) = self.try_recv(buf)? {
            return Ok(Some(a));
        }
        // mio is edge-triggered: the socket was drained above (WouldBlock), so the next
        // readiness event is a new datagram.
        match self.poll.poll(&mut self.events, Some(timeout)) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::Interrupted => return Ok(None),
            Err(e) => return Err(e),
        }
        self.try_recv(buf)
    }

    /// Sends one datagram. Returns false if the socket's buffer was full and it was dropped.
    pub fn send_to(&mut self, data: &[u8], to: SocketAddr) -> io::Result<bool> {
        match self.socket.send_to(data, to) {
            Ok(_) => {
                self.counters.sent += 1;
                self.counters.sent_bytes += data.len() as u64;
                Ok(true)
            }
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                self.counters.send_dropped += 1;
                Ok(false)
            }
            Err(e) => Err(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    fn loopback() -> SocketAddr {
        "127.0.0.1:0".parse().unwrap()
    }

    /// Receives until `count` datagrams came or 5 s of real time passed.
    fn receive(ep: &mut UdpEndpoint, count: usize) -> Vec<(Arrival, Vec<u8>)> {
        let deadline = Instant::now() + Duration::from_secs(5);
        let mut got = Vec::new();
        let mut buf = [0u8; MAX_DATAGRAM];
        while got.len() < count && Instant::now() < deadline {
            if let Some(a) = ep
                .recv_timeout(&mut buf, Duration::from_millis(50))
                .unwrap()
            {
                got.push((a, buf[..a.len].to_vec()));
            }
        }
        got
    }

    #[test]
    fn datagrams_arrive_intact_with_the_clock_s_timestamps() {
        let clock = Clock::stepped(42_000);
        let mut host = UdpEndpoint::bind(loopback(), clock.clone()).unwrap();
        let mut board = UdpEndpoint::bind(loopback(), clock.clone()).unwrap();
        let host_addr = host.local_addr().unwrap();
        for k in 0..200u32 {
            let payload: Vec<u8> = k
                .to_le_bytes()
                .iter()
                .copied()
                .cycle()
                .take(4 + (k as usize % 300))
                .collect();
            assert!(board.send_to(&payload, host_addr).unwrap());
        }
        let got = receive(&mut host, 200);
        assert_eq!(got.len(), 200);
        for (k, (arrival, bytes)) in got.iter().enumerate() {
            // Loopback keeps order; every byte and the sender's address come through.
            assert_eq!(u32::from_le_bytes(bytes[..4].try_into().unwrap()), k as u32);
            assert_eq!(bytes.len(), 4 + k % 300);
            assert_eq!(arrival.from, board.local_addr().unwrap());
            assert_eq!(arrival.arrival_us, 42_000);
            assert!(!arrival.maybe_truncated);
        }
        assert_eq!(host.counters().received, 200);
        assert_eq!(board.counters().sent, 200);

        // The host answers the board at the address its datagram came from; time moved on.
        clock.advance_us(500).unwrap();
        assert!(host.send_to(b"pong", got[0].0.from).unwrap());
        let reply = receive(&mut board, 1);
        assert_eq!(reply[0].1, b"pong");
        assert_eq!(reply[0].0.arrival_us, 42_500);
    }

    #[test]
    fn the_arrival_is_the_kernel_s_receive_time_so_queueing_counts() {
        // A datagram left 50 ms in the socket before it is read: the kernel stamped it when it
        // came in, so its arrival is at least 50 ms before its read (and within a sane window).
        let clock = Clock::real();
        let mut host = UdpEndpoint::bind(loopback(), clock.clone()).unwrap();
        let mut board = UdpEndpoint::bind(loopback(), clock.clone()).unwrap();
        let before_us = clock.now_us();
        assert!(board.send_to(b"sample", host.local_addr().unwrap()).unwrap());
        std::thread::sleep(Duration::from_millis(50));
        let got = receive(&mut host, 1);
        let a = got[0].0;
        assert_eq!(got[0].1, b"sample");
        if cfg!(target_os = "linux") {
            assert!(a.kernel_stamped);
            assert!(a.read_us - a.arrival_us >= 50_000, "queued {} µs", a.read_us - a.arrival_us);
            // The real-time clock and the pipeline's agree to the rounding of a µs.
            assert!(a.arrival_us >= before_us - 1, "arrival {} before the send at {before_us}", a.arrival_us);
            assert!(a.read_us - a.arrival_us < 30_000_000, "queued {} µs", a.read_us - a.arrival_us);
        } else {
            assert_eq!(a.arrival_us, a.read_us);
        }
    }

    #[test]
    fn datagrams_read_in_one_batch_keep_their_own_arrival_times() {
        // Three datagrams 20 ms apart, all waiting when the reader comes: one `recvmmsg` reads
        // them, and each arrival is its own kernel stamp (20 ms after the one before), not the
        // batch's read time (which would put them µs apart). The bound is half the gap: a stamp's
        // conversion to the pipeline clock reads two clocks one after the other, and a reader
        // preempted between them shifts that datagram's arrival by as long.
        let clock = Clock::real();
        let mut host = UdpEndpoint::bind(loopback(), clock.clone()).unwrap();
        let mut board = UdpEndpoint::bind(loopback(), clock.clone()).unwrap();
        for k in 0..3u8 {
            if k > 0 {
                std::thread::sleep(Duration::from_millis(20));
            }
            assert!(board.send_to(&[k; 8], host.local_addr().unwrap()).unwrap());
        }
        std::thread::sleep(Duration::from_millis(10));
        let got = receive(&mut host, 3);
        assert_eq!(got.iter().map(|(_, b)| b[0]).collect::<Vec<_>>(), [0, 1, 2]);
        if cfg!(target_os = "linux") {
            for w in got.windows(2) {
                let gap_us = w[1].0.arrival_us - w[0].0.arrival_us;
                assert!(gap_us >= 10_000, "arrivals {gap_us} µs apart");
                assert!(w[1].0.read_us >= w[0].0.read_us);
            }
        }
    }

    #[test]
    fn nothing_waiting_is_none_and_oversized_datagrams_are_flagged() {
        let mut host = UdpEndpoint::bind(loopback(), Clock::stepped(0)).unwrap();
        let mut buf = [0u8; 16];
        assert_eq!(host.try_recv(&mut buf).unwrap(), None);
        assert_eq!(
            host.recv_timeout(&mut buf, Duration::from_millis(20))
                .unwrap(),
            None
        );
        let mut board = UdpEndpoint::bind(loopback(), Clock::stepped(0)).unwrap();
        board
            .send_to(&[7u8; 40], host.local_addr().unwrap())
            .unwrap();
        let deadline = Instant::now() + Duration::from_secs(5);
        let arrival = loop {
            if let Some(a) = host
                .recv_timeout(&mut buf, Duration::from_millis(50))
                .unwrap()
            {
                break a;
            }
            assert!(Instant::now() < deadline, "the datagram never came");
        };
        assert!(arrival.maybe_truncated);
        assert_eq!(arrival.len, 16);
    }

    #[test]
    fn a_stalled_reader_loses_none_of_a_second_of_the_suit() {
        // Nine boards at ~170 datagrams/s of ~200 bytes, for a second of not reading: the
        // kernel's default buffer holds about a tenth of it.
        let mut host = UdpEndpoint::bind(loopback(), Clock::stepped(0)).unwrap();
        let board = UdpEndpoint::bind(loopback(), Clock::stepped(0)).unwrap();
        const SENT: usize = 1500;
        for k in 0..SENT {
            board.socket.send_to(&[(k % 251) as u8; 200], host.local_addr().unwrap()).unwrap();
        }
        let mut buf = [0u8; MAX_DATAGRAM];
        let mut got = 0;
        while host.recv_timeout(&mut buf, Duration::from_millis(200)).unwrap().is_some() {
            got += 1;
        }
        assert_eq!(got, SENT, "datagrams dropped by the receive buffer");
    }
}
