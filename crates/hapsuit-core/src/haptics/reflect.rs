//! Force reflection with a local contact model: the coupling the live pipeline uses by default
//! (`method = "reflect"`; the paper's eq. (17) stays available as `method = "paper"`).
//!
//! Eq. (17) couples the finger to the gripper's *position*, which reaches the board a network
//! round trip and the gripper's own response after the finger moved: in free air the finger then
//! feels K_h times that lag, a spring pulling it toward where it was, and the loop (finger →
//! network → gripper → network → coupling) oscillates (issue 14: ±7 N at ~6 Hz). Here the finger
//! feels nothing in free air (motor off), and in contact a local model of the object, a one-sided
//! wall rendered on the board, so that the stiff part of the loop closes at 1 kHz on the board and
//! not over the network (the "local model" family of delayed teleoperation: Mitra and Niemeyer's
//! model-mediated teleoperation); the gripper squeezes with the force the finger feels on that
//! wall, as its holding force (Baxter's gripper takes a position and a holding force), so the
//! gripper's force follows the finger's and is bounded by what the finger feels.
//!
//! - A contact begins when the gripper's force estimate rises above `touch_n` while it is
//!   commanded closer than its fingers are (a squeeze, not an opening's tail). The wall x_w is
//!   where the gripper's fingers stopped (its measured opening in finger distance); the board
//!   renders F = max(0, −K_l (x_f − x_w') − B_l v_f) with x_w' the wall moved out to the finger if
//!   the finger was already past it when the set-point arrived ([`PushEntry`]: the touch is known
//!   only a round trip after the finger closed past the object, and pushing the finger back out
//!   would give it energy).
//! - In contact the gripper is commanded closed with the holding force the finger feels (the
//!   board's reported force, from `hold_n` to hold the object, up to `f_max`): its force follows
//!   the finger's a gripper response later, never a spike from a command deep past the object.
//! - The contact ends when the finger lets go of the wall (its force at `release_n` or less, the
//!   finger `let_go_m` outside the board's wall) or nothing is between the gripper's fingers
//!   (their force at `release_n` or less, closed `let_go_m` past the wall). The finger may then
//!   stand closer than the object by the depth it had when the contact became known (the drift,
//!   [`ForceReflection::drift_m`], as the board sees it); the gripper follows the finger shifted by that drift, which each opening step of the finger takes
//!   back by `drift_recovery` of it, so the gripper opens off the object as soon as the finger
//!   opens off the wall, and is back with the finger once it opened by drift / drift_recovery.
//!
//! Without a contact the board gets `Free` set-points: no force.

use super::coupling::{CouplingGains, DevicePort};
use super::error::{require, HapticsError};
use super::FingerGripperMap;

/// The coupling the live pipeline runs with the pinch devices, by name.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum CouplingMethod {
    /// Force reflection through a local contact model ([`ForceReflection`]).
    #[default]
    Reflect,
    /// The paper's virtual coupling, eq. (17), to the gripper's opening, and the gripper's
    /// reference from the same law.
    Paper,
}

impl CouplingMethod {
    pub const ALL: [CouplingMethod; 2] = [CouplingMethod::Reflect, CouplingMethod::Paper];

    pub fn name(self) -> &'static str {
        match self {
            CouplingMethod::Reflect => "reflect",
            CouplingMethod::Paper => "paper",
        }
    }

    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL.into_iter().find(|m| m.name() == name).ok_or_else(|| format!("haptic method must be \"reflect\" or \"paper\", got {name:?}"))
    }
}

/// Settings of the force reflection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReflectParams {
    /// K_l, the local model's stiffness [N/m]: the stiffest wall the device renders passively
    /// (the finger sinks K_l⁻¹ per newton into any object).
    pub k_local_n_per_m: f64,
    /// B_l, damping of the local model [N·s/m].
    pub b_local_n_s_per_m: f64,
    /// Largest force rendered, and the gripper's largest holding force [N].
    pub f_max_n: f64,
    /// The gripper's least holding force [N]: in free air, above `touch_n`, so that closing on
    /// an object registers the touch; in contact, so that the object is held even while the
    /// finger presses less (the finger closed past the object to near where it meant to before the
    /// touch was known: it feels little, but it grasps).
    pub hold_n: f64,
    /// A contact begins when the gripper's force estimate rises above `touch_n`; it ends when the
    /// finger's force, or the gripper's with its fingers closed past the wall, is `release_n` or
    /// less [N] (hysteresis: the estimate is noisy and carries the drive's friction while it
    /// moves).
    pub touch_n: f64,
    pub release_n: f64,
    /// The finger has let go of the wall when, its force at `release_n` or less, it stands this
    /// far outside it (not merely bounced off it at the touch); nothing is between the gripper's
    /// fingers when, their force at `release_n` or less, they closed this far past the wall [m].
    pub let_go_m: f64,
    /// The share of the finger's opening that takes the drift back after a contact (0..1].
    pub drift_recovery: f64,
}

