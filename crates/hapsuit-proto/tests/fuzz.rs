//! Property tests of the codec: any bytes decode without a panic; valid packets round-trip;
//! every single-byte change of a valid packet is rejected (the tag covers every byte).

use hapsuit_proto::*;
use proptest::prelude::*;

fn key() -> SuitKey {
    SuitKey::from_bytes([0x3c; 32])
}

fn header() -> impl Strategy<Value = Header> {
    (any::<u8>(), any::<u32>(), any::<u32>(), any::<u64>()).prop_map(|(board_id, session, seq, t_us)| Header { board_id, session, seq, t_us })
}

/// Strictly increasing timestamps for `n` samples.
fn times(n: usize) -> impl Strategy<Value = Vec<u64>> {
    (any::<u32>(), prop::collection::vec(1u64..100_000, n)).prop_map(|(t0, steps)| {
        steps.iter().scan(u64::from(t0), |t, d| {
            *t += d;
            Some(*t)
        }).collect()
    })
}

fn imu() -> impl Strategy<Value = Payload> {
    let settings = (0u8..4, 0u8..4, 0u8..2, any::<[u8; 3]>()).prop_map(|(g, a, m, asa)| ImuSettings {
        gyro_range: GyroRange::from_code(g).unwrap(),
        accel_range: AccelRange::from_code(a).unwrap(),
        mag_resolution: MagResolution::from_code(m).unwrap(),
        asa,
    });
    let samples = (1usize..=MAX_WINDOW).prop_flat_map(|n| {
        (times(n), prop::collection::vec((any::<[i16; 3]>(), any::<[i16; 3]>(), any::<[i16; 3]>(), any::<i16>(), 0u8..4), n))
    });
    (settings, samples).prop_map(|(settings, (ts, raw))| {
        let samples: Vec<ImuRawSample> = ts.iter().zip(raw).map(|(&t_us, (gyr, acc, mag, temp, flags))| ImuRawSample { t_us, gyr, acc, mag, temp, flags }).collect();
        Payload::Imu(ImuPacket { settings, samples: Window::from_slice(&samples).unwrap() })
    })
}

fn haptic() -> impl Strategy<Value = Payload> {
    let samples = (1usize..=MAX_WINDOW).prop_flat_map(|n| {
        (times(n), prop::collection::vec((any::<i32>(), any::<i32>(), any::<i16>(), any::<i16>(), any::<u16>(), 0u8..8), n))
    });
    (any::<u16>(), 0u8..4, any::<u32>(), samples).prop_map(|(loop_rate_hz, state, setpoint_seq, (ts, raw))| {
        let samples: Vec<HapticSample> = ts
            .iter()
            .zip(raw)
            .map(|(&t_us, (encoder_counts, x_f_um, motor_current_ma, force_cmd_mn, force_raw, flags))| HapticSample { t_us, encoder_counts, x_f_um, motor_current_ma, force_cmd_mn, force_raw, flags })
            .collect();
        Payload::Haptic(HapticState { loop_rate_hz, loop_state: LoopState::from_code(state).unwrap(), setpoint_seq, samples: Window::from_slice(&samples).unwrap() })
    })
}

