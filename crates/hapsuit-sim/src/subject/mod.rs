//! The simulated subject: a body with random segment lengths and sensors strapped at unknown
//! orientations, moving through the calibration protocol of SPEC.md and then a task: scripted
//! ([`Timeline::new`]) or as a person following the pipeline's prompts ([`Operator`]).

pub mod body;
pub mod motion;
pub mod operator;
pub mod protocol;
pub mod scenario;

pub use body::{BodyState, SubjectBody};
pub use operator::{Ask, Operator, Task, Traits};
pub use protocol::Timeline;
pub use scenario::Scenario;
