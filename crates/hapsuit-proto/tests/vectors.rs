//! The shared test vectors (spec/vectors/protocol/, format in spec/vectors/README.md).
//!
//! Each test builds its cases with the codec, checks that the committed file holds exactly these
//! (so the file cannot drift from the code), then decodes every committed vector and checks its
//! stated meaning. `HAPSUIT_REGENERATE_VECTORS=1 cargo test --release -p hapsuit-proto --test
//! vectors` rewrites the files instead of comparing them.

use std::path::PathBuf;

use hapsuit_proto::haptic::{FLAG_CURRENT_LIMITED, FLAG_FORCE_SENSOR};
use hapsuit_proto::imu::{FLAG_MAG_FRESH, FLAG_MAG_OVERFLOW};
use hapsuit_proto::meaning::Meaning;
use hapsuit_proto::*;
use serde_json::{json, Value};

const FORMAT: &str = "hapsuit-protocol-vectors/1";

fn vector_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../spec/vectors/protocol").join(name)
}

/// The suit key of the vectors: bytes 0x00..0x1f (the RFC 7693 test key).
fn suit_key() -> SuitKey {
    SuitKey::from_bytes(std::array::from_fn(|i| i as u8))
}

/// Another suit's key, for forged packets.
fn other_key() -> SuitKey {
    SuitKey::from_bytes([0xa5; 32])
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(text: &str) -> Vec<u8> {
    assert!(text.len() % 2 == 0, "odd hex length");
    (0..text.len()).step_by(2).map(|i| u8::from_str_radix(&text[i..i + 2], 16).unwrap()).collect()
}

fn bytes_of(p: &Packet, key: &SuitKey) -> Vec<u8> {
    let (buf, len) = encode_to_array(p, key).unwrap();
    buf[..len].to_vec()
}

/// Recomputes the tag after an edit, so the edit (not the tag) is what the decoder sees.
fn reseal(mut bytes: Vec<u8>, key: &SuitKey) -> Vec<u8> {
    let body = bytes.len() - TAG_LEN;
    let tag = mac::tag(key, &bytes[..body]);
    bytes[body..].copy_from_slice(&tag);
    bytes
}

fn header(board_id: u8, seq: u32, t_us: u64) -> Header {
    Header { board_id, session: 0x5e55_1001, seq, t_us }
}

fn imu_sample(t_us: u64, i: i16, flags: u8) -> ImuRawSample {
    ImuRawSample {
        t_us,
        gyr: [131 * i, -262, 13],
        acc: [-120 + i, 310, 16384],
        mag: [410 - i, -55, 120],
        temp: 1335,
        flags,
    }
}

fn good_packets() -> Vec<(&'static str, &'static str, Packet)> {
    let caps = Capabilities(Capabilities::IMU | Capabilities::CLUTCH_INPUT | Capabilities::BATTERY_SENSE);
    let hello = Hello { board_nonce: 0x0123_4567_89ab_cdef, firmware: FirmwareVersion { major: 1, minor: 4, patch: 258 }, capabilities: caps };
    let paper = ImuSettings { asa: [176, 178, 165], ..Default::default() };
    let wide = ImuSettings {
        gyro_range: GyroRange::Dps2000,
        accel_range: AccelRange::G16,
        mag_resolution: MagResolution::Bits16,
        asa: [0, 255, 128],
    };
    let window4 = [
        imu_sample(1_000_000, 1, FLAG_MAG_FRESH),
        imu_sample(1_010_000, 2, 0),
        imu_sample(1_020_000, 3, FLAG_MAG_FRESH | FLAG_MAG_OVERFLOW),
        imu_sample(1_030_000, 4, FLAG_MAG_FRESH),
    ];
    let window8: Vec<ImuRawSample> = (0..8).map(|i| imu_sample(5_000_000 + 10_000 * i as u64, i as i16, FLAG_MAG_FRESH)).collect();
    let extreme = ImuRawSample { t_us: u64::MAX, gyr: [i16::MIN, i16::MAX, 0], acc: [i16::MAX, i16::MIN, -1], mag: [i16::MIN, i16::MAX, -1], temp: i16::MIN, flags: FLAG_MAG_FRESH };
    let haptic = HapticState {
        loop_rate_hz: 998,
        loop_state: LoopState::Coupling,
        setpoint_seq: 4321,
        samples: Window::from_slice(&[
            HapticSample { t_us: 2_000_000, encoder_counts: -1200, x_f_um: 41_250, motor_current_ma: -350, force_cmd_mn: 1200, force_raw: 2048, flags: FLAG_FORCE_SENSOR },
            HapticSample { t_us: 2_005_000, encoder_counts: -1190, x_f_um: 41_100, motor_current_ma: -420, force_cmd_mn: 1500, force_raw: 2101, flags: FLAG_FORCE_SENSOR | FLAG_CURRENT_LIMITED },
        ])
        .unwrap(),
    };
    let setpoint = Setpoint {
        t_board_us: 2_010_000,
        x_g_um: 38_000,
        v_g_um_s: -12_500,
        stiffness_n_per_m: 800.0,
        damping_n_s_per_m: 2.5,
        force_max_n: 6.0,
        mode: CouplingMode::Couple,
    };
    let config = Config {
        imu_rate_hz: 100,
        gyro_range: GyroRange::Dps2000,
        accel_range: AccelRange::G16,
        mag_resolution: MagResolution::Bits16,
        dlpf_cfg: 3,
        window: 4,
        haptic_report_hz: 200,
        heartbeat_interval_ms: 200,
    };
    let heartbeat = Heartbeat { battery_mv: 3987, inputs: 0x01, status: 0x08, rx_ok: 65535, rx_rejected: 3, config_seq: 17 };
    vec![
        ("hello", "discovery: IMU board 2 with clutch input and battery sense, firmware 1.4.258; session 0", Packet { header: Header { board_id: 2, session: 0, seq: 1, t_us: 523_000 }, payload: Payload::Hello(hello) }),
        ("welcome", "the host's answer: session 0x5e551001, heartbeats every 200 ms, board timeout 1000 ms", Packet { header: header(2, 1, 1_700_000_000_000_000), payload: Payload::Welcome(Welcome { board_nonce: hello.board_nonce, heartbeat_interval_ms: 200, link_timeout_ms: 1000 }) }),
        ("heartbeat_clutch_pressed", "battery 3.987 V, clutch pressed, low-battery status, last config seq 17", Packet { header: header(2, 57, 1_200_000), payload: Payload::Heartbeat(heartbeat) }),
        ("ping", "time sync: header t_us is the host's send time t1", Packet { header: header(2, 2, 1_700_000_000_100_000), payload: Payload::Ping(Ping { ping_id: 7 }) }),
        ("pong", "time sync: t1 echoed, t2 board receive time, header t_us board send time t3", Packet { header: header(2, 58, 1_250_350), payload: Payload::Pong(Pong { ping_id: 7, t_host_ping_us: 1_700_000_000_100_000, t_board_rx_us: 1_250_300 }) }),
        ("imu_paper_settings_window4", "±250 °/s, ±2 g, 14-bit magnetometer, ASA 176/178/165; 4 samples: fresh mag, no mag, overflow, fresh", Packet { header: header(4, 1000, 1_030_400), payload: Payload::Imu(ImuPacket { settings: paper, samples: Window::from_slice(&window4).unwrap() }) }),
        ("imu_wide_settings_extremes", "±2000 °/s, ±16 g, 16-bit magnetometer, ASA 0/255/128; one sample at the int16 limits", Packet { header: Header { board_id: 0, session: u32::MAX, seq: u32::MAX, t_us: u64::MAX }, payload: Payload::Imu(ImuPacket { settings: wide, samples: Window::from_slice(&[extreme]).unwrap() }) }),
        ("imu_window8", "the longest packet: 8 samples (279 bytes)", Packet { header: header(6, 2000, 5_070_100), payload: Payload::Imu(ImuPacket { settings: paper, samples: Window::from_slice(&window8).unwrap() }) }),
        ("haptic_state", "pinch device coupling at 998 Hz, following set-point seq 4321; force sensor fitted", Packet { header: header(8, 300, 2_005_100), payload: Payload::Haptic(haptic) }),
        ("setpoint", "X_g = 38 mm closing at 12.5 mm/s from board time 2.01 s; K = 800 N/m, B = 2.5 N·s/m, 6 N limit", Packet { header: header(8, 4321, 1_700_000_000_200_000), payload: Payload::Setpoint(setpoint) }),
        ("config_wide", "100 Hz, ±2000 °/s, ±16 g, 16-bit mag, DLPF 3, window 4, haptic 200 Hz, heartbeat 200 ms", Packet { header: header(4, 3, 1_700_000_000_300_000), payload: Payload::Config(config) }),
        ("prompt_t_pose_retry", "the operator is asked for the T-pose again (attempt 2), both arms", Packet { header: header(17, 5, 1_700_000_000_400_000), payload: Payload::Prompt(Prompt { step: PromptStep::PoseT, attempt: 2, sides: 0x03 }) }),
    ]
}

struct Case {
    name: String,
    note: String,
    key: SuitKey,
    bytes: Vec<u8>,
    expect: Result<Packet, ErrorKind>,
}

fn bad_cases(goods: &[(&'static str, &'static str, Packet)]) -> Vec<Case> {
    let key = suit_key();
    let good = |name: &str| bytes_of(&goods.iter().find(|g| g.0 == name).unwrap().2, &key);
    let hb = good("heartbeat_clutch_pressed");
    let imu = good("imu_paper_settings_window4");
    let edit = |mut b: Vec<u8>, at: usize, v: u8| {
        b[at] = v;
        b
    };
    let mut cases = vec![];
    let mut bad = |name: &str, note: &str, bytes: Vec<u8>, kind: ErrorKind, key: &SuitKey| {
        cases.push(Case { name: name.into(), note: note.into(), key: key.clone(), bytes, expect: Err(kind) })
    };
    bad("truncated_empty", "an empty datagram", vec![], ErrorKind::Truncated, &key);
    bad("truncated_header", "the first 20 bytes of a heartbeat", hb[..20].to_vec(), ErrorKind::Truncated, &key);
    bad("truncated_tail", "a heartbeat without its last byte", hb[..hb.len() - 1].to_vec(), ErrorKind::Truncated, &key);
    bad("truncated_imu", "an IMU packet cut after its second sample", imu[..24 + 7 + 2 * 29].to_vec(), ErrorKind::Truncated, &key);
    bad("bad_length_trailing_byte", "a heartbeat with one byte appended", [hb.clone(), vec![0]].concat(), ErrorKind::BadLength, &key);
    let mut long_hb = hb[..hb.len() - TAG_LEN].to_vec();
    long_hb[6] += 1;
    long_hb.extend([0u8; 1 + TAG_LEN]);
    bad("bad_length_for_kind", "a heartbeat payload of 13 bytes (it has 12), payload_len and tag consistent", reseal(long_hb, &key), ErrorKind::BadLength, &key);
    bad("bad_length_sample_count", "an IMU packet whose count says 3 but which carries 4 samples", reseal(edit(imu.clone(), 24 + 6, 3), &key), ErrorKind::BadLength, &key);
    bad("bad_magic", "first byte 'X' instead of 'H', tag recomputed", reseal(edit(hb.clone(), 0, b'X'), &key), ErrorKind::BadFormat, &key);
    bad("wrong_version", "version 2, tag recomputed", reseal(edit(hb.clone(), 2, 2), &key), ErrorKind::UnknownVersion, &key);
    bad("bad_mac_flipped_payload_bit", "one payload bit flipped (battery voltage), tag unchanged", edit(hb.clone(), 24, hb[24] ^ 0x01), ErrorKind::BadMac, &key);
    bad("bad_mac_flipped_tag_bit", "one bit of the tag flipped", edit(hb.clone(), hb.len() - 1, hb[hb.len() - 1] ^ 0x80), ErrorKind::BadMac, &key);
    bad("bad_mac_zero_tag", "the tag replaced by zeros", [hb[..hb.len() - TAG_LEN].to_vec(), vec![0; TAG_LEN]].concat(), ErrorKind::BadMac, &key);
    let other = other_key();
    bad("forged_other_suit", "a well-formed heartbeat tagged under another suit's key (0xa5 x 32)", bytes_of(&goods[2].2, &other), ErrorKind::BadMac, &key);
    bad("unknown_kind", "kind byte 0x55, tag recomputed", reseal(edit(hb.clone(), 3, 0x55), &key), ErrorKind::BadFormat, &key);
    bad("reserved_not_zero", "header byte 5 (reserved) is 1, tag recomputed", reseal(edit(hb.clone(), 5, 1), &key), ErrorKind::BadFormat, &key);
    bad("bad_gyro_range", "gyro_range code 4, tag recomputed", reseal(edit(imu.clone(), 24, 4), &key), ErrorKind::BadFormat, &key);
    bad("bad_mag_resolution", "mag_resolution code 2, tag recomputed", reseal(edit(imu.clone(), 26, 2), &key), ErrorKind::BadFormat, &key);
    bad("imu_zero_samples", "an IMU packet with count 0 and no samples", {
        let mut b = imu[..24 + 7].to_vec();
        b[6] = 7;
        b[7] = 0;
        b[30] = 0;
        b.extend([0u8; TAG_LEN]);
        reseal(b, &key)
    }, ErrorKind::BadFormat, &key);
    // The second sample's timestamp (bytes 0..8 of sample 1) set equal to the first's.
    let mut same_t = imu.clone();
    let (s0, s1) = (24 + 7, 24 + 7 + 29);
    let t0 = same_t[s0..s0 + 8].to_vec();
    same_t[s1..s1 + 8].copy_from_slice(&t0);
    bad("imu_timestamps_not_increasing", "two samples with the same board timestamp", reseal(same_t, &key), ErrorKind::BadFormat, &key);
    bad("imu_unknown_sample_flag", "sample flag bit 7 set", reseal(edit(imu.clone(), s0 + 28, 0x81), &key), ErrorKind::BadFormat, &key);
    let sp = good("setpoint");
    let mut nan = sp.clone();
    nan[24 + 16..24 + 20].copy_from_slice(&f32::NAN.to_le_bytes());
    bad("setpoint_nan_stiffness", "stiffness NaN: a board must never couple with it", reseal(nan, &key), ErrorKind::BadFormat, &key);
    let hello = good("hello");
    bad("hello_with_session", "a Hello with a non-zero session", reseal(edit(hello, 8, 1), &key), ErrorKind::BadFormat, &key);
    cases
}

fn all_cases() -> Vec<Case> {
    let goods = good_packets();
    let key = suit_key();
    let mut cases: Vec<Case> = goods
        .iter()
        .map(|(name, note, p)| Case { name: name.to_string(), note: note.to_string(), key: key.clone(), bytes: bytes_of(p, &key), expect: Ok(*p) })
        .collect();
    cases.extend(bad_cases(&goods));
    cases
}

fn case_json(c: &Case) -> Value {
    let mut v = json!({ "name": c.name, "note": c.note, "key_hex": hex(c.key.as_bytes()), "hex": hex(&c.bytes), "len": c.bytes.len() });
    match &c.expect {
        Ok(p) => {
            v["expect"] = json!("ok");
            v["decoded"] = serde_json::to_value(Meaning(p)).unwrap();
        }
        Err(kind) => v["expect"] = json!(kind.name()),
    }
    v
}

/// Equal JSON, integers exactly, other numbers to 1e-12 relative (so a parser's last-digit rounding is no error).
fn same(a: &Value, b: &Value, path: &str) -> Result<(), String> {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) if x.is_f64() || y.is_f64() => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0) { Ok(()) } else { Err(format!("{path}: {x} != {y}")) }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            x.iter().zip(y).enumerate().try_for_each(|(i, (x, y))| same(x, y, &format!("{path}[{i}]")))
        }
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => x.iter().try_for_each(|(k, xv)| {
            y.get(k).ok_or(format!("{path}.{k}: missing")).and_then(|yv| same(xv, yv, &format!("{path}.{k}")))
        }),
        _ if a == b => Ok(()),
        _ => Err(format!("{path}: {a} != {b}")),
    }
}

