//! What the simulated operator sees of the robot, as a person watching it (spec/sim-suit.md,
//! "Sight"): the working arm's joints and the objects, handed over by whoever shows it the robot
//! (`hapsuit demo`, the fault matrix: a line of JSON on the simulated suit's standard input), and
//! what the operator makes of it after a hold: the moment of its task whose robot it sees — the
//! scripted fingertip nearest to the gripper it sees, in the part of the task the objects say it
//! is in (an object held: between its grasp and release, the pinch kept closed; else the first
//! object not on its target: before its pinch, so it is grasped again if it is still at its start
//! place; the whole task if the robot is nowhere near that part of it).

use std::sync::{Arc, Mutex};

use hapsuit_core::arm::ArmModel;
use hapsuit_core::mapping::MappingParams;
use hapsuit_core::robot::{forward_kinematics, ChainData, ChainModel};
use hapsuit_sim::subject::motion::Waypoints;
use nalgebra::Vector3;
use serde::Deserialize;

use super::pick_place::{PickPlace, FINGER_OPEN_M};

/// The scripted fingertip is tabulated every this much task time [s] (at the task's hand speeds,
/// ≤ 0.3 m/s, a step of 6 mm at most).
const STEP_S: f64 = 0.02;
/// An object whose centre is within this of its target, and not held, is seen as placed [m] (the
/// paper's 5 cm).
const PLACED_M: f64 = 0.05;
/// The part of the task the objects show is where the robot is only if its fingertip passes
/// within this of the gripper seen [m]; if not (an object missed before, not held, the robot gone
/// on without it), the nearest moment of the whole task is taken: going back from far away would
/// keep the distance as the clutch's offset for the rest of the task.
const NEAR_M: f64 = 0.05;
/// Fingers within this of the task's open distance are open [m].
const OPEN_TOL_M: f64 = 1e-3;

/// One object as seen.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeenObject {
    pub name: String,
    /// Its centre, robot base frame [m].
    pub position_m: [f64; 3],
    /// The arm holding it ("left", "right"), if any.
    pub held_by: Option<String>,
}

/// The robot as seen at one instant.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotView {
    /// Each arm's joints (left, right), when the robot shows them [rad].
    pub q_rad: [Option<[f64; 7]>; 2],
    pub objects: Vec<SeenObject>,
}

/// The newest view, handed over from another thread (the reader of the suit's standard input).
#[derive(Debug, Clone, Default)]
pub struct Window(Arc<Mutex<Option<RobotView>>>);

impl Window {
    pub fn show(&self, view: RobotView) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = Some(view);
    }

    /// The view shown since the last take, if any.
    pub fn take(&self) -> Option<RobotView> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).take()
    }
}

/// How the operator reads a view against its task.
#[derive(Debug, Clone)]
pub struct TaskSight {
    /// The working arm: 0 left, 1 right.
    work: usize,
    chain: ChainModel,
    /// (task time [s], scripted fingertip through the default mapping, robot base frame [m]).
    tip_m: Vec<(f64, Vector3<f64>)>,
    fingers: Waypoints,
    /// Per object in the task's order: (name, target centre [m], grasp, release [s, task time]).
    objects: Vec<(String, Vector3<f64>, f64, f64)>,
    /// When the hand is at the engaging place, before any object [s, task time].
    clutch_press_s: f64,
    duration_s: f64,
}

impl TaskSight {
    /// For `task`, done with `arm` through `mapping` (the working arm's), the robot's working arm
    /// `chain` (to the fingertip), the objects' targets `targets_m` (the task's order).
    pub fn new(task: &PickPlace, arm: &ArmModel, mapping: &MappingParams, chain: ChainModel, targets_m: &[Vector3<f64>]) -> TaskSight {
        let joints = &task.arms[task.work];
        let n = (task.duration_s / STEP_S).ceil() as usize;
        let tip_m = (0..=n)
            .map(|i| {
                let u = (i as f64 * STEP_S).min(task.duration_s);
                let q: [f64; 7] = std::array::from_fn(|j| joints[j].at(u));
                // The default mapping (MappingParams::for_arm, clutch offset zero): fingertip =
                // robot shoulder + scale · hand point.
                (u, mapping.shoulder_base_m + mapping.scale * arm.hand_point_torso_m(&q))
            })
            .collect();
        let objects = task.grasps.iter().zip(targets_m).map(|((name, g, r), t)| (name.clone(), *t, *g, *r)).collect();
        TaskSight { work: task.work, chain, tip_m, fingers: task.finger_intent[task.work].clone(), objects, clutch_press_s: task.clutch_press_s, duration_s: task.duration_s }
    }

