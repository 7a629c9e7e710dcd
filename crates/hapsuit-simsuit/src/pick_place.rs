//! The pick-and-place task of the simulated operator: first the working hand goes to where the
//! robot's fingertip is at Baxter's neutral pose and holds there while the operator presses the
//! clutch (engaging there makes the clutch offset zero); then for each object of the scene the
//! hand goes above it, down to it, pinches (grasp), lifts, carries it to above its target, puts it
//! down, opens (release) and lifts; the other arm rests in the N-pose. The hand's places are the
//! scene's robot-space points taken back through the core's default mapping
//! ([`MappingParams::for_arm`]: fingertip = robot shoulder + scale · (hand − operator's shoulder),
//! clutch offset zero), so the robot's fingertip passes over the objects.

use hapsuit_core::arm::{ArmModel, Pose};
use hapsuit_core::mapping::MappingParams;
use nalgebra::Vector3;

use super::hand_ik::hand_ik;
use super::scene::Scene;
use hapsuit_sim::subject::motion::Waypoints;

/// Times of one object's steps [s].
const MOVE_S: f64 = 2.0;
const DESCEND_S: f64 = 1.0;
const PINCH_S: f64 = 0.6;
const CARRY_S: f64 = 2.5;
/// The hold at the neutral fingertip's place, and the clutch press within it [s].
const ENGAGE_HOLD_S: f64 = 1.5;
const CLUTCH_AFTER_S: f64 = 0.5;
/// Height of the approach points above the object's centre, robot space [m].
const ABOVE_M: f64 = 0.12;
/// The finger distance the operator holds open, and squeezes toward to grasp [m].
pub const FINGER_OPEN_M: f64 = 0.08;
pub const FINGER_SQUEEZE_M: f64 = 0.02;

/// The scripted task: joint waypoints per arm, the finger-distance intent per hand, and when
/// each object is grasped and released (stage time [s]).
#[derive(Debug, Clone)]
pub struct PickPlace {
    /// The working arm: 0 left, 1 right.
    pub work: usize,
    /// [left, right][joint].
    pub arms: [[Waypoints; 7]; 2],
    /// [left, right]: the distance each operator's pinch aims at [m].
    pub finger_intent: [Waypoints; 2],
    pub duration_s: f64,
    /// (object name, grasp time, release time) [s, stage time].
    pub grasps: Vec<(String, f64, f64)>,
    /// When the operator presses the clutch, holding the hand at the neutral fingertip's place
    /// (stage time [s]; pressed for `hapsuit_sim::subject::operator::CLUTCH_PRESS_S`).
    pub clutch_press_s: f64,
    /// The largest distance between a scripted hand point and the one the arm reaches [m].
    pub ik_error_m: f64,
}

