//! Which robot arm follows the operator, and why the others hold: the live pipeline's safety state
//! machine, on its own (no sockets, threads or clocks). Events in ([`Event`]: the operator's
//! engage / disengage / toggle per arm, the emergency stop and its release, a sensor's data going
//! stale and coming back, the robot disabled or in error and well again, an arm's calibration done
//! or lost), per-arm states and the robot commands to carry out ([`Action`]) out.
//!
//! The rules (ARCHITECTURE.md, "safe by default"):
//! - Every operator command names its arm and means one thing: engage never disengages, a second
//!   disengage is a no-op and says so; `toggle` (a pinch board's clutch button) flips only its own
//!   arm.
//! - An arm is engaged only by the operator. Whatever disengaged it (the operator, an emergency
//!   stop, stale data, the robot, the calibration), it stays disengaged, holding, until the
//!   operator engages it again once nothing blocks it.
//! - The emergency stop holds both arms at once, then stops the robot ([`Action::EmergencyStop`]);
//!   it is latched until released, and a release engages nothing.
//! - A robot that is disabled or in error (on Baxter one state for the whole robot) disengages and
//!   holds both arms.

use hapsuit_core::arm::{Segment, Side};

/// Why an arm holds (is not driven by the operator).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HoldReason {
    /// The robot has no such arm in use.
    NotInUse,
    EmergencyStop,
    /// The robot reports itself disabled (its own e-stop, another client).
    RobotDisabled,
    /// The robot back end failed (its message: [`Engagement::robot_error`]).
    RobotError,
    /// No calibration of this arm's sensors yet.
    NoCalibration,
    /// A sensor of this arm's chain has data older than the limit (or none).
    Stale(Segment),
    /// Nothing blocks the arm: it waits for the operator's engage (or its pinch board's clutch).
    AwaitingClutch,
}

impl HoldReason {
    pub fn describe(self) -> String {
        match self {
            HoldReason::NotInUse => "this arm is not in use".into(),
            HoldReason::EmergencyStop => "emergency stop".into(),
            HoldReason::RobotDisabled => "the robot is disabled (its e-stop, or another client)".into(),
            HoldReason::RobotError => "the robot back end reports an error".into(),
            HoldReason::NoCalibration => "no calibration yet".into(),
            HoldReason::Stale(s) => format!("no fresh data from the {s} sensor"),
            HoldReason::AwaitingClutch => "press the clutch to resume".into(),
        }
    }

    /// Whether the operator may engage the arm now.
    pub fn blocks(self) -> bool {
        self != HoldReason::AwaitingClutch
    }
}

/// What the robot reports that keeps it from being driven.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RobotFault {
    Disabled,
    /// A back-end error, its message.
    Error(String),
}

/// What happens to the pipeline.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    Engage(Side),
    Disengage(Side),
    /// A clutch button's press: disengages the arm if engaged, else engages it.
    Toggle(Side),
    EmergencyStop,
    ReleaseEmergencyStop,
    /// A sensor of the side's chain has gone stale (the torso's: both sides get one each).
    Stale(Side, Segment),
    /// The side's chain has fresh data again.
    DataBack(Side),
    Robot(RobotFault),
    /// The robot is enabled and without error again.
    RobotOk,
    /// The side's sensors are calibrated (mounted) / no longer.
    CalibrationDone(Side),
    CalibrationLost(Side),
}

/// A robot command a transition asks for, in the order given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Hold this arm at its measured joints (its gripper keeps its last command), and disengage
    /// its mapping.
    Hold(Side),
    /// Engage this arm's mapping at the next tick: the operator's hand now onto the fingertip at
    /// the measured joints.
    Engage(Side),
    /// The robot's own stop (Baxter: `/robot/set_super_stop`), after the arms were held.
    EmergencyStop,
    /// The robot's stop released (Baxter: reset and enable); nothing is engaged.
    ReleaseEmergencyStop,
}

