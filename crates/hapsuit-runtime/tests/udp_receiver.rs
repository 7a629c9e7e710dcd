//! The receive stage over real UDP on 127.0.0.1: a board thread says Hello, is welcomed, answers
//! the host's pings and streams IMU packets; the host's loop receives, polls and sends. Both stop
//! by themselves (a packet count, and a 10 s deadline).

mod common;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::SimBoard;
use hapsuit_proto::LinkState;
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::receiver::{Incoming, Receiver, ReceiverParams};
use hapsuit_runtime::udp::{UdpEndpoint, MAX_DATAGRAM};

const PACKETS: usize = 300;

#[test]
fn a_board_streams_to_the_host_over_loopback() {
    let clock = Clock::real();
    let loopback = "127.0.0.1:0".parse().unwrap();
    let mut host = UdpEndpoint::bind(loopback, clock.clone()).unwrap();
    let host_addr = host.local_addr().unwrap();
    let deadline = Instant::now() + Duration::from_secs(10);

    let board_clock = clock.clone();
    // The host's clock sync needs a few pongs: the board goes on answering pings after its last
    // packet until the host has them (a loaded machine can delay the first pings past it).
    let synced = Arc::new(AtomicBool::new(false));
    let board_synced = synced.clone();
    let board_thread = std::thread::spawn(move || {
        let mut ep = UdpEndpoint::bind(loopback, board_clock.clone()).unwrap();
        // The board's clock: 5 s ahead of the host's, gaining 80 µs per second.
        let mut board = SimBoard::new(9, 5_000_000, 80e-6);
        let mut buf = [0u8; MAX_DATAGRAM];
        let mut sent = 0;
        let mut next_imu_us = 0;
        while Instant::now() < deadline && (sent < PACKETS || !board_synced.load(Ordering::Relaxed)) {
            let now = board_clock.now_us();
            if let Some(b) = board.poll(now) {
                ep.send_to(&b, host_addr).unwrap();
            }
            while let Some(a) = ep
                .recv_timeout(&mut buf, Duration::from_micros(500))
                .unwrap()
            {
                if let Some(reply) = board.handle(&buf[..a.len], a.arrival_us) {
                    ep.send_to(&reply, host_addr).unwrap();
                }
            }
            if board.link.state() == LinkState::Connected && now >= next_imu_us && sent < PACKETS {
                ep.send_to(&board.imu(now), host_addr).unwrap();
                sent += 1;
                next_imu_us = now + 5_000; // 200 Hz
            }
        }
        (sent, board)
    });

    let mut rx = Receiver::new(common::key(), ReceiverParams::default(), 77);
    let mut buf = [0u8; MAX_DATAGRAM];
    let mut imu_packets = 0;
    while Instant::now() < deadline && !board_thread.is_finished() {
        if let Some(a) = host
            .recv_timeout(&mut buf, Duration::from_millis(1))
            .unwrap()
        {
            if let Incoming::Data { .. } = rx.datagram(&buf[..a.len], a.from, a.arrival_us) {
                imu_packets += 1;
            }
        }
        rx.poll(clock.now_us());
        if rx.board_to_host_us(9, 0).is_some() {
            synced.store(true, Ordering::Relaxed);
        }
        let out: Vec<_> = rx.take_outgoing().collect();
        for o in out {
            host.send_to(o.data(), o.to).unwrap();
        }
    }
    // Whatever the board's last packets were, they are in the socket now.
    while let Some(a) = host
        .recv_timeout(&mut buf, Duration::from_millis(50))
        .unwrap()
    {
        if let Incoming::Data { .. } = rx.datagram(&buf[..a.len], a.from, a.arrival_us) {
            imu_packets += 1;
        }
    }
    let (sent, board) = board_thread.join().unwrap();
    assert_eq!(
        sent, PACKETS,
        "the board did not finish before the deadline"
    );
    // Loopback loses nothing: every IMU packet (and the heartbeats) came through, none refused.
    let stats = rx.board_mut(9).unwrap().stats.snapshot(clock.now_us());
    assert_eq!(stats.lost, 0);
    assert_eq!(stats.rejected.total(), 0);
    assert!(imu_packets >= PACKETS, "{imu_packets} data packets");
    // The board's clock, mapped through the pings' sync, reads the host's time (to within the
    // scheduling jitter of two threads on a busy machine).
    let now = clock.now_us();
    let mapped = rx
        .board_to_host_us(9, board.board_us(now))
        .expect("pongs came back");
    assert!(
        (mapped - now).abs() < 5_000,
        "board time maps {} µs off",
        mapped - now
    );
}
