//! The interface every robot back end implements, mirroring `hapsuit.robots.base.RobotBackend`
//! (the Python ABC) so that the simulated robot (Rust) and Python back ends behind a PyO3 adapter
//! (the ROS 1 Baxter) plug into the pipeline alike. Units are SI: joint positions [rad],
//! velocities [rad/s], gripper opening [m] between the fingertips, grip force [N].

pub use hapsuit_core::arm::segment::Side;

/// A side from its name (`"left"`, `"right"`), with the error a back end reports.
pub fn side_from_name(name: &str) -> Result<Side, BackendError> {
    Side::from_name(name).ok_or_else(|| BackendError::BadSideName(name.to_string()))
}

/// One arm's measured state.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmState {
    /// In the order of [`RobotBackend::joint_names`].
    pub q_rad: Vec<f64>,
    pub dq_rad_s: Vec<f64>,
    pub gripper_opening_m: f64,
    pub gripper_force_n: f64,
    pub enabled: bool,
}

/// The robot's measured state at one instant of the pipeline clock.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotState {
    pub t_us: i64,
    pub arms: Vec<(Side, ArmState)>,
}

impl RobotState {
    pub fn arm(&self, side: Side) -> Option<&ArmState> {
        self.arms.iter().find(|(s, _)| *s == side).map(|(_, a)| a)
    }
}

/// What can go wrong talking to a robot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BackendError {
    #[error("robot side must be \"left\" or \"right\", got {0:?}")]
    BadSideName(String),
    #[error("this robot has no {} arm in use", .0.name())]
    NoSuchArm(Side),
    #[error("{} arm: {got} joint values given, the arm has {expected} joints", side.name())]
    JointCount {
        side: Side,
        expected: usize,
        got: usize,
    },
    #[error("{} arm: {what} is not finite ({value})", side.name())]
    NotFinite {
        side: Side,
        what: String,
        value: f64,
    },
    #[error("robot back end is not connected: {0}")]
    Disconnected(String),
    #[error("robot back end failed: {0}")]
    Failed(String),
    #[error("the robot is emergency-stopped: it takes no commands until the stop is released")]
    EmergencyStopped,
    /// An error as a recording has it (its message exactly), for a replay.
    #[error("{0}")]
    Recorded(String),
}

