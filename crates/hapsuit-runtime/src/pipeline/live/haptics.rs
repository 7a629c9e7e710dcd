//! The grippers and the pinch devices at a tick: each gripper follows its operator's finger
//! while its arm is engaged, and each connected pinch device gets its coupling's set-point.

use hapsuit_core::arm::Side;
use hapsuit_core::haptics::{BoardMode, BoardSetpoint, FingerHeard, GripperCommand};
use hapsuit_proto::{CouplingMode, Payload, Setpoint};

use super::super::boards::haptic_board;
use super::Pipeline;

impl Pipeline {
    /// The pinch device of arm `k` as last heard.
    fn finger_heard(&self, k: usize) -> Option<FingerHeard> {
        let p = &self.pinch[k];
        p.x_f_m.map(|x_f_m| FingerHeard { x_f_m, v_f_m_s: p.v_f_m_s, force_n: p.force_cmd_n })
    }

    /// What arm `k`'s gripper is commanded this tick, opening and holding force: from the
    /// operator's finger ([`hapsuit_core::haptics::HostCoupling::gripper_command`]), while the arm is engaged, with a
    /// pinch device reporting (what is commanded is what is recorded). A held arm's gripper keeps
    /// its last command: a carried object is not dropped (and the finger keeps feeling it).
    pub(super) fn gripper_target(&self, k: usize) -> Option<GripperCommand> {
        self.finger_heard(k).filter(|_| self.teleop.engaged(k)).map(|f| self.coupling[k].gripper_command(&f))
    }

    /// Grippers follow the operator's fingers (while engaged); each connected pinch device gets
    /// the set-point of its coupling ([`hapsuit_core::haptics::HostCoupling::tick`]: eq. (17) to the gripper's opening,
    /// or force reflection of the gripper's force).
    pub(super) fn haptics(&mut self, now_us: i64, dt_s: f64) {
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let finger = self.finger_heard(k);
            if let Some(cmd) = self.gripper_target(k) {
                if let Err(e) = self.backend.command_gripper_holding(side, cmd.opening_m, cmd.holding_force_n) {
                    self.backend_error.get_or_insert_with(|| e.to_string());
                }
            }
            let m = &self.measured[k];
            let c = self.coupling[k].tick(m.gripper_opening_m, m.gripper_force_n, dt_s, finger.as_ref());
            let id = haptic_board(side);
            let Some(board) = self.receiver.board_mut(id) else { continue };
            let Some(map) = board.clock.map() else { continue };
            let sp = wire_setpoint(&c, map.host_to_board_us(now_us));
            if self.receiver.send(id, Payload::Setpoint(sp), now_us).is_ok() {
                self.pinch[k].setpoints_sent += 1;
            }
        }
    }
}

/// A coupling's set-point on the wire, for the instant `t_board_us` on the board's clock.
pub fn wire_setpoint(c: &BoardSetpoint, t_board_us: u64) -> Setpoint {
    Setpoint {
        t_board_us,
        x_g_um: (c.x_g_m * 1e6).round() as i32,
        v_g_um_s: (c.v_g_m_s * 1e6).round() as i32,
        stiffness_n_per_m: c.gains.k_h_n_per_m as f32,
        damping_n_s_per_m: c.gains.b_h_n_s_per_m as f32,
        force_max_n: c.gains.f_max_n as f32,
        mode: match c.mode {
            BoardMode::Free => CouplingMode::Free,
            BoardMode::Couple => CouplingMode::Couple,
            BoardMode::Push => CouplingMode::Push,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::engagement::Event;
    use crate::pipeline::PipelineParams;
    use hapsuit_core::arm::ArmModel;
    use hapsuit_proto::SuitKey;
    use crate::replay::backend::RecordedRobot;

    #[test]
    fn an_arm_not_in_use_gets_no_gripper_command() {
        let urdf = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/baxter/baxter.urdf")).unwrap();
        let arm = |side| ArmModel { side, upperarm_length_m: 0.3, forearm_length_m: 0.25, hand_length_m: 0.18, shoulder_width_m: 0.38 };
        // The back end has the left arm only.
        let left_only = RecordedRobot::new(vec![], [vec!["left_s0".into()], vec![]]);
        let mut p = Pipeline::new(PipelineParams::new([arm(Side::Left), arm(Side::Right)], -0.25), SuitKey::from_bytes([1; 32]), 7, &urdf, Box::new(left_only)).unwrap();
        assert_eq!(p.in_use, [true, false]);
        p.pinch[0].x_f_m = Some(0.03);
        p.pinch[1].x_f_m = Some(0.03);
        let refused = p.command(Event::Engage(Side::Right));
        assert!(!refused.ok && refused.message.contains("not in use"), "{refused:?}");
        assert_eq!(p.gripper_target(0), None, "no gripper moves while its arm holds");
        p.teleop.arms[0].mapper.engaged = true;
        let left = p.gripper_target(0).expect("the engaged left arm follows its finger");
        assert_eq!(left.opening_m, p.params.finger_map.finger_to_gripper(0.03));
        assert_eq!(p.gripper_target(1), None, "the right arm is not in use");
    }
}
