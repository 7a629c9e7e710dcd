//! The simulated suit (`hapsuit sim-suit`, spec/sim-suit.md): the simulated subject going
//! through the calibration protocol and a pick-and-place task, played as the suit's boards on the
//! wire protocol: IMU boards, haptic boards running the coupling loop against the set-points they
//! receive, each on its own clock and socket, through an impaired network. For tests, [`stepped`]
//! plays the subject straight into an in-process pipeline on a stepped clock; [`sim_backend`] is the
//! simulated Baxter behind the runtime's robot back-end trait (`hapsuit run --robot sim`); [`offline`]
//! drives it from a processed session through the live pipeline's teleoperation step (`hapsuit teleop`).

pub mod hand_ik;
pub mod pick_place;
pub mod scene;
pub mod haptic_board;
pub mod imu_board;
pub mod offline;
pub mod run;
pub mod sight;
pub mod sim_backend;
pub mod sim_board_clock;
pub mod stepped;
pub mod truth;
pub mod world;

pub use run::{run, BoardReport, SuitConfig, SuitReport};
