//! One control tick of the dual-arm teleoperation, what the offline `hapsuit teleop` loop does per
//! tick: each engaged arm's hand pose through the core's end-effector mapping ([`ArmMapper`],
//! clutch, bounds, rate limits) and damped CLIK from the last command, then both arms through the
//! dual-arm safety filter. Works in place on buffers made once: a tick allocates nothing.

use hapsuit_core::arm::{ArmModel, Side};
use hapsuit_core::clik::{damped_step, paper_step, ClikWorkspace, DampedParams, PAPER_ITERATIONS};
use hapsuit_core::mapping::{ArmMapper, DualArmSafety, MappingParams, SafetyParams, SafetyWorkspace};
use hapsuit_core::robot::{baxter, forward_kinematics, ChainData, ChainModel, RobotError};
use nalgebra::Isometry3;

/// The CLIK an arm uses: the damped default, or the paper's eq. (18) by name (offline `hapsuit
/// teleop --method paper`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum ClikMethod {
    #[default]
    Damped,
    Paper,
}

/// One robot arm's part of the loop.
pub struct TeleopArm {
    pub side: Side,
    pub model: ChainModel,
    pub data: ChainData,
    pub mapper: ArmMapper,
    pub method: ClikMethod,
    pub clik: DampedParams,
    pub ws: ClikWorkspace,
    /// The last joint command [rad].
    pub q_cmd_rad: Vec<f64>,
    pub target_base: Option<Isometry3<f64>>,
    pub limit_hits: u64,
    pub bounded: u64,
    pub rate_limited: u64,
}

/// What a tick did to the stages it timed (mapping, CLIK) and whether safety shortened it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TickTimes {
    pub mapping_us: i64,
    pub clik_us: i64,
    pub shortened: bool,
}

pub struct Teleop {
    /// Left then right, as Baxter's URDF names them.
    pub arms: Vec<TeleopArm>,
    pub safety: DualArmSafety,
    safety_ws: SafetyWorkspace,
    q_prev: [Vec<f64>; 2],
    pub safety_shortened: u64,
}

impl Teleop {
    /// Baxter's two arms (to their fingertips) from `urdf_text`, mapped from the operator's arms
    /// (`human` per side), control period `dt_s`.
    pub fn baxter(urdf_text: &str, human: &[ArmModel; 2], table_z_m: f64, dt_s: f64) -> Result<Self, RobotError> {
        let mut arms = Vec::new();
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let model = baxter::arm_chain(urdf_text, side.name(), true)?;
            let mapper = ArmMapper::new(MappingParams::for_arm(&model, &human[k], table_z_m));
            arms.push(TeleopArm {
                side,
                data: ChainData::new(&model),
                mapper,
                method: ClikMethod::Damped,
                clik: DampedParams::new(&model, dt_s),
                ws: ClikWorkspace::new(&model),
                q_cmd_rad: baxter::NEUTRAL_Q_RAD.to_vec(),
                target_base: None,
                limit_hits: 0,
                bounded: 0,
                rate_limited: 0,
                model,
            });
        }
        let safety = DualArmSafety {
            params: SafetyParams::new(table_z_m),
            left: baxter::arm_chain(urdf_text, "left", true)?,
            right: baxter::arm_chain(urdf_text, "right", true)?,
        };
        let q_prev = [vec![0.0; arms[0].model.dof()], vec![0.0; arms[1].model.dof()]];
        Ok(Self { safety_ws: SafetyWorkspace::new(&safety), safety, arms, q_prev, safety_shortened: 0 })
    }

    /// The clutch engages arm `k`: the hand pose now (shoulder-relative, torso frame) maps onto the
    /// fingertip at the measured joints, which also become the command CLIK starts from.
    pub fn engage(&mut self, k: usize, hand_shoulder_torso: &Isometry3<f64>, q_measured_rad: &[f64]) -> Result<(), RobotError> {
        let a = &mut self.arms[k];
        a.q_cmd_rad.copy_from_slice(q_measured_rad);
        forward_kinematics(&a.model, &mut a.data, q_measured_rad)?;
        a.mapper.engage(hand_shoulder_torso, &a.data.tip_base);
        a.target_base = None;
        Ok(())
    }

    /// Every arm disengaged (a hold): they resume only through the clutch.
    pub fn disengage_all(&mut self) {
        for a in &mut self.arms {
            a.mapper.disengage();
            a.target_base = None;
        }
    }

    pub fn engaged(&self, k: usize) -> bool {
        self.arms[k].mapper.engaged
    }

    /// One tick: `hands[k]` the hand pose of arm k's operator arm (None: that arm keeps its last
    /// command). The new commands are in each arm's `q_cmd_rad`. `now_us` reads the clock for the
    /// stage times.
    pub fn tick(
        &mut self,
        hands: &[Option<Isometry3<f64>>; 2],
        dt_s: f64,
        mut now_us: impl FnMut() -> i64,
    ) -> Result<TickTimes, RobotError> {
        let mut times = TickTimes::default();
        for (k, a) in self.arms.iter_mut().enumerate() {
            self.q_prev[k].copy_from_slice(&a.q_cmd_rad);
            let Some(hand) = hands[k].filter(|_| a.mapper.engaged) else { continue };
            let t0 = now_us();
            let Some(m) = a.mapper.update(&hand, dt_s) else { continue };
            let t1 = now_us();
            a.bounded += u64::from(m.bounded);
            a.rate_limited += u64::from(m.rate_limited);
            a.target_base = Some(m.target_base);
            let report = match a.method {
                ClikMethod::Damped => damped_step(&a.model, &a.clik, &mut a.ws, &mut a.q_cmd_rad, &m.target_base)?,
                ClikMethod::Paper => paper_step(&a.model, &mut a.ws, &mut a.q_cmd_rad, &m.target_base, PAPER_ITERATIONS)?,
            };
            a.limit_hits += u64::from(report.limits_hit);
            times.mapping_us += t1 - t0;
            times.clik_us += now_us() - t1;
        }
        let (l, r) = self.arms.split_at_mut(1);
        times.shortened = self.safety.filter(
            &mut self.safety_ws,
            &self.q_prev[0],
            &mut l[0].q_cmd_rad,
            &self.q_prev[1],
            &mut r[0].q_cmd_rad,
        )?;
        self.safety_shortened += u64::from(times.shortened);
        Ok(times)
    }
}
