//! Arm motion capture: the 7-DOF arm model of SPEC.md (the paper's Table 2), the three-pose
//! sensor-to-segment calibration (the paper's eq. (16)), closed-form joint angles, the wrist
//! position from segment orientations, and the body solver that turns per-sensor orientations
//! into arm poses at a fixed output rate.

pub mod average;
pub mod body_solver;

pub mod calibration;
pub mod evaluation;
pub mod functional;
pub mod girdle;
pub mod joint_angles;
pub mod joint_centre;
pub mod model;
pub mod pose_check;
pub mod process;
pub mod segment;
pub mod wrist;

pub use body_solver::{arm_row, arm_row_with, slerp_shortest, BodySolver, BodySolverParams, SensorTrack, FLAG_GAP_BRIDGED, FLAG_SATURATED};
pub use calibration::{Calibration, CalibrationError, CalibrationParams, PoseWindows, SensorResidual};
pub use joint_angles::joint_angles;
pub use model::{ArmModel, Pose};
pub use pose_check::{check_pose, PoseCheckParams, PoseFit, PoseMismatch};
pub use segment::{Segment, Side};
pub use wrist::{wrist_torso_m, ArmGeometry};
