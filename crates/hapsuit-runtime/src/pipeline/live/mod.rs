//! The live pipeline: datagrams in ([`Pipeline::datagram`], `datagram.rs`: receive stage, then
//! each IMU sample through its sensor's filter as it arrives), and a tick ([`Pipeline::tick`],
//! `tick.rs`: board links and pings, the live calibration, the robot read and the safety state
//! machine fed; `drive.rs`: the online body solver, mapping + CLIK + safety filter to the robot
//! back end; `haptics.rs`: the grippers from the pinch devices and the haptic set-points back to
//! them). The operator's commands are `commands.rs`'s.
//!
//! Safety: which arm follows the operator and why the others hold is [`Engagement`]'s (the state
//! machine of `engagement/`); the pipeline feeds it and carries out its [`super::engagement::Action`]s
//! on the robot. An arm holds (its measured joints are commanded) while a sensor of its chain has
//! an estimate older than `stale_us` (from the tick that sees it), while it has no calibration,
//! while the robot reports itself disabled or in error, and on an emergency stop (at once, in the
//! command, then the robot's own stop). After a hold an arm moves again only when the operator
//! engages it ([`Pipeline::command`]: the dashboard's `engage`, or the clutch button of its own
//! side's pinch board, a toggle).
//!
//! Time: every instant comes from the caller (the pipeline clock); the stages' own durations
//! (the latency figures) from the injected [`Stopwatch`] ([`Pipeline::set_stopwatch`]).
//! What happens is told to the recording as [`Observed`] events (`observer.rs`), never written by
//! a stage itself.

mod commands;
mod datagram;
mod drive;
mod haptics;
mod params;
mod tick;

pub use haptics::wire_setpoint;
pub use params::{PinchView, PipelineError, PipelineParams, TickView};

use hapsuit_core::arm::Side;
use hapsuit_core::haptics::{CouplingGains, ForceReflection, HostCoupling, PinchDevice};
use hapsuit_core::orientation::{build, Method};
use hapsuit_proto::SuitKey;

use super::calibrate::LiveCalibration;
use super::engagement::Engagement;
use super::observer::Observed;
use super::prompt::{prompt_now, Prompter};
use super::record::observer::RecordingObserver;
use super::sensor::SensorFilter;
use super::teleop::Teleop;
use crate::backend::{ArmState, RobotBackend};
use crate::clock::Stopwatch;
use crate::receiver::Receiver;
use crate::recording::markers::SceneShapes;
use crate::recording::{Recorder, RecordingError};
use crate::stats::LatencyStats;

pub struct Pipeline {
    pub params: PipelineParams,
    pub receiver: Receiver,
    pub sensors: [SensorFilter; 7],
    pub calibration: LiveCalibration,
    pub teleop: Teleop,
    /// Which arm is engaged, and why the others hold.
    pub engagement: Engagement,
    pub backend: Box<dyn RobotBackend>,
    pub latency: LatencyStats,
    pub pinch: [PinchView; 2],
    pub view: TickView,
    /// The run's MCAP recording, if one is made ([`Pipeline::record_to`]): the observer of the
    /// pipeline's events.
    pub recorder: Option<RecordingObserver>,
    /// What the stages time themselves with.
    stopwatch: Stopwatch,
    /// What a recording needs to replay the run: the receiver's session seed and the key's id;
    /// a write error of an operator event (returned by the next tick).
    session_seed: u32,
    key_id: String,
    recording_error: Option<RecordingError>,
    robot_joint_names: [Vec<String>; 2],
    /// Newest datagram arrival whose samples a command used, per sensor [µs].
    arrival_us: [i64; 7],
    /// Per sensor: a sample was used since the last tick (the next tick's are in: [`Pipeline::samples_in`]).
    fresh: [bool; 7],
    /// The stopwatch at the current tick's start: a command's time is the tick's plus this.
    tick_start_ns: i64,
    /// The link session each sensor's samples came in.
    session: [u32; 7],
    /// Per board id: its clutch input is down (each board reports only its own input).
    clutch_down: [bool; 256],
    /// A robot command that failed since the last tick: the robot is in error from that tick on.
    backend_error: Option<String>,
    /// The arms solved at this tick (their chain calibrated and fresh, the robot well).
    solved: [bool; 2],
    measured: [ArmState; 2],
    /// The host's side of each pinch device's coupling.
    coupling: [HostCoupling; 2],
    last_tick_us: Option<i64>,
    /// The back end's arms (left, right): an arm not in use is never read, engaged or commanded.
    in_use: [bool; 2],
    /// What the operator is asked for, sent to the boards that show it.
    prompter: Prompter,
}

fn empty_arm() -> ArmState {
    ArmState { q_rad: Vec::with_capacity(8), dq_rad_s: Vec::with_capacity(8), gripper_opening_m: 0.0, gripper_force_n: 0.0, enabled: false }
}

/// `what` at `t_us` to the observer, if there is one.
fn tell(observer: &mut Option<RecordingObserver>, t_us: i64, what: Observed) -> Result<(), RecordingError> {
    match observer {
        Some(o) => o.observe(t_us, &what),
        None => Ok(()),
    }
}

