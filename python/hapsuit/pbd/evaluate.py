"""The skill against a plain reach-and-place in MuJoCo, around a box on the table between the
object and the target (``hapsuit pbd evaluate``, spec/pbd.md).

Demonstrations: scripted (hapsuit.pbd.scripted, carrying the ball over the box) at object and
target places drawn uniformly in ``REGION`` (at least 50 cm apart) and hand speeds drawn in ``SPEEDS_M_S``, recorded,
extracted and learned as ``hapsuit pbd extract``/``learn`` do. Trials: new places drawn in the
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

from hapsuit.pbd.execute import ArmDriver, run_skill
from hapsuit.pbd.extract import extract
from hapsuit.pbd.scripted import GRASP_HEIGHT_M, R_DOWN, demonstrate, min_jerk
from hapsuit.pbd.skill import learn
from hapsuit.robots.mujoco import MujocoRobot
from hapsuit.robots.mujoco_model import GRIPPER, TABLE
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


def evaluate(n_demos: int = 5, n_trials: int = 30, n_outside: int = 10, seed: int = 0, progress=None) -> dict:
    rng = np.random.default_rng(seed)
    demos, demo_times = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(n_demos):
            o, g = _pair(rng)
            path, _ = demonstrate(Path(tmp) / f"demo{k:02d}.mcap", o, g, float(rng.uniform(*SPEEDS_M_S)), boxes=[BOX])
            d = extract(path)
            demos.append(d)
            demo_times.append(float(d.t_s[-1]))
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
        "demonstrations": "scripted (hapsuit.pbd.scripted), not simulated operators through suit → pipeline → robot",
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
