//! The Python module `hapsuit._core`: thin PyO3 wrappers over hapsuit-core. No algorithm lives
//! here; each submodule converts numpy arrays and Python values to the core's types and back.

use pyo3::prelude::*;

mod convert;
mod errors;

// --- orientation ---
mod orientation;

// --- arm motion capture ---
mod arm;
mod arm_tracks;
mod sim_imu;

// --- robot kinematics, teleoperation and haptics ---
mod haptics;
mod offline;
mod robot;
mod sim_robot;
mod teleop;

// --- live system ---
mod proto;
mod engagement;
mod pipeline;
mod snapshot;
mod py_backend;
mod runtime;
mod sim_suit;
mod stepped_suit;
mod fault_proxy;
mod replay;
mod ros1;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // --- orientation ---
    orientation::register(m)?;

    // --- arm motion capture ---
    arm::register(m)?;
    arm_tracks::register(m)?;
    sim_imu::register(m)?;

    // --- robot kinematics, teleoperation and haptics ---
    robot::register(m)?;
    teleop::register(m)?;
    offline::register(m)?;
    haptics::register(m)?;
    sim_robot::register(m)?;

    // --- live system ---
    proto::register(m)?;
    pipeline::register(m)?;
    engagement::register(m)?;
    runtime::register(m)?;
    sim_suit::register(m)?;
    stepped_suit::register(m)?;
    fault_proxy::register(m)?;
    replay::register(m)?;
    ros1::register(m)?;

    Ok(())
}
