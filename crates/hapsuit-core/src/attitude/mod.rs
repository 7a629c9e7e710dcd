//! Attitude filters: from gyroscope, accelerometer and (calibrated) magnetometer samples to the
//! sensor's orientation `q_earth_sensor` in the NWU earth frame (x north, y west, z up).
//!
//! - [`paper`]: the paper's filter, eqs. (1)–(6): gyroscope integration blended with one normalised
//!   gradient-descent step on the accelerometer/magnetometer objective.
//! - [`paper_lanes`]: the same filter for several sensors side by side, in SIMD lanes.
//! - [`gradient`]: that objective's gradient (eqs. (3)–(5)), shared by the filter and its tests.
//! - [`init`]: the starting orientation from one accelerometer (and magnetometer) sample.
//! - [`hapsuit`]: hapsuit's own filter (gyroscope strapdown in an inertial frame, inclination from
//!   the accelerometer low-passed in that frame, heading from the magnetometer with an online
//!   hard-iron calibration that follows magnets attached to the sensor).

pub mod gradient;
pub mod hapsuit;
pub mod init;
pub mod paper;
pub mod paper_lanes;

pub use paper::{PaperAttitude, PaperAttitudeParams, PaperAttitudeState};
pub use paper_lanes::{LaneSamples, PaperLanes};
