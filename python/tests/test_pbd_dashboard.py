"""A skill run on the dashboard (hapsuit.pbd.dashboard.SkillSource, ``hapsuit pbd run
--dashboard``): its state is spec/dashboard.md's with the skill's phase as it goes, the robot and
the engagement; through the dashboard's server a page's e-stop stops the run (nothing commanded
after it), and the suit's commands are refused."""

from __future__ import annotations

import asyncio
import json
import threading

import aiohttp
from test_pbd_gate import OBJECT_XY, TARGET_XY, CountingRobot, small_skill

from hapsuit.dashboard import Dashboard
from hapsuit.dashboard.server import ACK
from hapsuit.pbd import PHASES
from hapsuit.pbd.dashboard import SkillSource
from hapsuit.pbd.execute import run_skill
from hapsuit.pbd.gate import SkillGate


def test_the_state_follows_the_skill_through_its_phases():
    robot = CountingRobot()
    gate = SkillGate(robot, "right")
    gate.command({"name": "engage", "side": "right"})
    source = SkillSource(robot, gate, "skill.json", OBJECT_XY, TARGET_XY)
    seen = []
    phase = source.phase

    def at_phase(name):
        phase(name)
        seen.append(source.snapshot())

    source.phase = at_phase
    report = run_skill(small_skill(), robot, OBJECT_XY, TARGET_XY, robot.table_z_m, gate=gate, monitor=source)
    assert report.grasped and report.stopped is None
    assert [s["skill"]["phase"] for s in seen] == list(PHASES)
    assert [s["skill"]["t_s"] for s in seen] == sorted(s["skill"]["t_s"] for s in seen) and seen[-1]["skill"]["t_s"] > 1
    s = seen[2]  # the transport: the ball held, the arm engaged and driven by the skill
    assert s["teleop"] == {"engaged": {"left": False, "right": True}, "estop": False,
                           "hold": {"left": "this arm is not in use", "right": None}}
    assert [o["held_by"] for o in s["robot"]["objects"]] == ["right"] and s["robot"]["table"]["top_z_m"] == robot.table_z_m
    assert set(s["robot"]["joints"]) >= {f"right_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")}
    assert len(s["robot"]["targets"]["right"]) == 3 and "right_gripper" in s["robot"]["links_m"]
    end = source.snapshot()
    assert end["skill"]["done"] and end["skill"]["stopped"] is None and end["skill"]["t_s"] == report.completion_time_s
    assert source.command({"name": "calibrate_start"})["ok"] is False


def test_a_page_s_estop_stops_the_skill_run(tmp_path):
    web = tmp_path / "web"  # the page's files are not needed here (the page is not installed: `make web`)
    for d in ("src", "node_modules/three/build", "node_modules/urdf-loader"):
        (web / d).mkdir(parents=True)
    (web / "node_modules" / "three" / "build" / "three.module.js").write_text("")
    robot = CountingRobot()
    gate = SkillGate(robot, "right")
    gate.command({"name": "engage", "side": "right"})
    source = SkillSource(robot, gate, "skill.json", OBJECT_XY, TARGET_XY)
    dash = Dashboard(source, port=0, web_dir=web).start_in_thread()
    result = {}
    run = threading.Thread(target=lambda: result.update(report=run_skill(
        small_skill(), robot, OBJECT_XY, TARGET_XY, robot.table_z_m, gate=gate, monitor=source, realtime=True)))

    async def page():
        url = f"http://127.0.0.1:{dash.dashboard.port}"
        async with aiohttp.ClientSession() as session, session.ws_connect(
                f"{url}/ws?token={dash.dashboard.access.operator_token}", origin=url) as ws:
            assert json.loads((await ws.receive(timeout=5)).data)["role"] == "operator"
            while True:  # states until the skill carries the ball
                state = json.loads((await ws.receive(timeout=10)).data)
                await ws.send_str(ACK)
                if state["skill"]["phase"] == "transport":
                    break
            await ws.send_str(json.dumps({"type": "command", "name": "calibrate_start"}))
            while (reply := json.loads((await ws.receive(timeout=5)).data))["type"] != "reply":
                await ws.send_str(ACK)
            assert reply["ok"] is False and "not during a skill run" in reply["message"]
            await ws.send_str(json.dumps({"type": "command", "name": "estop"}))
            while (reply := json.loads((await ws.receive(timeout=5)).data))["type"] != "reply":
                await ws.send_str(ACK)
            assert reply["ok"] and reply["changed"]
            return len(robot.commands)

    try:
        run.start()
        commands_at_estop = asyncio.run(page())
        run.join(20)
    finally:
        dash.stop()
    assert not run.is_alive() and result["report"].stopped == "emergency stop"
    assert len(robot.commands) == commands_at_estop  # nothing commanded after the page's e-stop
    end = source.snapshot()
    assert end["skill"]["done"] and end["skill"]["stopped"] == "emergency stop" and end["teleop"]["estop"]


def test_pbd_run_with_the_dashboard_serves_it_and_runs_the_skill_in_real_time(tmp_path, monkeypatch, capsys):
    import time

    from hapsuit.cli import main
    from hapsuit.dashboard import server

    monkeypatch.setattr(server, "REPO_ROOT", tmp_path)
    for d in ("web/src", "web/node_modules/three/build", "web/node_modules/urdf-loader"):
        (tmp_path / d).mkdir(parents=True)
    (tmp_path / "web/node_modules/three/build/three.module.js").write_text("")
    small_skill().save(tmp_path / "skill.json")
    t0 = time.monotonic()
    # (exit 1: this small skill carries the ball 30 cm, under the paper's 50 cm for a success)
    main(["pbd", "run", str(tmp_path / "skill.json"), "--robot", "sim", "--objects",
          f"tennis_ball@{OBJECT_XY[0]},{OBJECT_XY[1]}", "--targets", f"spot@{TARGET_XY[0]},{TARGET_XY[1]}",
          "--dashboard", "--dashboard-port", "0", "--dashboard-linger-s", "0", "--json", str(tmp_path / "run.json")])
    wall_s = time.monotonic() - t0
    out = capsys.readouterr().out
    assert "dashboard: http://127.0.0.1:" in out and "?token=" in out
    r = json.loads((tmp_path / "run.json").read_text())
    assert r["grasped"] and r["stopped"] is None and r["placed_error_m"] < 0.01
    assert wall_s >= r["completion_time_s"] > 3  # the simulated world kept to the wall clock
