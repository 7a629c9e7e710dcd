"""The simulated operator of the study, a closed loop: each 10 ms they see the scene as it was a
visual delay ago (with a person's error on each glance), feel the pinch device and read the
dashboard's prompts, and move. They follow the calibration's prompts (N, T, F poses), press the
clutch, then do the task in aimed movements: each one planned from what they see (the hand moved
by what they think the gripper must still go, over Fitts' time), then watched until the robot has
settled, then corrected, until the gripper is where it must be. A grasp that does not lift the
object is retried; the parameters are an :class:`~hapsuit.study.operators.Operator`'s."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hapsuit import _core
from hapsuit.study.hand import Hand, min_jerk, rotation, rotvec
from hapsuit.study.operators import Operator

TICK_S = 0.01
#: The pinch the operator holds open and squeezes toward [m] (the simulated suit's).
FINGER_OPEN_M, FINGER_SQUEEZE_M = 0.08, 0.02
#: How high above the object the operator brings the gripper before going down, and lifts it [m].
ABOVE_M = 0.10
#: How far above the table the fingertips stay when grasping and placing [m].
TIP_CLEARANCE_M = 0.015
#: The held object is brought this far above the table, then set down over ``SET_DOWN_S`` [m, s].
PLACE_ABOVE_M, SET_DOWN_S = 0.03, 2.0
#: Time to move between calibration poses [s] (a deliberate posture change).
POSE_MOVE_S = 1.5
#: One round of the warm-up's motion [s]: SPEC.md's warm-up asks for 20 s of motion with every
#: sensor turned every way (the magnetometer calibration), which the pipeline counts; the
#: operator repeats rounds while it still asks for the warm-up.
WARM_UP_ROUND_S = 12.0
#: The working arm's pose when the operator engages (θ3 shoulder flexion, θ4 elbow flexion) [rad].
READY_Q_RAD = np.array([0.0, 0.0, 0.6, 1.2, 0.0, 0.0, 0.0])
#: A hand place farther than this from where the arm can reach makes the operator re-index
#: (clutch out, hand back, clutch in) [m].
REINDEX_M = 0.01
#: The most aimed movements toward one place before the operator goes on as it is.
MAX_CORRECTIONS = 15
#: How closely the operator brings the held object to each place it is carried through [m wide].
VIA_WIDTH_M = 0.03
#: Hand-to-hand passing: the giver holds the object with the fingertips this far above its centre
#: and the receiver this far below it, so the two grippers' fingers stay apart (the receiver's pads
#: are 22 mm tall, and the dual-arm safety filter keeps the two tool segments 5 cm apart) [m].
GIVER_ABOVE_CENTRE_M, RECEIVER_BELOW_CENTRE_M = 0.03, 0.035
#: The receiver's gripper comes in from its side: first to this far beside the object, then in
#: until the fingertips are this far past its axis, the pads either side of it [m].
BESIDE_M, PAST_AXIS_M = 0.13, 0.02


@dataclass
class Seen:
    """What the operator sees (MuJoCo's truth, a visual delay old): the fingertip of the arm they
    work, the object's centre [m, base frame] and that gripper's opening [m]; and, when given,
    both arms' (``tips_m``, ``openings_m`` by side: the operator looks at the arm they work)."""

    tip_m: np.ndarray
    object_m: np.ndarray
    opening_m: float
    tips_m: dict | None = None
    openings_m: dict | None = None
    #: Each gripper's orientation (rotation matrix, base frame: its z the way it points, its y the
    #: way its fingers close), by side.
    grippers_R: dict | None = None

    def of(self, side: str) -> "Seen":
        """What is seen of the arm ``side`` (this one if only one arm's is given)."""
        if self.tips_m is None:
            return self
        return replace(self, tip_m=self.tips_m[side], opening_m=self.openings_m[side])


@dataclass(frozen=True)
class Handover:
    """Hand-to-hand passing: the arm that picks the object (the operator's ``side``) brings it to
    ``place_m`` (its centre, base frame), the ``receiver`` arm takes it there from its side, the
    giver lets go, and the receiver carries it to ``to_m`` [m]."""

    receiver: str
    place_m: tuple[float, float, float]
    to_m: tuple[float, float, float]


class OperatorModel:
    def __init__(self, op: Operator, lengths_m, side: str, obj, table_z_m: float, target_xy_m, via_m=(),
                 handover: Handover | None = None):
        """``via_m``: places [m, base frame] the held object's centre is carried through, in
        order, before the target (e.g. over an obstacle); none by default. ``handover``: pass
        the object to the other hand instead of placing it at ``target_xy_m``."""
        self.handover = handover
        self.op, self.side, self.obj, self.table_z_m = op, side, obj, table_z_m
        self.target_xy_m = np.array(target_xy_m)
        self.via_m = [np.asarray(v, dtype=float) for v in via_m]
        self.rng = np.random.default_rng(op.seed + 1)
        ua, fa, hand, _ = lengths_m
        self.hands = {s: Hand(s, ua, fa, hand) for s in ("left", "right")}
        self.q = {s: np.array(_core.arm_pose_joint_angles("N", s)) for s in ("left", "right")}
        # Each hand's pinch and clutch button (``finger`` and ``clutch`` are the working arm's).
        self.fingers = {s: FINGER_OPEN_M for s in ("left", "right")}
        self.clutches = {s: False for s in ("left", "right")}
        # Each hand's turn (torso frame) from how it is held at the ready pose.
        self.turns: dict = {s: None for s in ("left", "right")}
        self.ready: dict = {}  # an arm's ready pose with its hand turned (``turn_hand``)
        self._seen_all: Seen | None = None
        self.trunk_turn_rad = 0.0  # the trunk turned on the spot from the operator's heading (warm-up)
        self.gain = 1.0  # what the operator believes the robot's scale is; learnt by watching
        self.t_s = 0.0
        self.task_started_s: float | None = None
        self.done_s: float | None = None
        self.done = False
        self.holding_sides: set[str] = set()  # the arms the operator holds the object with
        self.retries = 0
        self.reindexes = 0
        self.seen: Seen | None = None
        self.feedback: dict = {}
        self._plan = self._behaviour()

    @property
    def finger(self) -> float:
        return self.fingers[self.side]

    @finger.setter
    def finger(self, m: float) -> None:
        self.fingers[self.side] = m

    @property
    def clutch(self) -> bool:
        return self.clutches[self.side]

    @clutch.setter
    def clutch(self, down: bool) -> None:
        self.clutches[self.side] = down

    @property
    def holding(self) -> bool:
        """Whether the operator holds the object (with any arm); set: with the working arm or not."""
        return bool(self.holding_sides)

    @holding.setter
    def holding(self, held: bool) -> None:
        (self.holding_sides.add if held else self.holding_sides.discard)(self.side)

    def work(self, side: str) -> None:
        """The operator turns to the arm ``side``: what they do and look at from now on."""
        self.side = side
        self.seen = self._seen_all.of(side)

    def ready_q(self) -> np.ndarray:
        """The working arm at the ready pose, the hand held as ``hand_turned`` (``turn_hand``)."""
        return self.ready.get(self.side, READY_Q_RAD).copy()

    def hand_turned(self) -> np.ndarray:
        """How the working hand is held: as at the ready pose (the clutch press), turned by its
        ``turns``."""
        R = self.hands[self.side].pose(READY_Q_RAD)[1]
        return R if self.turns[self.side] is None else self.turns[self.side] @ R

    # --- one tick ---
    def step(self, seen: Seen, feedback: dict):
        """The operator's body this tick: (q_left, q_right, finger intent [l, r], clutch [l, r]),
        or None when they have finished."""
        self.seen, self.feedback = seen.of(self.side), feedback
        self._seen_all = seen
        self.t_s += TICK_S
        try:
            next(self._plan)
        except StopIteration:
            return None
        fingers = [self.fingers["left"], self.fingers["right"]]
        clutch = [self.clutches["left"], self.clutches["right"]]
        return (list(self.q["left"]), list(self.q["right"]), fingers, clutch, self.trunk_turn_rad)

    # --- what they perceive ---
    def glance(self) -> Seen:
        """One look at the scene (a visual delay old)."""
        return self.seen

    def judged(self, offset_m: np.ndarray) -> np.ndarray:
        """An offset seen between two things in view (where the gripper must still go), as this
        glance judges it: each axis off by a Weber fraction of the offset and a floor (depth,
        the robot's x, several times worse)."""
        floor = np.array([self.op.sigma_depth_m, self.op.sigma_across_m, self.op.sigma_across_m])
        sigma = np.hypot(self.op.weber_fraction * np.abs(offset_m), floor)
        return offset_m + self.rng.normal(0.0, sigma)

    # --- building blocks (generators: one yield per tick) ---
    def wait(self, seconds: float):
        for _ in range(max(1, int(round(seconds / TICK_S)))):
            yield

    def move(self, side: str, q_to: np.ndarray, seconds: float):
        """A minimum-jerk movement of one arm's joints to ``q_to`` over ``seconds``."""
        q_from = self.q[side].copy()
        n = max(1, int(round(seconds / TICK_S)))
        for i in range(1, n + 1):
            self.q[side] = q_from + (q_to - q_from) * min_jerk(i / n)
            yield

    def move_hand(self, p_to_m: np.ndarray, R_hand: np.ndarray, seconds: float):
        """An aimed movement of the working hand: straight to ``p_to_m`` with a minimum-jerk
        speed profile over ``seconds`` (hand paths of aimed movements are nearly straight: Morasso
        1981, *Exp. Brain Res.* 42:223–227; Flash & Hogan 1985), the hand kept turned ``R_hand``."""
        hand = self.hands[self.side]
        p_from = hand.pose(self.q[self.side])[0]
        n = max(1, int(round(seconds / TICK_S)))
        for i in range(1, n + 1):
            p = p_from + (p_to_m - p_from) * min_jerk(i / n)
            self.q[self.side], _ = hand.reach(p, R_hand, self.q[self.side], iterations=4)
            yield

    def settle(self, timeout_s: float = 3.0):
        """Watches the gripper until it has stopped (moved < 3 mm over 0.2 s) or ``timeout_s``."""
        last, still = self.seen.tip_m.copy(), 0
        for _ in range(int(timeout_s / TICK_S)):
            yield
            moved = np.linalg.norm(self.seen.tip_m - last)
            last = self.seen.tip_m.copy()
            still = still + 1 if moved < 0.003 * TICK_S / 0.2 * 5 else 0
            if still * TICK_S >= 0.2:
                return

    def aim(self, error_m, width_m: float):
        """Aimed movements until what ``error_m(glance)`` says is left (where the gripper must
        still go, base frame) is within half of ``width_m``."""
        hand = self.hands[self.side]
        # The hand kept turned as it was at the clutch press (the ready pose; for a hand turned
        # since, as it is turned), so the gripper keeps that orientation.
        R_hand = self.hand_turned()
        for _ in range(MAX_CORRECTIONS):
            seen = self.glance()
            e = self.judged(error_m(seen))
            if np.linalg.norm(e) <= width_m / 2:
                return
            dh = e / self.gain
            p_hand = hand.pose(self.q[self.side])[0]
            q_to, left_m = hand.reach(p_hand + dh, R_hand, self.q[self.side])
            if left_m > REINDEX_M and np.linalg.norm(self.q[self.side] - self.ready_q()) > 0.1:
                # Out of comfortable reach: clutch out, bring the hand back to the ready pose,
                # clutch in (the robot holds meanwhile), and look again (from the ready pose
                # the operator goes as far as the arm reaches).
                yield from self.reindex()
                continue
            moved_hand = hand.pose(q_to)[0] - p_hand
            tip_before = seen.tip_m
            yield from self.move_hand(p_hand + moved_hand, R_hand, self.op.movement_time_s(float(np.linalg.norm(e)), width_m))
            yield from self.settle()
            yield from self.wait(self.op.visual_delay_s)
            # The gain learnt from what this movement did (only from movements long enough to judge).
            after = self.glance().tip_m
            if np.linalg.norm(moved_hand) > 0.02:
                observed = float(np.dot(after - tip_before, moved_hand) / np.dot(moved_hand, moved_hand))
                self.gain = 0.5 * self.gain + 0.5 * float(np.clip(observed, 0.3, 5.0))

    def to_point(self, point_m: np.ndarray, width_m: float):
        yield from self.aim(lambda seen: point_m - seen.tip_m, width_m)

    # --- the session ---
    def _behaviour(self):
        yield from self.calibrate()
        if not self.feedback.get("calibrated"):
            return
        yield from self.engage()
        self.task_started_s = self.t_s
        yield from (self.pass_object(self.handover) if self.handover else self.pick_and_place())

    def warm_up(self):
        """One round of the warm-up, from the N-pose back to it: both arms swung between the
        N-, T- and F-poses with the elbow, forearm and wrist turning, while the person turns once
        on the spot, so every sensor turns every way (each weight is whole cycles of the round)."""
        n = int(round(WARM_UP_ROUND_S / TICK_S))
        pose = {p: {s: np.array(_core.arm_pose_joint_angles(p, s)) for s in ("left", "right")} for p in "NTF"}
        for i in range(1, n + 1):
            u = i / n
            a = 0.5 * (1.0 - np.cos(2 * np.pi * 2 * u))   # toward T, twice
            b = 0.5 * (1.0 - np.cos(2 * np.pi * 3 * u))   # toward F, three times
            for s in ("left", "right"):
                q = pose["N"][s] + (pose["T"][s] - pose["N"][s]) * a + (pose["F"][s] - pose["N"][s]) * b * (1.0 - a)
                q[3] += 0.6 * (1.0 - np.cos(2 * np.pi * 4 * u))   # elbow flexion, up to 1.2 rad
                q[4] += 0.6 * np.sin(2 * np.pi * 5 * u)           # pronation
                q[5] += 0.4 * np.sin(2 * np.pi * 6 * u)           # wrist
                q[6] += 0.3 * np.sin(2 * np.pi * 7 * u)
                self.q[s] = q
            self.trunk_turn_rad = 2 * np.pi * min_jerk(u)
            yield
        self.trunk_turn_rad = 0.0  # a whole turn: facing as before

    def calibrate(self):
        """Follows the dashboard's calibration prompts: warms up (moving) while asked to, then
        the pose each prompt names, reached a reaction time after it appears; gives up if the
        calibration is refused."""
        poses = {"n": "N", "t": "T", "f": "F", "idle": "N"}
        held = "N"
        for _ in range(int(240 / TICK_S)):
            stage = self.feedback.get("stage", "idle")
            if stage in ("done", "refused"):
                return
            if stage == "warm_up":
                if held != "warm_up":
                    yield from self.wait(self.op.reaction_s)
                    held = "warm_up"
                yield from self.warm_up()
                continue
            want = poses.get(stage, held)
            if want != held:
                yield from self.wait(self.op.reaction_s)
                q = {s: np.array(_core.arm_pose_joint_angles(want, s)) for s in ("left", "right")}
                n = int(round(POSE_MOVE_S / TICK_S))
                q0 = {s: self.q[s].copy() for s in q}
                for i in range(1, n + 1):
                    for s in q:
                        self.q[s] = q0[s] + (q[s] - q0[s]) * min_jerk(i / n)
                    yield
                held = want
            yield

    def press_clutch(self):
        self.clutch = True
        yield from self.wait(0.3)
        self.clutch = False
        yield from self.wait(self.op.reaction_s)

    def reindex(self):
        """Clutch out, the hand back to the ready pose, clutch in."""
        self.reindexes += 1
        yield from self.press_clutch()
        yield from self.move(self.side, self.ready_q(), self.op.movement_time_s(0.3, 0.05))
        yield from self.press_clutch()

    def engage(self):
        """The working hand brought to the middle of its reach (upper arm forward 35°, elbow bent
        70°: room to move every way), its clutch pressed for 0.3 s, then the other arm lowered to
        rest."""
        yield from self.wait(self.op.reaction_s)
        yield from self.move(self.side, READY_Q_RAD.copy(), POSE_MOVE_S)
        yield from self.press_clutch()
        other = "left" if self.side == "right" else "right"
        yield from self.move(other, np.array(_core.arm_pose_joint_angles("N", other)), POSE_MOVE_S)

    def grasp(self, grip_dz_m: float):
        """Picks the object up with the working arm from above, the fingertips ``grip_dz_m`` from
        its centre: over it, down onto it, squeeze, lift; a grasp that did not lift it is
        retried."""
        up = np.array([0.0, 0.0, ABOVE_M])
        width_grasp = 0.016  # the slack between the open fingers and the object, about
        while True:
            yield from self.over_object()
            yield from self.aim(lambda s: (s.object_m + [0, 0, ABOVE_M]) - s.tip_m, width_grasp)
            yield from self.aim(lambda s: (s.object_m + [0, 0, grip_dz_m]) - s.tip_m, width_grasp)
            self.finger = FINGER_SQUEEZE_M
            yield from self.wait(self.op.reaction_s)
            yield from self.settle_gripper()
            self.holding = True
            lift_from = self.glance().object_m
            yield from self.to_point(self.glance().tip_m + up, 0.04)
            if self.glance().object_m[2] - lift_from[2] > 0.04:
                return
            # The object stayed: open, and try again from above it.
            self.holding = False
            self.retries += 1
            self.finger = FINGER_OPEN_M
            yield from self.settle_gripper()
            yield from self.to_point(self.glance().tip_m + up, 0.04)

    def pick_and_place(self):
        o = self.obj
        # The fingertips at the object's middle, or just above the table for a low object.
        yield from self.grasp(max(o.height_m / 2 - 0.03, TIP_CLEARANCE_M) - o.height_m / 2)
        for via in self.via_m:  # through each place asked, the object aimed at it
            yield from self.aim(lambda s, via=via: via - s.object_m, VIA_WIDTH_M)
        target = np.array([*self.target_xy_m, 0.0])
        # Carry: the object (not the gripper) to above the target.
        yield from self.aim(lambda s: np.array([*(target[:2] - s.object_m[:2]), self.table_z_m + o.height_m / 2 + ABOVE_M - s.object_m[2]]), 0.03)
        yield from self.aim(lambda s: np.array([*(target[:2] - s.object_m[:2]), self.table_z_m + o.height_m / 2 + PLACE_ABOVE_M - s.object_m[2]]), 0.02)
        yield from self.set_down()
        self.finger = FINGER_OPEN_M
        yield from self.wait(self.op.reaction_s)
        yield from self.settle_gripper()
        self.holding = False
        self.done_s = self.t_s
        yield from self.withdraw_up()
        self.done = True

    def withdraw_up(self):
        """Away from the object just let go: slowly straight up until the fingertips are seen
        clear of its top, then on."""
        hand = self.hands[self.side]
        p0 = hand.pose(self.q[self.side])[0]
        seen = self.glance()
        clear_m = max(PLACE_ABOVE_M, seen.object_m[2] + self.obj.height_m / 2 + 0.01 - seen.tip_m[2])
        yield from self.move_hand(p0 + np.array([0, 0, clear_m / self.gain]), self.hand_turned(), SET_DOWN_S)
        yield from self.to_point(self.glance().tip_m + np.array([0.0, 0.0, ABOVE_M]), 0.04)

    def pass_object(self, h: Handover):
        """Hand-to-hand passing, as a person does it with two robot arms: the object picked up
        high (the fingertips ``GIVER_ABOVE_CENTRE_M`` over its centre) and brought to the
        handover place; then the other arm: its hand brought to the ready pose, its own clutch
        pressed, the hand turned palm toward the middle, the gripper brought beside the object
        and in from that side below the giver's fingers, squeezed. Once the receiver's fingers
        are seen stopped on the object (not closed past where it is) the giver lets go and goes
        up and away, and the receiver carries it to ``to_m``. A receiving grasp whose fingers
        closed on nothing is opened, backed out and retried."""
        giver, o = self.side, self.obj
        sign = 1.0 if h.receiver == "left" else -1.0  # the receiver's side of the object (+y: left)
        yield from self.grasp(GIVER_ABOVE_CENTRE_M)
        place = np.asarray(h.place_m, dtype=float)
        yield from self.aim(lambda s: place - s.object_m, 0.03)
        # The receiving arm, engaged by its own clutch (the giver's stays engaged, its hand still).
        self.work(h.receiver)
        yield from self.wait(self.op.reaction_s)
        yield from self.move(h.receiver, READY_Q_RAD.copy(), POSE_MOVE_S)
        yield from self.press_clutch()
        yield from self.turn_hand(self.turn_to_receive(sign), POSE_MOVE_S)
        below = np.array([0.0, 0.0, -RECEIVER_BELOW_CENTRE_M])
        closed_on_nothing_m = 2 * o.radius_m - 0.01  # fingers this close: past where the object is
        while True:
            yield from self.aim(lambda s: s.object_m + below + [0, sign * BESIDE_M, 0] - s.tip_m, 0.03)
            yield from self.aim(lambda s: s.object_m + below + [0, -sign * PAST_AXIS_M, 0] - s.tip_m, 0.016)
            self.finger = FINGER_SQUEEZE_M
            yield from self.wait(self.op.reaction_s)
            yield from self.settle_gripper()
            if self.glance().opening_m > closed_on_nothing_m:
                break
            self.retries += 1
            self.finger = FINGER_OPEN_M
            yield from self.settle_gripper()
            yield from self.aim(lambda s: s.object_m + below + [0, sign * BESIDE_M, 0] - s.tip_m, 0.03)
        self.holding = True
        # The giver lets go, and goes up and away.
        self.work(giver)
        self.finger = FINGER_OPEN_M
        yield from self.wait(self.op.reaction_s)
        yield from self.settle_gripper()
        self.holding = False
        yield from self.withdraw_up()
        # The receiver takes it on.
        self.work(h.receiver)
        to = np.asarray(h.to_m, dtype=float)
        yield from self.aim(lambda s: to - s.object_m, 0.03)
        self.done_s = self.t_s
        self.done = True

    def turn_to_receive(self, sign: float) -> np.ndarray:
        """The turn [rotation vector, rad, torso frame] the operator sees the receiving gripper
        needs: from how it is now to pointing across at the object from its side (``sign``: +1
        from the left, +y), its fingers closing across the line of sight (±x, whichever is
        nearer), so its pads come either side of an upright object. Palm toward the middle: about
        90° about the forward axis, and the rest about the way the gripper points."""
        R = self.glance().grippers_R[self.side]
        z = np.array([0.0, -sign, 0.0])
        y = np.array([np.sign(R[0, 1]) or 1.0, 0.0, 0.0])
        R_to = np.column_stack([np.cross(y, z), y, z])
        return rotvec(R_to @ R.T)

    def turn_hand(self, rotvec_rad: np.ndarray, seconds: float):
        """Turns the working hand by ``rotvec_rad`` (torso frame, from how it is held at the ready
        pose) over ``seconds`` at a minimum-jerk pace, the hand point kept where it is; from then
        on it is held so (``hand_turned``), its ready pose too."""
        hand = self.hands[self.side]
        p = hand.pose(self.q[self.side])[0]
        n = max(1, int(round(seconds / TICK_S)))
        for i in range(1, n + 1):
            self.turns[self.side] = rotation(rotvec_rad * min_jerk(i / n))
            self.q[self.side], _ = hand.reach(p, self.hand_turned(), self.q[self.side], iterations=4)
            yield
        self.ready[self.side] = hand.reach(hand.pose(READY_Q_RAD)[0], self.hand_turned(), self.q[self.side])[0]

    def over_object(self):
        """The gripper brought over the object from above, as a person brings a hand to a thing
        they will pick up from its top: up to ``ABOVE_M`` over it first if lower, then across at
        that height or higher (the height kept), so the fingers pass nowhere near it until they
        are over it and come down onto it last (the hand's transport then its slow final approach,
        Jeannerod 1984, *J. Motor Behav.* 16:235–254). Without it the first movement (planned at the
        1:1 gain the operator starts with, below the robot's motion scale: the target went 1.6×
        the hand's way for seed 7's operator) aimed low and diagonally at the point above the
        object, and the fingers swept across the table into a tennis ball and pushed it away
        before any grasp (seeds 7, 13 and 28, docs/study.md)."""
        def rise(s):
            return np.array([0.0, 0.0, max(0.0, s.object_m[2] + ABOVE_M - s.tip_m[2])])

        def across(s):
            return np.array([*(s.object_m[:2] - s.tip_m[:2]), max(0.0, s.object_m[2] + ABOVE_M - s.tip_m[2])])

        yield from self.aim(rise, 0.03)
        yield from self.aim(across, 0.03)

    def set_down(self):
        """Lowers the held object slowly until it is seen to stop going down while the hand
        still does (it stands on the table), as a person sets a thing down before letting go."""
        hand = self.hands[self.side]
        R_hand = self.hand_turned()
        p0 = hand.pose(self.q[self.side])[0]
        depth_m = (PLACE_ABOVE_M + 0.03) / self.gain  # past the table: the contact stops it
        n = int(round(SET_DOWN_S / TICK_S))
        z0 = last_z = self.seen.object_m[2]
        still = 0
        for i in range(1, n + 1):
            self.q[self.side], _ = hand.reach(p0 - np.array([0, 0, depth_m * i / n]), R_hand, self.q[self.side], iterations=4)
            yield
            z = self.seen.object_m[2]
            # Stopped, once it has come down most of the way (before, the robot has not yet moved).
            still = still + 1 if (last_z - z < 0.0005 and z0 - z > PLACE_ABOVE_M / 2) else 0
            last_z = z
            if still * TICK_S >= self.op.visual_delay_s + 0.1:
                return

    def settle_gripper(self, timeout_s: float = 3.0):
        """Watches the gripper until its fingers have stopped (1 mm over 0.2 s)."""
        last, still = self.seen.opening_m, 0
        for _ in range(int(timeout_s / TICK_S)):
            yield
            still = still + 1 if abs(self.seen.opening_m - last) < 0.001 / 20 else 0
            last = self.seen.opening_m
            if still * TICK_S >= 0.2:
                return
