//! The live pipeline (issue 5; the way of a datagram to a robot command: docs/architecture.md):
//! which board is which ([`boards`]), each sensor's online filter ([`sensor`]), the online body
//! solver ([`body`]), the live calibration ([`calibrate`]), its magnetometer progress ([`magcal`])
//! and what it asks of the operator ([`prompt`]), the per-arm engagement / hold / e-stop state
//! machine ([`engagement`]), the per-tick teleoperation step ([`teleop`]), the pipeline that joins
//! them ([`live`]), what it tells its observer ([`observer`]), what the recording makes of it
//! ([`record`]), when it ticks ([`schedule`]) and its threaded loop on a UDP endpoint ([`run`]).

pub mod body;
pub mod boards;
pub mod calibrate;
pub mod engagement;
pub mod run;
pub mod live;
pub mod magcal;
pub mod observer;
pub mod prompt;
pub mod record;
pub mod schedule;
pub mod sensor;
pub mod teleop;

pub use engagement::{Engagement, Event, HoldReason, Outcome};
pub use live::{Pipeline, PipelineError, PipelineParams};
