//! The simulated dual-arm Baxter: arms following position commands through a servo lag, grippers,
//! and objects on a table that the grippers squeeze, carry, put down and pass to each other.
//! Stepped at 100 Hz or faster (longer steps are split).

use hapsuit_core::robot::{baxter, forward_kinematics, ChainData, ChainModel, RobotError};
use nalgebra::Isometry3;

use crate::gripper::{Contact, GripperParams, SimGripper};
use crate::objects::SimObject;
use crate::robot::SimArm;

/// The simulation's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimBaxterParams {
    /// Servo lag of the joints [s]. Default 0.05.
    pub servo_lag_s: f64,
    /// The longest internal step [s]. Default 0.01 (100 Hz).
    pub max_step_s: f64,
    /// The table's height in the base frame [m]. Default −0.25.
    pub table_z_m: f64,
    pub gripper: GripperParams,
    /// An object is between the fingers when its centre is this close to the fingertip point [m].
    pub grasp_radius_m: f64,
    /// A grip this strong (the true contact force) holds an object firmly: it moves with the gripper [N].
    pub hold_force_n: f64,
}

impl Default for SimBaxterParams {
    fn default() -> Self {
        Self {
            servo_lag_s: 0.05,
            max_step_s: 0.01,
            table_z_m: -0.25,
            gripper: GripperParams::default(),
            grasp_radius_m: 0.03,
            hold_force_n: 2.0,
        }
    }
}

/// One arm with its gripper, and the chain to its fingertip frame.
#[derive(Debug, Clone)]
pub struct SimSide {
    pub name: String,
    pub model: ChainModel,
    pub data: ChainData,
    pub arm: SimArm,
    pub gripper: SimGripper,
}

#[derive(Debug, Clone)]
pub struct SimBaxter {
    pub params: SimBaxterParams,
    pub sides: Vec<SimSide>,
    pub objects: Vec<SimObject>,
    pub t_s: f64,
    /// Emergency-stopped ([`SimBaxter::estop`]): the arms hold and every command is refused.
    pub stopped: bool,
}

/// A command refused because the robot is emergency-stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the simulated robot is emergency-stopped: it takes no commands until the stop is released")]
pub struct EmergencyStopped;

impl SimBaxter {
    /// Both arms from Baxter's URDF text, at the neutral pose, grippers open.
    pub fn new(urdf_text: &str, params: SimBaxterParams) -> Result<Self, RobotError> {
        let sides = baxter::SIDES
            .iter()
            .map(|side| {
                let model = baxter::arm_chain(urdf_text, side, true)?;
                let mut data = ChainData::new(&model);
                let arm = SimArm::new(model.limits().clone(), params.servo_lag_s, &baxter::NEUTRAL_Q_RAD);
                forward_kinematics(&model, &mut data, &arm.q_rad)?;
                Ok(SimSide { name: side.to_string(), model, data, arm, gripper: SimGripper::new(params.gripper) })
            })
            .collect::<Result<Vec<_>, RobotError>>()?;
        Ok(Self { params, sides, objects: Vec::new(), t_s: 0.0, stopped: false })
    }

    /// The robot's own stop: every arm holds where it is now, the grippers keep their last
    /// command (a carried object is not dropped), and commands are refused until
    /// [`SimBaxter::release_estop`].
    pub fn estop(&mut self) {
        for s in &mut self.sides {
            s.arm.hold();
        }
        self.stopped = true;
    }

    /// Takes commands again; the arms hold until commanded.
    pub fn release_estop(&mut self) {
        self.stopped = false;
    }

    /// A joint position command for arm `i` (clamped to the limits: returns whether it was),
    /// refused while stopped.
    pub fn command_joints(&mut self, i: usize, q_rad: &[f64]) -> Result<bool, EmergencyStopped> {
        if self.stopped {
            return Err(EmergencyStopped);
        }
        Ok(self.sides[i].arm.command(q_rad))
    }