impl Pipeline {
    pub fn new(
        params: PipelineParams,
        key: SuitKey,
        session_seed: u32,
        urdf_text: &str,
        backend: Box<dyn RobotBackend>,
    ) -> Result<Self, PipelineError> {
        let key_id = crate::replay::params::key_id(&key);
        // Live, the suit has just been switched on: its magnetometers' offsets are unknown (and
        // may be large) and so are its gyroscopes' biases, so hapsuit's filter learns them from
        // power-on unless told otherwise.
        let mut filter_params = params.filter_params.clone();
        if params.method == Method::Hapsuit {
            for name in ["hard_iron_from_power_on", "gyr_bias_from_power_on"] {
                if !filter_params.iter().any(|(n, _)| n == name) {
                    filter_params.set(name, true);
                }
            }
        }
        let est = build(params.method, &filter_params).map_err(PipelineError::Filter)?;
        let teleop = Teleop::baxter(urdf_text, &params.human, params.table_z_m, 1.0 / params.rate_hz)?;
        let sides = backend.sides();
        let in_use = Side::BOTH.map(|s| sides.contains(&s));
        // The pinch devices' 1 kHz loop on the device of spec/pinch_device.toml.
        let reflect = ForceReflection::new(params.reflect, PinchDevice::spec().port(1e-3)).map_err(PipelineError::Haptics)?;
        let paper_gains = CouplingGains {
            k_h_n_per_m: f64::from(params.coupling_stiffness_n_per_m),
            b_h_n_s_per_m: f64::from(params.coupling_damping_n_s_per_m),
            f_max_n: f64::from(params.coupling_force_max_n),
        };
        let coupling = HostCoupling::new(params.haptic_method, params.finger_map, paper_gains, reflect);
        Ok(Self {
            in_use,
            engagement: Engagement::new(in_use),
            robot_joint_names: [teleop.arms[0].model.joint_names().to_vec(), teleop.arms[1].model.joint_names().to_vec()],
            receiver: Receiver::new(key, params.receiver.clone(), session_seed),
            sensors: std::array::from_fn(|_| SensorFilter::new(est.clone(), &params.calibration.still)),
            calibration: LiveCalibration::new(params.calibration),
            teleop,
            backend,
            latency: LatencyStats::default(),
            pinch: [PinchView::default(); 2],
            view: TickView::default(),
            recorder: None,
            stopwatch: Stopwatch::monotonic(),
            session_seed,
            key_id,
            recording_error: None,
            arrival_us: [i64::MIN; 7],
            fresh: [false; 7],
            tick_start_ns: 0,
            session: [0; 7],
            clutch_down: [false; 256],
            backend_error: None,
            solved: [false; 2],
            measured: [empty_arm(), empty_arm()],
            coupling: [coupling.clone(), coupling],
            last_tick_us: None,
            prompter: Prompter::default(),
            params,
        })
    }

    /// Times the stages with `stopwatch` from now on (real monotonic time unless told).
    pub fn set_stopwatch(&mut self, stopwatch: Stopwatch) {
        self.stopwatch = stopwatch;
    }

    /// Records the run from now on into `recorder`, starting with the robot's URDF.
    pub fn record_to(&mut self, recorder: Recorder, t_us: i64, urdf_text: &str) -> Result<(), PipelineError> {
        let json = crate::replay::params::to_json(&self.params, self.session_seed, &self.key_id, self.view.ticks, self.receiver.boards().len());
        self.recorder = Some(RecordingObserver::start(recorder, t_us, &json, urdf_text)?);
        Ok(())
    }

    /// The robot world's table and objects' shapes for the recording being made: from now on
    /// the back end's objects (`RobotBackend::objects`) are recorded where it has them, as
    /// markers on `/scene/markers` every 50 ms (spec/recording.md), the first at `t_us`. Nothing
    /// without a recording.
    pub fn record_scene(&mut self, shapes: SceneShapes, t_us: i64) -> Result<(), PipelineError> {
        if let Some(rec) = self.recorder.as_mut() {
            rec.set_scene(shapes);
        }
        self.tell_scene(t_us)
    }

    /// The scene's markers, when recording with shapes and they are due.
    fn tell_scene(&mut self, t_us: i64) -> Result<(), PipelineError> {
        let Some(rec) = self.recorder.as_mut().filter(|r| r.scene_due(t_us)) else { return Ok(()) };
        let objects: Vec<_> = self.backend.objects().into_iter().map(|(name, p, held)| (name, p, held.is_some())).collect();
        rec.scene(t_us, &objects)?;
        Ok(())
    }

    /// Ends the recording: its final path.
    pub fn finish_recording(&mut self) -> Result<Option<std::path::PathBuf>, PipelineError> {
        Ok(match self.recorder.take() {
            Some(r) => Some(r.finish()?),
            None => None,
        })
    }

    /// Output period [µs].
    pub fn period_us(&self) -> i64 {
        (1e6 / self.params.rate_hz).round() as i64
    }

    pub fn estop(&self) -> bool {
        self.engagement.estop()
    }

    /// What the operator is asked for now ([`super::prompt`]).
    pub fn current_prompt(&self) -> hapsuit_proto::Prompt {
        prompt_now(&self.calibration, Side::BOTH.map(|s| self.engagement.hold(s)))
    }
}
