//! What the operator feels depends on the object: squeezing the pinch device closes the gripper on
//! it through the haptic coupling, and the force at the fingers rises with the object's stiffness
//! while the fingers come to rest near the object's width.

use hapsuit_core::haptics::{CouplingGains, DevicePort, FingerGripperMap, HapticParams, HapticRenderer};
use hapsuit_sim::gripper::{Contact, GripperParams, SimGripper};
use hapsuit_sim::objects::SimObject;
use hapsuit_sim::pinch::{PinchParams, SimPinch};
use hapsuit_sim::pinch_station::PinchStation;
use nalgebra::Vector3;

/// Squeezes toward 2 cm for 3 s on `object`; returns (force at the fingers, finger distance,
/// the object's width in finger distance).
fn squeeze(object: &SimObject) -> (f64, f64, f64) {
    let device = PinchParams::default();
    let port = DevicePort { damping_n_s_per_m: device.damping_n_s_per_m(), period_s: 0.001 };
    let gains = CouplingGains::new(2000.0, 0.3, 10.0, port).unwrap();
    let map = FingerGripperMap::DEFAULT;
    let mut station = PinchStation::new(SimPinch::new(device, 0.09), HapticRenderer::new(HapticParams::new(gains, 0.001, 0.2, map).unwrap()));
    station.device.intent_m = 0.02;
    let mut gripper = SimGripper::new(GripperParams::default());
    let contact = Contact { width_m: object.width_m, stiffness_n_per_m: object.stiffness_n_per_m };
    for _ in 0..3000 {
        let out = station.tick(gripper.opening_m, gripper.opening_rate_m_s);
        gripper.command(out.gripper_reference_m);
        gripper.step(0.001, Some(contact));
    }
    (station.last.unwrap().force_n, station.device.x_f_m, map.gripper_to_finger(object.width_m))
}

#[test]
fn force_rises_with_stiffness_and_fingers_rest_near_the_width() {
    let at = Vector3::zeros();
    let (bottle, ball, glass) = (SimObject::small_plastic_bottle(at), SimObject::tennis_ball(at), SimObject::glass(at));
    assert!(bottle.stiffness_n_per_m < ball.stiffness_n_per_m && ball.stiffness_n_per_m < glass.stiffness_n_per_m);
    let (f_bottle, _, _) = squeeze(&bottle);
    let (f_ball, x_ball, w_ball) = squeeze(&ball);
    let (f_glass, x_glass, w_glass) = squeeze(&glass);
    println!("force at the fingers: bottle {f_bottle:.2} N, ball {f_ball:.2} N, glass {f_glass:.2} N; fingers at {x_ball:.4} m (ball, width {w_ball:.4}), {x_glass:.4} m (glass, width {w_glass:.4})");
    assert!(f_bottle > 0.5 && f_bottle < f_ball && f_ball < f_glass, "bottle {f_bottle} ball {f_ball} glass {f_glass}");
    // Firm objects stop the fingers within 1 cm of their width (in finger distance).
    assert!((x_ball - w_ball).abs() < 0.01, "ball: fingers at {x_ball}, width {w_ball}");
    assert!((x_glass - w_glass).abs() < 0.01 && x_glass < w_glass, "glass: fingers at {x_glass}, width {w_glass}");
    // With nothing between the fingers there is (almost) nothing to feel.
    let air = SimObject::new("air", 0.0, 0.0, 1.0, at);
    let (f_air, x_air, _) = squeeze(&air);
    assert!(f_air.abs() < 0.2 && (x_air - 0.02).abs() < 0.002, "{f_air} {x_air}");
}
