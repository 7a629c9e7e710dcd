"""``hapsuit run --robot mujoco --record``: the live pipeline records the MuJoCo world's table and
objects as markers (``/scene/markers``) where the back end has them, as the study's stepped trials
do: the pipeline knows the objects' places (``RobotBackend.objects``), the caller their shapes
(``scene_json``)."""

from __future__ import annotations

import os
import time

import pytest

from hapsuit import _core
from hapsuit.dashboard.scene_state import scene_json
from hapsuit.recording import read_messages
from hapsuit.robots.model import baxter_urdf_path, read_urdf
from hapsuit.robots.mujoco import MujocoRobot
from hapsuit.robots.mujoco_model import OBJECTS, TABLE


def test_the_live_pipeline_records_the_mujoco_objects_as_markers(tmp_path):
    robot = MujocoRobot(objects=[("glass", 0.65, -0.60), ("tennis_ball", 0.62, -0.70)])
    # 1 s of the pipeline's clock at 4× real time; with no suit it ticks at every deadline (100 Hz).
    pipe = _core.LivePipeline(read_urdf(baxter_urdf_path()), os.urandom(32), port=0, host="127.0.0.1",
                              clock_scale=4.0, robot=robot)
    pipe.record(tmp_path / "run.mcap", scene_json=scene_json(robot))
    pipe.start(duration_s=1.0)
    while pipe.running():
        time.sleep(0.05)
    pipe.stop()
    msgs = list(read_messages(pipe.recording, topics=["/scene/markers"], decode=True))
    # One at the start, then one every 50 ms of the pipeline's clock.
    assert 19 <= len(msgs) <= 22, len(msgs)
    table, glass, ball = msgs[-1].decoded.markers
    assert table.pose.position.z + table.scale.z / 2 == pytest.approx(TABLE.top_z_m)
    assert glass.type == 3 and glass.scale.x == pytest.approx(2 * OBJECTS["glass"].radius_m)
    assert ball.type == 2
    for marker, name in ((glass, "glass"), (ball, "tennis_ball")):
        p = robot.object_position_m(name)
        assert [marker.pose.position.x, marker.pose.position.y, marker.pose.position.z] == pytest.approx(list(p), abs=1e-3)


def test_a_back_end_without_objects_records_no_scene():
    assert scene_json(object()) is None