impl Default for ReflectParams {
    fn default() -> Self {
        Self { k_local_n_per_m: 4000.0, b_local_n_s_per_m: 1.0, f_max_n: 20.0, hold_n: 2.5, touch_n: 1.5, release_n: 0.8, let_go_m: 0.002, drift_recovery: 0.5 }
    }
}

/// The pinch device as the host last heard it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerHeard {
    pub x_f_m: f64,
    pub v_f_m_s: f64,
    /// The force the board rendered [N].
    pub force_n: f64,
}

/// What the gripper is commanded: an opening [m] and a holding force [N] (`f64::INFINITY`: the
/// gripper's own limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperCommand {
    pub opening_m: f64,
    pub holding_force_n: f64,
}

/// A contact as the host holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReflectContact {
    /// The wall [m of finger distance].
    pub wall_m: f64,
    /// The finger's force has been heard above `touch_n` in this contact.
    pub felt: bool,
}

/// The host's side of the force reflection for one pinch device.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceReflection {
    pub params: ReflectParams,
    /// The push set-points' gains, checked passive on the device.
    pub gains: CouplingGains,
    pub contact: Option<ReflectContact>,
    /// The finger as heard at the previous tick [m].
    x_f_prev_m: Option<f64>,
    /// How much closer than the wall the finger stands when it meets the board's wall [m]: the
    /// depth the finger had when the contact became known ([`PushEntry`] on the board).
    pub drift_m: f64,
}

impl ForceReflection {
    pub fn new(params: ReflectParams, port: DevicePort) -> Result<Self, HapticsError> {
        require(params.release_n >= 0.0, "release_n [N]", "≥ 0", params.release_n)?;
        require(params.touch_n > params.release_n, "touch_n [N]", "> release_n", params.touch_n)?;
        require(params.hold_n > params.touch_n, "hold_n [N]", "> touch_n", params.hold_n)?;
        require(params.let_go_m >= 0.0, "let_go_m [m]", "≥ 0", params.let_go_m)?;
        require(params.drift_recovery > 0.0 && params.drift_recovery <= 1.0, "drift_recovery", "in (0, 1]", params.drift_recovery)?;
        let gains = CouplingGains::new(params.k_local_n_per_m, params.b_local_n_s_per_m, params.f_max_n, port)?;
        require(params.f_max_n >= params.hold_n, "f_max_n [N]", "≥ hold_n", params.f_max_n)?;
        Ok(Self { params, gains, contact: None, x_f_prev_m: None, drift_m: 0.0 })
    }

    /// The gripper's command for the finger as heard, through `map`: in contact closed with the
    /// finger's force as its holding force (from `hold_n`, up to `f_max`); else the finger shifted
    /// by the drift, with the light holding force `hold_n`.
    pub fn gripper_command(&self, finger: &FingerHeard, map: &FingerGripperMap) -> GripperCommand {
        let p = &self.params;
        match self.contact {
            Some(_) => GripperCommand { opening_m: map.gripper_closed_m, holding_force_n: finger.force_n.clamp(p.hold_n, p.f_max_n) },
            None => GripperCommand { opening_m: map.finger_to_gripper(finger.x_f_m + self.drift_m), holding_force_n: p.hold_n },
        }
    }