/// What an event did: `ok` false for a command refused (a reason in `message`), `changed` false
/// for one that changed nothing (a second disengage), the robot commands to carry out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outcome {
    pub ok: bool,
    pub changed: bool,
    pub message: String,
    pub actions: Vec<Action>,
}

impl Outcome {
    fn done(message: String, actions: Vec<Action>) -> Self {
        Self { ok: true, changed: true, message, actions }
    }
    fn no_op(message: String) -> Self {
        Self { ok: true, changed: false, message, actions: Vec::new() }
    }
    fn refused(message: String) -> Self {
        Self { ok: false, changed: false, message, actions: Vec::new() }
    }
}

fn k(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

/// The state: per arm whether it is engaged, and what blocks engagement.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Engagement {
    in_use: [bool; 2],
    engaged: [bool; 2],
    estop: bool,
    robot: Option<RobotFault>,
    calibrated: [bool; 2],
    stale: [Option<Segment>; 2],
}

impl Engagement {
    /// Both arms disengaged, no calibration, data fresh, robot well; `in_use`: the robot's arms
    /// (left, right).
    pub fn new(in_use: [bool; 2]) -> Self {
        Self { in_use, engaged: [false; 2], estop: false, robot: None, calibrated: [false; 2], stale: [None; 2] }
    }

    pub fn engaged(&self, side: Side) -> bool {
        self.engaged[k(side)]
    }

    pub fn estop(&self) -> bool {
        self.estop
    }

    /// What the robot reports that stops it, if anything.
    pub fn robot_fault(&self) -> Option<&RobotFault> {
        self.robot.as_ref()
    }

    /// The back end's error message while it is in error.
    pub fn robot_error(&self) -> Option<&str> {
        match &self.robot {
            Some(RobotFault::Error(e)) => Some(e),
            _ => None,
        }
    }

    /// What keeps `side` from being engaged, most important first, if anything does.
    pub fn blocked(&self, side: Side) -> Option<HoldReason> {
        let i = k(side);
        if !self.in_use[i] {
            Some(HoldReason::NotInUse)
        } else if self.estop {
            Some(HoldReason::EmergencyStop)
        } else if let Some(f) = &self.robot {
            Some(match f {
                RobotFault::Disabled => HoldReason::RobotDisabled,
                RobotFault::Error(_) => HoldReason::RobotError,
            })
        } else if !self.calibrated[i] {
            Some(HoldReason::NoCalibration)
        } else {
            self.stale[i].map(HoldReason::Stale)
        }
    }

    /// Why `side` holds, `None` while it is engaged (driven).
    pub fn hold(&self, side: Side) -> Option<HoldReason> {
        if self.engaged(side) {
            None
        } else {
            Some(self.blocked(side).unwrap_or(HoldReason::AwaitingClutch))
        }
    }

    /// Disengages every engaged arm for which `blocked` now holds: their holds.
    fn disengage_blocked(&mut self) -> Vec<Action> {
        let mut actions = Vec::new();
        for side in Side::BOTH {
            if self.engaged(side) && self.blocked(side).is_some() {
                self.engaged[k(side)] = false;
                actions.push(Action::Hold(side));
            }
        }
        actions
    }