/// Writes `generated` (when regenerating) or checks the committed file holds exactly it; returns the file.
fn committed(name: &str, generated: &Value) -> Value {
    let path = vector_path(name);
    if std::env::var_os("HAPSUIT_REGENERATE_VECTORS").is_some() {
        let tmp = path.with_extension("json.tmp");
        std::fs::write(&tmp, serde_json::to_string_pretty(generated).unwrap() + "\n").unwrap();
        std::fs::rename(&tmp, &path).unwrap();
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let file: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    if let Err(diff) = same(&file, generated, name) {
        panic!("{} differs from what the codec generates ({diff}); if the change is deliberate, rerun with HAPSUIT_REGENERATE_VECTORS=1", path.display());
    }
    file
}

#[test]
fn packet_vectors_decode_to_their_stated_meaning() {
    let cases = all_cases();
    let generated = json!({
        "format": FORMAT,
        "spec": "spec/protocol.md",
        "regenerate": "HAPSUIT_REGENERATE_VECTORS=1 cargo test --release -p hapsuit-proto --test vectors",
        "vectors": cases.iter().map(case_json).collect::<Vec<_>>(),
    });
    let file = committed("packets.json", &generated);
    for v in file["vectors"].as_array().unwrap() {
        let name = v["name"].as_str().unwrap();
        let key = SuitKey::from_hex(v["key_hex"].as_str().unwrap()).unwrap();
        let bytes = unhex(v["hex"].as_str().unwrap());
        assert_eq!(bytes.len() as u64, v["len"].as_u64().unwrap(), "{name}: len");
        match (decode(&bytes, &key), v["expect"].as_str().unwrap()) {
            (Ok(p), "ok") => {
                same(&serde_json::to_value(Meaning(&p)).unwrap(), &v["decoded"], name).unwrap();
                let (buf, len) = encode_to_array(&p, &key).unwrap();
                assert_eq!(&buf[..len], &bytes[..], "{name}: re-encoding gives other bytes");
            }
            (Err(e), expected) => assert_eq!(e.kind().name(), expected, "{name}: {e}"),
            (Ok(p), expected) => panic!("{name}: expected {expected}, decoded {p:?}"),
        }
    }
    // Every kind of packet and every error a single packet can show is covered.
    for kind in PacketKind::ALL {
        assert!(cases.iter().any(|c| matches!(&c.expect, Ok(p) if p.kind() == kind)), "no vector of kind {kind:?}");
    }
    for kind in ErrorKind::ALL.into_iter().filter(|k| !matches!(k, ErrorKind::Replayed | ErrorKind::WrongSession)) {
        assert!(cases.iter().any(|c| c.expect == Err(kind)), "no vector for {kind:?}");
    }
}

fn step_json(seq: u32, result: Result<SeqStatus, ProtoError>) -> Value {
    match result {
        Ok(SeqStatus::First) => json!({ "seq": seq, "expect": "first" }),
        Ok(SeqStatus::Newer { skipped }) => json!({ "seq": seq, "expect": "newer", "skipped": skipped }),
        Ok(SeqStatus::Late { behind }) => json!({ "seq": seq, "expect": "late", "behind": behind }),
        Err(ProtoError::Replayed { .. }) => json!({ "seq": seq, "expect": "replayed" }),
        Err(ProtoError::TooOld { .. }) => json!({ "seq": seq, "expect": "too_old" }),
        Err(e) => panic!("a replay window gives no {e}"),
    }
}

/// What a receiver with a session does with a decoded packet: session check, then the window.
fn receive(window: &mut ReplayWindow, session: u32, p: &Packet) -> Result<SeqStatus, ProtoError> {
    if p.header.session != session {
        return Err(ProtoError::WrongSession { got: p.header.session });
    }
    window.accept(p.header.seq)
}

#[test]
fn replay_vectors_match_the_window() {
    let sequences: [(&str, &[u32]); 4] = [
        ("in_order_duplicate", &[1, 2, 3, 3, 4]),
        ("reordered_within_window", &[10, 13, 12, 11, 12, 14]),
        ("window_edge", &[100, 163, 100, 99, 101, 164, 101]),
        ("jump_forgets_the_past", &[5, 500, 499, 436, 435, 5]),
    ];
    let windows: Vec<Value> = sequences
        .iter()
        .map(|(name, seqs)| {
            let mut w = ReplayWindow::new();
            json!({ "name": name, "steps": seqs.iter().map(|&s| step_json(s, w.accept(s))).collect::<Vec<_>>() })
        })
        .collect();
    // One session's stream of packets as the host receives them.
    let key = suit_key();
    let session = 0x5e55_1001;
    let hb = |seq: u32, session: u32| {
        let p = Packet { header: Header { board_id: 2, session, seq, t_us: 1_000_000 + 10_000 * u64::from(seq) }, payload: Payload::Heartbeat(Heartbeat { battery_mv: 3900, ..Default::default() }) };
        bytes_of(&p, &key)
    };
    let stream = [hb(1, session), hb(2, session), hb(2, session), hb(4, session), hb(3, session), hb(5, 0x0bad_5e55), hb(90, session), hb(20, session)];
    let mut w = ReplayWindow::new();
    let packets: Vec<Value> = stream
        .iter()
        .map(|b| {
            let r = receive(&mut w, session, &decode(b, &key).unwrap());
            json!({ "hex": hex(b), "expect": r.map_or_else(|e| e.kind().name().to_string(), |_| "accepted".to_string()) })
        })
        .collect();
    let generated = json!({
        "format": FORMAT,
        "spec": "spec/protocol.md, section Replay protection",
        "window": replay::REPLAY_WINDOW,
        "windows": windows,
        "streams": [{ "name": "host_receives_heartbeats", "key_hex": hex(key.as_bytes()), "session": session, "packets": packets }],
    });
    let file = committed("replay.json", &generated);
    for case in file["windows"].as_array().unwrap() {
        let mut w = ReplayWindow::new();
        for step in case["steps"].as_array().unwrap() {
            let seq = step["seq"].as_u64().unwrap() as u32;
            same(&step_json(seq, w.accept(seq)), step, case["name"].as_str().unwrap()).unwrap();
        }
    }
    for stream in file["streams"].as_array().unwrap() {
        let key = SuitKey::from_hex(stream["key_hex"].as_str().unwrap()).unwrap();
        let session = stream["session"].as_u64().unwrap() as u32;
        let mut w = ReplayWindow::new();
        for (i, p) in stream["packets"].as_array().unwrap().iter().enumerate() {
            let packet = decode(&unhex(p["hex"].as_str().unwrap()), &key).unwrap();
            let got = receive(&mut w, session, &packet).map_or_else(|e| e.kind().name().to_string(), |_| "accepted".into());
            assert_eq!(got, p["expect"].as_str().unwrap(), "stream packet {i}");
        }
    }
}

fn state_name(s: LinkState) -> &'static str {
    match s {
        LinkState::Disconnected => "disconnected",
        LinkState::Handshaking => "handshaking",
        LinkState::Connected => "connected",
    }
}

