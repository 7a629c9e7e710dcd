//! One tick: the board links and the live calibration advanced, the robot read, the safety state
//! machine fed what the tick sees (calibration, stale data, the robot's fault) and its holds
//! carried out; then the arms driven (`drive.rs`), the haptics (`haptics.rs`), the prompt, and the
//! tick's figures to the observer.

use hapsuit_core::arm::{Segment, Side};

use super::super::body::chain;
use super::super::boards::side_index;
use super::super::engagement::{Event, HoldReason, RobotFault};
use super::super::observer::{ArmRecord, Observed, TickRecord};
use super::super::prompt::step_name;
use super::{tell, Pipeline, PipelineError};

impl Pipeline {
    /// One tick at `now_us`.
    pub fn tick(&mut self, now_us: i64) -> Result<(), PipelineError> {
        self.tick_start_ns = self.stopwatch.now_ns();
        let fresh = std::mem::take(&mut self.fresh);
        let dt_s = self.last_tick_us.map_or(1.0 / self.params.rate_hz, |t| ((now_us - t) as f64 * 1e-6).max(1e-6));
        self.last_tick_us = Some(now_us);
        if let Some(e) = self.recording_error.take() {
            return Err(e.into());
        }
        tell(&mut self.recorder, now_us, Observed::TickStart { index: self.view.ticks, stage: &self.calibration.stage })?;
        self.receiver.poll(now_us);
        // Board (re)connections show in the sessions of their data (see `datagram`).
        self.receiver.take_events().for_each(drop);
        let had_calibration = self.calibration.result.is_some();
        let stage_before = self.recorder.is_some().then(|| self.calibration.stage.clone());
        self.calibration.tick(now_us, &self.sensors);
        if let Some(before) = &stage_before {
            let c = &self.calibration;
            tell(&mut self.recorder, now_us, Observed::Calibration { before, after: &c.stage, events: &c.events, result: c.result.as_ref() })?;
        }
        let (fault, enabled) = self.read_robot();
        let error = match &fault {
            Some(RobotFault::Error(e)) => Some(e.as_str()),
            _ => None,
        };
        tell(&mut self.recorder, now_us, Observed::RobotStatus { enabled, error })?;
        let (calibrated, stale) = self.data_conditions(now_us);
        let actions = self.engagement.observe(calibrated, stale, fault);
        // A hold that fails is the robot's error at the next tick, which holds again.
        let _ = self.carry_out(&actions);
        if !had_calibration && self.calibration.result.is_some() && self.params.engage_after_calibration {
            for side in Side::BOTH {
                self.engage_event(Event::Engage(side));
            }
        }
        self.view.t_us = now_us;
        self.view.ticks += 1;
        self.view.robot_enabled = enabled;
        self.drive(now_us, dt_s, &fresh)?;
        self.view.hold = self.pipeline_hold();
        self.view.hold_ticks += u64::from(self.view.hold.is_some());
        self.haptics(now_us, dt_s);
        self.prompt(now_us)?;
        self.tell_tick_end(now_us)?;
        self.backend.advance(dt_s);
        // The world's objects where the tick has moved them.
        self.tell_scene(now_us)
    }

    /// Whether the samples the next tick needs are in: every sensor of the chains of the engaged
    /// arms has had one since the last tick, or, while no arm is engaged (warm-up, calibration,
    /// between clutch presses), of every arm in use. The live loop ticks on that
    /// ([`super::super::schedule`]). An arm that is held is commanded nothing new, so the right
    /// arm's command does not wait for a left-arm board (that wait was the whole 6 ms median of
    /// arrival → command with one arm engaged, `make bench-pipeline`); the held arm's samples are
    /// filtered as they come and used at the next tick.
    pub fn samples_in(&self) -> bool {
        let engaged = Side::BOTH.map(|s| self.in_use[side_index(s)] && self.engagement.engaged(s));
        let needed = if engaged.contains(&true) { engaged } else { self.in_use };
        let mut sides = Side::BOTH.into_iter().filter(|s| needed[side_index(*s)]).peekable();
        sides.peek().is_some() && sides.flat_map(chain).all(|seg| self.fresh[seg.index()])
    }

