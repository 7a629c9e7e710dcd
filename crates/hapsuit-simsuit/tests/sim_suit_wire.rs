//! The simulated suit against a minimal host built from hapsuit-proto's `HostLink` (not the
//! pipeline), on 127.0.0.1 and a scaled clock shared by both: every board connects, the samples
//! and the network's loss and duplicates match the configured impairments, the haptic board
//! follows a set-point, and after the host falls silent (a restart) every board reconnects.
//!
//! Each board connects exactly twice. It once connected three times when the machine was loaded:
//! the suit's loop, fallen behind the clock, caught up faster than real time, and its boards timed
//! their links on the loop's steps, so a second of their time passed between two of the host's
//! pings (which go out on the clock) and they dropped the session. The boards now keep time on the
//! shared clock (`run.rs`, spec/sim-suit.md "Board clocks"). The ×2 clock leaves this test's own
//! host 400 ms of real time per missed keep-alive before a board may rightly time out.

use std::collections::{HashMap, HashSet};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use hapsuit_proto::{decode, encode, CouplingMode, HostLink, LinkParams, Payload, Ping, Received, Setpoint, SuitKey, MAX_PACKET_LEN};
use hapsuit_runtime::clock::Clock;
use hapsuit_sim::imu::mpu9250::ErrorModel;
use hapsuit_faultproxy::impair::Impairment;
use hapsuit_simsuit::scene::Scene;
use hapsuit_core::arm::{Segment, Side};
use hapsuit_runtime::pipeline::boards::{haptic_board, imu_board};
use hapsuit_simsuit::world::WorldConfig;
use hapsuit_simsuit::{run, SuitConfig};

const URDF: &str = include_str!("../../../assets/robots/baxter/baxter.urdf");
const SCENE: &str = include_str!("../../../assets/scenes/pick_place.toml");
const DURATION_S: f64 = 8.0;
/// The host goes silent from 3 s to 4.5 s of simulation time, then starts afresh.
const SILENT_S: (f64, f64) = (3.0, 4.5);

#[derive(Default)]
struct Seen {
    sample_t_us: HashSet<u64>,
    seqs: HashSet<u32>,
    replayed: u64,
    packets: u64,
    last_x_f_um: Option<i32>,
}

