//! hapsuit-sim: the simulated world that stands in for the hardware and goes through the same code
//! paths: a subject moving through the calibration protocol and tasks, the IMUs strapped to it with
//! the MPU-9250's errors, a robot following position commands, its grippers and the objects they hold.
//!
//! This file only declares modules, grouped by the part of the world they simulate.

// --- the subject and its IMUs ---
pub mod imu;
pub mod recording;
pub mod subject;

// --- the robot, grippers and objects ---
pub mod gripper;
pub mod gripper_percent;
pub mod objects;
pub mod pinch;
pub mod pinch_station;
pub mod robot;
pub mod robot_world;
