//! The simulated operator wearing the suit: a random body and person ([`Traits`]: reaction,
//! speed, precision), who follows the pipeline's prompts through the calibration and then does
//! the pick-and-place task at its own pace ([`Operator`]), seven IMU boards and two haptic boards
//! with their clocks, all drawn from one seed. The board ids are the suit's (spec/sim-suit.md,
//! "Boards").

use hapsuit_core::arm::segment::{Segment, Side};
use hapsuit_core::mapping::MappingParams;
use hapsuit_core::arm::Pose;
use hapsuit_core::robot::{baxter, forward_kinematics, ChainData, RobotError};
use hapsuit_proto::control::{SIDE_LEFT, SIDE_RIGHT};
use hapsuit_proto::{Prompt, PromptStep};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_xorshift::XorShiftRng;

use super::sim_board_clock::SimBoardClock;
use super::haptic_board::HapticBoard;
use super::imu_board::ImuBoard;
use super::pick_place::{PickPlace, FINGER_OPEN_M};
use super::scene::Scene;
use super::sight::{RobotView, TaskSight};
use hapsuit_sim::imu::exact::EarthField;
use hapsuit_sim::imu::mpu9250::{ErrorModel, SensorErrors};
use hapsuit_sim::pinch::{PinchParams, SimPinch};
use hapsuit_sim::subject::protocol::BLEND_S;
use hapsuit_sim::subject::scenario::ArmsAndTrunk;
use hapsuit_sim::subject::{Ask, Operator, SubjectBody, Task, Traits};

/// The haptic boards' names, left then right (their ids: `hapsuit_runtime::pipeline::boards`).
pub const HAPTIC_BOARD_NAMES: [&str; 2] = ["haptic_left", "haptic_right"];

/// What the world is drawn from.
#[derive(Debug, Clone)]
pub struct WorldConfig {
    pub seed: u64,
    pub scene: Scene,
    /// Baxter's URDF text (for the default mapping the task is scripted through).
    pub urdf_text: String,
    pub errors: ErrorModel,
    /// Each board's clock starts up to this long before time zero [ms] ...
    pub clock_offset_max_ms: f64,
    /// ... and runs fast or slow by up to this much [ppm].
    pub drift_max_ppm: f64,
}

/// The operator a seed draws, and the generator left to draw the rest of the world from (so a
/// host can be told the operator's segment lengths, as a real user measures them).
pub fn body_for_seed(seed: u64) -> (SubjectBody, XorShiftRng) {
    let mut rng = XorShiftRng::seed_from_u64(seed);
    (SubjectBody::random(&mut rng), rng)
}

/// The simulated operator and the suit's boards.
#[derive(Debug, Clone)]
pub struct World {
    pub body: SubjectBody,
    pub operator: Operator,
    pub field: EarthField,
    pub task: PickPlace,
    pub imu: Vec<ImuBoard>,
    pub haptic: Vec<HapticBoard>,
    /// How the operator reads what it sees of the robot against its task.
    pub sight: TaskSight,
    pub rng: XorShiftRng,
}

