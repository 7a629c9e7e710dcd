//! The arms driven at a tick: the operator's arms solved (each whose chain is calibrated and
//! fresh, with the robot well), the engagements asked since the last tick taken at the hands
//! now, and every engaged arm through mapping and CLIK to the robot back end.

use hapsuit_core::arm::Side;
use hapsuit_core::mapping::hand_pose_torso;
use nalgebra::{Isometry3, Vector3};

use super::super::body::{chain, solve_arm};
use super::super::engagement::{Event, HoldReason};
use super::{Pipeline, PipelineError};
use crate::stats::Stage;

impl Pipeline {
    /// `fresh`: per sensor, whether this tick has a new sample of it.
    pub(super) fn drive(&mut self, now_us: i64, dt_s: f64, fresh: &[bool; 7]) -> Result<(), PipelineError> {
        self.solved = Side::BOTH.map(|s| !matches!(self.engagement.blocked(s), Some(r) if r != HoldReason::NotInUse));
        let Some(cal) = self.calibration.result.as_ref().filter(|_| self.solved.iter().any(|s| *s)) else { return Ok(()) };
        let t0 = self.stopwatch.now_ns();
        let mut hands: [Option<Isometry3<f64>>; 2] = [None, None];
        for k in (0..2).filter(|k| self.solved[*k]) {
            let arm = &self.params.human[k];
            let row = solve_arm(arm, cal, &self.sensors, now_us);
            self.view.wrist_torso_m[k] = row.as_ref().map(|r| r.wrist_torso_m);
            self.view.q_human_rad[k] = row.as_ref().map(|r| r.q_rad);
            hands[k] = row.map(|r| hand_pose_torso(arm, &Vector3::from(r.wrist_torso_m), &r.q_rad));
        }
        self.latency.record(Stage::Body, self.stopwatch.us_since(t0));
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            if self.engagement.engaged(side) && !self.teleop.engaged(k) {
                match &hands[k] {
                    Some(h) => self.teleop.engage(k, h, &self.measured[k].q_rad)?,
                    // Not solvable although nothing blocks it (cannot happen with a fresh,
                    // mounted chain): it holds rather than engage later unasked.
                    None => {
                        self.engage_event(Event::Disengage(side));
                    }
                }
            }
        }
        if !(0..2).any(|k| self.teleop.engaged(k)) {
            return Ok(());
        }
        let stopwatch = &self.stopwatch;
        let times = self.teleop.tick(&hands, dt_s, || stopwatch.now_ns() / 1000)?;
        self.latency.record(Stage::Mapping, times.mapping_us);
        self.latency.record(Stage::Clik, times.clik_us);
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            self.view.target_base_m[k] = self.teleop.arms[k].target_base.map(|t| t.translation.vector.into());
            if !self.teleop.engaged(k) {
                continue;
            }
            if let Err(e) = self.backend.command_joints(side, &self.teleop.arms[k].q_cmd_rad) {
                self.backend_error.get_or_insert_with(|| e.to_string());
            }
            // From the arrival of the chain's last sample to now: the tick's time and its work so
            // far. A tick without a new sample of the arm (a deadline's, every board late) has no
            // arrival to command; its samples' age is not this figure.
            let command_us = now_us + self.stopwatch.us_since(self.tick_start_ns);
            let last_arrival_us = chain(side).into_iter().filter(|seg| fresh[seg.index()]).map(|seg| self.arrival_us[seg.index()]).max();
            if let Some(a) = last_arrival_us {
                self.latency.record(Stage::ArrivalToCommand, command_us - a);
            }
            // The oldest sample the command stands on, fresh or not (a sensor never heard has
            // no arrival: the arm is not solved without it).
            let oldest_arrival_us = chain(side).into_iter().map(|seg| self.arrival_us[seg.index()]).min().filter(|a| *a != i64::MIN);
            if let Some(a) = oldest_arrival_us {
                self.latency.record(Stage::OldestSampleAge, command_us - a);
            }
        }
        Ok(())
    }
}
