//! The `hapsuit-session/1` exchange format (SPEC.md) and the processed result `arms.csv`: parsed
//! from bytes and written to strings here, so the heavy reading stays in Rust; the file system is
//! the caller's (it writes to a temporary file and renames, so nothing is half-written).

pub mod arms_csv;
pub mod calibration_file;
pub mod csv_table;
pub mod device;
pub mod error;
pub mod imu_csv;
pub mod meta;
pub mod number;

pub use arms_csv::{parse_arms_csv, write_arms_csv, ArmRow};
pub use calibration_file::{CalibrationFile, CALIBRATION_FORMAT};
pub use device::DeviceSettings;
pub use error::SessionError;
pub use imu_csv::{parse_imu_csv, write_imu_csv, ImuSeries};
pub use meta::{Phase, SensorInfo, SessionMeta, Subject};