impl World {
    pub fn new(config: &WorldConfig) -> Result<World, RobotError> {
        let (body, mut rng) = body_for_seed(config.seed);
        let arms = Side::BOTH.map(|side| body.arm(side));
        let mut mapping = Vec::new();
        let mut neutral_tip = Vec::new();
        let mut chains = Vec::new();
        for (i, side) in baxter::SIDES.iter().enumerate() {
            let chain = baxter::arm_chain(&config.urdf_text, side, true)?;
            mapping.push(MappingParams::for_arm(&chain, &arms[i], config.scene.table_z_m));
            let mut data = ChainData::new(&chain);
            forward_kinematics(&chain, &mut data, &baxter::NEUTRAL_Q_RAD)?;
            neutral_tip.push(data.tip_base.translation.vector);
            chains.push(chain);
        }
        let work = baxter::SIDES.iter().position(|s| *s == config.scene.side).unwrap_or(1);
        let traits = Traits::random(&mut rng);
        // The person's own pace through the task: 0.9 (quick) to 1.25 (slow) times the script's.
        let pace = rng.random_range(0.9..1.25);
        let task = PickPlace::new(&config.scene, arms, [mapping[0], mapping[1]], neutral_tip[work], BLEND_S, pace);
        let motion = ArmsAndTrunk::scripted(0.0, Vector3::zeros(), task.arms.clone(), task.duration_s);
        let operator = Operator::new(&mut rng, traits, Task { motion, clutch_press_s: task.clutch_press_s, duration_s: task.duration_s, arms: [work == 0, work == 1] });
        let targets: Vec<Vector3<f64>> = (0..config.scene.objects.len()).map(|i| config.scene.centres_m(i).1).collect();
        let sight = TaskSight::new(&task, &arms[work], &mapping[work], chains.swap_remove(work), &targets);
        let clock = |rng: &mut XorShiftRng| SimBoardClock {
            offset_us: rng.random_range(0.0..=config.clock_offset_max_ms.max(0.0)) * 1e3,
            drift_ppm: if config.drift_max_ppm > 0.0 { rng.random_range(-config.drift_max_ppm..config.drift_max_ppm) } else { 0.0 },
        };
        let imu = (0..Segment::ALL.len())
            .map(|k| {
                let c = clock(&mut rng);
                ImuBoard::new(k, c, SensorErrors::draw(&mut rng, config.errors))
            })
            .collect();
        let haptic = (0..2).map(|_| HapticBoard::new(clock(&mut rng), SimPinch::new(PinchParams::default(), FINGER_OPEN_M))).collect();
        let field = EarthField::new(50.0, 60f64.to_radians());
        Ok(World { body, operator, field, task, imu, haptic, sight, rng })
    }

    /// The phase at time `t_s`: still, warmup, N, T, F, task, or "" between phase windows.
    pub fn phase(&self, t_s: f64) -> String {
        let t_us = (t_s * 1e6) as i64;
        self.operator.timeline.phases().into_iter().find(|p| t_us >= p.start_us && t_us < p.end_us).map_or(String::new(), |p| p.name)
    }

    /// The input bits of board `board` (the suit's order: 7 IMU boards, then the haptic boards
    /// left, right) at `t_s`: each haptic board's clutch is its arm's, pressed as the operator
    /// presses it.
    pub fn inputs(&self, board: usize, t_s: f64) -> u8 {
        let pressing = board.checked_sub(7).and_then(|k| Side::BOTH.get(k)).is_some_and(|side| self.operator.clutch_down(*side, t_s));
        if pressing { hapsuit_proto::control::INPUT_CLUTCH } else { 0 }
    }

    /// The operator looks at the robot at `t_s` (what it makes of it counts after a hold).
    pub fn see(&mut self, t_s: f64, view: &RobotView) {
        if let Some(u) = self.sight.task_u_s(view) {
            self.operator.see(t_s, u);
        }
    }

    /// Where the operator's fingers aim on each side at `t_s` [m]: the task's pinches, at the
    /// task's time as the operator goes through it.
    pub fn finger_intent_m(&self, t_s: f64) -> [f64; 2] {
        let u = self.operator.task_time_s(t_s);
        [0, 1].map(|i| u.map_or(FINGER_OPEN_M, |u| self.task.finger_intent[i].at(u)))
    }
}

/// What a prompt asks of the operator.
pub fn ask(p: &Prompt) -> Ask {
    let attempt = u32::from(p.attempt);
    match p.step {
        PromptStep::Idle => Ask::Idle,
        PromptStep::WarmUp => Ask::WarmUp,
        PromptStep::PoseN => Ask::Pose(Pose::N, attempt),
        PromptStep::PoseT => Ask::Pose(Pose::T, attempt),
        PromptStep::PoseF => Ask::Pose(Pose::F, attempt),
        PromptStep::PressClutch => Ask::PressClutch([p.sides & SIDE_LEFT != 0, p.sides & SIDE_RIGHT != 0]),
        PromptStep::Teleoperate => Ask::Teleoperate,
        PromptStep::Wait => Ask::Wait,
    }
}
