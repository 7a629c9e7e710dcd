//! The session's timeline: the calibration protocol of SPEC.md (still, warm-up, N-, T-, F-pose)
//! and then the task, each stage blended into the next by a minimum-jerk transition that lies in
//! the gap between two phase windows.

use std::f64::consts::TAU;

use hapsuit_core::arm::model::Pose;
use hapsuit_core::arm::segment::Side;
use hapsuit_core::session::meta::Phase;
use nalgebra::Vector3;
use rand::RngExt;

use super::body::BodyState;
use super::motion::min_jerk;
use super::scenario::{ArmsAndTrunk, Scenario};

/// What the body does during a stage.
#[derive(Clone, Debug)]
pub enum Motion {
    Hold(BodyState),
    /// A motion in its own time, which starts `offset_s` into it at the stage's start.
    Moving { motion: ArmsAndTrunk, offset_s: f64 },
}

impl Motion {
    /// A motion from its own time 0.
    pub fn moving(motion: ArmsAndTrunk) -> Motion {
        Motion::Moving { motion, offset_s: 0.0 }
    }
}

#[derive(Clone, Debug)]
struct Stage {
    phase: &'static str,
    start_s: f64,
    end_s: f64,
    /// The first part of the stage blends in from the previous one; the phase window begins after.
    blend_s: f64,
    motion: Motion,
}

impl Stage {
    fn at(&self, t: f64) -> BodyState {
        match &self.motion {
            Motion::Hold(s) => *s,
            Motion::Moving { motion, offset_s } => motion.at(t - self.start_s + offset_s),
        }
    }
}

/// Stage lengths [s].
const STILL_S: f64 = 3.0;
const WARMUP_S: f64 = 22.0;
const POSE_S: f64 = 3.0;
pub const BLEND_S: f64 = 1.5;

/// The whole session's motion.
#[derive(Clone, Debug)]
pub struct Timeline {
    stages: Vec<Stage>,
    /// The heading of the calibration poses [rad].
    pub calibration_heading_rad: f64,
}

pub fn pose_state(pose: Pose, heading_rad: f64, p0: Vector3<f64>) -> BodyState {
    BodyState {
        trunk_heading_rad: heading_rad,
        trunk_pitch_rad: 0.0,
        trunk_roll_rad: 0.0,
        p_torso_earth_m: p0,
        q_left_rad: pose.joint_angles(Side::Left),
        q_right_rad: pose.joint_angles(Side::Right),
    }
}

impl Timeline {
    /// The protocol then `task_s` seconds of the scenario, facing a random heading.
    pub fn new<R: rand::Rng>(rng: &mut R, scenario: Scenario, task_s: f64) -> Timeline {
        Self::with_task(rng, task_s, |rng, psi, p0, dur| ArmsAndTrunk::task(rng, scenario, psi, p0, dur))
    }

    /// The protocol then `task_s` seconds of the motion `task(rng, heading, p0, duration)` makes
    /// (it starts with a blend from the F-pose).
    pub fn with_task<R: rand::Rng>(
        rng: &mut R,
        task_s: f64,
        task: impl FnOnce(&mut R, f64, Vector3<f64>, f64) -> ArmsAndTrunk,
    ) -> Timeline {
        let psi0: f64 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        // The warm-up turns the subject round once: the poses face ψ0 again, written ψ0 + 2π so
        // the heading stays continuous.
        let psi = psi0 + TAU;
        let p0 = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(1.35..1.5));
        let mut stages = Vec::new();
        let mut t = 0.0;
        let mut push = |phase, dur: f64, blend_s: f64, motion| {
            stages.push(Stage { phase, start_s: t, end_s: t + blend_s + dur, blend_s, motion });
            t += blend_s + dur;
        };
        push("still", STILL_S, 0.0, Motion::Hold(pose_state(Pose::N, psi0, p0)));
        push("warmup", WARMUP_S, 0.0, Motion::moving(ArmsAndTrunk::warmup(rng, psi0, p0, WARMUP_S)));
        push("N", POSE_S, BLEND_S, Motion::Hold(pose_state(Pose::N, psi, p0)));
        push("T", POSE_S, BLEND_S, Motion::Hold(pose_state(Pose::T, psi, p0)));
        push("F", POSE_S, BLEND_S, Motion::Hold(pose_state(Pose::F, psi, p0)));
        let task = task(rng, psi, p0, task_s + BLEND_S);
        push("task", task_s, BLEND_S, Motion::moving(task));
        Timeline { stages, calibration_heading_rad: psi }
    }

    /// A timeline that starts holding `first` and goes on as it is told ([`Timeline::then`]),
    /// as the simulated operator decides.
    pub fn open(phase: &'static str, first: BodyState, calibration_heading_rad: f64) -> Timeline {
        Timeline { stages: vec![Stage { phase, start_s: 0.0, end_s: f64::INFINITY, blend_s: 0.0, motion: Motion::Hold(first) }], calibration_heading_rad }
    }

    /// From `start_s` on (no earlier than the newest stage's start), blends over `blend_s` into
    /// `motion`, which goes on until the next stage; the stage before ends at `start_s`. Its
    /// phase window begins after the blend.
    pub fn then(&mut self, phase: &'static str, start_s: f64, blend_s: f64, motion: Motion) {
        let last = self.stages.last_mut().expect("a timeline has a stage");
        let start_s = start_s.max(last.start_s + last.blend_s);
        last.end_s = start_s;
        self.stages.push(Stage { phase, start_s, end_s: f64::INFINITY, blend_s, motion });
    }

    /// The motion in effect at `t` (the newest stage begun by then) and its start [s].
    pub fn motion_at(&self, t: f64) -> (&Motion, f64) {
        let stage = self.stages.iter().rev().find(|s| s.start_s <= t).unwrap_or(&self.stages[0]);
        (&stage.motion, stage.start_s)
    }

    pub fn duration_s(&self) -> f64 {
        self.stages.last().map(|s| s.end_s).unwrap_or(0.0)
    }

    /// The body at time t [s].
    pub fn at(&self, t: f64) -> BodyState {
        let i = self.stages.iter().position(|s| t < s.end_s).unwrap_or(self.stages.len() - 1);
        let stage = &self.stages[i];
        let u = t - stage.start_s;
        if i > 0 && u < stage.blend_s {
            let prev = self.stages[i - 1].at(t);
            BodyState::blend(&prev, &stage.at(t), min_jerk(u / stage.blend_s))
        } else {
            stage.at(t)
        }
    }

    /// The phase windows, in µs: each stage after its blend-in.
    pub fn phases(&self) -> Vec<Phase> {
        self.stages
            .iter()
            .map(|s| Phase {
                name: s.phase.to_string(),
                start_us: ((s.start_s + s.blend_s) * 1e6).round() as i64,
                end_us: (s.end_s * 1e6).round() as i64,
            })
            .collect()
    }
}
