"""Demonstrations from the MCAP recordings of teleoperation (spec/recording.md's topics).

Per tick of the recording: the measured joints (``/robot/<side>/joint_states``) give the hand's
pose through the robot model's forward kinematics (``RobotModel.baxter_arm(side)``, the
fingertip frame), the gripper's measured opening and force come from ``/robot/<side>/gripper``,
the commanded opening from ``/robot/<side>/gripper_command``. Recordings carry no object state,
so the object is where the hand grasped it and the target where the hand let it go (on the
table, ``table_z_m`` of ``/hapsuit/params``). A demonstration begins at the arm's first command
(``/robot/<side>/command``, written while the arm is engaged): what comes before, a live
recording's calibration and the operator getting ready, does not move the robot.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hapsuit.pbd.demos import Demo
from hapsuit.pbd.segment import segment
from hapsuit.recording import read_messages
from hapsuit.robots.model import RobotModel
from hapsuit.robots.mujoco_model import GRIPPER, TABLE


def _series(path: Path, side: str) -> dict[str, dict[int, object]]:
    topics = {f"/robot/{side}/joint_states": "joints", f"/robot/{side}/gripper": "gripper",
              f"/robot/{side}/gripper_command": "command", f"/robot/{side}/command": "arm_command",
              "/hapsuit/params": "params"}
    out: dict[str, dict[int, object]] = {k: {} for k in topics.values()}
    for m in read_messages(path, topics=topics, decode=True):
        out[topics[m.topic]][m.t_us] = m.decoded
    return out


def extract(path: Path, side: str | None = None, closed_opening_m: float = GRIPPER.closed_opening_m) -> Demo:
    """One demonstration from one recording: the arm ``side`` (by default the one whose gripper
    held the most force)."""
    path = Path(path)
    sides = [side] if side else ["left", "right"]
    series = {s: _series(path, s) for s in sides}
    if side is None:
        def peak(s):
            return max((float(g.effort[0]) for g in series[s]["gripper"].values() if len(g.effort)), default=-1.0)
        side = max(sides, key=peak)
    s = series[side]
    engaged_us = min(s["arm_command"], default=None)
    ticks = sorted(t for t in set(s["joints"]) & set(s["gripper"]) if engaged_us is None or t >= engaged_us)
    if len(ticks) < 5:
        raise ValueError(f"{path}: expected /robot/{side}/joint_states and /robot/{side}/gripper on the same ticks, "
                         f"found {len(ticks)} such ticks")
    model = RobotModel.baxter_arm(side)
    order = None
    q = np.empty((len(ticks), model.dof))
    for i, t in enumerate(ticks):
        js = s["joints"][t]
        if order is None:
            names = list(js.name)
            order = [names.index(n) for n in model.joint_names] if set(model.joint_names) <= set(names) \
                else list(range(model.dof))
        q[i] = np.asarray(js.position)[order]
    T = np.array([model.fk(qi) for qi in q])
    opening = np.array([float(s["gripper"][t].position[0]) for t in ticks])
    force = np.array([float(s["gripper"][t].effort[0]) for t in ticks])
    commands = sorted(s["command"].items())
    command = np.full(len(ticks), np.nan)
    for j, t in enumerate(ticks):  # the newest command at or before each tick
        while commands and commands[0][0] <= t:
            command[j:] = float(commands.pop(0)[1].position[0])
    command = np.where(np.isnan(command), opening, command)
    table_z_m = TABLE.top_z_m
    for p in s["params"].values():
        table_z_m = float(json.loads(p.data).get("table_z_m", table_z_m))
    t_s = (np.array(ticks) - ticks[0]) / 1e6
    seg = segment(t_s, opening, force, closed_opening_m, source=str(path))
    p = T[:, :3, 3]
    i_grasp, i_release = seg.bounds[2], seg.bounds[3]
    p_object = np.array([p[i_grasp, 0], p[i_grasp, 1], table_z_m])
    p_target = np.array([p[i_release - 1, 0], p[i_release - 1, 1], table_z_m])
    return Demo(source=str(path), side=side, t_s=t_s, p_hand_base_m=p, R_base_hand=T[:, :3, :3], q_rad=q,
                gripper_opening_m=opening, gripper_force_n=force, gripper_command_m=command, bounds=seg.bounds,
                grasp_t_s=seg.grasp_t_s, release_t_s=seg.release_t_s, holding_force_n=seg.holding_force_n,
                p_object_base_m=p_object, p_target_base_m=p_target)
