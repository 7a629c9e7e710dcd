//! The host's clock sync measured against the simulated boards' true clocks, through the fault
//! proxy (30 % loss and 20 ms of jitter in both directions): the simulated suit → proxy → the
//! pipeline's receive stage (`Receiver`: handshake, pings, `BoardClock`) on one clock shared by
//! all three (real time: on a loaded machine the processes' wake-up latencies are one-way delays,
//! which a scaled clock would multiply), so the truth is exact: a board reads
//! offset + (clock − the suit's start)·(1 + drift) (the suit's report).
//!
//! The targets: from 10 s after a board connects, |offset error| ≤ 1 ms at every 10 ms; from 30 s
//! on, the drift within 10 ppm (so of the right sign beyond 10 ppm). Ignored in `make test`
//! (`make soak` runs it): on a machine loaded many times over its cores the processes that stand
//! for the boards and the network wake milliseconds late, which adds to one direction's fastest
//! delay, an asymmetry no two-way method can see, and the test would fail with the load, not with
//! the code. The same targets are held in `make test` against a simulated link with this loss and
//! jitter and no scheduler (`hapsuit-core`, timing::clock_sync tests).

use std::collections::HashMap;
use std::net::UdpSocket;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use hapsuit_core::timing::ClockMap;
use hapsuit_faultproxy::{Control, Impairment, Proxy, ProxyConfig};
use hapsuit_proto::SuitKey;
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::receiver::{LinkEvent, Receiver, ReceiverParams};
use hapsuit_sim::imu::mpu9250::ErrorModel;
use hapsuit_simsuit::scene::Scene;
use hapsuit_simsuit::world::WorldConfig;
use hapsuit_simsuit::{run, SuitConfig};

const URDF: &str = include_str!("../../../assets/robots/baxter/baxter.urdf");
const SCENE: &str = include_str!("../../../assets/scenes/pick_place.toml");
const DURATION_S: f64 = 40.0;
const TICK_US: i64 = 10_000;

