//! Recordings made before a format change still load and replay to the same estimates.
//!
//! `data/run-v1.mcap` was recorded by the writer of commit ccdc0a1 (parameters `hapsuit-run/1`
//! walked by hand, a loaded calibration in `/hapsuit/events` in its "exact" layout
//! `{"heading_rad", "mountings": [[segment, [w, x, y, z]], ...], "residuals": [{"segment", ...}]}`):
//! hapsuit-simsuit's stepped run, seed 5, Reach, a 1.5 s task, key `[3; 32]`, the calibration
//! below loaded before tick 5 (a mounting with w < 0 that is not renormalised when read: the
//! replay must take it exactly as held).

use std::path::{Path, PathBuf};

use hapsuit_core::arm::segment::Link;
use hapsuit_core::arm::{Calibration, Segment, SensorResidual, Side};
use hapsuit_proto::SuitKey;
use hapsuit_runtime::pipeline::record::{EVENTS_TOPIC, PARAMS_TOPIC};
use hapsuit_runtime::pipeline::run::Command;
use hapsuit_runtime::recording::{decode, read_recording};
use hapsuit_runtime::replay::inputs::{Input, RecordedInputs};
use hapsuit_runtime::replay::{replay, ReplayOptions};
use nalgebra::{Quaternion, UnitQuaternion};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/run-v1.mcap")
}

/// The calibration the fixture's run loaded (the same expressions as when it was made).
fn loaded() -> Calibration {
    let q = UnitQuaternion::new_unchecked(Quaternion::new(-0.1 - 0.2, 0.3, 0.5_f64.sqrt(), 0.4));
    let mut mountings: Vec<(Segment, UnitQuaternion<f64>)> = Segment::ALL.iter().map(|s| (*s, UnitQuaternion::identity())).collect();
    mountings[2].1 = UnitQuaternion::new_normalize(*q.quaternion());
    let residual = SensorResidual { segment: Segment::Arm(Side::Left, Link::Hand), pose_deg: [0.1, 0.2 / 3.0, 1e-300], leave_one_out_deg: [1.5, 2.5, 3.5] };
    Calibration { heading_rad: 0.1 + 0.2, mountings, residuals: vec![residual] }
}

#[test]
fn the_fixture_is_a_recording_of_the_old_formats() {
    let rec = read_recording(&fixture()).unwrap();
    let text = |topic: &str| -> Vec<String> {
        rec.messages.iter().filter(|m| m.topic == topic).map(|m| decode::string_msg(&m.data).unwrap()).collect()
    };
    let params = text(PARAMS_TOPIC);
    assert!(params.len() == 1 && params[0].contains("\"format\":\"hapsuit-run/1\""), "{params:?}");
    let events = text(EVENTS_TOPIC);
    assert!(events.iter().any(|e| e.contains("\"event\":\"load_calibration\"") && e.contains("\"mountings\":[[\"torso\",")), "{events:?}");
}

#[test]
fn a_recording_made_before_reads_its_parameters_and_loaded_calibration_exactly() {
    let path = fixture();
    let inputs = RecordedInputs::from_recording(&path, &read_recording(&path).unwrap()).unwrap();
    assert_eq!(inputs.run.params.rate_hz, 100.0);
    assert_eq!((inputs.run.ticks_before, inputs.run.boards_before), (0, 0));
    let commands: Vec<&Command> = inputs.inputs.iter().filter_map(|i| if let Input::Command { command, .. } = i { Some(command) } else { None }).collect();
    let Some(Command::LoadCalibration(c)) = commands.iter().find(|c| matches!(c, Command::LoadCalibration(_))) else { panic!("{commands:?}") };
    // Bit for bit: every number as held, the w < 0 mounting not flipped nor renormalised.
    assert_eq!(*c, loaded());
    assert_eq!(c.mountings[2].1.w.to_bits(), loaded().mountings[2].1.w.to_bits());
    assert!(c.mountings[2].1.w < 0.0);
}

#[test]
fn a_recording_made_before_replays_to_the_same_estimates() {
    let out = std::env::temp_dir().join(format!("hapsuit-old-recording-{}.mcap", std::process::id()));
    let rep = replay(&fixture(), SuitKey::from_bytes([3; 32]), &ReplayOptions { method: None, out: out.clone() }, &mut |_, _| {}).unwrap();
    assert!(rep.complete && rep.note.is_none(), "{:?}", rep.note);
    // It predates the live calibration's stillness by the core's rest detector: those
    // thresholds are the defaults. Its calibration was loaded, not captured, so nothing moves.
    let warning = rep.params_warning.as_deref().unwrap_or_default();
    assert!(warning.ends_with("taken as their defaults (the replay may differ for that reason): calibration.still_detector"), "{warning}");
    assert_eq!(rep.ticks, 450);
    // Measured when made: 3150 sensor quaternions, 800 joint-angle and 800 wrist rows, 8 robot
    // commands, every one equal (max |Δ| 0). A change meant to alter the estimates (a filter's
    // detector, a threshold) shows here: say so and by how much in its commit, and bound that.
    for (kind, k) in &rep.comparison.kinds {
        println!("{:>20}: {:>6} matched, max |Δ| {:.1e}", kind.name(), k.matched, k.max_abs);
        assert!(k.matched > 0, "{kind:?}");
        assert_eq!((k.only_recorded, k.only_replayed), (0, 0), "{kind:?}");
        assert!(k.max_abs <= 1e-9, "{kind:?}: {k:?}");
    }
    assert!(rep.comparison.kinds.iter().filter(|(_, k)| k.matched >= 800).count() >= 3, "{:?}", rep.comparison.kinds);
    let _ = std::fs::remove_file(out);
}
