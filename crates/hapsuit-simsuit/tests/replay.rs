//! A recorded run replays to the same estimates: the simulated subject through the in-process
//! pipeline on a stepped clock (calibration, clutch, emergency stop, teleoperation) recorded to
//! MCAP, replayed by hapsuit-runtime's replay with the robot's recorded state; every sensor
//! quaternion, joint angle, wrist position and robot command within 1e-9 of the recorded one. A
//! copy of the recording taken mid-run (what a kill leaves) replays up to its last flushed chunk.
//! The export's files parse back with the session readers. A run using the dashboard's commands
//! (a refused pose retried, a calibration loaded, a quick N-pose) replays the same.

use std::path::PathBuf;

use hapsuit_core::orientation::Method;
use hapsuit_core::session::{parse_arms_csv, parse_imu_csv, SessionMeta};
use hapsuit_proto::SuitKey;
use hapsuit_runtime::pipeline::run::Command;
use hapsuit_runtime::recording::{decode, read_recording};
use hapsuit_runtime::replay::{export, replay, Kind, ReplayOptions};
use hapsuit_sim::subject::Scenario;
use hapsuit_simsuit::stepped::{run_stepped, SteppedRun};

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("hapsuit-replay-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_recorded_run_replays_to_the_same_estimates_and_exports() {
    let d = dir();
    let urdf = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/baxter/baxter.urdf")).unwrap();
    let key = SuitKey::from_bytes([3; 32]);
    let path = d.join("run.mcap");
    let cut = d.join("cut.mcap.part");
    let run = SteppedRun { seed: 5, scenario: Scenario::Reach, task_s: 8.0, method: Method::Hapsuit, key: key.clone(), urdf_text: urdf, record: Some(path.clone()), commands: vec![], max_pose_misfit_deg: None };
    let part = d.join("run.mcap.part");
    // 40 s in (after the calibration at 35 s, during the task): what a kill would leave.
    let r = run_stepped(&run, &mut |tick, _| {
        if tick == 4_000 {
            std::fs::copy(&part, &cut).unwrap();
        }
    })
    .unwrap();
    let at = r.calibrated_at_s.expect("the live calibration succeeds");
    assert!(r.commanded_ticks.iter().all(|&n| n > 100), "{:?}", r.commanded_ticks);
    assert_eq!(r.recording.as_deref(), Some(path.as_path()));

    let mut calls = 0;
    let opts = ReplayOptions { method: None, out: d.join("again.mcap") };
    let rep = replay(&path, key.clone(), &opts, &mut |_, _| calls += 1).unwrap();
    assert!(rep.complete && rep.note.is_none() && rep.params_warning.is_none(), "{:?} {:?}", rep.note, rep.params_warning);
    assert_eq!(rep.ticks, r.ticks);
    assert!(calls > 1);
    for (kind, k) in &rep.comparison.kinds {
        println!("{:>20}: {:>6} matched, max |Δ| {:.1e}, {} only recorded, {} only replayed", kind.name(), k.matched, k.max_abs, k.only_recorded, k.only_replayed);
        assert!(k.matched > 100, "{kind:?}: {k:?}");
        assert_eq!((k.only_recorded, k.only_replayed), (0, 0), "{kind:?}");
        assert!(k.max_abs <= 1e-9, "{kind:?}: {k:?}");
    }
    println!("calibrated at {at:.2} s; {} ticks, {} datagrams replayed", rep.ticks, rep.datagrams);

    // The copy taken mid-run: everything recorded in it is reproduced.
    let rep = replay(&cut, key.clone(), &ReplayOptions { method: None, out: d.join("cut_again.mcap") }, &mut |_, _| {}).unwrap();
    assert!(!rep.complete);
    let note = rep.note.clone().unwrap();
    assert!(note.contains("cut short") && note.contains("cut.mcap.part"), "{note}");
    assert!(rep.ticks > 3_400 && rep.ticks < 4_000, "{}", rep.ticks);
    for (kind, k) in &rep.comparison.kinds {
        assert!(k.matched > 0 || *kind == Kind::RobotCommand, "{kind:?}: {k:?}");
        assert_eq!(k.only_recorded, 0, "{kind:?}");
        assert!(k.max_abs <= 1e-9, "{kind:?}: {k:?}");
    }
    println!("{note}");

    // The finished file cut at any byte (a disk that filled up, a copy stopped half-way): what can
    // be read replays the same, or the error says what is wrong.
    let bytes = std::fs::read(&path).unwrap();
    for percent in [2, 35, 70, 99] {
        let piece = d.join(format!("piece{percent}.mcap"));
        std::fs::write(&piece, &bytes[..bytes.len() * percent / 100]).unwrap();
        match replay(&piece, key.clone(), &ReplayOptions { method: None, out: d.join("piece_again.mcap") }, &mut |_, _| {}) {
            Ok(rep) => {
                assert!(!rep.complete && rep.note.is_some(), "{percent} %");
                for (kind, k) in &rep.comparison.kinds {
                    assert_eq!(k.only_recorded, 0, "{percent} %: {kind:?}");
                    assert!(k.max_abs <= 1e-9, "{percent} %: {kind:?}: {k:?}");
                }
            }
            Err(e) => {
                let e = e.to_string();
                assert!(percent < 10 && e.contains(&format!("piece{percent}.mcap")), "{percent} %: {e}");
                println!("cut at {percent} %: {e}");
            }
        }
    }

    // Another method: new estimates, compared with the recorded ones.
    let rep = replay(&path, key.clone(), &ReplayOptions { method: Some(Method::Paper), out: d.join("paper.mcap") }, &mut |_, _| {}).unwrap();
    let q = rep.comparison.get(Kind::SensorQuaternion);
    assert_eq!((rep.recorded_method, rep.method), (Method::Hapsuit, Method::Paper));
    assert!(q.matched > 1000 && q.max_angle_deg > 0.01, "{q:?}");
    println!("paper against hapsuit: sensor orientations up to {:.2}° apart", q.max_angle_deg);

    // The wrong key is refused, naming the file.
    let e = replay(&path, SuitKey::from_bytes([4; 32]), &opts, &mut |_, _| {}).unwrap_err().to_string();
    assert!(e.contains("run.mcap") && e.contains("key"), "{e}");

    let ex = export(&path).unwrap();
    let meta = SessionMeta::parse(&ex.session_toml).unwrap();
    assert_eq!(meta.sensors.len(), 7);
    let names: Vec<&str> = meta.phases.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["warmup", "N", "T", "F", "task"]);
    let imu = parse_imu_csv(ex.imu_csv.as_bytes(), &meta).unwrap();
    assert!(imu.iter().all(|s| s.len() as u64 + 2 >= r.ticks), "{:?}", ex.samples);
    assert!(imu.iter().all(|s| s.mag_ut.iter().all(|m| m[0].is_finite())), "every sample has its field");
    let rows = parse_arms_csv(ex.arms_csv.as_bytes(), "arms.csv").unwrap();
    assert_eq!(rows.len(), ex.arm_rows);
    assert!(rows.len() > 1500, "{}", rows.len());
    assert!(ex.calibration_json.as_deref().unwrap().contains("hapsuit-calibration/1"));

    // The dashboard's commands: a calibration refused (a tight misfit limit) and its pose
    // retried, the first run's calibration loaded, a quick N-pose re-calibration; each recorded
    // and replayed through the same `apply`.
    let saved = r.calibration.clone().expect("the first run calibrated");
    // The retry is asked every 0.5 s (taken only while the calibration is refused: when that is
    // depends on the operator's reactions), then the calibration loaded and a quick N-pose.
    let mut commands: Vec<(u64, Command)> = (2_000..9_000).step_by(50).map(|t| (t, Command::RetryPose)).collect();
    commands.extend([(9_000, Command::LoadCalibration(saved.clone())), (9_400, Command::QuickN)]);
    let ops = d.join("ops.mcap");
    let run = SteppedRun { task_s: 10.0, record: Some(ops.clone()), commands, max_pose_misfit_deg: Some(0.01), ..run };
    let r = run_stepped(&run, &mut |_, _| {}).unwrap();
    assert!(r.commanded_ticks.iter().all(|&n| n > 100), "the loaded calibration drives the robot: {:?}", r.commanded_ticks);
    let events = |path: &std::path::Path| -> Vec<(i64, String)> {
        let rec = read_recording(path).unwrap();
        rec.messages.iter().filter(|m| m.topic == "/hapsuit/events").map(|m| (m.t_us, decode::string_msg(&m.data).unwrap())).collect()
    };
    let recorded = events(&ops);
    for name in ["retry_pose", "load_calibration", "quick_n"] {
        assert!(recorded.iter().any(|(_, e)| e.contains(&format!("\"event\":\"{name}\""))), "{name} not in {recorded:?}");
    }
    let rep = replay(&ops, key.clone(), &ReplayOptions { method: None, out: d.join("ops_again.mcap") }, &mut |_, _| {}).unwrap();
    assert_eq!(rep.ticks, r.ticks);
    for (kind, k) in &rep.comparison.kinds {
        println!("{:>20}: {:>6} matched, max |Δ| {:.1e} (retry, load, quick N)", kind.name(), k.matched, k.max_abs);
        assert!(k.matched > 100, "{kind:?}: {k:?}");
        assert_eq!((k.only_recorded, k.only_replayed), (0, 0), "{kind:?}");
        assert!(k.max_abs <= 1e-9, "{kind:?}: {k:?}");
    }
    assert_eq!(events(&rep.out), recorded, "the replay carries out and records the same commands");
    std::fs::remove_dir_all(&d).unwrap();
}
