//! The operator's commands to the pipeline: engagement and the emergency stop through the state
//! machine ([`Engagement`](super::Engagement)) and its robot commands carried out at once; the
//! calibration's retry, quick N-pose and load. Each carried out is told to the observer.

use hapsuit_core::arm::{Calibration, Pose, Side};

use super::super::boards::side_index;
use super::super::engagement::{Action, Event, Outcome};
use super::super::observer::{Observed, Operator};
use super::{tell, Pipeline};

impl Pipeline {
    /// An operator's command ([`Event::Engage`], `Disengage`, `Toggle` of one arm,
    /// `EmergencyStop`, `ReleaseEmergencyStop`), carried out at once: the holds and the robot's
    /// stop reach the back end before this returns; an engagement takes the operator's hand at
    /// the next tick. Recorded unless refused.
    pub fn command(&mut self, event: Event) -> Outcome {
        let op = match &event {
            Event::Engage(s) => Operator::Engage(*s),
            Event::Disengage(s) => Operator::Disengage(*s),
            Event::Toggle(s) => Operator::Toggle(*s),
            Event::EmergencyStop => Operator::EmergencyStop,
            Event::ReleaseEmergencyStop => Operator::ReleaseEmergencyStop,
            other => unreachable!("{other:?} is the pipeline's own event, not an operator's command"),
        };
        let outcome = self.engage_event(event);
        if outcome.ok {
            self.tell_operator(op);
        }
        outcome
    }

    /// `event` through the state machine and its actions carried out, not recorded (a pinch
    /// board's clutch press: its datagram is the record).
    pub(super) fn engage_event(&mut self, event: Event) -> Outcome {
        let mut outcome = self.engagement.handle(event);
        if let Err(e) = self.carry_out(&outcome.actions) {
            outcome.message = format!("{}; but the robot back end failed: {e}", outcome.message);
        }
        outcome
    }

    /// A clutch press as recorded before the commands named their arm (`{"event": "clutch"}`):
    /// it toggled every arm in use that could be toggled. Replays of such recordings only.
    pub fn legacy_clutch(&mut self) {
        for side in Side::BOTH {
            if self.engagement.engaged(side) || self.engagement.blocked(side).is_none() {
                self.command(Event::Toggle(side));
            }
        }
    }

    /// The robot commands of a transition: holds and the robot's stop now, engagements at the
    /// next tick (in `drive`, which has the operator's hand). A failure is also the robot's
    /// error from the next tick on.
    pub(super) fn carry_out(&mut self, actions: &[Action]) -> Result<(), crate::backend::BackendError> {
        let mut first_error = None;
        for action in actions {
            let result = match *action {
                Action::Hold(side) => {
                    let k = side_index(side);
                    self.teleop.arms[k].mapper.disengage();
                    self.teleop.arms[k].target_base = None;
                    self.backend.hold(Some(side))
                }
                Action::Engage(_) => Ok(()),
                Action::EmergencyStop => self.backend.estop(),
                Action::ReleaseEmergencyStop => self.backend.release_estop(),
            };
            if let Err(e) = result {
                self.backend_error.get_or_insert_with(|| e.to_string());
                first_error.get_or_insert(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    }

    /// Redoes the pose the calibration refused ([`super::LiveCalibration::retry_pose`]), recorded.
    pub fn retry_pose(&mut self) -> Result<Pose, String> {
        let pose = self.calibration.retry_pose()?;
        self.tell_operator(Operator::RetryPose);
        Ok(pose)
    }

    /// Starts the quick N-pose re-calibration at `now_us` ([`super::LiveCalibration::quick_n`]),
    /// recorded with its time (and not as a calibration start: it keeps the heading).
    pub fn quick_n(&mut self, now_us: i64) -> Result<(), String> {
        self.calibration.quick_n(now_us)?;
        let t_us = self.view.t_us;
        let result = tell(&mut self.recorder, t_us, Observed::Operator(Operator::QuickN { t_us: now_us, stage: &self.calibration.stage }));
        self.keep_recording_error(result);
        Ok(())
    }

    /// Uses `calibration` from now on ([`super::LiveCalibration::load`]), recorded in full (every
    /// number exactly, so that a replay uses the same).
    pub fn load_calibration(&mut self, calibration: Calibration) {
        self.tell_operator(Operator::LoadCalibration(&calibration));
        self.calibration.load(calibration);
    }

    /// An operator's command to the observer, stamped with the newest tick's time.
    fn tell_operator(&mut self, op: Operator) {
        let result = tell(&mut self.recorder, self.view.t_us, Observed::Operator(op));
        self.keep_recording_error(result);
    }

    /// A write error of an operator's command: returned by the next tick.
    fn keep_recording_error(&mut self, result: Result<(), crate::recording::RecordingError>) {
        if let Err(e) = result {
            self.recording_error.get_or_insert(e);
        }
    }
}
