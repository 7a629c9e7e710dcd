//! The simulated Baxter ([`SimBaxter`]) behind the runtime's [`RobotBackend`]: what `hapsuit run
//! --robot sim` commands. The pipeline steps it with its own clock ([`SimBackend::advance`]).
//! Here, not in hapsuit-runtime, so that the live system depends on no simulation.

use hapsuit_sim::robot_world::SimBaxter;

use hapsuit_runtime::backend::{check_joint_command, ArmState, BackendError, RobotBackend, RobotState, Side};

pub struct SimBackend {
    pub sim: SimBaxter,
    /// Commands clamped to the joint limits so far.
    pub clamped_commands: u64,
}

impl SimBackend {
    pub fn new(sim: SimBaxter) -> Self {
        Self { sim, clamped_commands: 0 }
    }

    fn index(&self, side: Side) -> Result<usize, BackendError> {
        self.sim.side_index(side.name()).ok_or(BackendError::NoSuchArm(side))
    }
}

impl RobotBackend for SimBackend {
    fn advance(&mut self, dt_s: f64) {
        self.sim.step(dt_s);
    }

    /// No allocation once `out` is sized.
    fn arm_state_into(&mut self, side: Side, out: &mut ArmState) -> Result<(), BackendError> {
        let s = &self.sim.sides[self.index(side)?];
        out.q_rad.clear();
        out.q_rad.extend_from_slice(&s.arm.q_rad);
        out.dq_rad_s.clear();
        out.dq_rad_s.extend_from_slice(&s.arm.dq_rad_s);
        out.gripper_opening_m = s.gripper.opening_m;
        out.gripper_force_n = s.gripper.force_n;
        // Stopped, it is disabled, as Baxter after its stop.
        out.enabled = !self.sim.stopped;
        Ok(())
    }

    fn objects(&self) -> Vec<(String, [f64; 3], Option<Side>)> {
        let side_of = |i: usize| Side::from_name(&self.sim.sides[i].name);
        self.sim
            .objects
            .iter()
            .map(|o| (o.name.clone(), o.pose_base.translation.vector.into(), o.held.and_then(|(i, _)| side_of(i))))
            .collect()
    }

    fn gripper_contact_truth_n(&self, side: Side) -> Option<f64> {
        Some(self.sim.sides[self.index(side).ok()?].gripper.contact_force_n)
    }

    fn sides(&self) -> Vec<Side> {
        Side::BOTH.into_iter().filter(|s| self.sim.side_index(s.name()).is_some()).collect()
    }

    fn joint_names(&self, side: Side) -> Result<Vec<String>, BackendError> {
        Ok(self.sim.sides[self.index(side)?].model.joint_names().to_vec())
    }

    fn read_state(&mut self) -> Result<RobotState, BackendError> {
        let mut arms = Vec::new();
        for side in self.sides() {
            let mut a = ArmState { q_rad: vec![], dq_rad_s: vec![], gripper_opening_m: 0.0, gripper_force_n: 0.0, enabled: true };
            self.arm_state_into(side, &mut a)?;
            arms.push((side, a));
        }
        Ok(RobotState { t_us: (self.sim.t_s * 1e6).round() as i64, arms })
    }

    fn command_joints(&mut self, side: Side, q_rad: &[f64]) -> Result<(), BackendError> {
        let i = self.index(side)?;
        check_joint_command(side, Some(self.sim.sides[i].arm.q_rad.len()), q_rad)?;
        if self.sim.command_joints(i, q_rad).map_err(|_| BackendError::EmergencyStopped)? {
            self.clamped_commands += 1;
        }
        Ok(())
    }

    fn command_gripper(&mut self, side: Side, opening_m: f64) -> Result<(), BackendError> {
        self.command_gripper_holding(side, opening_m, f64::INFINITY)
    }

    fn command_gripper_holding(&mut self, side: Side, opening_m: f64, holding_force_n: f64) -> Result<(), BackendError> {
        let i = self.index(side)?;
        if !opening_m.is_finite() {
            return Err(BackendError::NotFinite { side, what: "gripper opening".into(), value: opening_m });
        }
        if holding_force_n.is_nan() {
            return Err(BackendError::NotFinite { side, what: "gripper holding force".into(), value: holding_force_n });
        }
        self.sim.command_gripper_holding(i, opening_m, holding_force_n).map_err(|_| BackendError::EmergencyStopped)
    }

    /// The simulated robot's stop ([`SimBaxter::estop`]): it holds and refuses commands.
    fn estop(&mut self) -> Result<(), BackendError> {
        self.sim.estop();
        Ok(())
    }

    fn release_estop(&mut self) -> Result<(), BackendError> {
        self.sim.release_estop();
        Ok(())
    }

    fn hold(&mut self, side: Option<Side>) -> Result<(), BackendError> {
        for s in &mut self.sim.sides {
            if side.is_none_or(|w| w.name() == s.name) {
                s.arm.hold();
            }
        }
        Ok(())
    }
}