fn received_name(r: &Result<Received, ProtoError>) -> String {
    match r {
        Ok(Received::Hello { .. }) => "hello".into(),
        Ok(Received::Accepted { connected: true, .. }) => "connected".into(),
        Ok(Received::Accepted { .. }) => "accepted".into(),
        Err(e) => e.kind().name().into(),
    }
}

/// A scripted life of one board's link on both sides: what a board must send when, and how each
/// side must take what arrives (spec/protocol.md, "Connection").
struct LinkScript {
    key: SuitKey,
    board: BoardLink,
    host: HostLink,
    steps: Vec<Value>,
}

impl LinkScript {
    fn board_poll(&mut self, t: u64) -> Option<Vec<u8>> {
        let action = self.board.poll(t);
        let (name, sent) = match action {
            BoardAction::SendHello(p) => ("hello", Some(bytes_of(&p, &self.key))),
            BoardAction::HeartbeatDue => ("heartbeat_due", None),
            BoardAction::Nothing => ("nothing", None),
        };
        self.steps.push(json!({ "t_us": t, "side": "board", "do": "poll", "action": name, "sent": sent.as_deref().map(hex), "state": state_name(self.board.state()) }));
        sent
    }

    fn board_send(&mut self, t: u64, payload: Payload) -> Vec<u8> {
        let p = self.board.outgoing(payload, t).unwrap();
        let sent = bytes_of(&p, &self.key);
        self.steps.push(json!({ "t_us": t, "side": "board", "do": "send", "sent": hex(&sent), "decoded": serde_json::to_value(Meaning(&p)).unwrap() }));
        sent
    }