    /// One host tick: `f_gripper_n` the gripper's force estimate (squeezing, ≥ 0), `x_g_m` its
    /// measured opening in finger distance, `finger` the device as last heard. The wall for a
    /// push set-point [m], or `None`: free fingers.
    pub fn step(&mut self, f_gripper_n: f64, x_g_m: f64, finger: &FingerHeard) -> Option<f64> {
        let p = self.params;
        let depth = |wall: f64| (wall - finger.x_f_m).max(0.0);
        let opened_m = self.x_f_prev_m.map_or(0.0, |x| (finger.x_f_m - x).max(0.0));
        self.x_f_prev_m = Some(finger.x_f_m);
        let mut contact = match self.contact {
            // A touch: the force up while the gripper is commanded closer than its fingers are
            // (not the estimate's tail while it opens off an object the finger let go of).
            None if f_gripper_n > p.touch_n && finger.x_f_m + self.drift_m < x_g_m => ReflectContact { wall_m: x_g_m, felt: false },
            None => {
                // The drift is taken back by a share of each opening step of the finger: the
                // gripper opens off the object with the finger, a little slower.
                self.drift_m = (self.drift_m - p.drift_recovery * opened_m).max(0.0);
                return None;
            }
            Some(c) => c,
        };
        // The finger let go: no force, and standing outside the board's wall (not merely
        // bounced off it at the touch). Nothing between the gripper's fingers: no force, and
        // closed past the wall.
        let let_go = finger.force_n <= p.release_n && finger.x_f_m >= contact.wall_m - self.drift_m + p.let_go_m;
        let gone = f_gripper_n <= p.release_n && x_g_m < contact.wall_m - p.let_go_m;
        if let_go || gone {
            self.contact = None;
            return None;
        }
        // The board's wall, from its force while the finger presses on it:
        // F = K_l (x_w' − x_f) − B_l v_f; before the finger is felt, where the finger is now (the
        // board starts the push there). Kept while the finger leaves it (the board's wall then
        // follows the finger out, at no force: nothing to learn it from).
        if finger.force_n > p.touch_n {
            contact.felt = true;
            self.drift_m = (contact.wall_m - finger.x_f_m - (finger.force_n + p.b_local_n_s_per_m * finger.v_f_m_s) / p.k_local_n_per_m).max(0.0);
        } else if !contact.felt {
            self.drift_m = self.drift_m.max(depth(contact.wall_m));
        }
        self.contact = Some(contact);
        Some(contact.wall_m)
    }
}

/// The board's start of a push (the firmware's `haptic_push_wall_m`): a wall that arrives inside
/// the finger (the touch is known a round trip after the finger closed past the object) is moved
/// out to the finger, so the finger is not pushed back out (energy the passivity controller would
/// refuse it anyway, by damping it to a standstill deep in the wall); as the finger then opens the
/// moved wall follows it out until it is back at the set-point's. Passive: the wall moves only
/// outward with a finger that left it, at zero force.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PushEntry {
    /// How far inside the set-point's wall the rendered one is [m] (≥ 0).
    pub offset_m: f64,
    /// The previous tick rendered a push.
    pub active: bool,
}

impl PushEntry {
    /// The wall to render for the set-point's `x_wall_m` with the finger at `x_f_m`.
    pub fn wall_m(&mut self, x_wall_m: f64, x_f_m: f64) -> f64 {
        let depth = (x_wall_m - x_f_m).max(0.0);
        self.offset_m = if self.active { self.offset_m.min(depth) } else { depth };
        self.active = true;
        x_wall_m - self.offset_m
    }

    /// A tick without a push: the next push starts afresh.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PORT: DevicePort = DevicePort { damping_n_s_per_m: 5.0, period_s: 0.001 };

    fn map() -> FingerGripperMap {
        FingerGripperMap::DEFAULT
    }

    fn heard(x_f_m: f64, force_n: f64) -> FingerHeard {
        FingerHeard { x_f_m, v_f_m_s: 0.0, force_n }
    }