    /// A gripper opening command for arm `i` [m], at the gripper's largest force, refused while
    /// stopped.
    pub fn command_gripper(&mut self, i: usize, opening_m: f64) -> Result<(), EmergencyStopped> {
        self.command_gripper_holding(i, opening_m, f64::INFINITY)
    }

    /// A gripper opening [m] and holding force [N] for arm `i` ([`SimGripper::command_holding`]),
    /// refused while stopped.
    pub fn command_gripper_holding(&mut self, i: usize, opening_m: f64, holding_force_n: f64) -> Result<(), EmergencyStopped> {
        if self.stopped {
            return Err(EmergencyStopped);
        }
        self.sides[i].gripper.command_holding(opening_m, holding_force_n);
        Ok(())
    }

    pub fn side_index(&self, side: &str) -> Option<usize> {
        self.sides.iter().position(|s| s.name == side)
    }

    /// The fingertip frame of arm `i` in the base frame, at its measured joints.
    pub fn fingertip(&self, i: usize) -> Isometry3<f64> {
        self.sides[i].data.tip_base
    }

    /// The object between arm `i`'s fingers, if any: the one it holds, or the nearest whose centre
    /// is within the grasp radius of the fingertip point.
    fn object_between_fingers(&self, i: usize) -> Option<usize> {
        if let Some(k) = self.objects.iter().position(|o| matches!(o.held, Some((h, _)) if h == i)) {
            return Some(k);
        }
        let tip = self.fingertip(i).translation.vector;
        self.objects
            .iter()
            .enumerate()
            .map(|(k, o)| (k, (o.pose_base.translation.vector - tip).norm()))
            .filter(|&(_, d)| d <= self.params.grasp_radius_m)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }

    /// Advances the world by `dt_s`, in steps no longer than `max_step_s`.
    pub fn step(&mut self, dt_s: f64) {
        let n = (dt_s / self.params.max_step_s).ceil().max(1.0) as usize;
        for _ in 0..n {
            self.substep(dt_s / n as f64);
        }
    }

    fn substep(&mut self, dt_s: f64) {
        for s in &mut self.sides {
            s.arm.step(dt_s);
            forward_kinematics(&s.model, &mut s.data, &s.arm.q_rad).expect("arm sized for its chain");
        }
        let mut released = Vec::new();
        for i in 0..self.sides.len() {
            let between = self.object_between_fingers(i);
            let contact = between.map(|k| Contact { width_m: self.objects[k].width_m, stiffness_n_per_m: self.objects[k].stiffness_n_per_m });
            self.sides[i].gripper.step(dt_s, contact);
            let Some(k) = between else { continue };
            let firm = self.sides[i].gripper.contact_force_n >= self.params.hold_force_n;
            let tip = self.fingertip(i);
            let obj = &mut self.objects[k];
            match obj.held {
                // Grasped: it keeps its pose in this fingertip's frame from now on.
                None if firm => obj.held = Some((i, tip.inverse() * obj.pose_base)),
                Some((h, _)) if h == i && !firm => {
                    obj.held = None;
                    released.push(k);
                }
                _ => {}
            }
        }
        // Let go by its holder: a firm grip of another gripper takes it over (a hand-over), or it
        // comes to rest on the table.
        for k in released {
            let taker = (0..self.sides.len()).find(|&i| {
                self.object_between_fingers(i) == Some(k) && self.sides[i].gripper.contact_force_n >= self.params.hold_force_n
            });
            match taker {
                Some(i) => self.objects[k].held = Some((i, self.fingertip(i).inverse() * self.objects[k].pose_base)),
                None => self.objects[k].rest_on_table(self.params.table_z_m),
            }
        }
        for obj in &mut self.objects {
            if let Some((h, in_tip)) = obj.held {
                obj.pose_base = self.sides[h].data.tip_base * in_tip;
            }
        }
        self.t_s += dt_s;
    }
}