#[test]
#[ignore = "load-dependent: make soak runs it"]
fn offset_within_1ms_from_10s_and_drift_within_10ppm_from_30s_under_loss_and_jitter() {
    let key = SuitKey::from_bytes([3; 32]);
    let clock = Clock::real();
    let host = UdpSocket::bind("127.0.0.1:0").unwrap();
    host.set_read_timeout(Some(Duration::from_micros(500))).unwrap();
    let net = Impairment { loss: 0.3, jitter_ms: 20.0, ..Default::default() };
    let proxy = Proxy::bind(ProxyConfig {
        listen: "127.0.0.1:0".parse().unwrap(),
        host: host.local_addr().unwrap(),
        to_host: net,
        to_board: net,
        attacks: Default::default(),
        wrong_key: SuitKey::from_bytes([4; 32]),
        duration_s: DURATION_S + 5.0,
        seed: 9,
    })
    .unwrap();
    let config = SuitConfig {
        world: WorldConfig {
            seed: 5,
            scene: Scene::from_toml(SCENE).unwrap(),
            urdf_text: URDF.to_string(),
            errors: ErrorModel::paper(),
            clock_offset_max_ms: 5000.0,
            drift_max_ppm: 100.0,
        },
        host: proxy.listen_addr(),
        key: key.clone(),
        duration_s: Some(DURATION_S),
        impairments: Impairment::default(),
        truth: None,
        sight: None,
    };
    let control = std::sync::Arc::new(Control::default());
    let (proxy_clock, proxy_control) = (clock.clone(), control.clone());
    let proxy = std::thread::spawn(move || proxy.run(&proxy_clock, &proxy_control));
    let suit_clock = clock.clone();
    let suit = std::thread::spawn(move || run(&config, &suit_clock, &AtomicBool::new(false)));

    let mut receiver = Receiver::new(key, ReceiverParams::default(), 0xC10C);
    let mut connected_us: HashMap<u8, i64> = HashMap::new();
    // (host time, board id, the map then).
    let mut maps: Vec<(i64, u8, ClockMap)> = Vec::new();
    let mut buf = [0u8; 2048];
    let mut next_tick = clock.now_us() + TICK_US;
    let real_limit = Instant::now() + Duration::from_secs(300);
    while !suit.is_finished() && Instant::now() < real_limit {
        if let Ok((n, from)) = host.recv_from(&mut buf) {
            let now = clock.now_us();
            receiver.datagram(&buf[..n], from, now);
        }
        let now = clock.now_us();
        if now < next_tick {
            continue;
        }
        next_tick += TICK_US;
        receiver.poll(now);
        for e in receiver.take_events() {
            if let LinkEvent::Connected { board_id, sessions, .. } = e {
                assert_eq!(sessions, 1, "board {board_id} reconnected");
                connected_us.insert(board_id, now);
            }
        }
        receiver
            .send_outgoing(|out| {
                let sent = clock.now_us();
                host.send_to(out.data(), out.to).map(|_| sent)
            })
            .unwrap();
        for (&id, board) in receiver.boards() {
            if let Some(map) = board.clock.map() {
                maps.push((now, id, *map));
            }
        }
    }
    let report = suit.join().unwrap().unwrap();
    control.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let proxied = proxy.join().unwrap().unwrap();
    println!("proxy: to host {:?}, to boards {:?}", proxied.to_host, proxied.to_board);
    let lost = proxied.to_host.lost as f64 / proxied.to_host.received as f64;
    assert!((lost - 0.3).abs() < 0.02, "the proxy lost {lost} of the boards' datagrams");
    assert_eq!(report.boards.len(), 9);
    let mut worst = Vec::new();
    for b in &report.boards {
        let truth = |host_us: i64| b.clock.offset_us + (host_us - report.start_us) as f64 * (1.0 + b.clock.drift_ppm * 1e-6);
        let since = connected_us[&b.board_id];
        let (mut worst_us, mut worst_ppm, mut n) = (0.0f64, 0.0f64, 0);
        let (mut worst_bound_us, mut worst_at_s) = (0.0, 0.0);
        let mut drift_seen = None;
        for (t, _, map) in maps.iter().filter(|(_, id, _)| *id == b.board_id) {
            let age_us = t - since;
            if age_us < 10_000_000 {
                continue;
            }
            let err_us = (map.board_to_host_us(truth(*t).round() as u64) - t) as f64;
            if err_us.abs() > worst_us {
                worst_bound_us = map.asymmetry_bound_us;
                worst_at_s = age_us as f64 * 1e-6;
            }
            worst_us = worst_us.max(err_us.abs());
            n += 1;
            if age_us >= 30_000_000 {
                worst_ppm = worst_ppm.max((map.board_drift_ppm() - b.clock.drift_ppm).abs());
                drift_seen = Some(map.board_drift_ppm());
            }
        }
        println!(
            "{}: true drift {:+.1} ppm, estimated {:+.1} ppm at the end; worst offset error {worst_us:.0} µs ({n} instants from 10 s; at {worst_at_s:.1} s, the map's bound then {worst_bound_us:.0} µs), worst drift error {worst_ppm:.2} ppm (from 30 s)",
            b.name, b.clock.drift_ppm, drift_seen.unwrap_or(f64::NAN)
        );
        assert!(drift_seen.is_some(), "{}: never 30 s connected", b.name);
        worst.push((b.name.clone(), n, worst_us, worst_ppm));
    }
    for (name, n, worst_us, worst_ppm) in &worst {
        assert!(*n > 1000, "{name}: only {n} instants measured");
        assert!(*worst_us <= 1_000.0, "{name}: offset error {worst_us} µs");
        assert!(*worst_ppm <= 10.0, "{name}: drift error {worst_ppm} ppm");
    }
}
