"""``hapsuit pbd run --robot baxter`` against the simulated Baxter node over a real rosmaster
(issue 19 item 3): the skill drives the arm through BaxterBackend and closes the gripper with the
demonstrations' holding force, which reaches the gripper as its configured holding force (spec/
pbd.md, "Grip mapping"); the run ends grasped, not stopped, with no command clamped."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from ros_harness import ros  # noqa: F401 - a fixture
from test_pbd_gate import OBJECT_XY, TARGET_XY, small_skill

from hapsuit.cli import main
from hapsuit.ros import topics

OBJECT_PCT = 40.0  # the simulated node's object stops the fingers at 40 % of the stroke
HOLDING_N = 8.0


def test_a_skill_runs_on_baxter_and_holds_with_the_demonstrated_force(ros, tmp_path, monkeypatch):  # noqa: F811
    monkeypatch.setenv("ROS_HOME", str(ros.home))
    monkeypatch.setenv("ROS_LOG_DIR", str(ros.home / "log"))
    ros.start_sim("--object-pct", f"{OBJECT_PCT:g}", "--object-stiffness", "200000")  # rigid as a glass
    stroke = topics.GRIPPER_STROKE_M  # Baxter's grip, not MuJoCo's: closed 0, open the stroke
    skill = replace(small_skill(), close_command_m=0.0, open_command_m=stroke,
                    held_opening_m=OBJECT_PCT / 100 * stroke, holding_force_n=HOLDING_N)
    skill.save(tmp_path / "skill.json")
    out = tmp_path / "run.json"
    code = main(["pbd", "run", str(tmp_path / "skill.json"), "--robot", "baxter", "--master-uri", ros.uri,
                 "--ros-ip", "127.0.0.1", "--speed-ratio", "1.0", "--objects", f"tennis_ball@{OBJECT_XY[0]},{OBJECT_XY[1]}",
                 "--targets", f"spot@{TARGET_XY[0]},{TARGET_XY[1]}", "--json", str(out)])
    result = json.loads(out.read_text())
    assert code == 0, result
    assert result["robot"] == "baxter" and result["grasped"] and result["stopped"] is None, result
    assert result["clamped_commands"] == 0
    # The gripper squeezed with the skill's holding force (its configured holding force), not its 35 N.
    assert result["grip_force_n"] == pytest.approx(HOLDING_N, abs=0.2), result
    assert result["start_m"] is None and result["end_m"] is None  # nothing measures the object on Baxter