impl PickPlace {
    /// The task for `scene`, with each arm mapped by `mapping` [left, right] and the working
    /// arm's fingertip at `neutral_tip_base_m` when the task starts; the stage begins with
    /// `blend_s` of blending in from the F-pose; every step takes `pace` times its scripted time.
    pub fn new(scene: &Scene, arms: [ArmModel; 2], mapping: [MappingParams; 2], neutral_tip_base_m: Vector3<f64>, blend_s: f64, pace: f64) -> PickPlace {
        let work = if scene.side == "left" { 0 } else { 1 };
        let rest = 1 - work;
        let f = Pose::F.joint_angles(arms[work].side);
        let mut t = blend_s;
        let mut points: Vec<(f64, [f64; 7])> = vec![(0.0, f), (t, f)];
        let mut fingers = vec![(0.0, FINGER_OPEN_M)];
        let mut grasps = Vec::new();
        let mut ik_error_m: f64 = 0.0;
        let m = mapping[work];
        // Robot-space point → the operator's hand point relative to the shoulder, torso frame.
        let hand_for = |p_base: Vector3<f64>| (p_base - m.shoulder_base_m) / m.scale;
        let mut go = |points: &mut Vec<(f64, [f64; 7])>, t: &mut f64, dur: f64, p_base: Vector3<f64>| {
            let guess = points.last().unwrap().1;
            let (q, err) = hand_ik(&arms[work], &hand_for(p_base), &guess);
            ik_error_m = ik_error_m.max(err * m.scale);
            *t += dur * pace;
            points.push((*t, q));
        };
        let up = Vector3::new(0.0, 0.0, ABOVE_M);
        go(&mut points, &mut t, MOVE_S, neutral_tip_base_m);
        let clutch_press_s = t + CLUTCH_AFTER_S;
        t += ENGAGE_HOLD_S;
        points.push((t, points.last().unwrap().1));
        for (i, object) in scene.objects.iter().enumerate() {
            let (start, target) = scene.centres_m(i);
            go(&mut points, &mut t, MOVE_S, start + up);
            go(&mut points, &mut t, DESCEND_S, start);
            fingers.push((t, FINGER_OPEN_M));
            t += PINCH_S * pace;
            fingers.push((t, FINGER_SQUEEZE_M));
            let grasp_t = t;
            points.push((t, points.last().unwrap().1));
            go(&mut points, &mut t, DESCEND_S, start + up);
            go(&mut points, &mut t, CARRY_S, target + up);
            go(&mut points, &mut t, DESCEND_S, target);
            fingers.push((t, FINGER_SQUEEZE_M));
            t += PINCH_S * pace;
            fingers.push((t, FINGER_OPEN_M));
            grasps.push((object.name.clone(), grasp_t, t));
            points.push((t, points.last().unwrap().1));
            go(&mut points, &mut t, DESCEND_S, target + up);
        }
        let duration_s = t + 1.0;
        let joint_waypoints = |pts: &[(f64, [f64; 7])]| -> [Waypoints; 7] {
            std::array::from_fn(|j| Waypoints { points: pts.iter().map(|(t, q)| (*t, q[j])).collect() })
        };
        let n = Pose::N.joint_angles(arms[rest].side);
        let rest_points = [(0.0, Pose::F.joint_angles(arms[rest].side)), (blend_s + MOVE_S, n)];
        let mut arms_w = [joint_waypoints(&rest_points), joint_waypoints(&rest_points)];
        arms_w[work] = joint_waypoints(&points);
        let mut finger_intent = [Waypoints { points: vec![(0.0, FINGER_OPEN_M)] }, Waypoints { points: vec![(0.0, FINGER_OPEN_M)] }];
        finger_intent[work] = Waypoints { points: fingers };
        PickPlace { work, arms: arms_w, finger_intent, duration_s, grasps, clutch_press_s, ik_error_m }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hapsuit_core::arm::Side;
    use hapsuit_core::robot::{baxter, forward_kinematics, ChainData};
    use hapsuit_sim::subject::operator::CLUTCH_PRESS_S;

    const URDF: &str = include_str!("../../../assets/robots/baxter/baxter.urdf");

    #[test]
    fn through_the_default_mapping_the_fingertip_passes_over_every_object_and_target() {
        let scene = Scene::from_toml(include_str!("../../../assets/scenes/pick_place.toml")).unwrap();
        let arms = Side::BOTH.map(|side| ArmModel { side, upperarm_length_m: 0.31, forearm_length_m: 0.25, hand_length_m: 0.19, shoulder_width_m: 0.38 });
        let mapping = [0, 1].map(|i| {
            let chain = baxter::arm_chain(URDF, baxter::SIDES[i], true).unwrap();
            MappingParams::for_arm(&chain, &arms[i], scene.table_z_m)
        });
        let chain = baxter::arm_chain(URDF, "right", true).unwrap();
        let mut data = ChainData::new(&chain);
        forward_kinematics(&chain, &mut data, &baxter::NEUTRAL_Q_RAD).unwrap();
        let neutral = data.tip_base.translation.vector;
        let task = PickPlace::new(&scene, arms, mapping, neutral, 1.5, 1.1);
        assert!(task.ik_error_m < 1e-3, "{}", task.ik_error_m);
        assert_eq!(task.grasps.len(), 3);
        let w = 1;
        let m = mapping[w];
        let q_at = |t: f64| -> [f64; 7] { std::array::from_fn(|j| task.arms[w][j].at(t)) };
        let tip = |t: f64| m.shoulder_base_m + arms[w].hand_point_torso_m(&q_at(t)) * m.scale;
        // Held at the neutral fingertip's place throughout the clutch press.
        for dt in [0.0, CLUTCH_PRESS_S] {
            assert!((tip(task.clutch_press_s + dt) - neutral).norm() < 1e-3);
        }
        for (i, (_, grasp_t, release_t)) in task.grasps.iter().enumerate() {
            let (start, target) = scene.centres_m(i);
            assert!((tip(*grasp_t) - start).norm() < 1e-3, "{i}: grasp at {:?}", tip(*grasp_t));
            assert!((tip(*release_t) - target).norm() < 1e-3, "{i}: release at {:?}", tip(*release_t));
            // The fingers squeeze while the object is carried and are open when it is let go.
            assert_eq!(task.finger_intent[w].at(0.5 * (grasp_t + release_t) ), FINGER_SQUEEZE_M);
            assert_eq!(task.finger_intent[w].at(*release_t), FINGER_OPEN_M);
        }
    }
}
