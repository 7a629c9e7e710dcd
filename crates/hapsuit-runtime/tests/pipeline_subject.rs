//! The whole pipeline against the simulated subject (hapsuit-sim): each sensor's exact signals
//! (no noise) as raw MPU-9250 readings in IMU packets, through the receiver, the filters, the live
//! calibration on the subject's own N/T/F protocol, the online body solver and the teleoperation
//! of the simulated Baxter. The live wrist estimate must follow the subject's true wrist.

use std::net::SocketAddr;

use hapsuit_core::arm::Side;
use hapsuit_proto::{
    encode_to_array, AccelRange, BoardAction, BoardLink, BoardLinkParams, Capabilities, FirmwareVersion, GyroRange, ImuPacket,
    ImuRawSample, ImuSettings, Payload, SuitKey, Window,
};
use hapsuit_runtime::pipeline::boards::imu_board;
use hapsuit_runtime::pipeline::sim_backend::SimBackend;
use hapsuit_runtime::pipeline::{Pipeline, PipelineParams};
use hapsuit_sim::imu::{exact_signals, EarthField};
use hapsuit_sim::robot_world::{SimBaxter, SimBaxterParams};
use hapsuit_sim::subject::{Scenario, SubjectBody, Timeline};
use nalgebra::Vector3;
use rand::rngs::SmallRng;
use rand::SeedableRng;

const T0_US: i64 = 1_765_000_000_000_000;

fn raw(settings: &ImuSettings, t_us: u64, gyr: &Vector3<f64>, acc: &Vector3<f64>, mag: &Vector3<f64>) -> ImuRawSample {
    let lsb = |v: f64| v.round().clamp(-32768.0, 32767.0) as i16;
    let per_rad_s = settings.gyro_range.lsb_per_dps() * 180.0 / std::f64::consts::PI;
    let per_m_s2 = settings.accel_range.lsb_per_g() / 9.80665;
    let per_ut = 1.0 / settings.mag_resolution.ut_per_lsb();
    // The AK8963's axes: (H_x, H_y, H_z) = (m_y, m_x, −m_z) of the sensor frame (ASA 128: no adjustment).
    ImuRawSample {
        t_us,
        gyr: [lsb(gyr.x * per_rad_s), lsb(gyr.y * per_rad_s), lsb(gyr.z * per_rad_s)],
        acc: [lsb(acc.x * per_m_s2), lsb(acc.y * per_m_s2), lsb(acc.z * per_m_s2)],
        mag: [lsb(mag.y * per_ut), lsb(mag.x * per_ut), lsb(-mag.z * per_ut)],
        temp: 0,
        flags: 1,
    }
}

