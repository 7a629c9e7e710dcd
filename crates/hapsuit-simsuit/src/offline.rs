//! Offline teleoperation (`hapsuit teleop SESSION --robot sim`): a processed session's arm poses,
//! resampled at the robot's ticks, drive the simulated Baxter through the live pipeline's own
//! teleoperation step ([`Teleop::tick`]: mapping, CLIK, dual-arm safety), and the session's finger
//! distances drive simulated pinch devices whose 1 kHz loop ([`PinchStation`]) commands the
//! grippers. The tick is the live pipeline's in the same order (`pipeline/live/tick.rs`: the
//! robot read, the engagement at the hands now, the step, the joint commands, the grippers, the
//! world advanced); what differs is the source of the hands (the session's rows, not the suit's
//! filters and calibration) and of the fingers (the operator's intended distances on a simulated
//! device rather than a haptic board's reports), and that both arms engage at the first tick.

use hapsuit_core::arm::{ArmModel, Side};
use hapsuit_core::mapping::hand_pose_torso;
use hapsuit_core::robot::RobotError;
use hapsuit_runtime::pipeline::teleop::Teleop;
use hapsuit_sim::pinch_station::PinchStation;
use hapsuit_sim::robot_world::SimBaxter;
use nalgebra::{Isometry3, Vector3};

/// The robot's control rate offline [Hz].
pub const RATE_HZ: f64 = 100.0;
/// Pinch-device loop periods per robot tick: 10, a 1 kHz loop.
pub const HAPTIC_TICKS_PER_TICK: usize = 10;
/// The damped CLIK's null-space pull toward mid-range, per iteration. Stronger than the core's
/// default: an operator's long session drifts the arm's self-motion toward joint limits, where
/// the solver otherwise makes detours (on a simulated circle session, right arm: 202 mm RMS at
/// 0.05, 42 mm at 0.5).
pub const POSTURE_GAIN: f64 = 0.5;

/// One operator arm's input at every tick: its wrist centre relative to the shoulder in the torso
/// frame [m] and its joint angles (SPEC q1..q7, unwrapped) [rad]; the finger distance the
/// operator intends [m] if the session has one for this side.
pub struct ArmInput {
    pub wrist_torso_m: Vec<[f64; 3]>,
    pub q_rad: Vec<[f64; 7]>,
    pub finger_intent_m: Option<Vec<f64>>,
}

/// What one robot arm did, per tick.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ArmLog {
    /// The mapped target's position in the base frame [m] (after the step).
    pub target_m: Vec<[f64; 3]>,
    /// The fingertip at the measured joints after the world advanced [m, base frame].
    pub tip_m: Vec<[f64; 3]>,
    /// The pinch device's force on the finger at the tick's last loop period [N] (empty without
    /// a finger track).
    pub finger_force_n: Vec<f64>,
    /// The gripper's reported force after the world advanced [N].
    pub grip_force_n: Vec<f64>,
    pub limit_hits: u64,
    pub bounded: u64,
    pub rate_limited: u64,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct OfflineRun {
    /// Left then right; None for an arm the session or the robot lacks.
    pub arms: [Option<ArmLog>; 2],
    pub safety_shortened: u64,
    /// Joint commands the simulated arms clamped to their limits.
    pub clamped_commands: u64,
}

