//! Control packets (spec/protocol.md, "Control"), one module per kind: discovery and handshake
//! (Hello, Welcome), heartbeats, time-sync ping/pong, device configuration and the operator's
//! prompts.

use crate::error::{Invalid, ProtoError};

mod config;
mod handshake;
mod heartbeat;
mod prompt;
mod time_sync;

pub use config::Config;
pub(crate) use config::CONFIG_LEN;
pub use handshake::{Capabilities, FirmwareVersion, Hello, Welcome};
pub(crate) use handshake::{HELLO_LEN, WELCOME_LEN};
pub use heartbeat::{
    Heartbeat, INPUT_CLUTCH, STATUS_HAPTIC_FAULT, STATUS_IMU_FAULT, STATUS_LOW_BATTERY, STATUS_MAG_FAULT,
};
pub(crate) use heartbeat::HEARTBEAT_LEN;
pub use prompt::{Prompt, PromptStep, SIDE_LEFT, SIDE_RIGHT};
pub(crate) use prompt::PROMPT_LEN;
pub use time_sync::{Ping, Pong};
pub(crate) use time_sync::{PING_LEN, PONG_LEN};

fn bad((field, expected): Invalid) -> ProtoError {
    ProtoError::BadField { field, expected }
}