    fn board_receive(&mut self, t: u64, bytes: &[u8]) {
        let r = decode(bytes, &self.key).and_then(|p| self.board.on_packet(&p, t));
        self.steps.push(json!({ "t_us": t, "side": "board", "do": "receive", "hex": hex(bytes), "result": received_name(&r), "state": state_name(self.board.state()) }));
    }

    fn host_receive(&mut self, t: u64, bytes: &[u8]) -> Option<Vec<u8>> {
        let r = decode(bytes, &self.key).and_then(|p| self.host.on_packet(&p, t));
        let sent = match &r {
            Ok(Received::Hello { welcome }) => Some(bytes_of(welcome, &self.key)),
            _ => None,
        };
        self.steps.push(json!({ "t_us": t, "side": "host", "do": "receive", "hex": hex(bytes), "result": received_name(&r), "sent": sent.as_deref().map(hex), "state": state_name(self.host.state()) }));
        sent
    }

    fn host_send(&mut self, t: u64, payload: Payload) -> Vec<u8> {
        let p = self.host.outgoing(payload, t).unwrap();
        let sent = bytes_of(&p, &self.key);
        self.steps.push(json!({ "t_us": t, "side": "host", "do": "send", "sent": hex(&sent), "decoded": serde_json::to_value(Meaning(&p)).unwrap() }));
        sent
    }

