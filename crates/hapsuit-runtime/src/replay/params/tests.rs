use super::*;
use hapsuit_core::orientation::Method;
use serde_json::Value;

fn arm(side: Side, k: f64) -> ArmModel {
    ArmModel { side, upperarm_length_m: 0.3 + k, forearm_length_m: 0.25 - k, hand_length_m: 0.18, shoulder_width_m: 0.38 + k }
}

fn defaults() -> PipelineParams {
    PipelineParams::new([arm(Side::Left, 0.0), arm(Side::Right, 0.0)], -0.25)
}

/// Every field, set away from its default, reads back to the same parameters (their `Debug`
/// text, which holds every field, is equal).
#[test]
fn every_field_round_trips_exactly() {
    let mut p = PipelineParams::new([arm(Side::Left, 0.01), arm(Side::Right, 0.1 / 3.0)], -0.2513);
    p.rate_hz = 125.0;
    p.stale_us = 80_000;
    p.method = Method::Paper;
    p.filter_params.set("beta_rad_s", 0.1 / 7.0).set("mag_enabled", false).set("gain", 3.0);
    p.receiver.link.timeout_us = 900_000;
    p.receiver.board_clock.ping_interval_us = 150_000;
    p.receiver.board_clock.sync.max_drift_ppm = 123.456;
    p.receiver.stats.rate_window_us = 2_000_000;
    p.calibration.warm_up_max_s = 75.0;
    p.calibration.warm_up_motion_s = 15.0;
    p.calibration.pose_timeout_s = 12.0;
    p.calibration.max_attempts = 5;
    p.calibration.check.tolerance_deg = 20.0;
    p.calibration.still.gyr_max_rad_s = 0.2;
    p.calibration.still.min_s = 0.3;
    p.calibration.still.tau_s = 0.7;
    p.calibration.still.acc_m_s2 = 0.25;
    p.calibration.fit.max_pose_misfit_deg = 12.5;
    p.engage_after_calibration = true;
    p.finger_map = FingerGripperMap::new(0.02, 0.1, 0.001, 0.09).unwrap();
    p.haptic_method = CouplingMethod::Paper;
    p.coupling_stiffness_n_per_m = 1500.5;
    p.coupling_damping_n_s_per_m = 0.3;
    p.reflect.hold_n = 3.25;
    p.reflect.let_go_m = 0.003;
    p.reflect.drift_recovery = 0.75;
    let key = SuitKey::from_bytes([9; 32]);
    let text = to_json(&p, 0xDEAD_BEEF, &key_id(&key), 0, 0);
    assert!(text.starts_with(&format!("{{\"format\":\"{FORMAT}\"")) && !text.contains("debug"), "{text}");
    let back = from_json(&text).unwrap();
    assert_eq!(format!("{:?}", back.params), format!("{p:?}"));
    assert!(back.defaulted.is_empty());
    assert_eq!((back.session_seed, back.key_id.len(), back.ticks_before), (0xDEAD_BEEF, 16, 0));
    assert!(!text.contains(&"09".repeat(32)), "the key itself is never written");
    assert_ne!(key_id(&key), key_id(&SuitKey::from_bytes([8; 32])));
}