#[test]
fn the_live_wrist_follows_the_simulated_subject_after_live_calibration() {
    let mut rng = SmallRng::seed_from_u64(5);
    let body = SubjectBody::random(&mut rng);
    let timeline = Timeline::new(&mut rng, Scenario::Reach, 12.0);
    let field = EarthField::new(48.0, 1.1);
    let key = SuitKey::from_bytes([3; 32]);
    let urdf = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/baxter/baxter.urdf")).unwrap();
    let mut params = PipelineParams::new([body.arm(Side::Left), body.arm(Side::Right)], -0.25);
    // This subject never presses the clutch: engage as soon as it is calibrated.
    params.engage_after_calibration = true;
    let sim = SimBaxter::new(&urdf, SimBaxterParams::default()).unwrap();
    let mut p = Pipeline::new(params, key.clone(), 1, &urdf, Box::new(SimBackend::new(sim))).unwrap();
    let settings = ImuSettings { gyro_range: GyroRange::Dps2000, accel_range: AccelRange::G16, ..Default::default() };
    let fw = FirmwareVersion { major: 1, minor: 0, patch: 0 };
    let mut links: Vec<(usize, BoardLink, SocketAddr)> = body
        .sensors
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let id = imu_board(s.segment);
            let link = BoardLink::new(id, fw, Capabilities(Capabilities::IMU), 77 + u64::from(id), BoardLinkParams::default());
            (k, link, SocketAddr::from(([127, 0, 0, 1], 42_000 + u16::from(id))))
        })
        .collect();
    let encode = |pk: &hapsuit_proto::Packet| {
        let (b, n) = encode_to_array(pk, &key).unwrap();
        b[..n].to_vec()
    };
    for (_, link, addr) in &mut links {
        let BoardAction::SendHello(h) = link.poll(1) else { panic!() };
        p.datagram(&encode(&h), *addr, T0_US).unwrap();
        let w: Vec<_> = p.receiver.take_outgoing().collect();
        link.on_packet(&hapsuit_proto::decode(w[0].data(), &key).unwrap(), 2).unwrap();
    }
    p.calibration.start(T0_US);
    let n = (timeline.duration_s() * 100.0) as i64 - 2;
    let mut errors_m = Vec::new();
    let mut calibrated_at = None;
    for i in 1..n {
        let t_s = i as f64 * 0.01;
        let t_us = T0_US + i * 10_000;
        for (k, link, addr) in &mut links {
            let e = exact_signals(&body, &timeline, &field, *k, t_s);
            let board_t = (i * 10_000) as u64 + 1_000_000;
            let sample = raw(&settings, board_t, &e.gyr_rad_s, &e.acc_m_s2, &e.mag_ut);
            let pk = link.outgoing(Payload::Imu(ImuPacket { settings, samples: Window::from_slice(&[sample]).unwrap() }), board_t).unwrap();
            p.datagram(&encode(&pk), *addr, t_us - 2_000).unwrap();
        }
        p.tick(t_us).unwrap();
        // Held poses, filters settled: every live estimate within 2° of the truth.
        if i == 4_000 {
            for (k, _, _) in &links {
                let e = exact_signals(&body, &timeline, &field, *k, t_s - 0.002);
                let seg = body.sensors[*k].segment;
                let err_deg = p.sensors[seg.index()].newest.unwrap().q_earth_sensor.angle_to(&e.q_earth_sensor).to_degrees();
                assert!(err_deg < 2.0, "{seg}: {err_deg}°");
            }
        }
        if calibrated_at.is_none() && p.calibration.result.is_some() {
            calibrated_at = Some(t_s);
        }
        // The task: compare the live wrist (left arm) with the truth at the sample instant.
        if t_s > timeline.duration_s() - 11.0 {
            let truth = timeline.at(t_s - 0.002);
            let w_true = body.arm(Side::Left).wrist_torso_m(truth.q_arm(Side::Left));
            let w = Vector3::from(p.view.wrist_torso_m[0].expect("left wrist solved"));
            errors_m.push((w - w_true).norm());
        }
    }
    let v = p.calibration.view();
    assert_eq!(v.phase, "done", "{:?}", v.message);
    let at = calibrated_at.unwrap();
    assert!(at > 28.0 && at < 42.0, "calibrated at {at} s");
    assert!(v.residual_rms_deg.iter().all(|(_, r)| *r < 3.0), "{:?}", v.residual_rms_deg);
    let rms = (errors_m.iter().map(|e| e * e).sum::<f64>() / errors_m.len() as f64).sqrt();
    let max = errors_m.iter().cloned().fold(0.0, f64::max);
    let mut sorted = errors_m.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    println!(
        "live wrist error over the task: median {:.1} mm, RMS {:.1} mm, max {:.1} mm ({} ticks)",
        median * 1e3,
        rms * 1e3,
        max * 1e3,
        errors_m.len()
    );
    for st in p.latency.summaries() {
        println!("{:>18}: n {:>6}, p50 {:>5} µs, p99 {:>5} µs, max {:>6} µs", st.stage.name(), st.count, st.p50_us, st.p99_us, st.max_us);
    }
    // Measured 53 mm RMS: the torso's attitude estimate drifts by up to ~11° while the trunk
    // moves in the task (a filter matter, which turns the whole arm); the pipeline adds no error
    // of its own (its body solve equals the batch solver's, see body.rs).
    assert!(rms < 0.08, "RMS {rms} m");
    assert!(median < 0.03, "median {median} m");
    assert!(p.view.hold.is_none(), "{:?}", p.view.hold);
    assert!(p.teleop.engaged(0) && p.teleop.engaged(1));
}
