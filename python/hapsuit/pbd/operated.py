"""Demonstrations by simulated operators through the whole chain: a study trial
(hapsuit.study.trial.run_trial: the operator's arms and pinch → SteppedSuit's IMU and pinch-board
packets → the live pipeline, its calibration, body solver, mapping and CLIK → MujocoRobot),
recorded by the pipeline's recorder as any teleoperation is, so ``hapsuit pbd extract`` reads it.

The operator carries the tennis ball over the obstacle the same way every time: after lifting it,
straight up above the object to the crossing height, across to above the box's centre and on to
above the target at that height (the ball's bottom clearing the box's top by
``CLEARANCE_MARGIN_M``), then down toward the target and set down as in the study. Each of these
places is aimed at with the operator's own aimed movements (seen a visual delay old, judged with
their errors, corrected until it looks within half of ``VIA_WIDTH_M``).

Speed: an operator's movement times follow Fitts' law (hapsuit.study.operators). A demonstration's
hand speed v is met by scaling the drawn operator's a and b together, so that one aimed movement
over the object–target distance D (to the carry's aim width) takes D / v; the speeds asked
(evaluate.SPEEDS_M_S) are slower than the literature's operators (whose such movement over
55 cm takes 0.4–1.1 s), so these operators are deliberate movers (the factor is returned with the result).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from hapsuit.robots.mujoco import MujocoRobot
from hapsuit.robots.mujoco_model import OBJECTS, TABLE
from hapsuit.study.operator import VIA_WIDTH_M
from hapsuit.study.operators import Operator, draw_operator
from hapsuit.study.trial import Placement, TrialResult, run_trial

#: How far the ball's bottom clears the box's top where it crosses it [m].
CLEARANCE_MARGIN_M = 0.06
#: The operators' seeds start here (the study's own seeds are 1, 2, …).
SEED_BASE = 1000


def via_over_box_m(object_xy_m, target_xy_m, box) -> list[np.ndarray]:
    """The places the ball's centre is carried through: above the object, above the centre of
    ``box`` (MujocoRobot's (name, x, y, (half x, half y, half z))) and above the target, all at
    the crossing height."""
    _, bx, by, half = box
    z_m = TABLE.top_z_m + 2 * half[2] + CLEARANCE_MARGIN_M + OBJECTS["tennis_ball"].height_m / 2
    return [np.array([*object_xy_m, z_m]), np.array([bx, by, z_m]), np.array([*target_xy_m, z_m])]


def operator_at_speed(op: Operator, speed_m_s: float, distance_m: float) -> tuple[Operator, float]:
    """``op`` with Fitts' a and b scaled by one factor so that an aimed movement over
    ``distance_m`` to the carry's aim width takes ``distance_m / speed_m_s``; (operator, factor)."""
    factor = distance_m / speed_m_s / op.movement_time_s(distance_m, VIA_WIDTH_M)
    return replace(op, fitts_a_s=op.fitts_a_s * factor, fitts_b_s_per_bit=op.fitts_b_s_per_bit * factor), factor


def demonstrate(path: Path, object_xy_m, target_xy_m, speed_m_s: float, seed: int, box=None,
                robot: MujocoRobot | None = None, on_tick=None) -> tuple[Path, TrialResult, float]:
    """Records one operator's pick-and-place of the tennis ball from ``object_xy_m`` to
    ``target_xy_m`` into ``path`` (``NAME.mcap``), over ``box`` if one is given, in ``robot``
    (default: a MujocoRobot with the ball and ``box``), ``on_tick`` called after every tick;
    returns the file, the trial's result and the movement-time factor. A ``ValueError`` if the
    trial failed (a demonstration must be a success)."""
    distance_m = float(np.hypot(target_xy_m[0] - object_xy_m[0], target_xy_m[1] - object_xy_m[1]))
    op, factor = operator_at_speed(draw_operator(SEED_BASE + seed), speed_m_s, distance_m)
    if robot is None:
        robot = MujocoRobot(objects=[("tennis_ball", *object_xy_m)], boxes=[box] if box else [])
    via = via_over_box_m(object_xy_m, target_xy_m, box) if box else []
    result = run_trial(op, Placement("tennis_ball", tuple(object_xy_m), tuple(target_xy_m)), record=Path(path),
                       robot=robot, on_tick=on_tick, via_m=via)
    if not result.success:
        raise ValueError(f"operator {op.seed}'s demonstration from {object_xy_m} to {target_xy_m} failed: "
                         f"calibrated {result.calibrated}, moved {result.moved_m:.3f} m, placed "
                         f"{result.placement_error_m:.3f} m off, drops {result.drops}, gave up {result.gave_up}")
    return Path(path), result, factor
