//! The whole pipeline against the simulated operator (the stepped harness, `stepped.rs`): each
//! sensor's exact signals (no noise) as raw MPU-9250 readings in IMU packets, through the
//! receiver, the filters, the live calibration on the operator's own warm-up and N/T/F poses, the
//! online body solver and the teleoperation of the simulated Baxter. The live estimates must
//! follow the operator's truth: every sensor's orientation, and the wrist over the task.

use hapsuit_core::arm::Side;
use hapsuit_core::orientation::Method;
use hapsuit_proto::SuitKey;
use hapsuit_sim::imu::exact_signals;
use hapsuit_sim::subject::Scenario;
use hapsuit_simsuit::stepped::{run_stepped_watched, SteppedRun, Tick};
use nalgebra::Vector3;

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

#[test]
fn the_live_estimates_follow_the_simulated_operator_after_live_calibration() {
    let urdf = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/baxter/baxter.urdf")).unwrap();
    let run = SteppedRun {
        seed: 5,
        scenario: Scenario::Reach,
        task_s: 12.0,
        method: Method::Hapsuit,
        key: SuitKey::from_bytes([3; 32]),
        urdf_text: urdf,
        record: None,
        commands: vec![],
        max_pose_misfit_deg: None,
    };
    // Every sensor's orientation error once the filters settled (after 20 s) [deg], and the left
    // wrist's error in the task while the robot follows it [m].
    let mut sensor_deg: Vec<Vec<f64>> = vec![vec![]; 7];
    let mut wrist_m = Vec::new();
    let mut residuals_deg = None;
    let r = run_stepped_watched(&run, &mut |t: &Tick| {
        let p = t.pipeline;
        if residuals_deg.is_none() && p.calibration.result.is_some() {
            residuals_deg = Some(p.calibration.view().residual_rms_deg);
        }
        if t.t_s > 20.0 {
            for (k, s) in t.body.sensors.iter().enumerate() {
                let truth = exact_signals(t.body, &t.operator.timeline, t.field, k, t.t_s).q_earth_sensor;
                let est = p.sensors[s.segment.index()].newest.expect("every sensor heard").q_earth_sensor;
                sensor_deg[k].push(est.angle_to(&truth).to_degrees());
            }
        }
        let in_task = t.operator.task_start_s.is_some_and(|s| t.t_s > s);
        if in_task && p.view.hold.is_none() && p.teleop.engaged(0) {
            let q = t.operator.timeline.at(t.t_s);
            let w_true = t.body.arm(Side::Left).wrist_torso_m(q.q_arm(Side::Left));
            let w = Vector3::from(p.view.wrist_torso_m[0].expect("left wrist solved"));
            wrist_m.push((w - w_true).norm());
        }
    })
    .unwrap();
    let at = r.calibrated_at_s.expect("the live calibration succeeds");
    let residuals_deg = residuals_deg.unwrap();
    println!("calibration residuals: {residuals_deg:?}");
    assert!(residuals_deg.iter().all(|(_, r)| *r < 3.0), "{residuals_deg:?}");
    for (k, e) in sensor_deg.iter_mut().enumerate() {
        let (p50, p99) = (percentile(e, 0.5), percentile(e, 0.99));
        println!("sensor {k}: orientation error median {p50:.2}°, p99 {p99:.2}° ({} ticks)", e.len());
        // Measured 0.14° to 0.42° (p99 0.7° to 3.8°, the torso's while the trunk turns).
        assert!(p50 < 1.0, "sensor {k}: median {p50}°");
    }
    let rms = (wrist_m.iter().map(|e| e * e).sum::<f64>() / wrist_m.len() as f64).sqrt();
    let median = percentile(&mut wrist_m, 0.5);
    println!("calibrated at {at:.2} s; live left wrist error over the task: median {:.1} mm, RMS {:.1} mm ({} ticks)", median * 1e3, rms * 1e3, wrist_m.len());
    assert!(wrist_m.len() > 500, "{} ticks followed", wrist_m.len());
    // Measured median 14.1 mm, RMS 13.6 mm (the seed-5 operator, 1163 ticks).
    assert!(rms < 0.03, "RMS {rms} m");
    assert!(median < 0.025, "median {median} m");
}