    /// Carries out `event`.
    pub fn handle(&mut self, event: Event) -> Outcome {
        match event {
            Event::Engage(side) => self.engage(side),
            Event::Disengage(side) => self.disengage(side),
            Event::Toggle(side) if self.engaged(side) => self.disengage(side),
            Event::Toggle(side) => self.engage(side),
            Event::EmergencyStop if self.estop => Outcome::no_op("the emergency stop is already on".into()),
            Event::EmergencyStop => {
                self.estop = true;
                self.engaged = [false; 2];
                // Both arms at once (engaged or not: one may still be on its way to its last
                // command), then the robot's own stop.
                let mut actions: Vec<Action> = Side::BOTH.into_iter().filter(|s| self.in_use[k(*s)]).map(Action::Hold).collect();
                actions.push(Action::EmergencyStop);
                Outcome::done("emergency stop: both arms hold, the robot is stopped".into(), actions)
            }
            Event::ReleaseEmergencyStop if !self.estop => Outcome::no_op("no emergency stop to release".into()),
            Event::ReleaseEmergencyStop => {
                self.estop = false;
                Outcome::done("emergency stop released: the arms stay disengaged until engaged".into(), vec![Action::ReleaseEmergencyStop])
            }
            Event::Stale(side, segment) => self.condition(|s| s.stale[k(side)] = Some(segment), format!("{} arm: no fresh data from the {segment} sensor", side.name())),
            Event::DataBack(side) => self.condition(|s| s.stale[k(side)] = None, format!("{} arm: data fresh again", side.name())),
            Event::CalibrationDone(side) => self.condition(|s| s.calibrated[k(side)] = true, format!("{} arm: calibrated", side.name())),
            Event::CalibrationLost(side) => self.condition(|s| s.calibrated[k(side)] = false, format!("{} arm: no calibration", side.name())),
            Event::Robot(fault) => {
                let message = match &fault {
                    RobotFault::Disabled => HoldReason::RobotDisabled.describe(),
                    RobotFault::Error(e) => format!("robot back end: {e}"),
                };
                self.condition(|s| s.robot = Some(fault), message)
            }
            Event::RobotOk => self.condition(|s| s.robot = None, "the robot is enabled and well".into()),
        }
    }

    /// A change of what blocks the arms (`set`), then the holds it calls for; a no-op when the
    /// state is as it was.
    fn condition(&mut self, set: impl FnOnce(&mut Self), message: String) -> Outcome {
        let before = self.clone();
        set(self);
        if *self == before {
            return Outcome::no_op(message);
        }
        let actions = self.disengage_blocked();
        Outcome::done(message, actions)
    }

    fn engage(&mut self, side: Side) -> Outcome {
        let name = side.name();
        if self.engaged(side) {
            return Outcome::no_op(format!("the {name} arm is already engaged"));
        }
        if let Some(why) = self.blocked(side) {
            return Outcome::refused(format!("cannot engage the {name} arm: {}", why.describe()));
        }
        self.engaged[k(side)] = true;
        Outcome::done(format!("{name} arm engaged"), vec![Action::Engage(side)])
    }

    fn disengage(&mut self, side: Side) -> Outcome {
        let name = side.name();
        if !self.engaged(side) {
            return Outcome::no_op(format!("the {name} arm is not engaged: nothing to disengage"));
        }
        self.engaged[k(side)] = false;
        Outcome::done(format!("{name} arm disengaged: it holds"), vec![Action::Hold(side)])
    }

    /// The events that bring the state to what the pipeline sees at a tick (`calibrated` and the
    /// first `stale` segment per side, the robot's fault), each carried out; the holds they call
    /// for. Allocates nothing when nothing changed.
    pub fn observe(&mut self, calibrated: [bool; 2], stale: [Option<Segment>; 2], robot: Option<RobotFault>) -> Vec<Action> {
        let mut actions = Vec::new();
        if robot != self.robot {
            let event = match robot {
                Some(f) => Event::Robot(f),
                None => Event::RobotOk,
            };
            actions.extend(self.handle(event).actions);
        }
        for side in Side::BOTH {
            let i = k(side);
            if calibrated[i] != self.calibrated[i] {
                let event = if calibrated[i] { Event::CalibrationDone(side) } else { Event::CalibrationLost(side) };
                actions.extend(self.handle(event).actions);
            }
            if stale[i] != self.stale[i] {
                let event = match stale[i] {
                    Some(seg) => Event::Stale(side, seg),
                    None => Event::DataBack(side),
                };
                actions.extend(self.handle(event).actions);
            }
        }
        actions
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod transitions;
