"""The skill against a plain reach-and-place in MuJoCo, around a box on the table between the
object and the target (``hapsuit pbd evaluate``, spec/pbd.md).

Demonstrations (``source``): by default simulated operators through the whole chain
(hapsuit.pbd.operated: suit → pipeline → robot, carrying the ball over the box), or scripted
(hapsuit.pbd.scripted: the robot driven through waypoints over the box), at object and target
places drawn uniformly in ``REGION`` (at least 50 cm apart) and hand speeds drawn in
``SPEEDS_M_S``, recorded, extracted and learned as ``hapsuit pbd extract``/``learn`` do. Trials: new places drawn in the
same region, and places 10 cm outside it (the object 10 cm further in −y, the target 10 cm further
in +y). Each trial runs the skill and the baseline (straight to the object, grasp, lift 5 cm,
straight to the target, put down) on a fresh world. A success is the paper's count (moved ≥ 50 cm,
placed within 5 cm) with nothing touching the box.
"""

from __future__ import annotations

import tempfile
from importlib.metadata import version
from pathlib import Path

import numpy as np

from hapsuit.pbd import DEMO_SOURCES, operated, scripted
from hapsuit.pbd.demos import Demo
from hapsuit.pbd.execute import ArmDriver, run_skill
from hapsuit.pbd.extract import extract
from hapsuit.pbd.scripted import GRASP_HEIGHT_M, R_DOWN, min_jerk
from hapsuit.pbd.skill import learn
from hapsuit.robots.mujoco import MujocoRobot
from hapsuit.robots.mujoco_model import GRIPPER, OBJECTS, TABLE
from hapsuit.robots.sim import pick_and_place_succeeded

#: Where the demonstrations put the object and the target: x, y ranges [m, base frame].
REGION = {"object": ((0.70, 0.80), (-0.60, -0.50)), "target": ((0.62, 0.72), (-0.05, 0.05))}
#: The obstacle: a 16 × 10 × 15 cm box between the two regions.
BOX = ("box", 0.71, -0.27, (0.08, 0.05, 0.075))
#: The demonstrators' hand speeds [m/s] (drawn uniformly).
SPEEDS_M_S = (0.18, 0.32)
#: How far the baseline lifts the object before carrying it straight across [m].
BASELINE_LIFT_M = 0.05
#: How far apart the object and the target of a demonstration or a trial are at least [m].
MIN_MOVE_M = 0.50
#: How far outside the region the outside trials lie [m].
OUTSIDE_M = 0.10


_DESCRIPTION = {
    "operator": "simulated operators through the whole chain (hapsuit.pbd.operated: suit → pipeline → MujocoRobot)",
    "scripted": "scripted (hapsuit.pbd.scripted), not simulated operators through suit → pipeline → robot",
}


def demonstrate(source: str, path: Path, object_xy_m, target_xy_m, speed_m_s: float, seed: int) -> dict:
    """One demonstration over ``BOX`` recorded into ``path`` by ``source``; what it was. A
    ``ValueError`` if an operator's failed or touched the box."""
    info = {"object_xy_m": list(object_xy_m), "target_xy_m": list(target_xy_m), "speed_m_s": speed_m_s}
    if source == "operator":
        robot = MujocoRobot(objects=[("tennis_ball", *object_xy_m)], boxes=[BOX])
        contact = BoxContact(robot)
        _, result, factor = operated.demonstrate(path, object_xy_m, target_xy_m, speed_m_s, seed, box=BOX,
                                                 robot=robot, on_tick=contact)
        if contact.touched:
            raise ValueError(f"operator {result.seed}'s demonstration from {object_xy_m} to {target_xy_m} "
                             "touched the box (a demonstration must go over it)")
        return {**info, "operator_seed": result.seed, "movement_time_factor": factor,
                "operator_completion_time_s": result.completion_time_s}
    if source == "scripted":
        scripted.demonstrate(path, object_xy_m, target_xy_m, speed_m_s, boxes=[BOX])
        return info
    raise ValueError(f"demonstration source {source!r}: expected one of {', '.join(DEMO_SOURCES)}")


