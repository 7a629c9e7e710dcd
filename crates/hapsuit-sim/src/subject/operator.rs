//! The simulated operator as a person, not a script: it does what the pipeline asks of it
//! ([`Ask`], from the pipeline's prompts), after a human reaction time, imperfectly.
//! - Told to warm up, it turns every segment round (arm circles, wrist turns, turning round),
//!   round after round until told otherwise.
//! - Asked for a pose, it moves into it (minimum-jerk, at its own speed) and holds it a few
//!   degrees off, swaying; sometimes it shifts during the hold and comes back.
//! - Told to press the clutch, it starts its task: moves to where the task begins and presses
//!   the clutch of each arm the prompt names (each arm has its own); if the robot then holds (its
//!   data went stale, an emergency stop) it looks at the robot ([`Operator::see`]: the moment of
//!   its task whose robot it sees, its gripper and the objects), goes back to there, waits,
//!   presses the clutch again when asked and goes on from there; a press the pipeline did not
//!   see (the prompt still asks for it) is pressed again. Shown no robot (nobody hands it a view)
//!   it goes back to where it remembers the robot stopped.
//!
//! Its motion is an open [`Timeline`] it extends as it decides, each new stage beginning a little
//! after the decision ([`LEAD_S`]), so the body at any instant already sampled never changes.

use std::f64::consts::TAU;

use hapsuit_core::arm::model::Pose;
use hapsuit_core::arm::segment::Side;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_xorshift::XorShiftRng;

use super::body::BodyState;
use super::protocol::{pose_state, Motion, Timeline};
use super::scenario::ArmsAndTrunk;

/// A new stage begins this long after the decision [s] (longer than the IMU signals' central
/// differences look ahead, 1 ms).
pub const LEAD_S: f64 = 0.01;
/// How long a clutch press lasts [s].
pub const CLUTCH_PRESS_S: f64 = 0.3;
/// Standing still from the start at least this long before doing anything asked [s] (SPEC.md:
/// still ≥ 2 s).
const STILL_FIRST_S: f64 = 3.0;
/// A hold is shown this long after the robot's arm stopped following [s]: stale data is seen
/// after the pipeline's 100 ms, within a 10 ms tick, and the prompt takes a network's delay. Only
/// the memory of an operator shown no robot: a prompt delayed by loss comes later.
const HOLD_SHOWN_AFTER_S: f64 = 0.12;
/// One warm-up round [s].
const WARM_UP_ROUND_S: f64 = 22.0;

/// What the pipeline asks (the prompts of spec/protocol.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ask {
    Idle,
    WarmUp,
    /// A pose, and which attempt at it.
    Pose(Pose, u32),
    /// Press the clutch of these arms (left, right).
    PressClutch([bool; 2]),
    Teleoperate,
    Wait,
}

/// How this person behaves, drawn per seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Traits {
    /// Reaction time to a new prompt, drawn per prompt uniformly in this range [s].
    pub reaction_s: (f64, f64),
    /// Time to move into a pose [s].
    pub move_s: f64,
    /// Each joint of a held pose is off by up to this much (drawn per pose) [rad].
    pub pose_error_rad: f64,
    /// Slow sway while holding, per joint [rad].
    pub sway_rad: f64,
    /// The chance of shifting once during a pose.
    pub fidget_p: f64,
}

impl Traits {
    /// A random person: reacting in 0.25–1 s, moving into a pose in 1–2.2 s, holding it within
    /// 0.2–0.7° per joint (a degree or two over the arm: more, and the task, which this operator
    /// does without looking at the robot, misses the objects), swaying 0.1–0.3°, shifting during
    /// one pose in five to one in two.
    pub fn random<R: rand::Rng>(rng: &mut R) -> Traits {
        let quick = rng.random_range(0.25..0.5);
        Traits {
            reaction_s: (quick, quick + rng.random_range(0.2..0.5)),
            move_s: rng.random_range(1.0..2.2),
            pose_error_rad: rng.random_range(0.2_f64..0.7).to_radians(),
            sway_rad: rng.random_range(0.1_f64..0.3).to_radians(),
            fidget_p: rng.random_range(0.2..0.5),
        }
    }
}

