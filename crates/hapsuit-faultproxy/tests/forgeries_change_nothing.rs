//! The attacker's datagrams change nothing in the pipeline: after a board has connected, streamed
//! and synchronised its clock, every replay of its past datagrams (Hello, heartbeats, pongs, IMU),
//! every one-bit flip of one, wrong-key forgeries 1000 sequence numbers ahead, forged Hellos,
//! random bytes: the board's session, its sequence window, its clock map, its sensor's attitude
//! filter (samples, newest estimate) and its accepted count stay as they were, and each is
//! counted (rejected, duplicate or stale). Then the board's next genuine packet is used as before.

use std::net::SocketAddr;

use hapsuit_core::arm::{ArmModel, Segment, Side};
use hapsuit_faultproxy::attack;
use hapsuit_proto::{
    decode, encode_to_array, BoardAction, BoardLink, BoardLinkParams, Capabilities, FirmwareVersion, ImuPacket, ImuRawSample,
    ImuSettings, Packet, Payload, Pong, SuitKey, Window,
};
use hapsuit_runtime::pipeline::boards::imu_board;
use hapsuit_simsuit::sim_backend::SimBackend;
use hapsuit_runtime::pipeline::{Pipeline, PipelineParams};
use hapsuit_runtime::receiver::Incoming;
use hapsuit_sim::robot_world::{SimBaxter, SimBaxterParams};
use rand::SeedableRng;

const T0_US: i64 = 1_765_000_000_000_000;
const URDF: &str = include_str!("../../../assets/robots/baxter/baxter.urdf");

fn key() -> SuitKey {
    SuitKey::from_bytes([9; 32])
}

fn encode(p: &Packet) -> Vec<u8> {
    let (b, n) = encode_to_array(p, &key()).unwrap();
    b[..n].to_vec()
}

fn human(side: Side) -> ArmModel {
    ArmModel { side, upperarm_length_m: 0.3, forearm_length_m: 0.25, hand_length_m: 0.18, shoulder_width_m: 0.38 }
}

/// Board time: 3 s ahead of the host's, 300 µs each way.
fn board_us(host_us: i64) -> u64 {
    (host_us - T0_US + 3_000_000) as u64
}