def box_clearance_m(demo: Demo, box=BOX) -> float | None:
    """How far the held ball's bottom stayed above the box's top while the ball was over the box
    (the hand holding it within the box's footprint grown by the ball's radius) during transport
    [m]; None if it never was. The ball's bottom is the fingertip less the fingertip's height
    above the table at the grasp."""
    _, bx, by, (hx, hy, hz) = box
    r = OBJECTS["tennis_ball"].height_m / 2
    sl = slice(demo.bounds[2], demo.bounds[3])
    p = demo.p_hand_base_m[sl]
    over = (np.abs(p[:, 0] - bx) <= hx + r) & (np.abs(p[:, 1] - by) <= hy + r)
    if not over.any():
        return None
    tip_above_bottom_m = demo.p_hand_base_m[demo.bounds[2], 2] - demo.p_object_base_m[2]
    return float(np.min(p[over, 2] - tip_above_bottom_m) - (TABLE.top_z_m + 2 * hz))


class BoxContact:
    """Called every tick: whether anything but the table has touched the box."""

    def __init__(self, robot: MujocoRobot, box: str = BOX[0]):
        self.robot, self.box = robot, robot.model.geom(box).id
        self.table = robot.model.geom("table").id
        self.touched = False

    def __call__(self) -> None:
        d = self.robot.data
        for i in range(d.ncon):
            c = d.contact[i]
            if self.box in (c.geom1, c.geom2) and self.table not in (c.geom1, c.geom2):
                self.touched = True


def _draw(rng: np.random.Generator, region, shift=(0.0, 0.0)) -> tuple[float, float]:
    (x0, x1), (y0, y1) = region
    return float(rng.uniform(x0, x1) + shift[0]), float(rng.uniform(y0, y1) + shift[1])


def _pair(rng: np.random.Generator, object_shift=(0.0, 0.0), target_shift=(0.0, 0.0)):
    """An object and a target place drawn in their regions, redrawn until they are at least
    MIN_MOVE_M apart (the paper's count needs the object moved that far)."""
    while True:
        o, g = _draw(rng, REGION["object"], object_shift), _draw(rng, REGION["target"], target_shift)
        if np.hypot(o[0] - g[0], o[1] - g[1]) >= MIN_MOVE_M:
            return o, g


def baseline(robot: MujocoRobot, object_xy_m, target_xy_m, on_tick, speed_m_s: float = 0.25) -> float:
    """The demo-free reach-and-place; returns its duration [s]."""
    up = np.array([0, 0, 1.0])
    o, g = np.array([*object_xy_m, TABLE.top_z_m]), np.array([*target_xy_m, TABLE.top_z_m])
    drv = ArmDriver(robot, "right", R_DOWN, on_tick=on_tick)
    drv.gripper(GRIPPER.closed_opening_m + GRIPPER.stroke_m)
    start = drv.model.fk(drv.q_command_rad)[:3, 3]
    grasp, place = o + GRASP_HEIGHT_M * up, g + (GRASP_HEIGHT_M + 0.01) * up
    drv.follow(min_jerk([start, grasp], speed_m_s, drv.dt_s))
    drv.gripper(GRIPPER.closed_opening_m)
    drv.hold_until(grasp, lambda: False, 0.8)
    drv.follow(min_jerk([grasp, grasp + BASELINE_LIFT_M * up, place + BASELINE_LIFT_M * up, place], speed_m_s, drv.dt_s))
    drv.gripper(GRIPPER.closed_opening_m + GRIPPER.stroke_m)
    drv.hold_until(place, lambda: False, 0.8)
    drv.follow(min_jerk([place, place + 0.15 * up], speed_m_s, drv.dt_s))
    return drv.t_s