/// The task the operator does once calibrated: a motion in task time (placed where the operator
/// stands when it starts), when in it the clutch is pressed, and how long it lasts [s]; the arms
/// it teleoperates (left, right): it presses only their clutches.
#[derive(Debug, Clone)]
pub struct Task {
    pub motion: ArmsAndTrunk,
    pub clutch_press_s: f64,
    pub duration_s: f64,
    pub arms: [bool; 2],
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    Standing,
    WarmingUp { round_end_s: f64, heading_rad: f64 },
    Posing(Pose),
    /// The task runs: task time u = t − start_s + u0_s.
    Tasking { start_s: f64, u0_s: f64 },
    /// The robot stopped following at task time `u_s`: the hand waits there.
    Recovering { u_s: f64 },
    Finished,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Plan {
    /// Act on what was heard.
    React(Ask),
    /// Shift during a pose hold, and come back.
    Fidget(Pose),
    Unfidget(Pose),
    Press,
    /// Go on with the task from task time u.
    Resume(f64),
}

/// The operator.
#[derive(Debug, Clone)]
pub struct Operator {
    pub traits: Traits,
    pub timeline: Timeline,
    task: Task,
    state: State,
    heard: Ask,
    plans: Vec<(f64, Plan)>,
    p0_m: Vector3<f64>,
    /// The pose held now (joints, heading), for the shift and the return.
    held: Option<([[f64; 7]; 2], f64)>,
    /// Each clutch press: when [s], and the arms' clutches pressed (left, right).
    pub presses: Vec<(f64, [bool; 2])>,
    /// When the task began [s].
    pub task_start_s: Option<f64>,
    /// Each wait in the task: its stage's start, and the task time the hand waits at [s].
    task_holds: Vec<(f64, f64)>,
    /// Task time when the robot was last seen to stop following [s].
    stopped_u_s: Option<f64>,
    /// Task time of the newest press [s]: where the robot engaged, if it saw the press.
    press_u_s: f64,
    /// Told it teleoperates since its last press, and not told since that the robot holds.
    following: bool,
    /// When a hold mid-task was shown [s].
    hold_shown_s: Option<f64>,
    /// The newest look at the robot: when [s], and the task time whose robot it showed [s].
    seen: Option<(f64, f64)>,
    rng: XorShiftRng,
}

impl Operator {
    /// A person standing in the N-pose at a random heading and place, who will do `task`.
    pub fn new<R: rand::Rng>(rng: &mut R, traits: Traits, task: Task) -> Operator {
        let psi0: f64 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let p0_m = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(1.35..1.5));
        let timeline = Timeline::open("still", pose_state(Pose::N, psi0, p0_m), psi0);
        let rng = XorShiftRng::seed_from_u64(rng.random());
        Operator { traits, timeline, task, state: State::Standing, heard: Ask::Idle, plans: vec![], p0_m, held: None, presses: vec![], task_start_s: None, task_holds: vec![], stopped_u_s: None, press_u_s: 0.0, following: false, hold_shown_s: None, seen: None, rng }
    }

    fn reaction_s(&mut self) -> f64 {
        let (a, b) = self.traits.reaction_s;
        self.rng.random_range(a..=b)
    }

    /// Task time at `t_s` while the task runs (or waits at a place in it).
    fn task_u(&self, t_s: f64) -> Option<f64> {
        match self.state {
            State::Tasking { start_s, u0_s } => Some((t_s - start_s + u0_s).max(u0_s)),
            State::Recovering { u_s } => Some(u_s),
            _ => None,
        }
    }