#[test]
fn bad_fields_are_named() {
    let text = to_json(&defaults(), 1, "00", 0, 0);
    let broken = text.replace("\"stale_us\":100000", "\"stale_us\":\"soon\"");
    assert_eq!(from_json(&broken).unwrap_err(), "field stale_us: invalid type: string \"soon\", expected i64");
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["receiver"]["link"].as_object_mut().unwrap().remove("timeout_us");
    assert_eq!(from_json(&v.to_string()).unwrap_err(), "field receiver.link: missing field `timeout_us`");
    let broken = text.replace("\"side\":\"right\"", "\"side\":\"middle\"");
    assert_eq!(from_json(&broken).unwrap_err(), "field human[1].side: expected \"left\" or \"right\", found \"middle\"");
    let broken = text.replace("\"keepalive_us\"", "\"keep_alive_us\"");
    let e = from_json(&broken).unwrap_err();
    assert!(e.starts_with("field receiver.link.keep_alive_us: unknown field `keep_alive_us`"), "{e}");
    let broken = text.replace(FORMAT, "hapsuit-run/0");
    assert_eq!(from_json(&broken).unwrap_err(), "field format: expected \"hapsuit-run/2\" or \"hapsuit-run/1\", found \"hapsuit-run/0\"");
    assert!(from_json("{").unwrap_err().starts_with("not JSON"));
    // What only the older format has is refused in the newer.
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["debug"] = "PipelineParams { .. }".into();
    assert_eq!(from_json(&v.to_string()).unwrap_err(), "field debug: not in hapsuit-run/2");
    v.as_object_mut().unwrap().remove("debug");
    v.as_object_mut().unwrap().remove("reflect");
    assert_eq!(from_json(&v.to_string()).unwrap_err(), "field reflect: missing");
}

/// `hapsuit-run/1`: the same fields and the `Debug` text; before force reflection no
/// `haptic_method` nor `reflect`; before the holding force `model_tau_s` instead of its
/// three settings.
#[test]
fn the_older_format_reads_with_what_it_lacks_as_the_defaults() {
    let p = defaults();
    let mut v: Value = serde_json::from_str(&to_json(&p, 1, "00", 0, 0)).unwrap();
    v["format"] = FORMAT_V1.into();
    v["debug"] = format!("{p:?}").into();
    let back = from_json(&v.to_string()).unwrap();
    assert_eq!(format!("{:?}", back.params), format!("{p:?}"));
    assert!(back.defaulted.is_empty());

    let r = v["reflect"].as_object_mut().unwrap();
    for key in ["hold_n", "let_go_m", "drift_recovery"] {
        r.remove(key);
    }
    r.insert("model_tau_s".into(), 0.05.into());
    let back = from_json(&v.to_string()).unwrap();
    assert_eq!(back.params.reflect, ReflectParams::default());
    assert_eq!(back.defaulted, ["reflect.hold_n", "reflect.let_go_m", "reflect.drift_recovery"]);
    v["reflect"].as_object_mut().unwrap().remove("model_tau_s");
    assert_eq!(from_json(&v.to_string()).unwrap_err(), "field reflect.hold_n: missing");

    v.as_object_mut().unwrap().remove("reflect");
    v.as_object_mut().unwrap().remove("haptic_method");
    let back = from_json(&v.to_string()).unwrap();
    assert_eq!((back.params.haptic_method, back.params.reflect), (CouplingMethod::Paper, ReflectParams::default()));
    assert_eq!(back.defaulted, ["haptic_method", "reflect"]);
}

/// A recording from before the live calibration's stillness was the core's rest detector (in
/// either format) holds `still_rad_s` alone: its rate limit is kept, the detector's other
/// thresholds are the defaults, and the replay says so.
#[test]
fn a_recording_without_the_stillness_detector_takes_its_defaults_with_its_rate_limit() {
    let mut p = defaults();
    p.calibration.still.gyr_max_rad_s = 0.12;
    p.calibration.still.min_s = 0.4;
    for format in [FORMAT, FORMAT_V1] {
        let mut v: Value = serde_json::from_str(&to_json(&p, 1, "00", 0, 0)).unwrap();
        v["format"] = format.into();
        assert_eq!(v["calibration"]["still_rad_s"], 0.12);
        v["calibration"].as_object_mut().unwrap().remove("still_detector");
        let back = from_json(&v.to_string()).unwrap();
        let still = LiveCalibrationParams::still_default();
        assert_eq!(back.params.calibration.still, RestParams { gyr_max_rad_s: 0.12, ..still }, "{format}");
        assert_eq!(back.defaulted, ["calibration.still_detector"], "{format}");
    }
}
