use super::*;
use hapsuit_core::arm::segment::Link;
use Side::{Left, Right};

/// Both arms in use, calibrated, data fresh, robot well: ready to engage.
fn ready() -> Engagement {
    let mut e = Engagement::new([true, true]);
    for side in Side::BOTH {
        e.handle(Event::CalibrationDone(side));
    }
    e
}

fn other(side: Side) -> Side {
    match side {
        Left => Right,
        Right => Left,
    }
}

fn engaged(e: &Engagement) -> [bool; 2] {
    Side::BOTH.map(|s| e.engaged(s))
}

#[test]
fn every_clutch_transition_of_each_arm_with_the_other_engaged_or_not() {
    for side in Side::BOTH {
        for other_engaged in [false, true] {
            let o = other(side);
            let mut e = ready();
            if other_engaged {
                assert_eq!(e.handle(Event::Engage(o)).actions, vec![Action::Engage(o)]);
            }
            let ctx = format!("{side:?}, other engaged {other_engaged}");
            // engage: engages this arm only
            let out = e.handle(Event::Engage(side));
            assert!(out.ok && out.changed, "{ctx}: {out:?}");
            assert_eq!(out.actions, vec![Action::Engage(side)], "{ctx}");
            assert!(e.engaged(side) && e.engaged(o) == other_engaged, "{ctx}");
            assert_eq!(e.hold(side), None);
            // engage again: a no-op that says so
            let out = e.handle(Event::Engage(side));
            assert!(out.ok && !out.changed && out.actions.is_empty(), "{ctx}: {out:?}");
            assert!(out.message.contains("already engaged"), "{}", out.message);
            // disengage: holds this arm only
            let out = e.handle(Event::Disengage(side));
            assert!(out.ok && out.changed, "{ctx}");
            assert_eq!(out.actions, vec![Action::Hold(side)], "{ctx}");
            assert!(!e.engaged(side) && e.engaged(o) == other_engaged, "{ctx}");
            assert_eq!(e.hold(side), Some(HoldReason::AwaitingClutch));
            // disengage again: a no-op that says so, the other arm untouched
            let out = e.handle(Event::Disengage(side));
            assert!(out.ok && !out.changed && out.actions.is_empty(), "{ctx}");
            assert!(out.message.contains("not engaged: nothing to disengage"), "{}", out.message);
            assert_eq!(e.engaged(o), other_engaged, "{ctx}");
            // toggle: engages, then disengages, this arm only
            assert_eq!(e.handle(Event::Toggle(side)).actions, vec![Action::Engage(side)], "{ctx}");
            assert!(e.engaged(side) && e.engaged(o) == other_engaged, "{ctx}");
            assert_eq!(e.handle(Event::Toggle(side)).actions, vec![Action::Hold(side)], "{ctx}");
            assert!(!e.engaged(side) && e.engaged(o) == other_engaged, "{ctx}");
        }
    }
}

#[test]
fn the_emergency_stop_holds_both_arms_then_stops_the_robot_and_stays_latched() {
    let mut e = ready();
    e.handle(Event::Engage(Left));
    let out = e.handle(Event::EmergencyStop);
    assert!(out.ok && out.changed);
    assert_eq!(out.actions, vec![Action::Hold(Left), Action::Hold(Right), Action::EmergencyStop]);
    assert_eq!(engaged(&e), [false, false]);
    assert_eq!(e.hold(Left), Some(HoldReason::EmergencyStop));
    // A second press changes nothing; nothing engages while it is on, by any command.
    let again = e.handle(Event::EmergencyStop);
    assert!(again.ok && !again.changed && again.actions.is_empty());
    for event in [Event::Engage(Left), Event::Toggle(Right)] {
        let out = e.handle(event);
        assert!(!out.ok && out.actions.is_empty(), "{out:?}");
        assert_eq!(out.message.split(": ").nth(1), Some("emergency stop"), "{}", out.message);
    }
    // Conditions coming and going do not release it.
    e.observe([true, true], [Some(Segment::Torso); 2], None);
    e.observe([true, true], [None; 2], None);
    assert!(e.estop());
    // The release engages nothing: re-engaging needs the operator.
    let out = e.handle(Event::ReleaseEmergencyStop);
    assert_eq!(out.actions, vec![Action::ReleaseEmergencyStop]);
    assert_eq!(engaged(&e), [false, false]);
    assert_eq!(e.hold(Left), Some(HoldReason::AwaitingClutch));
    let twice = e.handle(Event::ReleaseEmergencyStop);
    assert!(twice.ok && !twice.changed && twice.actions.is_empty());
    assert_eq!(e.handle(Event::Engage(Left)).actions, vec![Action::Engage(Left)]);
}

