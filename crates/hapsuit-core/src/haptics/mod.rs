//! Haptic rendering at the pinch devices: the paper's virtual coupling, eq. (17),
//! F = −K_h(X_f − X_g) − B_h(Ẋ_f − Ẋ_g), between the operator's finger distance X_f and the
//! gripper's opening X_g (mapped into finger distance), run at 1 kHz; the gripper's position
//! reference from the same law; the passivity condition the gains must meet; force saturation and
//! a gain ramp at start. The project's default coupling is force reflection through a local
//! contact model ([`ForceReflection`]), which the board renders with the one-sided form of the same
//! law ([`push_force`]). The laws ([`coupling_force`], [`push_force`]) are the ones the firmware
//! runs, held equal to it by `spec/vectors/haptic_coupling.json` (see `spec/haptics.md`); the
//! device's constants come from `spec/pinch_device.toml` ([`PinchDevice`]). The passivity
//! observer ([`PassivityObserver`]) counts the energy given to the finger.

mod coupling;
mod device;
mod error;
mod evaluate;
mod finger_map;
mod host;
mod passivity;
mod reflect;
mod renderer;

pub use coupling::{coupling_force, push_force, CouplingGains, DevicePort};
pub use device::{PinchDevice, PINCH_DEVICE_KEYS, PINCH_DEVICE_TOML};
pub use error::HapticsError;
pub use evaluate::{evaluate, EvalParams, HapticMetrics, HapticTrace};
pub use finger_map::FingerGripperMap;
pub use host::{BoardMode, BoardSetpoint, HostCoupling};
pub use passivity::{energy_to_finger_j, PassivityController, PassivityObserver};
pub use reflect::{CouplingMethod, FingerHeard, ForceReflection, GripperCommand, PushEntry, ReflectContact, ReflectParams};
pub use renderer::{HapticOutput, HapticParams, HapticRenderer};