    /// The robot's fingertip in `view`, robot base frame [m].
    fn seen_tip_m(&self, view: &RobotView) -> Option<Vector3<f64>> {
        let q = view.q_rad[self.work]?;
        let mut data = ChainData::new(&self.chain);
        forward_kinematics(&self.chain, &mut data, &q).ok()?;
        Some(data.tip_base.translation.vector)
    }

    /// The task time whose robot `view` shows, or None if it shows no working arm.
    pub fn task_u_s(&self, view: &RobotView) -> Option<f64> {
        Some(self.task_u_at(&self.seen_tip_m(view)?, &view.objects))
    }

    /// The task time whose scripted fingertip is nearest `tip` (robot base frame [m]) in the
    /// part of the task that `objects` show.
    fn task_u_at(&self, tip: &Vector3<f64>, objects: &[SeenObject]) -> f64 {
        let side = if self.work == 0 { "left" } else { "right" };
        let seen = |name: &str| objects.iter().find(|o| o.name == name);
        let held = |name: &str| seen(name).is_some_and(|o| o.held_by.as_deref() == Some(side));
        // Holding an object: between its grasp and release. Else at the first object not yet
        // seen on its target: before its pinch. Else after the last release.
        let mut from_s = self.clutch_press_s;
        let mut window = (from_s, self.duration_s, false);
        if let Some((_, _, grasp_s, release_s)) = self.objects.iter().find(|o| held(&o.0)) {
            window = (*grasp_s, *release_s, false);
        } else {
            for (name, target, grasp_s, release_s) in &self.objects {
                let placed = seen(name).is_some_and(|o| (Vector3::from(o.position_m).xy() - target.xy()).norm() <= PLACED_M);
                if !placed {
                    window = (from_s, *grasp_s, true);
                    break;
                }
                from_s = *release_s;
                window = (from_s, self.duration_s, false);
            }
        }
        let (lo, hi, open) = window;
        match self.nearest(tip, |u| u >= lo - 1e-9 && u <= hi + 1e-9 && !(open && self.fingers.at(u) < FINGER_OPEN_M - OPEN_TOL_M)) {
            Some((u, d)) if d <= NEAR_M => u,
            _ => self.nearest(tip, |_| true).map_or(lo, |(u, _)| u),
        }
    }