    fn host_poll(&mut self, t: u64) {
        let lost = self.host.poll(t);
        self.steps.push(json!({ "t_us": t, "side": "host", "do": "poll", "lost": lost, "state": state_name(self.host.state()) }));
    }
}

#[test]
fn link_vectors_follow_the_state_machines() {
    let key = suit_key();
    let (board_id, boot_nonce, session_seed) = (2u8, 0x0123_4567_89ab_cdefu64, 0x5e55_0000u32);
    let firmware = FirmwareVersion { major: 1, minor: 4, patch: 258 };
    let caps = Capabilities(Capabilities::IMU | Capabilities::CLUTCH_INPUT | Capabilities::BATTERY_SENSE);
    let mut s = LinkScript {
        key: key.clone(),
        board: BoardLink::new(board_id, firmware, caps, boot_nonce, BoardLinkParams::default()),
        host: HostLink::new(board_id, LinkParams::default(), session_seed),
        steps: vec![],
    };
    let heartbeat = Payload::Heartbeat(Heartbeat { battery_mv: 3950, ..Default::default() });
    // Discovery: the first Hello is lost, the second one is answered.
    s.board_poll(0).unwrap();
    s.board_poll(250_000);
    let hello = s.board_poll(500_000).unwrap();
    let welcome = s.host_receive(500_400, &hello).unwrap();
    s.board_receive(501_000, &welcome);
    s.board_receive(501_100, &welcome); // the same Welcome again: a replay
    s.board_poll(501_200);
    let hb = s.board_send(501_200, heartbeat);
    s.host_receive(501_600, &hb);
    s.host_receive(501_700, &hb); // a duplicate
    let imu = ImuPacket { settings: ImuSettings::default(), samples: Window::from_slice(&[imu_sample(505_000, 1, FLAG_MAG_FRESH)]).unwrap() };
    let data = s.board_send(505_100, Payload::Imu(imu));
    s.host_receive(505_500, &data);
    let ping = s.host_send(600_000, Payload::Ping(Ping { ping_id: 1 }));
    s.board_receive(600_400, &ping);
    s.board_receive(600_500, &ping); // a replayed Ping
    let pong = s.board_send(600_600, Payload::Pong(Pong { ping_id: 1, t_host_ping_us: 600_000, t_board_rx_us: 600_400 }));
    s.host_receive(601_000, &pong);
    s.board_poll(701_200); // heartbeat interval (200 ms) after the last one
    // The host falls silent: the board drops the session after 1 s and says Hello with nonce + 1.
    s.board_poll(1_600_300);
    let hello2 = s.board_poll(1_600_500).unwrap();
    s.host_poll(1_601_000);
    let welcome2 = s.host_receive(1_601_100, &hello2).unwrap();
    s.board_receive(1_601_200, &ping); // a Ping of the old session
    s.board_receive(1_601_300, &welcome); // the old Welcome (old nonce)
    s.board_receive(1_601_400, &welcome2);
    let hb2 = s.board_send(1_601_500, heartbeat);
    s.host_receive(1_601_900, &hb2);
    s.host_receive(1_602_000, &hb); // the old session's heartbeat
    let generated = json!({
        "format": FORMAT,
        "spec": "spec/protocol.md, section Connection",
        "key_hex": hex(key.as_bytes()),
        "board": { "board_id": board_id, "boot_nonce": boot_nonce, "firmware": firmware, "capabilities": caps, "hello_interval_us": BoardLinkParams::default().hello_interval_us },
        "host": { "session_seed": session_seed, "timeout_us": LinkParams::default().timeout_us, "heartbeat_interval_ms": LinkParams::default().heartbeat_interval_ms, "board_timeout_ms": LinkParams::default().board_timeout_ms },
        "steps": s.steps,
    });
    let file = committed("link.json", &generated);
    assert!(file["steps"].as_array().unwrap().len() > 20);
}
