use super::*;
use crate::subject::scenario::Scenario;

fn operator(seed: u64) -> Operator {
    let mut rng = XorShiftRng::seed_from_u64(seed);
    let traits = Traits::random(&mut rng);
    let motion = ArmsAndTrunk::task(&mut rng, Scenario::Reach, 0.0, Vector3::zeros(), 10.0);
    Operator::new(&mut rng, traits, Task { motion, clutch_press_s: 1.0, duration_s: 10.0, arms: [false, true] })
}

fn run(op: &mut Operator, from_s: f64, to_s: f64, ask: Option<Ask>) {
    let mut t = from_s;
    if let Some(a) = ask {
        op.hear(t, a);
    }
    while t < to_s {
        op.step(t);
        t += 0.001;
    }
}

#[test]
fn it_reacts_after_a_reaction_time_and_holds_the_pose_imperfectly() {
    for seed in 0..10 {
        let mut op = operator(seed);
        let (lo, hi) = op.traits.reaction_s;
        assert!(0.25 <= lo && lo < hi && hi <= 1.0, "{:?}", op.traits);
        let before = op.at(0.0);
        run(&mut op, 0.0, 3.0, Some(Ask::WarmUp));
        // Standing still first (SPEC.md's still phase), then warming up.
        assert_eq!(op.at(STILL_FIRST_S), before, "seed {seed}");
        run(&mut op, 3.0, 5.0, None);
        assert_ne!(op.at(4.5), before, "seed {seed}");
        // Nothing moves before the reaction time, everything moves after.
        run(&mut op, 5.0, 5.0 + lo - 0.02, Some(Ask::Pose(Pose::T, 1)));
        let mid = op.at(5.0 + lo - 0.02);
        run(&mut op, 5.0 + lo - 0.02, 10.0, None);
        assert_ne!(op.at(5.0 + hi + 0.5), mid, "seed {seed}");
        let q = op.at(10.0).q_left_rad;
        let t_pose = Pose::T.joint_angles(Side::Left);
        let off = q.iter().zip(&t_pose).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // Within the pose error and sway (and any shift done by then), never exact.
        assert!(off > 1e-5 && off < 2f64.to_radians(), "seed {seed}: {off}");
    }
}

/// Calibrated (the F-pose held), pressed, told it teleoperates: at 12 s in its task.
fn teleoperating(seed: u64) -> Operator {
    let mut op = operator(seed);
    run(&mut op, 0.0, 8.0, Some(Ask::Pose(Pose::F, 1)));
    run(&mut op, 8.0, 11.0, Some(Ask::PressClutch([false, true])));
    run(&mut op, 11.0, 12.0, Some(Ask::Teleoperate));
    assert_eq!(op.presses.len(), 1);
    op
}

#[test]
fn after_a_hold_it_takes_the_task_up_where_it_sees_the_robot_not_where_it_remembers_it() {
    for seed in 0..5 {
        let mut op = teleoperating(seed);
        let u_then = op.task_time_s(12.0).expect("in its task");
        // The hold is shown late (the prompt lost and sent again): the robot stopped 0.5 s
        // of task before, and that is where the operator, looking, sees it.
        let u_seen = u_then - 0.5;
        op.hear(12.0, Ask::Wait);
        op.see(12.05, u_seen);
        run(&mut op, 12.0, 12.6, None);
        // Waiting for the press, then pressing, back at the moment it saw.
        op.hear(12.6, Ask::PressClutch([false, true]));
        let mut t = 12.6;
        while op.presses.len() < 2 && t < 16.0 {
            op.step(t);
            t += 0.001;
        }
        assert_eq!(op.presses.len(), 2, "seed {seed}: {:?}", op.presses);
        let press = op.presses[1].0;
        let u_at_press = op.task_time_s(press).expect("waiting in its task");
        assert!((u_at_press - u_seen).abs() < 1e-9, "seed {seed}: at {u_at_press}, saw {u_seen} (remembered {})", u_then - HOLD_SHOWN_AFTER_S);
        let heading = op.held.unwrap().1;
        let there = op.task.motion.clone().placed(heading, op.p0_m).at(u_seen);
        assert_eq!(op.at(press).q_right_rad, there.q_right_rad, "seed {seed}: the hand where the robot is");
        // Seen (the prompt says it teleoperates), then on from there.
        run(&mut op, t, t + 0.3, None);
        run(&mut op, t + 0.3, t + 2.0, Some(Ask::Teleoperate));
        let u = op.task_time_s(t + 2.0).unwrap();
        assert!(u > u_seen && u < u_seen + 2.0, "seed {seed}: {u}, saw {u_seen}, pressed at {press}");
    }
}

