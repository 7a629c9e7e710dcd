//! Every transition of the state machine: each reachable state (the e-stop, the robot's fault,
//! each arm's calibration and stale data, each arm engaged where nothing blocks it; both arms in
//! use, or the left only) under each event, checked against the rules of the module's
//! documentation, events in, states and robot commands out.

use super::*;
use hapsuit_core::arm::segment::Link;
use Side::{Left, Right};

fn other(side: Side) -> Side {
    match side {
        Left => Right,
        Right => Left,
    }
}

/// A sensor of `side`'s chain only.
fn hand(side: Side) -> Segment {
    Segment::Arm(side, Link::Hand)
}

/// Every state reachable from `Engagement::new(in_use)` by events, each with how it was made.
fn reachable(in_use: [bool; 2]) -> Vec<(String, Engagement)> {
    let mut states = Vec::new();
    for estop in [false, true] {
        for robot in [None, Some(RobotFault::Disabled), Some(RobotFault::Error("no state".into()))] {
            for calibrated in [[false, false], [true, false], [false, true], [true, true]] {
                for stale in [[None, None], [Some(hand(Left)), None], [None, Some(Segment::Torso)], [Some(Segment::Torso); 2]] {
                    for engage in [[false, false], [true, false], [false, true], [true, true]] {
                        let mut e = Engagement::new(in_use);
                        e.observe(calibrated, stale, robot.clone());
                        if estop {
                            e.handle(Event::EmergencyStop);
                        }
                        for side in Side::BOTH.into_iter().filter(|s| engage[k(*s)]) {
                            e.handle(Event::Engage(side));
                        }
                        // Only the arms nothing blocks can be engaged: the others are the state
                        // without them, already in the list.
                        if Side::BOTH.into_iter().all(|s| e.engaged(s) == engage[k(s)]) {
                            let how = format!("estop {estop}, robot {robot:?}, calibrated {calibrated:?}, stale {stale:?}, engaged {engage:?}");
                            states.push((how, e));
                        }
                    }
                }
            }
        }
    }
    states
}

fn events() -> Vec<Event> {
    let mut events = vec![Event::EmergencyStop, Event::ReleaseEmergencyStop, Event::Robot(RobotFault::Disabled), Event::Robot(RobotFault::Error("gone".into())), Event::RobotOk];
    for side in Side::BOTH {
        events.extend([
            Event::Engage(side),
            Event::Disengage(side),
            Event::Toggle(side),
            Event::Stale(side, hand(side)),
            Event::Stale(side, Segment::Torso),
            Event::DataBack(side),
            Event::CalibrationDone(side),
            Event::CalibrationLost(side),
        ]);
    }
    events
}

/// The arm an event names, if it names one.
fn named(event: &Event) -> Option<Side> {
    match *event {
        Event::Engage(s) | Event::Disengage(s) | Event::Toggle(s) | Event::Stale(s, _) | Event::DataBack(s) | Event::CalibrationDone(s) | Event::CalibrationLost(s) => Some(s),
        _ => None,
    }
}

#[test]
fn every_event_in_every_reachable_state_follows_the_rules() {
    let mut transitions = 0;
    for in_use in [[true, true], [true, false]] {
        let states = reachable(in_use);
        assert!(states.len() > 96, "{} states", states.len());
        for (how, before) in &states {
            for event in events() {
                let mut e = before.clone();
                let out = e.handle(event.clone());
                let ctx = format!("{how}: {event:?} -> {out:?}");
                transitions += 1;
                // `changed` says whether the state changed; a refusal changes nothing.
                assert_eq!(out.changed, e != *before, "{ctx}");
                assert!(out.ok || !out.changed, "{ctx}");
                assert!(out.changed || out.actions.is_empty(), "{ctx}");
                // An arm is engaged only by the operator's engage (or clutch) of that arm, with
                // nothing blocking it; an engaged arm is never blocked.
                for side in Side::BOTH {
                    let engages = matches!(event, Event::Engage(s) | Event::Toggle(s) if s == side);
                    if e.engaged(side) && !before.engaged(side) {
                        assert!(engages && before.blocked(side).is_none(), "{ctx}");
                        assert_eq!(out.actions, vec![Action::Engage(side)], "{ctx}");
                    }
                    assert!(!e.engaged(side) || e.blocked(side).is_none(), "{ctx}");
                    assert_eq!(e.hold(side).is_none(), e.engaged(side), "{ctx}");
                    if !in_use[k(side)] {
                        assert_eq!(e.hold(side), Some(HoldReason::NotInUse), "{ctx}");
                    }
                }
                // A command naming an arm never touches the other one.
                if let Some(side) = named(&event) {
                    let o = other(side);
                    assert_eq!((e.engaged(o), e.hold(o)), (before.engaged(o), before.hold(o)), "{ctx}");
                    assert!(out.actions.iter().all(|a| !matches!(a, Action::Hold(s) | Action::Engage(s) if *s == o)), "{ctx}");
                }
                // The robot commands: a hold for each arm that was disengaged (the e-stop: for every
                // arm in use, then the robot's stop), the stop's release only with the release.
                let mut holds: Vec<Action> = Side::BOTH.into_iter().filter(|s| before.engaged(*s) && !e.engaged(*s)).map(Action::Hold).collect();
                if event == Event::EmergencyStop && !before.estop() {
                    holds = Side::BOTH.into_iter().filter(|s| in_use[k(*s)]).map(Action::Hold).collect();
                    holds.push(Action::EmergencyStop);
                }
                if event == Event::ReleaseEmergencyStop && before.estop() {
                    holds.push(Action::ReleaseEmergencyStop);
                }
                if !out.actions.iter().any(|a| matches!(a, Action::Engage(_))) {
                    assert_eq!(out.actions, holds, "{ctx}");
                }
                // The e-stop is latched: on with the stop, off only with its release, which
                // engages nothing.
                let estop = match event {
                    Event::EmergencyStop => true,
                    Event::ReleaseEmergencyStop => false,
                    _ => before.estop(),
                };
                assert_eq!(e.estop(), estop, "{ctx}");
                if estop {
                    assert_eq!([e.hold(Left), e.hold(Right)].map(|h| h.is_some()), [true, true], "{ctx}");
                }
                // A refused engage says why: what blocks the arm.
                if let (Event::Engage(side), false) = (&event, out.ok) {
                    let why = before.blocked(*side).expect("refused only when blocked").describe();
                    assert!(out.message.ends_with(&why), "{ctx}");
                }
                // Idempotent: the same command again changes nothing and commands nothing (a
                // toggle flips back instead).
                let again = e.clone().handle(event.clone());
                if !matches!(event, Event::Toggle(_)) {
                    assert!(!again.changed && again.actions.is_empty(), "{ctx}, again: {again:?}");
                } else if out.changed {
                    let mut back = e.clone();
                    back.handle(event.clone());
                    assert_eq!(back, *before, "{ctx}");
                }
            }
        }
    }
    assert!(transitions > 3000, "{transitions}");
}