    /// The moment, among those `take` keeps, whose scripted fingertip is nearest `tip`, and how
    /// near [s, m]; the earliest of equally near ones (a hold at one place is taken from its start).
    fn nearest(&self, tip: &Vector3<f64>, take: impl Fn(f64) -> bool) -> Option<(f64, f64)> {
        let mut best: Option<(f64, f64)> = None;
        for (u, p) in &self.tip_m {
            let d = (p - *tip).norm();
            if take(*u) && best.is_none_or(|(_, bd)| d < bd - 1e-4) {
                best = Some((*u, d));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::scene::Scene;
    use crate::world::{World, WorldConfig};
    use hapsuit_sim::imu::mpu9250::ErrorModel;

    #[test]
    fn it_sees_where_its_task_is_keeps_a_held_object_pinched_and_grasps_a_missed_one_again() {
        let config = WorldConfig {
            seed: 3,
            scene: Scene::from_toml(include_str!("../../../assets/scenes/pick_place.toml")).unwrap(),
            urdf_text: include_str!("../../../assets/robots/baxter/baxter.urdf").to_string(),
            errors: ErrorModel::by_name("paper").unwrap(),
            clock_offset_max_ms: 0.0,
            drift_max_ppm: 0.0,
        };
        let world = World::new(&config).unwrap();
        let sight = &world.sight;
        let names: Vec<String> = sight.objects.iter().map(|o| o.0.clone()).collect();
        let at_start = |held: Option<usize>, placed: usize| -> Vec<SeenObject> {
            (0..names.len())
                .map(|i| {
                    let (start, target) = config.scene.centres_m(i);
                    let p = if i < placed { target } else { start };
                    SeenObject { name: names[i].clone(), position_m: p.into(), held_by: (held == Some(i)).then(|| "right".to_string()) }
                })
                .collect()
        };
        for (k, (_, _, grasp_s, release_s)) in sight.objects.iter().enumerate() {
            // Through the object's pick: seen carrying it, the moment found is in its carry (the
            // pinch closed); seen at the place of its pinch but not holding it, before the pinch.
            for u in [grasp_s + 0.01, 0.5 * (grasp_s + release_s), release_s - 0.01] {
                let tip = sight.tip_m.iter().min_by(|a, b| (a.0 - u).abs().total_cmp(&(b.0 - u).abs())).unwrap().1;
                let seen = sight.task_u_at(&tip, &at_start(Some(k), k));
                assert!(seen >= *grasp_s - 1e-9 && seen <= *release_s + 1e-9, "{k}: at {u}, seen {seen}");
                let there = sight.tip_m.iter().find(|(v, _)| (v - seen).abs() < 1e-9).unwrap().1;
                assert!((there - tip).norm() < 0.005, "{k}: at {u}, seen {seen}: {} m off", (there - tip).norm());
                assert!(sight.fingers.at(seen) < FINGER_OPEN_M - OPEN_TOL_M, "{k}: the pinch stays closed");
            }
            let tip = sight.tip_m.iter().min_by(|a, b| (a.0 - grasp_s).abs().total_cmp(&(b.0 - grasp_s).abs())).unwrap().1;
            let again = sight.task_u_at(&tip, &at_start(None, k));
            assert!(again < *grasp_s && sight.fingers.at(again) >= FINGER_OPEN_M - OPEN_TOL_M, "{k}: {again}, grasp at {grasp_s}");
            assert!((sight.tip_m.iter().find(|(v, _)| (v - again).abs() < 1e-9).unwrap().1 - tip).norm() < 0.005, "{k}: down at the object");
            // Gone on to carry the next object without this one: where it is, not back to it.
            if let Some((_, _, next_grasp, next_release)) = sight.objects.get(k + 1) {
                let u = 0.5 * (next_grasp + next_release);
                let tip = sight.tip_m.iter().min_by(|a, b| (a.0 - u).abs().total_cmp(&(b.0 - u).abs())).unwrap().1;
                let seen = sight.task_u_at(&tip, &at_start(Some(k + 1), k));
                assert!((seen - u).abs() < 0.05, "{k}: carrying the next at {u}, seen {seen}");
                let seen = sight.task_u_at(&tip, &at_start(None, k));
                let there = sight.tip_m.iter().find(|(v, _)| (v - seen).abs() < 1e-9).unwrap().1;
                // Not sent back to the missed one from far away: the clutch keeps at most NEAR_M.
                assert!((there - tip).norm() <= NEAR_M, "{k}: missed, the robot elsewhere: seen {seen}");
            }
        }
    }

    #[test]
    fn a_view_parses_from_the_line_the_harness_writes() {
        let line = r#"{"q_rad": [null, [0, -0.55, 0, 0.75, 0, 1.26, 0]], "objects": [{"name": "bottle", "position_m": [0.7, -0.2, -0.1], "held_by": "right"}]}"#;
        let v: RobotView = serde_json::from_str(line).unwrap();
        assert_eq!(v.q_rad[0], None);
        assert_eq!(v.objects[0].held_by.as_deref(), Some("right"));
        assert!(serde_json::from_str::<RobotView>(r#"{"q_rad": [null, null], "objects": [], "extra": 1}"#).is_err());
    }
}