#[test]
fn the_fingers_follow_the_task_at_every_instant_through_a_hold_and_its_resume() {
    // A hold while pinching: the task's time (what the fingers aim by) is defined at every
    // millisecond from before the hold to after the resume, and never jumps back more than
    // to where the operator saw the robot.
    for seed in 0..5 {
        let mut op = teleoperating(seed);
        let u_then = op.task_time_s(12.0).expect("in its task");
        op.hear(12.0, Ask::Wait);
        op.see(12.05, u_then - 0.2);
        let mut t: f64 = 12.0;
        let mut prev = u_then;
        while t < 17.0 {
            if (t - 12.6).abs() < 5e-4 {
                op.hear(t, Ask::PressClutch([false, true]));
            }
            if op.presses.len() == 2 && !matches!(op.heard, Ask::Teleoperate) && t > op.presses[1].0 + 0.3 {
                op.hear(t, Ask::Teleoperate);
            }
            op.step(t);
            // Sampled after the step, as the suit's loop samples the fingers.
            let u = op.task_time_s(t).unwrap_or_else(|| panic!("seed {seed}: no task time at {t:.3} s"));
            assert!(u >= prev - 1e-9 || (u - (u_then - 0.2)).abs() < 1e-9, "seed {seed}: {prev} -> {u} at {t:.3} s");
            prev = u;
            t += 0.001;
        }
        assert_eq!(op.presses.len(), 2, "seed {seed}");
        assert!(prev > u_then, "seed {seed}: went on ({prev})");
    }
}

#[test]
fn a_look_before_the_hold_was_shown_is_not_where_the_robot_stopped() {
    let mut op = teleoperating(2);
    let u_then = op.task_time_s(12.0).unwrap();
    op.see(11.9, u_then - 2.0);
    run(&mut op, 12.0, 13.5, Some(Ask::Wait));
    let u = op.task_time_s(13.5).expect("waiting in its task");
    assert!((u - (u_then - HOLD_SHOWN_AFTER_S)).abs() < 1e-9, "{u} {u_then}");
}

#[test]
fn a_hold_before_the_first_press_leaves_the_planned_press_at_the_start_place() {
    let mut op = operator(3);
    run(&mut op, 0.0, 4.0, Some(Ask::Pose(Pose::F, 1)));
    run(&mut op, 4.0, 4.0, Some(Ask::PressClutch([true, true])));
    let mut t = 4.0;
    while op.task_start_s.is_none() {
        op.step(t);
        t += 0.001;
    }
    let start = op.task_start_s.unwrap();
    // The data goes stale on the way to the start place, and comes back: wait, then the
    // clutch asked again, all before the planned press.
    run(&mut op, t, start + 0.3, Some(Ask::Wait));
    run(&mut op, start + 0.3, start + 3.0, Some(Ask::PressClutch([false, true])));
    assert_eq!(op.presses.len(), 1, "{:?}", op.presses);
    assert!((op.presses[0].0 - start - 1.0).abs() < 0.002, "{:?}", op.presses);
}

#[test]
fn the_task_starts_on_the_clutch_prompt_and_a_hold_is_recovered_by_pressing_again() {
    let mut op = operator(3);
    run(&mut op, 0.0, 4.0, Some(Ask::Pose(Pose::F, 1)));
    // Asked for both arms' clutches, it presses only its own arm's.
    run(&mut op, 4.0, 7.0, Some(Ask::PressClutch([true, true])));
    let start = op.task_start_s.expect("the task started");
    assert!(start > 4.0 && start < 5.1, "{start}");
    assert_eq!(op.presses.len(), 1);
    assert!((op.presses[0].0 - start - 1.0).abs() < 0.002);
    // The other arm waiting for its clutch is not this operator's: the task goes on.
    run(&mut op, 7.0, 8.0, Some(Ask::PressClutch([true, false])));
    assert_eq!(op.presses.len(), 1, "{:?}", op.presses);
    // The robot holds (stale data), then waits for the clutch: the operator goes back and presses.
    run(&mut op, 8.0, 8.5, Some(Ask::Wait));
    run(&mut op, 8.5, 12.0, Some(Ask::PressClutch([false, true])));
    assert_eq!(op.presses.len(), 2, "{:?}", op.presses);
    // Still asked a second after the press (the press was lost): pressed once more.
    run(&mut op, 12.0, 14.5, None);
    assert_eq!(op.presses.len(), 3, "{:?}", op.presses);
    run(&mut op, 14.5, 30.0, Some(Ask::Teleoperate));
    assert_eq!(op.presses.len(), 3, "seen: no more presses");
    assert!(op.finished());
    let first = op.presses[0].0;
    assert!(op.clutch_down(Side::Right, first + 0.1) && !op.clutch_down(Side::Right, first + CLUTCH_PRESS_S + 0.01));
    // Only the arm asked for: the other arm's clutch is never pressed.
    assert!(op.presses.iter().all(|(_, sides)| *sides == [false, true]) && !op.clutch_down(Side::Left, first + 0.1));
}
