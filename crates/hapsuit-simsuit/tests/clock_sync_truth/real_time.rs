//! The real-time variant: the simulated suit (`hapsuit_simsuit::run`, one socket per board) →
//! the fault proxy (30 % loss and 20 ms of jitter in both directions) → the pipeline's receive
//! stage (`Receiver`) on the host's `UdpEndpoint` (kernel receive stamps), all on one real clock,
//! so the truth is exact: a board reads offset + (clock − the suit's start)·(1 + drift) (the
//! suit's report). Ignored in `make test`; `make soak` runs it (see the module above for why).

use std::collections::HashMap;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use hapsuit_faultproxy::{Control, Impairment, Proxy, ProxyConfig};
use hapsuit_proto::SuitKey;
use hapsuit_runtime::clock::Clock;
use hapsuit_runtime::receiver::{LinkEvent, Receiver, ReceiverParams};
use hapsuit_runtime::udp::UdpEndpoint;
use hapsuit_sim::imu::mpu9250::ErrorModel;
use hapsuit_simsuit::scene::Scene;
use hapsuit_simsuit::world::WorldConfig;
use hapsuit_simsuit::{run, SuitConfig};

use super::{check, Measure};

const URDF: &str = include_str!("../../../../assets/robots/baxter/baxter.urdf");
const SCENE: &str = include_str!("../../../../assets/scenes/pick_place.toml");
const DURATION_S: f64 = 45.0;
const TICK_US: i64 = 10_000;

#[test]
#[ignore = "real time, load-dependent: make soak runs it"]
fn real_time_within_1ms_from_10s_and_10ppm_from_30s_under_loss_and_jitter() {
    let key = SuitKey::from_bytes([3; 32]);
    let clock = Clock::real();
    let mut host = UdpEndpoint::bind("127.0.0.1:0".parse().unwrap(), clock.clone()).unwrap();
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
    // (host time, board id, the map then): the truth is known only from the suit's report.
    let mut maps = Vec::new();
    let mut buf = [0u8; 2048];
    let mut next_tick = clock.now_us() + TICK_US;
    let real_limit = Instant::now() + Duration::from_secs(300);
    let mut kernel_stamped = 0u64;
    while !suit.is_finished() && Instant::now() < real_limit {
        if let Some(a) = host.recv_timeout(&mut buf, Duration::from_micros(500)).unwrap() {
            kernel_stamped += u64::from(a.kernel_stamped);
            receiver.datagram(&buf[..a.len], a.from, a.arrival_us);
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
    println!("proxy: to host {:?}, to boards {:?}; {kernel_stamped} arrivals kernel-stamped", proxied.to_host, proxied.to_board);
    let lost = proxied.to_host.lost as f64 / proxied.to_host.received as f64;
    assert!((lost - 0.3).abs() < 0.02, "the proxy lost {lost} of the boards' datagrams");
    assert_eq!(report.boards.len(), 9);
    let boards: Vec<_> = report
        .boards
        .iter()
        .map(|b| {
            let mut m = Measure::new(b.clock);
            m.connected(connected_us[&b.board_id]);
            for (t, _, map) in maps.iter().filter(|(_, id, _)| *id == b.board_id) {
                m.at(*t, b.clock.board_us((t - report.start_us) as f64), map);
            }
            m.finish()
        })
        .collect();
    check("real time, 30 % loss, 20 ms jitter", &boards, 1_000);
}
