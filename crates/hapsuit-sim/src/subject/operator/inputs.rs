//! What the simulated operator is given: the prompts it hears from the pipeline ([`Ask`]), the
//! person it is ([`Traits`]) and the task it does once calibrated ([`Task`]). How it acts on them
//! is [`super::Operator`]'s.

use hapsuit_core::arm::model::Pose;
use rand::RngExt;

use crate::subject::scenario::ArmsAndTrunk;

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
