"""What the dashboard draws, computed by the core's kinematics: the subject's skeleton points in
the torso frame from the arm model (SPEC.md's DH chain), and the robot's link origins in its base
frame from the URDF. The page draws the same state; its tests compare the two (spec/dashboard.md).
"""

from __future__ import annotations

import json

import numpy as np

from hapsuit import _core
from hapsuit.robots.model import RobotModel, baxter_urdf_path
from hapsuit.processed_session import Subject  # the operator's lengths, as sessions give them

#: The Baxter links whose origins the dashboard reports (each arm), drawn and checked by the tests.
BAXTER_LINKS = ("upper_shoulder", "lower_shoulder", "upper_elbow", "lower_elbow", "upper_forearm",
                "lower_forearm", "wrist", "hand", "gripper")
#: Drawn trunk length below the shoulder line [m] (a display choice; the arm model has no pelvis).
TRUNK_DRAWN_M = 0.5
#: Where the torso's sensor is drawn: on the chest, in the torso frame [m] (a display choice).
TORSO_SENSOR_DRAWN_M = (0.10, 0.0, -0.15)
#: Each arm segment's sensor is drawn midway between the segment's two ends.
SEGMENT_ENDS = {"upperarm": ("shoulder", "elbow"), "forearm": ("elbow", "wrist"), "hand": ("wrist", "hand")}


def _rotate(q_wxyz, v) -> np.ndarray:
    w, x, y, z = q_wxyz
    u = np.array([x, y, z])
    v = np.asarray(v, dtype=float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def human_points_torso_m(q_arms_rad: dict[str, np.ndarray], subject: Subject) -> dict[str, list]:
    """Shoulder, elbow, wrist and hand point of each arm [m] in the torso frame T."""
    pts = {"torso": [0.0, 0.0, 0.0], "pelvis": [0.0, 0.0, -TRUNK_DRAWN_M]}
    for side, q in q_arms_rad.items():
        sign = 1.0 if side == "left" else -1.0
        shoulder = np.array([0.0, sign * subject.shoulder_width_m / 2, 0.0])
        wrist, hand, segs = _core.arm_forward_kinematics(
            [float(v) for v in q], side, subject.upperarm_length_m, subject.forearm_length_m,
            subject.hand_length_m)
        # The elbow is DH frame 3's origin: l_ua along frame 3's x (Table 2, row 3's a).
        elbow = shoulder + subject.upperarm_length_m * _rotate(segs[0], [1.0, 0.0, 0.0])
        pts[f"{side}_shoulder"] = shoulder.tolist()
        pts[f"{side}_elbow"] = elbow.tolist()
        pts[f"{side}_wrist"] = (shoulder + np.asarray(wrist)).tolist()
        pts[f"{side}_hand"] = (shoulder + np.asarray(hand)).tolist()
    return pts


def sensors_torso(q_torso_sensor: dict[str, list], points: dict[str, list]) -> list[dict]:
    """Each sensor drawn on its segment: ``{name, segment, p_m, q}`` in the torso frame, ``q`` its
    orientation q_torso_sensor [w, x, y, z] (from the pipeline), ``p_m`` where it is drawn."""
    out = []
    for segment, q in q_torso_sensor.items():
        if segment == "torso":
            p = list(TORSO_SENSOR_DRAWN_M)
        else:
            side, link = segment.split("_", 1)
            a, b = (points.get(f"{side}_{end}") for end in SEGMENT_ENDS[link])
            if a is None or b is None:
                continue
            p = ((np.asarray(a) + np.asarray(b)) / 2).tolist()
        out.append({"name": segment, "segment": segment, "p_m": p, "q": list(q)})
    return out


class BaxterLinks:
    """Origins of Baxter's arm links in the base frame, from the core's URDF chains."""

    def __init__(self, urdf_path=None):
        path = urdf_path or baxter_urdf_path()
        self.models = {(side, link): RobotModel.from_urdf(path, base="base", tip=f"{side}_{link}")
                       for side in ("left", "right") for link in BAXTER_LINKS}

    def positions_m(self, joints: dict[str, float]) -> dict[str, list]:
        out = {}
        for (side, link), model in self.models.items():
            q = np.array([joints.get(n, 0.0) for n in model.joint_names])
            out[f"{side}_{link}"] = model.fk(q)[:3, 3].tolist()
        return out


def scene_objects(objects: list[dict]) -> dict:
    """The robot world's table and objects for the 3-D view (spec/dashboard.md, ``robot.table``
    and ``robot.objects``), from the snapshot's ``objects`` (name, ``position_m``, ``held_by``):
    each object's shape and size from the MuJoCo model's ``OBJECTS`` (the kinematic world's
    presets are the same sizes), the table from its ``TABLE``; nothing when the world has no
    objects (a real robot)."""
    if not objects:
        return {}
    from hapsuit.robots.mujoco_model import OBJECTS, TABLE

    out = []
    for o in objects:
        spec = OBJECTS.get(o["name"])
        if spec is None:
            continue
        out.append({"name": o["name"], "p_m": list(o["position_m"]), "shape": spec.shape, "radius_m": spec.radius_m,
                    "height_m": spec.height_m, "held_by": o.get("held_by")})
    table = {"top_z_m": TABLE.top_z_m, "centre_xy_m": list(TABLE.centre_xy_m), "half_xy_m": list(TABLE.half_xy_m),
             "thickness_m": TABLE.thickness_m}
    return {"table": table, "objects": out}


def scene_json(robot) -> str | None:
    """A robot back end's table and objects' shapes as JSON, as the recording takes them
    (``LivePipeline.record``'s and ``SteppedSuit.record``'s ``scene_json``: markers on
    ``/scene/markers``); None for a back end without objects (a real robot)."""
    objects = getattr(robot, "objects", None)
    shapes = scene_objects([{"name": n, "position_m": p, "held_by": h} for n, p, h in objects()]) if objects else {}
    return json.dumps(shapes) if shapes else None
