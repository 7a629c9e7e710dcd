//! The MCAP recording of a live run, in schemas Foxglove shows without set-up: ROS 1 messages
//! (`ros1msg` schemas, `ros1` encoding) for transforms (`tf2_msgs/TFMessage` on `/tf`), joint
//! states, IMU samples, magnetic field, points (`geometry_msgs/PointStamped`), the URDF and JSON
//! texts (`std_msgs/String`), and three hapsuit messages defined inline
//! (`hapsuit_msgs/HapticForce`, `hapsuit_msgs/RawPacket`, `hapsuit_msgs/Tick`), which Foxglove
//! decodes from the definitions the file carries. What the live pipeline writes on which topic is
//! spec/recording.md (`crate::pipeline::record`).
//!
//! A recording is written to `NAME.mcap.part` in zstd chunks, each closed and flushed to the file
//! every half second of pipeline time (or every N messages), and renamed to `NAME.mcap` when it is
//! finished. After a crash or a kill the `.part` file is readable up to its last flushed chunk.
//!
//! - [`ros1`]: ROS 1 serialisation of the messages.
//! - [`schemas`]: their `ros1msg` definitions.
//! - [`writer`]: the [`Recorder`].
//! - [`sink`]: a recorder on its own thread behind a bounded queue ([`RecordingSink`]).
//! - [`reader`]: reading a recording back, finished or cut short.
//! - [`decode`]: its messages read back from their ROS 1 bytes.
//! - [`markers`]: a simulated world's table and objects as markers (`/scene/markers`).

pub mod decode;
pub mod reader;
pub mod ros1;
#[macro_use]
pub mod schemas;
pub mod markers;
pub mod sink;
pub mod writer;

pub use reader::{read_recording, RecordedMessage, Recording};
pub use ros1::{FrameTransform, HapticSample};
pub use schemas::MessageSchema;
pub use sink::RecordingSink;
pub use writer::{Recorder, RecorderOptions, RecordingError};