def _trial(kind: str, skill, object_xy, target_xy) -> dict:
    robot = MujocoRobot(objects=[("tennis_ball", *object_xy)], boxes=[BOX])
    contact = BoxContact(robot)
    start = robot.object_position_m("tennis_ball")
    if kind == "skill":
        t_s = run_skill(skill, robot, object_xy, target_xy, TABLE.top_z_m, on_tick=contact).completion_time_s
    else:
        t_s = baseline(robot, object_xy, target_xy, contact)
    end = robot.object_position_m("tennis_ball")
    placed = pick_and_place_succeeded(start, end, [*target_xy, end[2]])
    return {"placed": placed, "collision": contact.touched, "success": placed and not contact.touched,
            "time_s": t_s, "clamped": robot.clamped_commands,
            "error_m": float(np.hypot(end[0] - target_xy[0], end[1] - target_xy[1]))}


def _summary(results: list[dict]) -> dict:
    return {"trials": len(results), "successes": sum(r["success"] for r in results),
            "placed": sum(r["placed"] for r in results), "collisions": sum(r["collision"] for r in results),
            "clamped_commands": sum(r["clamped"] for r in results),
            "placed_error_m": {"mean": float(np.mean([r["error_m"] for r in results])) if results else None,
                               "max": float(np.max([r["error_m"] for r in results])) if results else None}}


def evaluate(n_demos: int = 5, n_trials: int = 30, n_outside: int = 10, seed: int = 0, progress=None,
             source: str = DEMO_SOURCES[0]) -> dict:
    """``progress(where, k, skill_result, baseline_result)`` after each trial (``where``:
    ``"inside"``, ``"outside"``) and ``progress("demo", k, demo=info)`` after each demonstration."""
    if source not in DEMO_SOURCES:
        raise ValueError(f"demonstration source {source!r}: expected one of {', '.join(DEMO_SOURCES)}")
    rng = np.random.default_rng(seed)
    demos, demo_times, demo_info = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(n_demos):
            o, g = _pair(rng)
            path = Path(tmp) / f"demo{k:02d}.mcap"
            info = demonstrate(source, path, o, g, float(rng.uniform(*SPEEDS_M_S)), seed * 100 + k)
            d = extract(path)
            demos.append(d)
            demo_times.append(float(d.t_s[-1]))
            demo_info.append({**info, "duration_s": demo_times[-1], "box_clearance_m": box_clearance_m(d)})
            if progress:
                progress("demo", k, demo=demo_info[-1])
    skill = learn(demos)
    runs: dict[str, dict[str, list[dict]]] = {"inside": {"skill": [], "baseline": []},
                                               "outside": {"skill": [], "baseline": []}}
    for where, n, shift in (("inside", n_trials, ((0, 0), (0, 0))),
                            ("outside", n_outside, ((0, -OUTSIDE_M), (0, OUTSIDE_M)))):
        for k in range(n):
            o, g = _pair(rng, *shift)
            for kind in ("skill", "baseline"):
                runs[where][kind].append(_trial(kind, skill, o, g))
            if progress:
                progress(where, k, runs[where]["skill"][-1], runs[where]["baseline"][-1])
    inside = _summary(runs["inside"]["skill"])
    return {
        "engine": f"mujoco {version('mujoco')}",
        "demonstrations": _DESCRIPTION[source], "source": source, "demo_runs": demo_info,
        "demos": n_demos, "trials": n_trials, "successes": inside["successes"],
        "collisions": inside["collisions"], "placed": inside["placed"], "clamped_commands": inside["clamped_commands"],
        "placed_error_m": inside["placed_error_m"],
        "baseline": _summary(runs["inside"]["baseline"]),
        "outside": {"offset_m": OUTSIDE_M, **_summary(runs["outside"]["skill"]),
                    "baseline": _summary(runs["outside"]["baseline"])},
        "completion_time_s": {
            "demos_mean": float(np.mean(demo_times)),
            "skill_mean": float(np.mean([r["time_s"] for r in runs["inside"]["skill"]])) if n_trials else None,
            "baseline_mean": float(np.mean([r["time_s"] for r in runs["inside"]["baseline"]])) if n_trials else None,
        },
        "region": {k: {"x_m": list(v[0]), "y_m": list(v[1])} for k, v in REGION.items()},
        "box": {"centre_xy_m": [BOX[1], BOX[2]], "half_m": list(BOX[3])},
    }