#[test]
fn every_board_connects_streams_through_impairments_follows_set_points_and_reconnects() {
    let key = SuitKey::from_bytes([7; 32]);
    let host = hapsuit_runtime::udp::bind_socket("127.0.0.1:0".parse().unwrap()).unwrap();
    host.set_read_timeout(Some(Duration::from_millis(2))).unwrap();
    let impairments = Impairment { loss: 0.10, jitter_ms: 3.0, reorder: 0.05, duplicate: 0.05, ..Default::default() };
    let config = SuitConfig {
        world: WorldConfig {
            seed: 11,
            scene: Scene::from_toml(SCENE).unwrap(),
            urdf_text: URDF.to_string(),
            errors: ErrorModel::paper(),
            clock_offset_max_ms: 5000.0,
            drift_max_ppm: 50.0,
        },
        host: host.local_addr().unwrap(),
        key: key.clone(),
        duration_s: Some(DURATION_S),
        impairments,
        truth: None,
        sight: None,
    };
    let clock = Clock::scaled(2.0).unwrap();
    // The suit's time zero as the host sees it: its first datagram (a Hello at the boards' start).
    // Not the clock before the suit's thread starts: building the suit's world takes a while, on
    // a loaded machine seconds of this ×2 clock, and the host's silence would then fall on the
    // boards' first Hellos instead of an established session (one connection, not two).
    let mut t0: Option<i64> = None;
    let suit_clock = clock.clone();
    let suit = std::thread::spawn(move || run(&config, &suit_clock, &AtomicBool::new(false)));

    let imu_ids: Vec<u8> = Segment::ALL.into_iter().map(imu_board).collect();
    let ids: Vec<u8> = imu_ids.iter().copied().chain(Side::BOTH.map(haptic_board)).collect();
    let new_links = |seed: u32| -> HashMap<u8, HostLink> { ids.iter().map(|&id| (id, HostLink::new(id, LinkParams::default(), seed + u32::from(id)))).collect() };
    let mut links = new_links(1000);
    let mut restarted = false;
    let mut seen: HashMap<u8, Seen> = HashMap::new();
    let mut buf = [0u8; 2048];
    let mut out = [0u8; MAX_PACKET_LEN];
    let real_limit = Instant::now() + Duration::from_secs(120);
    while !suit.is_finished() && Instant::now() < real_limit {
        let received = host.recv_from(&mut buf);
        let now = clock.now_us();
        if received.is_ok() {
            t0.get_or_insert(now);
        }
        let t_s = t0.map_or(0.0, |t0| (now - t0) as f64 * 1e-6);
        let silent = t_s >= SILENT_S.0 && t_s < SILENT_S.1;
        if t_s >= SILENT_S.1 && !restarted {
            links = new_links(5000);
            restarted = true;
        }
        let Ok((n, from)) = received else { continue };
        if silent {
            continue;
        }
        let packet = decode(&buf[..n], &key).expect("the suit's packets are authentic and well formed");
        let id = packet.header.board_id;
        let link = links.get_mut(&id).expect("a known board id");
        let s = seen.entry(id).or_default();
        match link.on_packet(&packet, now as u64) {
            Ok(Received::Hello { welcome }) => {
                let len = encode(&welcome, &key, &mut out).unwrap();
                host.send_to(&out[..len], from).unwrap();
            }
            Ok(Received::Accepted { .. }) => {
                if restarted {
                    s.packets += 1;
                    s.seqs.insert(packet.header.seq);
                }
                match packet.payload {
                    Payload::Imu(imu) if restarted => s.sample_t_us.extend(imu.samples.as_slice().iter().map(|x| x.t_us)),
                    Payload::Haptic(h) => {
                        s.last_x_f_um = h.samples.newest().map(|x| x.x_f_um);
                        // Hold the gripper at 5 cm, on the board's clock as its packet gives it.
                        let sp = Setpoint { t_board_us: packet.header.t_us, x_g_um: 50_000, v_g_um_s: 0, stiffness_n_per_m: 1000.0, damping_n_s_per_m: 0.5, force_max_n: 10.0, mode: CouplingMode::Couple };
                        let p = link.outgoing(Payload::Setpoint(sp), now as u64).unwrap();
                        let len = encode(&p, &key, &mut out).unwrap();
                        host.send_to(&out[..len], from).unwrap();
                    }
                    _ => {}
                }
                if link.keepalive_due(now as u64) {
                    let p = link.outgoing(Payload::Ping(Ping { ping_id: 1 }), now as u64).unwrap();
                    let len = encode(&p, &key, &mut out).unwrap();
                    host.send_to(&out[..len], from).unwrap();
                }
            }
            Err(e) if e.kind() == hapsuit_proto::ErrorKind::Replayed => s.replayed += 1,
            Err(_) => {}
        }
    }
    let report = suit.join().unwrap().unwrap();
    assert!((report.duration_s - DURATION_S).abs() < 1e-3);
    let (mut offered, mut lost, mut dup) = (0, 0, 0);
    for b in &report.boards {
        // Connected at the start, and again after the host's restart.
        assert_eq!(b.connections, 2, "{}: {b:?}", b.name);
        offered += b.net.received;
        lost += b.net.lost;
        dup += b.net.duplicated;
        let s = &seen[&b.board_id];
        assert!(s.packets > 0, "{}", b.name);
        if imu_ids.contains(&b.board_id) {
            // 100 Hz on a clock within 50 ppm: 800 samples in 8 s, ±1 for where the first falls.
            assert!(b.samples.abs_diff((DURATION_S * 100.0) as u64) <= 1, "{}: {}", b.name, b.samples);
            // After the restart (up to 3.5 s of streaming at 100 Hz, less the Hellos lost), the window
            // of 4 recovers nearly every sample a lost packet carried.
            let got = s.sample_t_us.len() as f64;
            assert!(got > 200.0, "{}: {got} samples", b.name);
            let span = (s.sample_t_us.iter().max().unwrap() - s.sample_t_us.iter().min().unwrap()) as f64 / 10_000.0 + 1.0;
            assert!(got / span > 0.995, "{}: {got} of {span}", b.name);
        }
        // Sequence gaps seen by the host: the network's random loss (10 %; ~350 packets a board, ±4σ).
        let (lo, hi) = (*s.seqs.iter().min().unwrap(), *s.seqs.iter().max().unwrap());
        let gap = 1.0 - s.seqs.len() as f64 / f64::from(hi - lo + 1);
        assert!((gap - 0.10).abs() < 0.07, "{}: gap {gap}", b.name);
    }
    let lost_frac = lost as f64 / offered as f64;
    let dup_frac = dup as f64 / (offered - lost) as f64;
    assert!((lost_frac - 0.10).abs() < 0.015, "lost {lost_frac}");
    assert!((dup_frac - 0.05).abs() < 0.012, "duplicated {dup_frac}");
    let replayed: u64 = seen.values().map(|s| s.replayed).sum();
    assert!(replayed as f64 > 0.5 * dup as f64 && replayed <= dup, "host saw {replayed} duplicates of {dup}");
    // The right pinch, open at 8 cm and coupled to a gripper at 5 cm with K = 1000 N/m against
    // the relaxed hand's k (a pull does not stiffen the grip): (1000·0.05 + k·0.08)/(1000 + k).
    let k = hapsuit_sim::pinch::HandParams::default().stiffness_relaxed_n_per_m;
    let expected_um = (1000.0 * 0.05 + k * 0.08) / (1000.0 + k) * 1e6;
    let x_f = seen[&haptic_board(Side::Right)].last_x_f_um.unwrap();
    assert!((f64::from(x_f) - expected_um).abs() < 1_000.0, "x_f {x_f} µm, expected {expected_um:.0}");
    let hr = report.boards.iter().find(|b| b.board_id == haptic_board(Side::Right)).unwrap();
    assert!(hr.setpoints > 200, "{hr:?}");
    println!("suit report: {:?}", report.boards.iter().map(|b| (&b.name, b.net)).collect::<Vec<_>>());
}