#[test]
fn replayed_and_unauthenticated_datagrams_change_no_session_clock_or_filter() {
    let params = PipelineParams::new([human(Side::Left), human(Side::Right)], -0.25);
    let sim = SimBaxter::new(URDF, SimBaxterParams::default()).unwrap();
    let mut p = Pipeline::new(params, key(), 42, URDF, Box::new(SimBackend::new(sim))).unwrap();
    let id = imu_board(Segment::Torso);
    let addr = SocketAddr::from(([127, 0, 0, 1], 41_001));
    let fw = FirmwareVersion { major: 1, minor: 0, patch: 0 };
    let mut link = BoardLink::new(id, fw, Capabilities(Capabilities::IMU), 0xC0DE, BoardLinkParams::default());
    let mut sent: Vec<Vec<u8>> = Vec::new();
    // Hello → Welcome.
    let BoardAction::SendHello(hello) = link.poll(board_us(T0_US)) else { panic!("a new board says Hello") };
    sent.push(encode(&hello));
    p.datagram(sent.last().unwrap(), addr, T0_US + 300).unwrap();
    let welcome: Vec<_> = p.receiver.take_outgoing().collect();
    link.on_packet(&decode(welcome[0].data(), &key()).unwrap(), board_us(T0_US + 600)).unwrap();
    // 3 s of samples at 100 Hz, pings answered.
    let mut t = T0_US + 10_000;
    while t < T0_US + 3_000_000 {
        let sample = ImuRawSample { t_us: board_us(t), acc: [0, 0, 16_384], mag: [1_300, 0, -1_900], flags: 1, ..Default::default() };
        let imu = ImuPacket { settings: ImuSettings::default(), samples: Window::from_slice(&[sample]).unwrap() };
        sent.push(encode(&link.outgoing(Payload::Imu(imu), board_us(t)).unwrap()));
        assert!(matches!(p.datagram(sent.last().unwrap(), addr, t + 300).unwrap(), Incoming::Data { .. }));
        p.receiver.poll(t + 400);
        let out: Vec<_> = p.receiver.take_outgoing().collect();
        for o in out {
            let ping = decode(o.data(), &key()).unwrap();
            link.on_packet(&ping, board_us(t + 700)).unwrap();
            if let Payload::Ping(ping_p) = ping.payload {
                let pong = Pong { ping_id: ping_p.ping_id, t_host_ping_us: ping.header.t_us, t_board_rx_us: board_us(t + 700) };
                sent.push(encode(&link.outgoing(Payload::Pong(pong), board_us(t + 750)).unwrap()));
                p.datagram(sent.last().unwrap(), addr, t + 1_050).unwrap();
            }
        }
        t += 10_000;
    }
    let k = Segment::Torso.index();
    let board = &p.receiver.boards()[&id];
    let (sessions, map) = (board.link.sessions(), *board.clock.map().expect("synchronised"));
    let session = board.link.session();
    let before = p.receiver.board_mut(id).unwrap().stats.snapshot(t);
    let (samples, newest) = (p.sensors[k].samples, p.sensors[k].newest);
    assert!(samples > 250 && sessions == 1);

    // The attacker, from the board's own address and from elsewhere.
    let elsewhere = SocketAddr::from(([127, 0, 0, 1], 50_000));
    let wrong = SuitKey::from_bytes([10; 32]);
    let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(3);
    let (mut dropped, mut rejected) = (0u64, 0u64);
    let mut throw = |p: &mut Pipeline, bytes: &[u8], from: SocketAddr| match p.datagram(bytes, from, t).unwrap() {
        Incoming::Dropped { .. } => dropped += 1,
        Incoming::Rejected { .. } => rejected += 1,
        // A replayed Hello is answered (with an offer the board never takes), nothing more.
        Incoming::Control { kind: hapsuit_proto::PacketKind::Hello, .. } => {}
        other => panic!("an attacker's datagram was used: {other:?}"),
    };
    for bytes in &sent {
        throw(&mut p, bytes, addr);
        throw(&mut p, bytes, elsewhere);
        throw(&mut p, &attack::bit_flip(&mut rng, bytes), addr);
        throw(&mut p, &attack::wrong_key(bytes, 1000, &wrong).unwrap(), addr);
        throw(&mut p, &attack::forged_hello(&mut rng, id, &wrong), elsewhere);
        throw(&mut p, &attack::random(&mut rng, id), elsewhere);
    }
    p.receiver.take_outgoing().for_each(drop);
    let n = sent.len() as u64;
    // Every replay but the Hello's is a duplicate or stale; everything else is refused.
    assert_eq!(dropped, 2 * (n - 1));
    assert_eq!(rejected, 4 * n);
    let board = &p.receiver.boards()[&id];
    assert_eq!((board.link.sessions(), board.link.session()), (sessions, session), "the session is the same");
    assert_eq!(*board.clock.map().unwrap(), map, "the clock map is the same");
    assert_eq!(board.addr, addr, "host packets still go to the board, not to whoever replayed its Hello");
    assert_eq!((p.sensors[k].samples, p.sensors[k].newest), (samples, newest), "the filter is the same");
    let after = p.receiver.board_mut(id).unwrap().stats.snapshot(t);
    assert_eq!(after.accepted, before.accepted);
    assert_eq!(after.duplicated + after.stale, before.duplicated + before.stale + dropped);
    assert!(p.receiver.take_events().all(|e| !matches!(e, hapsuit_runtime::receiver::LinkEvent::Connected { sessions: 2.., .. })));

    // The board's next genuine packet is taken in its session, as before.
    let sample = ImuRawSample { t_us: board_us(t), acc: [0, 0, 16_384], mag: [1_300, 0, -1_900], flags: 1, ..Default::default() };
    let imu = ImuPacket { settings: ImuSettings::default(), samples: Window::from_slice(&[sample]).unwrap() };
    let next = encode(&link.outgoing(Payload::Imu(imu), board_us(t)).unwrap());
    assert!(matches!(p.datagram(&next, addr, t + 300).unwrap(), Incoming::Data { .. }));
    assert_eq!(p.sensors[k].samples, samples + 1);
}
