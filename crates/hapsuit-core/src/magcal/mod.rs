//! Magnetometer calibration: the hard-iron offset (a field fixed to the sensor, from magnets and
//! magnetised parts nearby).
//!
//! - [`kalman`]: the paper's recursive Kalman filter on the sphere equation, eqs. (10)–(15),
//!   online while the sensor turns; eq. (15) as printed, or our gated law, and an optional
//!   process noise (off in the paper's mode) so it can follow an offset that changes.
//! - [`sphere_fit`]: offline, the least-squares sphere through a whole recording's readings.

pub mod kalman;
pub mod sphere_fit;

pub use kalman::{HardIronKalman, HardIronKalmanState, MagCalParams, RateLaw};
pub use sphere_fit::{fit_sphere, SphereFit, SphereFitParams};