    /// Task time at `t_s` as the body shows it (for the fingers: they follow the same task).
    pub fn task_time_s(&self, t_s: f64) -> Option<f64> {
        let (motion, start) = self.timeline.motion_at(t_s);
        match motion {
            Motion::Moving { offset_s, .. } if self.task_start_s.is_some_and(|s| start >= s - 1e-9) => Some(t_s - start + offset_s),
            // A wait in the task: its task time, by the stage's start, not by the state now (the
            // state goes on to the next stage LEAD_S before the body does: the fingers would open
            // in between, and a held object would fall).
            Motion::Hold(_) => self.task_holds.iter().rev().find(|(s, _)| (s - start).abs() < 1e-9).map(|(_, u)| *u),
            _ => None,
        }
    }

    /// Whether the clutch of `side`'s arm is held down at `t_s`.
    pub fn clutch_down(&self, side: Side, t_s: f64) -> bool {
        let k = usize::from(side == Side::Right);
        self.presses.iter().any(|(p, sides)| sides[k] && (*p..*p + CLUTCH_PRESS_S).contains(&t_s))
    }

    /// The operator looks at the robot at `t_s` and sees it where its task is at task time `u_s`
    /// (its gripper, and the objects held or placed: whoever shows it the robot works that out).
    pub fn see(&mut self, t_s: f64, u_s: f64) {
        self.seen = Some((t_s, u_s));
    }

    /// Where to take the task up again after a hold: the task time of the robot it saw, when it
    /// looked after the hold was shown; else where it remembers the robot stopped.
    fn resume_u(&self) -> Option<f64> {
        match (self.seen, self.hold_shown_s) {
            (Some((seen_s, u)), Some(shown_s)) if seen_s >= shown_s => Some(u),
            _ => self.stopped_u_s,
        }
    }

    /// The task is over.
    pub fn finished(&self) -> bool {
        self.state == State::Finished
    }

    /// What the pipeline asks now, seen at `t_s`: acted on after a reaction time.
    pub fn hear(&mut self, t_s: f64, ask: Ask) {
        // A clutch asked only of arms this operator does not teleoperate is not for it: the
        // robot follows its own arms.
        let ask = match ask {
            Ask::PressClutch(sides) => {
                let mine = [sides[0] && self.task.arms[0], sides[1] && self.task.arms[1]];
                if mine == [false; 2] { Ask::Teleoperate } else { Ask::PressClutch(mine) }
            }
            other => other,
        };
        if ask == self.heard {
            return;
        }
        self.heard = ask;
        match (self.task_u(t_s), ask) {
            (Some(u), Ask::Wait | Ask::PressClutch(_)) if self.following => {
                // The robot stopped following a little before this was shown: that is where it
                // stands, and where the hand must be when the clutch engages it again (the
                // clutch keeps any difference as an offset for the rest of the task).
                self.stopped_u_s.get_or_insert((u - HOLD_SHOWN_AFTER_S).max(0.0));
                self.hold_shown_s.get_or_insert(t_s);
                self.following = false;
            }
            (_, Ask::Teleoperate) => self.following = true,
            _ => {}
        }
        let mut due = t_s + self.reaction_s();
        if self.state == State::Standing {
            // SPEC.md's protocol begins standing still (the gyroscopes' bias): a person who
            // has just put the suit on stands a few seconds before moving.
            due = due.max(STILL_FIRST_S);
        }
        self.plans.retain(|(_, p)| !matches!(p, Plan::React(_)));
        self.plans.push((due, Plan::React(ask)));
    }