    #[test]
    fn a_contact_walls_the_object_and_the_gripper_holds_with_the_fingers_force() {
        let mut r = ForceReflection::new(ReflectParams::default(), PORT).unwrap();
        let hold = r.params.hold_n;
        assert_eq!(r.step(1.0, 0.06, &heard(0.07, 0.0)), None, "below the touch threshold: free");
        assert_eq!(r.gripper_command(&heard(0.07, 0.0), &map()), GripperCommand { opening_m: map().finger_to_gripper(0.07), holding_force_n: hold });
        // The touch, the finger heard 4 mm past the gripper's fingers (it closed on while the
        // touch was on its way): the wall where the gripper's fingers stopped, the drift 4 mm.
        assert_eq!(r.step(6.0, 0.06, &heard(0.056, 0.0)), Some(0.06));
        assert!((r.drift_m - 0.004).abs() < 1e-12);
        // The gripper is commanded closed, holding with the finger's force: the least, hold_n,
        // until it is heard ...
        assert_eq!(r.gripper_command(&heard(0.055, 0.0), &map()), GripperCommand { opening_m: 0.0, holding_force_n: hold });
        // ... then with the finger's force, up to f_max; the drift from the board's wall.
        assert_eq!(r.step(6.0, 0.06, &heard(0.054, 8.0)), Some(0.06));
        assert!((r.drift_m - (0.006 - 8.0 / 4000.0)).abs() < 1e-12, "{}", r.drift_m);
        assert_eq!(r.gripper_command(&heard(0.054, 8.0), &map()).holding_force_n, 8.0);
        assert_eq!(r.gripper_command(&heard(0.054, 50.0), &map()).holding_force_n, r.params.f_max_n);
        // The finger lets go of the board's wall (at 0.054 + 8 N / K_l = 0.056): free once it is
        // let_go_m outside, and the gripper follows the finger shifted by the drift, off the
        // object, the drift shrinking by half of each opening step.
        assert!(r.step(8.0, 0.06, &heard(0.0575, 0.5)).is_some(), "bounced off the wall at the touch: still in contact");
        assert_eq!(r.step(8.0, 0.06, &heard(0.0585, 0.5)), None);
        let drift = r.drift_m;
        assert!((drift - 0.004).abs() < 1e-12, "{drift}");
        let cmd = r.gripper_command(&heard(0.0585, 0.0), &map());
        assert!(cmd.opening_m > map().finger_to_gripper(0.06), "the gripper off the object: {cmd:?}");
        assert_eq!(r.step(0.0, 0.061, &heard(0.0605, 0.0)), None);
        assert!((r.drift_m - (drift - 0.001)).abs() < 1e-12, "{} {drift}", r.drift_m);
        assert_eq!(r.step(0.0, 0.061, &heard(0.055, 0.0)), None, "closing keeps it");
        assert!((r.drift_m - (drift - 0.001)).abs() < 1e-12);
        r.step(0.0, 0.08, &heard(0.09, 0.0));
        assert_eq!(r.drift_m, 0.0);
    }

    #[test]
    fn the_contact_ends_when_nothing_is_between_the_grippers_fingers() {
        let mut r = ForceReflection::new(ReflectParams::default(), PORT).unwrap();
        assert_eq!(r.step(3.0, 0.06, &heard(0.062, 0.0)), None, "the finger opening: the estimate's tail, no touch");
        assert!(r.step(3.0, 0.06, &heard(0.058, 0.0)).is_some());
        // Hysteresis: 1 N still holds the contact; 0.5 N with the fingers still at the wall too
        // (a light hold), but not with them closed past it.
        assert!(r.step(1.0, 0.06, &heard(0.058, 0.0)).is_some());
        assert!(r.step(0.5, 0.059, &heard(0.058, 0.0)).is_some());
        assert_eq!(r.step(0.5, 0.057, &heard(0.058, 0.0)), None);
        assert!(r.contact.is_none());
    }

    #[test]
    fn a_push_starts_at_the_finger_and_follows_it_out_to_the_set_points_wall() {
        let mut e = PushEntry::default();
        // The wall at 6 cm arrives with the finger at 4 cm: rendered at the finger, no push.
        assert_eq!(e.wall_m(0.06, 0.04), 0.04);
        assert_eq!(e.wall_m(0.06, 0.039), 0.04, "pressed further in: the wall stays, the push rises");
        assert_eq!(e.wall_m(0.06, 0.05), 0.05, "opened: the wall follows the finger out");
        assert_eq!(e.wall_m(0.06, 0.065), 0.06, "and no further than the set-point's");
        assert_eq!(e.wall_m(0.06, 0.05), 0.06, "then it stays there");
        e.reset();
        assert_eq!(e.wall_m(0.06, 0.07), 0.06, "a finger outside: the set-point's wall");
    }

    #[test]
    fn methods_go_by_name() {
        for m in CouplingMethod::ALL {
            assert_eq!(CouplingMethod::from_name(m.name()), Ok(m));
        }
        assert!(CouplingMethod::from_name("wave").unwrap_err().contains("\"wave\""));
    }

    #[test]
    fn gains_past_the_devices_passivity_bound_are_refused() {
        let stiff = ReflectParams { k_local_n_per_m: 9000.0, ..ReflectParams::default() };
        assert!(matches!(ForceReflection::new(stiff, PORT), Err(HapticsError::NotPassive { .. })));
        let inverted = ReflectParams { touch_n: 0.5, release_n: 0.8, ..ReflectParams::default() };
        assert!(ForceReflection::new(inverted, PORT).is_err());
        let no_touch = ReflectParams { hold_n: 1.0, ..ReflectParams::default() };
        assert!(ForceReflection::new(no_touch, PORT).unwrap_err().to_string().contains("hold_n"));
    }
}