fn control() -> impl Strategy<Value = Payload> {
    prop_oneof![
        (any::<u64>(), any::<(u8, u8, u16)>(), 0u32..64).prop_map(|(board_nonce, (major, minor, patch), caps)| Payload::Hello(Hello { board_nonce, firmware: FirmwareVersion { major, minor, patch }, capabilities: Capabilities(caps) })),
        (any::<u64>(), 1u16..1000, 1u16..1000).prop_map(|(board_nonce, hb, extra)| Payload::Welcome(Welcome { board_nonce, heartbeat_interval_ms: hb, link_timeout_ms: hb + extra })),
        (any::<u16>(), 0u8..2, 0u8..16, any::<u16>(), any::<u16>(), any::<u32>()).prop_map(|(battery_mv, inputs, status, rx_ok, rx_rejected, config_seq)| Payload::Heartbeat(Heartbeat { battery_mv, inputs, status, rx_ok, rx_rejected, config_seq })),
        any::<u32>().prop_map(|ping_id| Payload::Ping(Ping { ping_id })),
        (any::<u32>(), any::<u64>(), any::<u64>()).prop_map(|(ping_id, t_host_ping_us, t_board_rx_us)| Payload::Pong(Pong { ping_id, t_host_ping_us, t_board_rx_us })),
        (any::<u64>(), any::<i32>(), any::<i32>(), 0f32..1e6, 0f32..1e3, 0f32..100.0, any::<bool>()).prop_map(|(t_board_us, x_g_um, v_g_um_s, k, b, f, couple)| Payload::Setpoint(Setpoint {
            t_board_us, x_g_um, v_g_um_s, stiffness_n_per_m: k, damping_n_s_per_m: b, force_max_n: f,
            mode: if couple { CouplingMode::Couple } else { CouplingMode::Free },
        })),
        (1u16..=1000, 0u8..4, 0u8..4, 0u8..2, 0u8..8, 1u8..=8, 1u16..=1000, 1u16..).prop_map(|(imu_rate_hz, g, a, m, dlpf_cfg, window, haptic_report_hz, heartbeat_interval_ms)| Payload::Config(Config {
            imu_rate_hz, gyro_range: GyroRange::from_code(g).unwrap(), accel_range: AccelRange::from_code(a).unwrap(),
            mag_resolution: MagResolution::from_code(m).unwrap(), dlpf_cfg, window, haptic_report_hz, heartbeat_interval_ms,
        })),
        (0u8..8, any::<u8>(), 0u8..4).prop_map(|(step, attempt, sides)| Payload::Prompt(Prompt { step: PromptStep::from_code(step).unwrap(), attempt, sides })),
    ]
}

fn packet() -> impl Strategy<Value = Packet> {
    (header(), prop_oneof![imu(), haptic(), control()]).prop_map(|(mut header, payload)| {
        match payload {
            Payload::Hello(_) => header.session = 0,
            Payload::Welcome(_) => header.session = header.session.max(1),
            _ => {}
        }
        Packet { header, payload }
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = decode(&bytes, &key());
    }

    /// Random bytes behind a plausible header (so the checks past magic and version run too).
    #[test]
    fn arbitrary_bytes_behind_a_valid_header_never_panic(kind in any::<u8>(), len in 0u16..300, rest in prop::collection::vec(any::<u8>(), 0..400)) {
        let mut bytes = vec![b'H', b'S', VERSION, kind, 0, 0];
        bytes.extend(len.to_le_bytes());
        bytes.extend(rest);
        let _ = decode(&bytes, &key());
    }

    #[test]
    fn valid_packets_round_trip(p in packet()) {
        let (buf, len) = encode_to_array(&p, &key()).unwrap();
        prop_assert!(len <= MAX_PACKET_LEN);
        prop_assert_eq!(decode(&buf[..len], &key()), Ok(p));
        prop_assert_eq!(decode(&buf[..len], &SuitKey::from_bytes([0x3d; 32])).unwrap_err().kind(), ErrorKind::BadMac);
    }

    /// Any change to any byte of a valid packet is rejected: the tag covers every byte, and a
    /// change of magic, version or length is caught before it.
    #[test]
    fn mutated_packets_are_rejected(p in packet(), at in any::<prop::sample::Index>(), flip in 1u8..=255) {
        let (mut buf, len) = encode_to_array(&p, &key()).unwrap();
        buf[at.index(len)] ^= flip;
        prop_assert!(decode(&buf[..len], &key()).is_err());
    }

    #[test]
    fn cut_or_extended_packets_are_rejected(p in packet(), cut in any::<prop::sample::Index>(), extra in prop::collection::vec(any::<u8>(), 1..20)) {
        let (buf, len) = encode_to_array(&p, &key()).unwrap();
        let cut_len = cut.index(len);
        prop_assert_eq!(decode(&buf[..cut_len], &key()).unwrap_err().kind(), ErrorKind::Truncated);
        let mut longer = buf[..len].to_vec();
        longer.extend(extra);
        prop_assert_eq!(decode(&longer, &key()).unwrap_err().kind(), ErrorKind::BadLength);
    }

    /// Whatever sequence numbers arrive, the window accepts each at most once.
    #[test]
    fn the_replay_window_accepts_each_number_at_most_once(seqs in prop::collection::vec(0u32..200, 1..300)) {
        let mut w = ReplayWindow::new();
        let mut accepted = std::collections::HashSet::new();
        for s in seqs {
            if w.accept(s).is_ok() {
                prop_assert!(accepted.insert(s), "{} accepted twice", s);
            }
        }
    }
}