    /// What the robot reports at this tick: each arm in use read into `measured` (a read that
    /// fails, or a command that failed since the last tick, is the robot's error), and whether
    /// every arm read enabled.
    fn read_robot(&mut self) -> (Option<RobotFault>, bool) {
        let mut error = self.backend_error.take();
        let mut enabled = true;
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            if self.in_use[k] {
                match self.backend.arm_state_into(side, &mut self.measured[k]) {
                    Ok(()) => enabled &= self.measured[k].enabled,
                    Err(e) => {
                        error.get_or_insert_with(|| e.to_string());
                        enabled = false;
                    }
                }
            }
        }
        let fault = match (error, enabled) {
            (Some(e), _) => Some(RobotFault::Error(e)),
            (None, false) => Some(RobotFault::Disabled),
            (None, true) => None,
        };
        (fault, enabled)
    }

    /// Per side: whether the calibration mounts every sensor of its chain, and the first of them
    /// whose newest estimate is older than `stale_us` at `now_us` (or that has none).
    fn data_conditions(&self, now_us: i64) -> ([bool; 2], [Option<Segment>; 2]) {
        let cal = self.calibration.result.as_ref();
        let calibrated = Side::BOTH.map(|side| cal.is_some_and(|c| chain(side).iter().all(|seg| c.mountings.iter().any(|(s, _)| s == seg))));
        let stale = Side::BOTH.map(|side| {
            chain(side).into_iter().find(|seg| self.sensors[seg.index()].newest.is_none_or(|e| now_us - e.t_us > self.params.stale_us))
        });
        (calibrated, stale)
    }

    /// Why no arm is driven, if none is: the first blocking reason of the arms in use, else
    /// awaiting the clutch.
    fn pipeline_hold(&self) -> Option<HoldReason> {
        let sides = || Side::BOTH.into_iter().filter(|s| self.in_use[side_index(*s)]);
        if sides().any(|s| self.engagement.engaged(s)) {
            return None;
        }
        Some(sides().find_map(|s| self.engagement.blocked(s)).unwrap_or(HoldReason::AwaitingClutch))
    }

    /// Sends the prompt to the boards that show it; a change is told to the observer.
    fn prompt(&mut self, now_us: i64) -> Result<(), PipelineError> {
        let p = self.current_prompt();
        if self.prompter.tick(now_us, p, &mut self.receiver) {
            let message = self.calibration.view().message;
            let what = Observed::Prompt { step: step_name(p.step), attempt: p.attempt, sides: p.sides, message: message.as_deref() };
            tell(&mut self.recorder, now_us, what)?;
        }
        Ok(())
    }

    /// The tick's figures to the observer (built only when there is one): an arm that holds for
    /// stale data, no calibration or the robot is not solved, and its older values are not told.
    fn tell_tick_end(&mut self, now_us: i64) -> Result<(), PipelineError> {
        if self.recorder.is_none() {
            return Ok(());
        }
        let gripper_command_m: [Option<f64>; 2] = std::array::from_fn(|k| self.gripper_target(k).map(|c| c.opening_m));
        let arms = std::array::from_fn(|k| {
            let side = Side::BOTH[k];
            let solved = self.solved[k];
            let measured = &self.measured[k];
            let pinch = &self.pinch[k];
            ArmRecord {
                joint_names: &self.robot_joint_names[k],
                measured,
                contact_truth_n: self.in_use[k].then(|| self.backend.gripper_contact_truth_n(side)).flatten(),
                q_human_rad: self.view.q_human_rad[k].as_ref().filter(|_| solved),
                wrist_torso_m: self.view.wrist_torso_m[k].filter(|_| solved),
                // What `drive` and `haptics` commanded at this tick.
                command_rad: self.teleop.engaged(k).then(|| &self.teleop.arms[k].q_cmd_rad[..]),
                gripper_command_m: gripper_command_m[k],
                haptic: pinch.x_f_m.map(|x_f| (pinch.force_cmd_n, x_f, self.params.finger_map.gripper_to_finger(measured.gripper_opening_m))),
            }
        });
        let record = TickRecord { q_earth_sensor: std::array::from_fn(|k| self.sensors[k].newest.map(|e| e.q_earth_sensor)), arms };
        tell(&mut self.recorder, now_us, Observed::TickEnd(&record))?;
        Ok(())
    }
}