#[test]
fn a_disabled_robot_holds_both_arms_with_a_reason_until_the_operator_engages() {
    for fault in [RobotFault::Disabled, RobotFault::Error("ValueError: no state".into())] {
        let mut e = ready();
        e.handle(Event::Engage(Left));
        e.handle(Event::Engage(Right));
        let actions = e.observe([true, true], [None; 2], Some(fault.clone()));
        assert_eq!(actions, vec![Action::Hold(Left), Action::Hold(Right)]);
        let why = match fault {
            RobotFault::Disabled => HoldReason::RobotDisabled,
            RobotFault::Error(_) => HoldReason::RobotError,
        };
        assert_eq!([e.hold(Left), e.hold(Right)], [Some(why); 2]);
        assert_eq!(e.robot_error().is_some(), why == HoldReason::RobotError);
        // Seen again at the next tick: nothing more to do.
        assert!(e.observe([true, true], [None; 2], Some(fault.clone())).is_empty());
        assert!(!e.handle(Event::Engage(Right)).ok);
        // The robot well again: still held, until the operator engages.
        assert!(e.observe([true, true], [None; 2], None).is_empty());
        assert_eq!(engaged(&e), [false, false]);
        assert_eq!(e.hold(Right), Some(HoldReason::AwaitingClutch));
        assert!(e.handle(Event::Engage(Right)).ok);
    }
}

#[test]
fn stale_data_holds_only_the_arms_it_feeds_and_data_back_engages_nothing() {
    let hand = |side| Segment::Arm(side, Link::Hand);
    let mut e = ready();
    e.handle(Event::Engage(Left));
    e.handle(Event::Engage(Right));
    // The left hand's sensor: the left arm holds, the right goes on.
    assert_eq!(e.observe([true, true], [Some(hand(Left)), None], None), vec![Action::Hold(Left)]);
    assert_eq!(engaged(&e), [false, true]);
    assert_eq!(e.hold(Left), Some(HoldReason::Stale(hand(Left))));
    assert!(!e.handle(Event::Engage(Left)).ok);
    assert!(e.observe([true, true], [None, None], None).is_empty());
    assert_eq!(e.hold(Left), Some(HoldReason::AwaitingClutch));
    // The torso's: both.
    e.handle(Event::Engage(Left));
    assert_eq!(e.observe([true, true], [Some(Segment::Torso); 2], None), vec![Action::Hold(Left), Action::Hold(Right)]);
    assert!(e.observe([true, true], [None; 2], None).is_empty());
    assert_eq!(engaged(&e), [false, false]);
}

#[test]
fn calibration_gates_engagement_and_its_loss_holds() {
    let mut e = Engagement::new([true, true]);
    assert_eq!(e.hold(Left), Some(HoldReason::NoCalibration));
    let out = e.handle(Event::Engage(Left));
    assert!(!out.ok && out.message == "cannot engage the left arm: no calibration yet", "{}", out.message);
    // A one-arm calibration: only that arm may engage.
    e.observe([true, false], [None; 2], None);
    assert!(e.handle(Event::Engage(Left)).ok);
    assert!(!e.handle(Event::Engage(Right)).ok);
    assert_eq!(e.observe([false, false], [None; 2], None), vec![Action::Hold(Left)]);
    assert_eq!(e.hold(Left), Some(HoldReason::NoCalibration));
}

#[test]
fn an_arm_not_in_use_is_never_engaged_or_held() {
    let mut e = Engagement::new([true, false]);
    e.observe([true, true], [None; 2], None);
    let out = e.handle(Event::Toggle(Right));
    assert!(!out.ok && out.message.contains("not in use"), "{out:?}");
    assert_eq!(e.hold(Right), Some(HoldReason::NotInUse));
    assert_eq!(e.handle(Event::EmergencyStop).actions, vec![Action::Hold(Left), Action::EmergencyStop]);
}
