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

mod inputs;
pub use inputs::{Ask, Task, Traits};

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
mod tests;