/// A robot the pipeline commands. Implementations keep joint position and velocity limits
/// whatever is commanded, and [`RobotBackend::hold`] keeps an arm where it is.
pub trait RobotBackend: Send {
    /// The arms in use.
    fn sides(&self) -> Vec<Side>;
    /// One arm's joints, in the order of every q array.
    fn joint_names(&self, side: Side) -> Result<Vec<String>, BackendError>;
    /// The newest measured state of every arm in use.
    fn read_state(&mut self) -> Result<RobotState, BackendError>;
    /// A joint position target for one arm, clamped to the limits by the back end.
    fn command_joints(&mut self, side: Side, q_rad: &[f64]) -> Result<(), BackendError>;
    /// A gripper opening target [m].
    fn command_gripper(&mut self, side: Side, opening_m: f64) -> Result<(), BackendError>;
    /// A gripper opening target [m] with the holding force to squeeze an object with [N] (Baxter's
    /// gripper takes both; `f64::INFINITY`: its own limit). The default, for a gripper without a
    /// force setting, commands the opening alone.
    fn command_gripper_holding(&mut self, side: Side, opening_m: f64, _holding_force_n: f64) -> Result<(), BackendError> {
        self.command_gripper(side, opening_m)
    }
    /// Holds one arm (or all, for `None`) still at its measured joints.
    fn hold(&mut self, side: Option<Side>) -> Result<(), BackendError>;
    /// The robot's own emergency stop (Baxter: `/robot/set_super_stop`, which disables the arms;
    /// a simulated robot holds and refuses commands), called by the pipeline right after it held
    /// every arm. Latched until [`RobotBackend::release_estop`]. The default, for a robot with
    /// no stop of its own, holds every arm.
    fn estop(&mut self) -> Result<(), BackendError> {
        self.hold(None)
    }
    /// Releases the stop of [`RobotBackend::estop`] (Baxter: reset the stop, enable again); the
    /// robot then holds where it is until commanded. The default has nothing to release.
    fn release_estop(&mut self) -> Result<(), BackendError> {
        Ok(())
    }
    /// One arm's measured state written into `out`, reusing its buffers (the pipeline's tick).
    fn arm_state_into(&mut self, side: Side, out: &mut ArmState) -> Result<(), BackendError> {
        let state = self.read_state()?;
        *out = state.arm(side).ok_or(BackendError::NoSuchArm(side))?.clone();
        Ok(())
    }
    /// Moves a simulated robot's world on by `dt_s` of the pipeline clock; a real robot moves by
    /// itself and ignores it.
    fn advance(&mut self, _dt_s: f64) {}
    /// The objects of a simulated robot's world: (name, position in the base frame [m], the arm
    /// holding it); a real robot knows none.
    fn objects(&self) -> Vec<(String, [f64; 3], Option<Side>)> {
        Vec::new()
    }
    /// A simulated robot's truth of one gripper: the object's true push on its fingers [N]
    /// (0: touching nothing), for evaluation only (the pipeline never controls by it); a real
    /// robot knows none.
    fn gripper_contact_truth_n(&self, _side: Side) -> Option<f64> {
        None
    }
    /// Leaves the robot holding position and releases the connection.
    fn close(&mut self) -> Result<(), BackendError> {
        self.hold(None)
    }
}

/// The checks every back end makes of a joint command before using it: the arm exists, the
/// count matches, every value is finite. A back end calls it with its own joint count.
pub fn check_joint_command(
    side: Side,
    n_joints: Option<usize>,
    q_rad: &[f64],
) -> Result<(), BackendError> {
    let expected = n_joints.ok_or(BackendError::NoSuchArm(side))?;
    if q_rad.len() != expected {
        return Err(BackendError::JointCount {
            side,
            expected,
            got: q_rad.len(),
        });
    }
    match q_rad.iter().enumerate().find(|(_, q)| !q.is_finite()) {
        Some((i, &value)) => Err(BackendError::NotFinite {
            side,
            what: format!("joint {i}"),
            value,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_parse_and_print_as_in_python() {
        for side in Side::BOTH {
            assert_eq!(side_from_name(side.name()).unwrap(), side);
        }
        let err = side_from_name("Left").unwrap_err();
        assert_eq!(
            err.to_string(),
            "robot side must be \"left\" or \"right\", got \"Left\""
        );
    }

    #[test]
    fn joint_commands_are_checked() {
        assert_eq!(
            check_joint_command(Side::Left, Some(2), &[0.1, -0.2]),
            Ok(())
        );
        assert_eq!(
            check_joint_command(Side::Right, None, &[0.0]),
            Err(BackendError::NoSuchArm(Side::Right))
        );
        let e = check_joint_command(Side::Left, Some(7), &[0.0; 6]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "left arm: 6 joint values given, the arm has 7 joints"
        );
        let e = check_joint_command(Side::Right, Some(2), &[0.0, f64::NAN]).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("right arm: joint 1 is not finite"),
            "{e}"
        );
    }

    #[test]
    fn state_finds_its_arms() {
        let arm = ArmState {
            q_rad: vec![0.0; 7],
            dq_rad_s: vec![0.0; 7],
            gripper_opening_m: 0.05,
            gripper_force_n: 0.0,
            enabled: true,
        };
        let state = RobotState {
            t_us: 5,
            arms: vec![(Side::Right, arm.clone())],
        };
        assert_eq!(state.arm(Side::Right), Some(&arm));
        assert_eq!(state.arm(Side::Left), None);
    }
}
