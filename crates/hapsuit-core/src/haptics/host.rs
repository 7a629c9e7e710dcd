//! The host's side of one pinch device's coupling, per control tick: the gripper's opening
//! command from the operator's finger, and the set-point back to the board, by the method chosen
//! ([`CouplingMethod`]): the paper's eq. (17) to the gripper's opening, or force reflection through
//! a local contact model ([`ForceReflection`]). The live pipeline runs it; the stepped haptic-link
//! tests run the same.

use super::{CouplingGains, CouplingMethod, FingerGripperMap, FingerHeard, ForceReflection, GripperCommand};

/// How the board is to drive the fingers (the wire's set-point mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoardMode {
    /// Motor off.
    Free,
    /// Eq. (17) to the set-point.
    Couple,
    /// Eq. (17) one-sided ([`super::push_force`]), started at the finger ([`super::PushEntry`]).
    Push,
}

/// A set-point for the board, in finger distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardSetpoint {
    pub x_g_m: f64,
    pub v_g_m_s: f64,
    pub gains: CouplingGains,
    pub mode: BoardMode,
}

/// One device's coupling on the host.
#[derive(Debug, Clone, PartialEq)]
pub struct HostCoupling {
    pub method: CouplingMethod,
    pub map: FingerGripperMap,
    /// Eq. (17)'s gains (method paper; the board checks their passivity).
    pub paper_gains: CouplingGains,
    pub reflect: ForceReflection,
    prev_x_g_m: Option<f64>,
    /// The gripper's opening rate in finger distance, as of the newest set-point [m/s].
    pub v_g_m_s: f64,
}

impl HostCoupling {
    pub fn new(method: CouplingMethod, map: FingerGripperMap, paper_gains: CouplingGains, reflect: ForceReflection) -> Self {
        Self { method, map, paper_gains, reflect, prev_x_g_m: None, v_g_m_s: 0.0 }
    }

    /// The gripper's command for the finger as heard. With the paper's coupling the opening is
    /// the finger's with eq. (17)'s damping lead, x_f + (B_h/K_h)(v_f − v_g) (spec/haptics.md,
    /// "The gripper's reference"), at the gripper's own force limit; force reflection's is
    /// [`ForceReflection::gripper_command`].
    pub fn gripper_command(&self, finger: &FingerHeard) -> GripperCommand {
        let g = &self.paper_gains;
        match self.method {
            CouplingMethod::Paper => {
                let lead_m = if g.k_h_n_per_m > 0.0 { g.b_h_n_s_per_m / g.k_h_n_per_m * (finger.v_f_m_s - self.v_g_m_s) } else { 0.0 };
                GripperCommand { opening_m: self.map.finger_to_gripper(finger.x_f_m + lead_m), holding_force_n: f64::INFINITY }
            }
            CouplingMethod::Reflect => self.reflect.gripper_command(finger, &self.map),
        }
    }

    /// One tick: the gripper was measured at `opening_m` with force estimate `force_n`, `dt_s`
    /// since the previous tick, the finger as last heard (`None`: not heard, or its gripper not
    /// commanded). The set-point.
    pub fn tick(&mut self, opening_m: f64, force_n: f64, dt_s: f64, finger: Option<&FingerHeard>) -> BoardSetpoint {
        let x_g_m = self.map.gripper_to_finger(opening_m);
        // The gripper's opening rate, finite-differenced over the tick, in finger distance.
        self.v_g_m_s = self.prev_x_g_m.map_or(0.0, |p| (x_g_m - p) / dt_s);
        self.prev_x_g_m = Some(x_g_m);
        match self.method {
            CouplingMethod::Paper => BoardSetpoint { x_g_m, v_g_m_s: self.v_g_m_s, gains: self.paper_gains, mode: BoardMode::Couple },
            CouplingMethod::Reflect => {
                // No finger (holding, no device yet): nothing to reflect.
                let push = finger.and_then(|f| self.reflect.step(force_n, x_g_m, f));
                BoardSetpoint {
                    x_g_m: push.unwrap_or(x_g_m),
                    v_g_m_s: 0.0,
                    gains: self.reflect.gains,
                    mode: if push.is_some() { BoardMode::Push } else { BoardMode::Free },
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::haptics::{DevicePort, ReflectParams};

    fn host(method: CouplingMethod) -> HostCoupling {
        let port = DevicePort { damping_n_s_per_m: 5.0, period_s: 0.001 };
        let map = FingerGripperMap::DEFAULT;
        let paper = CouplingGains::PAPER;
        HostCoupling::new(method, map, paper, ForceReflection::new(ReflectParams::default(), port).unwrap())
    }

    fn finger(x_f_m: f64, v_f_m_s: f64, force_n: f64) -> FingerHeard {
        FingerHeard { x_f_m, v_f_m_s, force_n }
    }

    #[test]
    fn the_paper_couples_to_the_opening_with_a_damping_lead_in_the_reference() {
        let mut h = host(CouplingMethod::Paper);
        let sp = h.tick(0.05, 0.0, 0.01, Some(&finger(0.05, 0.0, 0.0)));
        assert_eq!(sp.mode, BoardMode::Couple);
        assert!((sp.x_g_m - 0.05).abs() < 1e-12);
        let sp = h.tick(0.049, 0.0, 0.01, Some(&finger(0.05, 0.0, 0.0)));
        // The gripper closing at 0.1 m/s of opening: 0.08 m/s of finger distance.
        assert!((sp.v_g_m_s + 0.08).abs() < 1e-9, "{sp:?}");
        // Reference: (0.3/2000)·(0 − (−0.08)) = 12 µm of finger lead, ×1.25 in opening.
        let cmd = h.gripper_command(&finger(0.05, 0.0, 0.0));
        assert!((cmd.opening_m - (h.map.finger_to_gripper(0.05) + 1.25 * 12e-6)).abs() < 1e-12);
        assert_eq!(cmd.holding_force_n, f64::INFINITY);
    }

    #[test]
    fn reflection_is_free_in_air_and_pushes_from_a_wall_at_the_object_in_contact() {
        let mut h = host(CouplingMethod::Reflect);
        assert_eq!(h.tick(0.06, 0.5, 0.01, Some(&finger(0.05, 0.0, 0.0))).mode, BoardMode::Free, "friction alone is no contact");
        assert_eq!(h.gripper_command(&finger(0.05, 1.0, 0.0)).opening_m, h.map.finger_to_gripper(0.05), "no lead");
        let sp = h.tick(0.06, 6.0, 0.01, Some(&finger(0.05, 0.0, 0.0)));
        assert_eq!(sp.mode, BoardMode::Push);
        // The wall where the gripper's fingers stopped (0.06 of opening: 0.058 of finger).
        assert!((sp.x_g_m - h.map.gripper_to_finger(0.06)).abs() < 1e-12, "{sp:?}");
        assert_eq!(sp.gains, h.reflect.gains);
        assert_eq!(h.gripper_command(&finger(0.05, 0.0, 7.0)), GripperCommand { opening_m: 0.0, holding_force_n: 7.0 });
        assert_eq!(h.tick(0.06, 6.0, 0.01, None).mode, BoardMode::Free, "no finger heard");
    }
}