    /// Carries out what is due by `t_s`.
    pub fn step(&mut self, t_s: f64) {
        while let Some(i) = self.plans.iter().position(|(due, _)| *due <= t_s) {
            let (_, plan) = self.plans.remove(i);
            self.carry_out(t_s, plan);
        }
        match self.state {
            State::WarmingUp { round_end_s, heading_rad } if self.heard == Ask::WarmUp && t_s >= round_end_s - 2.0 * LEAD_S => {
                self.warm_up_round(round_end_s, heading_rad + TAU, 0.0);
            }
            State::Tasking { .. } if self.task_u(t_s).is_some_and(|u| u >= self.task.duration_s) => self.state = State::Finished,
            // A press the pipeline did not see: it still asks for the clutch a second after.
            State::Tasking { .. } | State::Recovering { .. }
                if matches!(self.heard, Ask::PressClutch(_))
                    && !self.plans.iter().any(|(_, p)| matches!(p, Plan::React(_) | Plan::Press | Plan::Resume(_)))
                    && self.presses.last().is_some_and(|(p, _)| t_s > p + CLUTCH_PRESS_S + 1.0) =>
            {
                let due = t_s + self.reaction_s();
                self.plans.push((due, Plan::React(self.heard)));
            }
            _ => {}
        }
    }

    fn warm_up_round(&mut self, start_s: f64, heading_rad: f64, blend_s: f64) {
        let motion = ArmsAndTrunk::warmup(&mut self.rng, heading_rad, self.p0_m, WARM_UP_ROUND_S);
        self.timeline.then("warmup", start_s, blend_s, Motion::moving(motion));
        self.state = State::WarmingUp { round_end_s: start_s + blend_s + WARM_UP_ROUND_S, heading_rad };
    }

    /// The trunk's heading at `t_s` (the poses face wherever the person turned to).
    fn heading_at(&self, t_s: f64) -> f64 {
        self.timeline.at(t_s).trunk_heading_rad
    }

    /// Holds `q` (left, right) at `heading` from `start_s`, moving there over `blend_s`.
    fn hold(&mut self, phase: &'static str, start_s: f64, blend_s: f64, q: [[f64; 7]; 2], heading: f64) {
        let motion = ArmsAndTrunk::held(&mut self.rng, q, heading, self.p0_m, self.traits.sway_rad);
        self.timeline.then(phase, start_s, blend_s, Motion::moving(motion));
        self.held = Some((q, heading));
    }

