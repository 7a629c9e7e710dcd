"""Baxter in the MuJoCo physics engine as a :class:`~hapsuit.robots.base.RobotBackend`.

The world is :func:`hapsuit.robots.mujoco_model.build_model`'s: both arms, the electric grippers
with contact, the table and the objects with their masses and friction. Joint commands behave as
Baxter's JointCommand position mode: the arm moves toward the newest target at most at the URDF's
velocity limit times the speed ratio (``/robot/limb/<side>/set_speed_ratio``, default 0.3), inside
the URDF's position limits, and its servos track that moving set-point. The gripper reports its
force as Baxter's electric gripper does: an estimate from its motor (the finger servo's force),
not the contact force, limited to the holding force it was commanded with
(:meth:`MujocoRobot.command_gripper_holding`). Time is an input: :meth:`MujocoRobot.advance` moves the world on.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from hapsuit.robots.model import BAXTER_NEUTRAL_Q_RAD, RobotModel
from hapsuit.robots.base import ArmState, RobotBackend, RobotState
from hapsuit.robots.mujoco_model import ARM_JOINTS, GRIPPER, SIDES, build_model


class MujocoRobot(RobotBackend):
    """Baxter in MuJoCo, starting at the neutral pose with the grippers open, with ``objects``
    as (name, x, y) on the table [m, base frame] and fixed ``boxes`` (obstacles) as (geom name, x, y,
    half sizes) standing on it."""

    def __init__(self, objects: list[tuple[str, float, float]] = (), speed_ratio: float = 0.3, urdf_path=None,
                 boxes=()):
        if not 0.0 < speed_ratio <= 1.0:
            raise ValueError(f"speed_ratio must be in (0, 1], got {speed_ratio}")
        self.model = build_model(list(objects), urdf_path, boxes=list(boxes))
        self.object_names = [o[0] for o in objects]
        self.data = mujoco.MjData(self.model)
        self.speed_ratio = speed_ratio
        m = self.model
        self._qadr = {s: np.array([m.joint(f"{s}_{j}").qposadr[0] for j in ARM_JOINTS]) for s in SIDES}
        self._dadr = {s: np.array([m.joint(f"{s}_{j}").dofadr[0] for j in ARM_JOINTS]) for s in SIDES}
        self._act = {s: np.array([m.actuator(f"{s}_{j}").id for j in ARM_JOINTS]) for s in SIDES}
        self._finger_q = {s: [m.joint(f"{s}_finger_{k}_slide").qposadr[0] for k in (0, 1)] for s in SIDES}
        self._finger_act = {s: [m.actuator(f"{s}_finger_{k}").id for k in (0, 1)] for s in SIDES}
        self._lower = {s: m.jnt_range[[m.joint(f"{s}_{j}").id for j in ARM_JOINTS], 0] for s in SIDES}
        self._upper = {s: m.jnt_range[[m.joint(f"{s}_{j}").id for j in ARM_JOINTS], 1] for s in SIDES}
        # The URDF's joint velocity limits, as the robot model reads them.
        self._vmax = {s: RobotModel.baxter_arm(s).limits.velocity for s in SIDES}
        for s in SIDES:
            self.data.qpos[self._qadr[s]] = BAXTER_NEUTRAL_Q_RAD
            self.data.qpos[self._finger_q[s]] = GRIPPER.stroke_m / 2  # open
        self._target = {s: BAXTER_NEUTRAL_Q_RAD.copy() for s in SIDES}
        self._setpoint = {s: BAXTER_NEUTRAL_Q_RAD.copy() for s in SIDES}
        self._opening_target = {s: GRIPPER.closed_opening_m + GRIPPER.stroke_m for s in SIDES}
        self._finger_ctrl = {s: GRIPPER.stroke_m / 2 for s in SIDES}
        self._holding_n = {s: GRIPPER.max_force_n for s in SIDES}
        self._stopped = False
        self.refused_commands = 0
        self.clamped_commands = 0
        self._apply_controls()
        mujoco.mj_forward(self.model, self.data)

    # --- RobotBackend ---
    def sides(self) -> list[str]:
        return list(SIDES)

    def joint_names(self, side: str) -> list[str]:
        self._check_side(side)
        return [f"{side}_{j}" for j in ARM_JOINTS]

    def read_state(self) -> RobotState:
        d = self.data
        arms = {}
        for s in SIDES:
            arms[s] = ArmState(q_rad=d.qpos[self._qadr[s]].copy(), dq_rad_s=d.qvel[self._dadr[s]].copy(),
                               gripper_opening_m=self.gripper_opening_m(s), gripper_force_n=self.gripper_force_n(s),
                               enabled=not self._stopped)
        return RobotState(t_us=int(round(d.time * 1e6)), arms=arms)

    def command_joints(self, side: str, q_rad: np.ndarray) -> None:
        self._check_side(side)
        q = np.asarray(q_rad, dtype=np.float64)
        if q.shape != (7,) or not np.all(np.isfinite(q)):
            raise ValueError(f"{side} arm: expected 7 finite joint values, got {q_rad!r}")
        if self._stopped:
            self.refused_commands += 1
            return
        clamped = np.clip(q, self._lower[side], self._upper[side])
        self.clamped_commands += bool(np.any(clamped != q))
        self._target[side] = clamped

    def command_gripper(self, side: str, opening_m: float) -> None:
        """An opening target [m] at the gripper's largest force (``GRIPPER.max_force_n``)."""
        self.command_gripper_holding(side, opening_m, math.inf)

    def command_gripper_holding(self, side: str, opening_m: float, holding_force_n: float) -> None:
        """An opening target [m] and the holding force [N]: each finger's servo is limited to
        that force (``math.inf`` or more than ``GRIPPER.max_force_n``: that), so the gripper
        stops on an object where its squeeze reaches the holding force and holds it so, as
        Baxter's electric gripper with its moving and holding force set to it."""
        self._check_side(side)
        if not math.isfinite(opening_m) or math.isnan(holding_force_n):
            raise ValueError(f"{side} gripper: opening {opening_m!r} m and holding force "
                             f"{holding_force_n!r} N must be numbers (the opening finite)")
        if self._stopped:
            self.refused_commands += 1
            return
        g = GRIPPER
        self._opening_target[side] = float(np.clip(opening_m, g.closed_opening_m, g.closed_opening_m + g.stroke_m))
        self._holding_n[side] = float(np.clip(holding_force_n, 0.0, g.max_force_n))
        for a in self._finger_act[side]:
            self.model.actuator_forcerange[a] = (-self._holding_n[side], self._holding_n[side])

    def holding_force_n(self, side: str) -> float:
        """The holding force the gripper was last commanded [N] (its servos' force limit)."""
        self._check_side(side)
        return self._holding_n[side]

    def hold(self, side: str | None = None) -> None:
        for s in [side] if side else SIDES:
            self._check_side(s)
            q = self.data.qpos[self._qadr[s]].copy()
            self._target[s] = q
            self._setpoint[s] = q

    def enable(self) -> None:
        """Back from an e-stop: the arms hold where they are until commanded again."""
        self._stopped = False

    def estop(self) -> None:
        """Holds both arms where they are (the grippers keep their grip) and refuses commands
        until :meth:`enable`."""
        self.hold()
        self._stopped = True

    # --- simulation only ---
    def advance(self, dt_s: float) -> None:
        """Moves the world on by ``dt_s`` seconds (whole physics steps of ``TIMESTEP_S``)."""
        if not dt_s >= 0.0:
            raise ValueError(f"dt_s must be >= 0, got {dt_s}")
        h = self.model.opt.timestep
        for _ in range(int(round(dt_s / h))):
            for s in SIDES:
                step = self._vmax[s] * self.speed_ratio * h
                self._setpoint[s] += np.clip(self._target[s] - self._setpoint[s], -step, step)
                gap = (self._opening_target[s] - GRIPPER.closed_opening_m) / 2 - self._finger_ctrl[s]
                self._finger_ctrl[s] += float(np.clip(gap, -GRIPPER.speed_m_s / 2 * h, GRIPPER.speed_m_s / 2 * h))
            self._apply_controls()
            mujoco.mj_step(self.model, self.data)

    def gripper_opening_m(self, side: str) -> float:
        """Distance between the finger pads [m]."""
        return GRIPPER.closed_opening_m + float(sum(self.data.qpos[a] for a in self._finger_q[side]))

    def gripper_force_n(self, side: str) -> float:
        """The grip force as the gripper's motor estimates it [N]: its servo's closing force
        (mean of the two fingers), so friction and the fingers' own motion show in it as they do
        on the real gripper."""
        f = [-self.data.actuator_force[a] for a in self._finger_act[side]]
        return float(max(0.0, np.mean(f)))

    def gripper_contact_truth_n(self, side: str) -> float:
        """The simulator's truth of one gripper [N]: the objects' normal push on its two pads,
        their mean (0: touching nothing). For evaluation only (``hapsuit eval haptics``' free
        motion and contact); the pipeline never controls by it."""
        self._check_side(side)
        m, d = self.model, self.data
        pads = {m.geom(f"{side}_pad_{k}").id for k in (0, 1)}
        objects = {m.body(name).id for name in self.object_names}
        total, f = 0.0, np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            for pad, other in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
                if pad in pads and int(m.geom_bodyid[other]) in objects:
                    mujoco.mj_contactForce(m, d, i, f)
                    total += f[0]
        return total / 2.0

    def objects(self) -> list[tuple[str, list[float], str | None]]:
        """The world's objects as the pipeline's snapshot and the dashboard show them: (name,
        centre [m, base frame], the side whose two finger pads both touch it, or None)."""
        out = []
        for name in self.object_names:
            held = next(iter(self.holders(name)), None)
            out.append((name, self.object_position_m(name).tolist(), held))
        return out

    def holders(self, name: str) -> list[str]:
        """The sides whose two finger pads both touch the object ``name`` (MuJoCo's contacts),
        in ``SIDES`` order: two during a hand-over."""
        m, d = self.model, self.data
        body = m.body(name).id
        pads = set()
        for i in range(d.ncon):
            c = d.contact[i]
            for a, b in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
                if int(m.geom_bodyid[a]) == body:
                    pads.add(m.geom(b).name)
        return [s for s in SIDES if {f"{s}_pad_0", f"{s}_pad_1"} <= pads]

    def object_position_m(self, name: str) -> np.ndarray:
        """An object's centre in the base frame [m]."""
        return self.data.body(name).xpos.copy()

    def _apply_controls(self) -> None:
        for s in SIDES:
            self.data.ctrl[self._act[s]] = self._setpoint[s]
            # Squeezing: a target inside the object makes the force-limited servo push at most at
            # the gripper's largest force.
            target = self._finger_ctrl[s] if self._finger_ctrl[s] > 0 else -0.01
            self.data.ctrl[self._finger_act[s]] = target

    @staticmethod
    def _check_side(side: str) -> None:
        if side not in SIDES:
            raise ValueError(f"robot side must be 'left' or 'right', got {side!r}")