/// Runs `ticks` robot ticks of period `dt_s` on `sim`: `arms[k]` the operator's arm of robot arm
/// k (left, right; None: that arm is not driven), `stations[k]` its pinch device (used when the
/// arm has a finger track), `human` the operator's lengths. Both arms are engaged at the first
/// tick's hands and measured joints; at the end the arms hold where they are.
/// `progress(done, total)` after each tick.
#[allow(clippy::too_many_arguments)]
pub fn run(
    sim: &mut SimBaxter,
    teleop: &mut Teleop,
    human: &ArmModel,
    arms: &[Option<ArmInput>; 2],
    stations: &mut [Option<PinchStation>; 2],
    ticks: usize,
    dt_s: f64,
    mut progress: impl FnMut(usize, usize),
) -> Result<OfflineRun, RobotError> {
    // Teleop's arm k is Side::BOTH[k]; the simulator's index of it.
    let sim_index: [Option<usize>; 2] = Side::BOTH.map(|s| sim.side_index(s.name()));
    let driven: Vec<(usize, usize, &ArmInput)> =
        (0..2).filter_map(|k| Some((k, sim_index[k]?, arms[k].as_ref()?))).collect();
    let mut out = OfflineRun::default();
    let mut logs: [ArmLog; 2] = Default::default();
    for tick in 0..ticks {
        let mut hands: [Option<Isometry3<f64>>; 2] = [None, None];
        for &(k, _, a) in &driven {
            hands[k] = Some(hand_pose_torso(human, &Vector3::from(a.wrist_torso_m[tick]), &a.q_rad[tick]));
        }
        if tick == 0 {
            for &(k, i, _) in &driven {
                let q = sim.sides[i].arm.q_rad.clone();
                teleop.engage(k, &hands[k].expect("a driven arm has a hand"), &q)?;
            }
        }
        teleop.tick(&hands, dt_s, || 0)?;
        out.safety_shortened = teleop.safety_shortened;
        for &(k, i, _) in &driven {
            let a = &teleop.arms[k];
            logs[k].target_m.push(a.target_base.map_or([f64::NAN; 3], |t| t.translation.vector.into()));
            // Offline nothing stops the simulated robot: a command is never refused.
            let clamped = sim.command_joints(i, &a.q_cmd_rad).expect("the offline robot is never stopped");
            out.clamped_commands += u64::from(clamped);
        }
        for &(k, i, a) in &driven {
            let (Some(intent), Some(station)) = (&a.finger_intent_m, stations[k].as_mut()) else { continue };
            station.device.intent_m = intent[tick];
            let g = &sim.sides[i].gripper;
            let (opening_m, rate_m_s) = (g.opening_m, g.opening_rate_m_s);
            let mut last = None;
            for _ in 0..HAPTIC_TICKS_PER_TICK {
                last = Some(station.tick(opening_m, rate_m_s));
            }
            let last = last.expect("at least one loop period per tick");
            sim.command_gripper(i, last.gripper_reference_m).expect("the offline robot is never stopped");
            logs[k].finger_force_n.push(last.force_n);
        }
        sim.step(dt_s);
        for &(k, i, _) in &driven {
            logs[k].tip_m.push(sim.fingertip(i).translation.vector.into());
            logs[k].grip_force_n.push(sim.sides[i].gripper.force_n);
        }
        progress(tick + 1, ticks);
    }
    // The session's data has stopped: the arms hold where they are.
    for side in &mut sim.sides {
        side.arm.hold();
    }
    for &(k, _, _) in &driven {
        let a = &teleop.arms[k];
        let mut log = std::mem::take(&mut logs[k]);
        (log.limit_hits, log.bounded, log.rate_limited) = (a.limit_hits, a.bounded, a.rate_limited);
        out.arms[k] = Some(log);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use hapsuit_core::haptics::{CouplingGains, DevicePort, FingerGripperMap, HapticParams, HapticRenderer};
    use hapsuit_sim::pinch::{PinchParams, SimPinch};
    use hapsuit_sim::robot_world::SimBaxterParams;

    const DT_S: f64 = 1.0 / RATE_HZ;
    /// A relaxed arm hanging forward: the SPEC angles q1..q7 [rad].
    const Q_HUMAN: [f64; 7] = [0.1, 0.0, 0.8, 0.5, 0.0, 0.0, 0.0];

    fn urdf() -> String {
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/baxter/baxter.urdf")).unwrap()
    }

    fn operator() -> ArmModel {
        ArmModel { side: Side::Left, upperarm_length_m: 0.30, forearm_length_m: 0.26, hand_length_m: 0.18, shoulder_width_m: 0.0 }
    }

    fn setup() -> (SimBaxter, Teleop) {
        let urdf = urdf();
        let sim = SimBaxter::new(&urdf, SimBaxterParams::default()).unwrap();
        let mut teleop = Teleop::baxter(&urdf, &[operator(), operator()], sim.params.table_z_m, DT_S).unwrap();
        for a in &mut teleop.arms {
            a.clik.posture_gain = POSTURE_GAIN;
        }
        (sim, teleop)
    }

    fn station(x_f0_m: f64) -> PinchStation {
        let device = PinchParams::default();
        let port = DevicePort { damping_n_s_per_m: device.damping_n_s_per_m(), period_s: 1e-3 };
        let g = CouplingGains::PAPER;
        let gains = CouplingGains::new(g.k_h_n_per_m, g.b_h_n_s_per_m, g.f_max_n.min(device.max_force_n()), port).unwrap();
        let map = FingerGripperMap::new(0.01, 0.09, 0.0, 0.1).unwrap();
        let params = HapticParams::new(gains, 1e-3, HapticParams::DEFAULT_RAMP_TIME_S, map).unwrap();
        PinchStation::new(SimPinch::new(device, x_f0_m), HapticRenderer::new(params))
    }

    /// The left arm only: the wrist at `wrist(t_s)`, the fingers at `finger(t_s)` if given.
    fn left_arm(ticks: usize, wrist: impl Fn(f64) -> [f64; 3], finger: Option<fn(f64) -> f64>) -> [Option<ArmInput>; 2] {
        let t = |k: usize| k as f64 * DT_S;
        let input = ArmInput {
            wrist_torso_m: (0..ticks).map(|k| wrist(t(k))).collect(),
            q_rad: vec![Q_HUMAN; ticks],
            finger_intent_m: finger.map(|f| (0..ticks).map(|k| f(t(k))).collect()),
        };
        [Some(input), None]
    }

    #[test]
    fn the_target_moves_by_scale_times_the_hand_and_the_tip_follows() {
        let (mut sim, mut teleop) = setup();
        let scale = teleop.arms[0].mapper.params.scale;
        // 4 cm forward and 2 cm up over the first second, then still for a second.
        let wrist = |t: f64| {
            let s = t.min(1.0);
            [0.05 + 0.04 * s, 0.1, -0.4 + 0.02 * s]
        };
        let arms = left_arm(200, wrist, None);
        let neutral_tip = sim.fingertip(sim.side_index("left").unwrap()).translation.vector;
        let run = run(&mut sim, &mut teleop, &operator(), &arms, &mut [None, None], 200, DT_S, |_, _| {}).unwrap();
        assert!(run.arms[1].is_none(), "the right arm has no input");
        let left = run.arms[0].as_ref().unwrap();
        assert_eq!((left.target_m.len(), left.tip_m.len(), left.grip_force_n.len()), (200, 200, 200));
        // Engaged at the first tick's hand on the measured fingertip: that tick's target is it.
        let first = Vector3::from(left.target_m[0]);
        assert!((first - neutral_tip).norm() < 1e-9, "{first} vs {neutral_tip}");
        let moved = Vector3::from(left.target_m[199]) - first;
        assert!((moved - scale * Vector3::new(0.04, 0.0, 0.02)).norm() < 1e-9, "{moved} at scale {scale}");
        assert_eq!((left.bounded, left.rate_limited, run.safety_shortened, run.clamped_commands), (0, 0, 0, 0));
        // The tip starts by the target (the first step's posture pull moves it by millimetres) and
        // follows it: a second after the hand stopped it has made the target's move to within the
        // damped CLIK's residual (a command not sent, or sent before the step, fails this).
        let err = |k: usize| (Vector3::from(left.tip_m[k]) - Vector3::from(left.target_m[k])).norm();
        let tip_moved = Vector3::from(left.tip_m[199]) - Vector3::from(left.tip_m[0]);
        assert!(err(0) < 5e-3 && (tip_moved - moved).norm() < 0.2 * moved.norm(), "{} {tip_moved} {moved}", err(0));
        // No finger track: no pinch device, the gripper stays open.
        assert!(left.finger_force_n.is_empty());
        let i = sim.side_index("left").unwrap();
        assert_eq!(sim.sides[i].gripper.opening_m, sim.params.gripper.max_opening_m);
        // The session over, the arm holds where it is.
        assert_eq!(sim.sides[i].arm.q_cmd_rad, sim.sides[i].arm.q_rad);
    }

    #[test]
    fn a_still_hand_keeps_the_papers_clik_at_the_measured_joints() {
        // Eq. (18) at zero pose error takes a zero step: the command stays the joints engaged at.
        let (mut sim, mut teleop) = setup();
        for a in &mut teleop.arms {
            a.method = hapsuit_runtime::pipeline::teleop::ClikMethod::Paper;
        }
        let i = sim.side_index("left").unwrap();
        let q0 = sim.sides[i].arm.q_rad.clone();
        let arms = left_arm(20, |_| [0.05, 0.1, -0.4], None);
        let run = run(&mut sim, &mut teleop, &operator(), &arms, &mut [None, None], 20, DT_S, |_, _| {}).unwrap();
        let left = run.arms[0].as_ref().unwrap();
        let dq = teleop.arms[0].q_cmd_rad.iter().zip(&q0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(dq < 1e-9, "{dq}");
        assert!(left.target_m.iter().all(|t| (Vector3::from(*t) - Vector3::from(left.target_m[0])).norm() < 1e-12));
        assert_eq!(left.limit_hits, 0);
    }

    #[test]
    fn the_gripper_follows_the_operators_fingers_through_the_pinch_device() {
        let (mut sim, mut teleop) = setup();
        // The fingers close from 9 cm to 3 cm over the first half second.
        let finger: fn(f64) -> f64 = |t| 0.09 - 0.06 * (t / 0.5).min(1.0);
        let arms = left_arm(150, |_| [0.05, 0.1, -0.4], Some(finger));
        let mut stations = [Some(station(0.09)), None];
        let run = run(&mut sim, &mut teleop, &operator(), &arms, &mut stations, 150, DT_S, |_, _| {}).unwrap();
        let left = run.arms[0].as_ref().unwrap();
        assert_eq!(left.finger_force_n.len(), 150);
        // 3 cm of finger maps to 2.5 cm of gripper (0.01..0.09 m onto 0..0.1 m); closing on
        // nothing, the finger feels little.
        let i = sim.side_index("left").unwrap();
        let opening = sim.sides[i].gripper.opening_m;
        assert!((opening - 0.025).abs() < 2e-3, "{opening}");
        let (finger_end, grip_max) = (left.finger_force_n[149], left.grip_force_n.iter().fold(0.0f64, |m, f| m.max(f.abs())));
        assert!(finger_end.abs() < 0.5 && grip_max < 1.0 && sim.sides[i].gripper.contact_force_n == 0.0, "{finger_end} {grip_max}");
        assert!(stations[0].as_ref().unwrap().device.x_f_m < 0.04, "the pinch device's finger closed");
    }
}