    fn carry_out(&mut self, t_s: f64, plan: Plan) {
        let start = t_s + LEAD_S;
        match plan {
            Plan::React(Ask::WarmUp) if !matches!(self.state, State::WarmingUp { .. }) => {
                let heading = self.heading_at(start);
                self.warm_up_round(start, heading, self.traits.move_s);
            }
            Plan::React(Ask::Pose(pose, attempt)) if !matches!(self.state, State::Tasking { .. } | State::Recovering { .. } | State::Finished) => {
                let e = self.traits.pose_error_rad;
                let q = [Side::Left, Side::Right].map(|side| {
                    let mut q = pose.joint_angles(side);
                    q.iter_mut().for_each(|v| *v += self.rng.random_range(-e..=e));
                    q
                });
                let heading = self.heading_at(start);
                self.hold(pose.name(), start, self.traits.move_s, q, heading);
                self.state = State::Posing(pose);
                self.plans.retain(|(_, p)| !matches!(p, Plan::Fidget(_) | Plan::Unfidget(_)));
                if attempt > 1 {
                    // Asked again: a visible shift first, as a person shows they heard.
                    self.plans.push((start + self.traits.move_s + 0.05, Plan::Fidget(pose)));
                } else if self.rng.random_bool(self.traits.fidget_p) {
                    let at = start + self.traits.move_s + self.rng.random_range(0.2..1.5);
                    self.plans.push((at, Plan::Fidget(pose)));
                }
            }
            Plan::React(Ask::PressClutch(_)) => match self.state {
                // A hold before the robot ever followed: the press planned at the task's start
                // place still comes.
                State::Tasking { .. } if self.plans.iter().any(|(_, p)| *p == Plan::Press) => {}
                State::Tasking { .. } | State::Recovering { .. } => self.recover(start),
                State::Finished => {}
                _ => {
                    let heading = self.held.map_or_else(|| self.heading_at(start), |(_, h)| h);
                    let motion = self.task.motion.clone().placed(heading, self.p0_m);
                    self.timeline.then("task", start, self.traits.move_s, Motion::moving(motion));
                    self.task_start_s = Some(start);
                    self.press_u_s = self.task.clutch_press_s;
                    self.state = State::Tasking { start_s: start, u0_s: 0.0 };
                    self.plans.push((start + self.task.clutch_press_s, Plan::Press));
                }
            },
            // The robot stopped following: the hand back to where it stopped, to wait there.
            Plan::React(Ask::Wait) if matches!(self.state, State::Tasking { .. }) => {
                if let Some(u) = self.resume_u() {
                    self.go_to_task_place(start, u);
                }
            }
            Plan::React(_) => {}
            Plan::Fidget(pose) if self.state == State::Posing(pose) => {
                if let Some((mut q, heading)) = self.held {
                    // A shift of 8–15° at the shoulder and elbow, then back.
                    let a = self.rng.random_range(8.0_f64..15.0).to_radians();
                    q.iter_mut().for_each(|arm| {
                        arm[0] += a;
                        arm[3] += a;
                    });
                    let (back, held) = (self.held, q);
                    self.hold(pose.name(), start, 0.4, held, heading);
                    self.held = back;
                    self.plans.push((start + 0.9, Plan::Unfidget(pose)));
                }
            }
            Plan::Unfidget(pose) if self.state == State::Posing(pose) => {
                if let Some((q, heading)) = self.held {
                    self.hold(pose.name(), start, 0.5, q, heading);
                }
            }
            Plan::Fidget(_) | Plan::Unfidget(_) => {}
            // Each clutch toggles its arm: pressed only while the pipeline asks for it, only the
            // arms it names.
            Plan::Press => {
                if let Ask::PressClutch(sides) = self.heard {
                    self.presses.push((t_s, sides));
                    self.press_u_s = self.task_u(t_s).unwrap_or(0.0);
                }
            }
            Plan::Resume(u) => {
                let motion = self.task.motion.clone().placed(self.held.map_or(0.0, |(_, h)| h), self.p0_m);
                self.timeline.then("task", start, 0.3, Motion::Moving { motion, offset_s: u });
                self.state = State::Tasking { start_s: start, u0_s: u };
                self.stopped_u_s = None;
                self.hold_shown_s = None;
            }
        }
    }

    /// The hand back to where the robot stopped (task time u), to wait there.
    fn go_to_task_place(&mut self, start: f64, u: f64) {
        let heading = self.held.map_or_else(|| self.heading_at(start), |(_, h)| h);
        let placed = self.task.motion.clone().placed(heading, self.p0_m);
        let body = placed.at(u);
        self.timeline.then("task", start, 0.6 * self.traits.move_s, Motion::Hold(body));
        self.task_holds.push((self.timeline.motion_at(f64::INFINITY).1, u));
        self.held = Some(([body.q_left_rad, body.q_right_rad], heading));
        self.state = State::Recovering { u_s: u };
    }

    /// The robot waits for the clutch in the middle of the task: back to where it stopped, press,
    /// then on from there.
    fn recover(&mut self, start: f64) {
        let u = match self.state {
            State::Recovering { u_s } => u_s,
            _ => {
                // Where the robot stopped, or (a press it did not see) where it was pressed.
                let u = self.resume_u().unwrap_or(self.press_u_s);
                self.go_to_task_place(start, u);
                u
            }
        };
        // One press, after the hand is back: any press planned before is dropped.
        self.plans.retain(|(_, p)| !matches!(p, Plan::Press | Plan::Resume(_)));
        let press = start + 0.6 * self.traits.move_s + 0.3;
        self.plans.push((press, Plan::Press));
        self.plans.push((press + CLUTCH_PRESS_S + 0.2, Plan::Resume(u)));
    }

    /// The body at `t_s` (what the sensors see).
    pub fn at(&self, t_s: f64) -> BodyState {
        self.timeline.at(t_s)
    }
}

#[cfg(test)]
mod tests {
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
}
