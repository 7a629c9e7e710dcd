"""The dashboard's server and its live source: a page that does not acknowledge gets no backlog
(only the newest state, once), commands are checked, and the operator's file commands (saved
calibrations, recordings) work on a real ``LivePipeline``. Who may connect:
test_dashboard_access.py. The page itself is tested in chromium (web/tests/dashboard.test.mjs). The boards' clock drift is checked against the simulated suit's."""

from __future__ import annotations

import asyncio
import json
import threading
import time

import aiohttp
import numpy as np
import pytest

from hapsuit import _core
from hapsuit.commands.demo import scene_objects
from hapsuit.dashboard import Dashboard
from hapsuit.dashboard.live_source import BOARD_NAMES, LiveSource
from hapsuit.dashboard.scene_state import Subject, human_points_torso_m, sensors_torso
from hapsuit.dashboard.server import ACK
from hapsuit.robots.model import assets_dir, baxter_urdf_path, read_urdf

SEGMENTS = ["torso", "left_upperarm", "left_forearm", "left_hand", "right_upperarm", "right_forearm", "right_hand"]


class CountingSource:
    def __init__(self):
        self.n = 0

    def snapshot(self) -> dict:
        self.n += 1
        return {"t_us": self.n}

    def command(self, cmd: dict) -> dict:
        return {"ok": True, "message": f"did {cmd['name']}"}


def test_a_page_that_does_not_acknowledge_gets_the_newest_state_only_once_it_does():
    async def run():
        dash = Dashboard(CountingSource(), port=0, rate_hz=60.0)
        await dash.start()
        try:
            page = f"http://127.0.0.1:{dash.port}"
            async with aiohttp.ClientSession() as session, session.ws_connect(
                    f"{page}/ws?token={dash.access.operator_token}", origin=page) as ws:
                assert json.loads((await ws.receive(timeout=5)).data) == {"type": "hello", "role": "operator"}
                first = json.loads((await ws.receive(timeout=5)).data)
                assert first["type"] == "state"
                with pytest.raises(asyncio.TimeoutError):  # no ack: nothing more, however long
                    await ws.receive(timeout=0.5)
                ticks = dash.frames_sent
                assert ticks > 10
                await ws.send_str(ACK)
                second = json.loads((await ws.receive(timeout=5)).data)
                assert second["t_us"] > first["t_us"] + 10, "the newest state, not the next one queued"
                # Commands are answered without an acknowledgement, and checked.
                await ws.send_str(json.dumps({"type": "command", "name": "estop"}))
                assert json.loads((await ws.receive(timeout=5)).data) == {
                    "type": "reply", "name": "estop", "ok": True, "message": "did estop"}
                await ws.send_str(json.dumps({"type": "command", "name": "fly"}))
                reply = json.loads((await ws.receive(timeout=5)).data)
                assert reply["ok"] is False and "unknown command 'fly'" in reply["message"]
                await ws.send_str("{not json")
                reply = json.loads((await ws.receive(timeout=5)).data)
                assert reply["ok"] is False and reply["message"].startswith("not JSON")
        finally:
            await dash.stop()

    asyncio.run(run())


def test_the_board_table_is_the_runtimes():
    assert list(BOARD_NAMES) == [1, 2, 3, 4, 5, 6, 7, 16, 17]
    assert [BOARD_NAMES[i][0] for i in range(1, 8)] == SEGMENTS
    assert BOARD_NAMES[16] == ("left_pinch", "haptic") and BOARD_NAMES[17] == ("right_pinch", "haptic")


def test_sensors_are_drawn_midway_along_their_segments():
    subject = Subject(0.3, 0.25, 0.18, 0.38)
    q = np.array([0.3, 0.2, -0.1, 1.1, 0.2, 0.1, -0.2])
    points = human_points_torso_m({"left": q}, subject)
    q_sensor = {"torso": [1, 0, 0, 0], "left_forearm": [0, 1, 0, 0], "right_hand": [1, 0, 0, 0]}
    drawn = {s["name"]: s for s in sensors_torso(q_sensor, points)}
    assert set(drawn) == {"torso", "left_forearm"}, "the right arm has no points: its sensor is not drawn"
    np.testing.assert_allclose(drawn["left_forearm"]["p_m"],
                               (np.array(points["left_elbow"]) + points["left_wrist"]) / 2)
    assert drawn["left_forearm"]["q"] == [0, 1, 0, 0]
    # Midway: as far from the elbow as from the wrist, half the forearm each.
    d = np.linalg.norm(np.array(drawn["left_forearm"]["p_m"]) - points["left_elbow"])
    assert d == pytest.approx(0.125, abs=1e-9)


@pytest.fixture
def source(tmp_path):
    pipe = _core.LivePipeline(read_urdf(baxter_urdf_path()), bytes(32), port=0, clock_scale=10.0, host="127.0.0.1",
                              lengths_m=[0.31, 0.27, 0.19, 0.4])
    pipe.start(30.0)
    yield LiveSource(pipe, record_dir=tmp_path / "rec", calibration_dir=tmp_path / "cal")
    pipe.stop()


def test_the_live_source_shows_every_board_and_the_operators_lengths(source):
    s = source.snapshot()
    assert [b["id"] for b in s["boards"]] == [name for name, _ in BOARD_NAMES.values()]
    assert not any(b["connected"] for b in s["boards"]), "no suit: no board heard"
    assert source.subject == Subject(0.31, 0.27, 0.19, 0.4)
    assert s["calibration"]["stage"] == "warm_up" and s["calibration"]["magcal"] == {}
    assert s["human"] == {"points_torso_m": {}, "sensors": []}
    assert s["teleop"]["hold"] == {"left": "no calibration yet", "right": "no calibration yet"}
    assert s["teleop"]["engaged"] == {"left": False, "right": False}
    assert s["robot"]["error"] is None and isinstance(s["robot"]["enabled"], bool)


def test_calibrations_are_saved_and_loaded_by_subject(source, tmp_path):
    cmd = lambda name, **kw: source.command({"type": "command", "name": name, **kw})  # noqa: E731
    assert cmd("save_calibration", subject="ann") == {"ok": False, "changed": False, "message": "no calibration to save yet"}
    assert cmd("calibrate_retry")["ok"] is False
    assert "needs a calibration" in cmd("recalibrate_n")["message"]
    r = cmd("load_calibration", subject="ann")
    assert r["ok"] is False and "no saved calibration" in r["message"]
    for bad in ("../x", "", None, "a b"):
        r = cmd("load_calibration", subject=bad)
        assert r["ok"] is False and "expected a name" in r["message"], bad
    (tmp_path / "cal").mkdir()
    q = [0.5, 0.5, -0.5, 0.5]
    (tmp_path / "cal" / "ann.json").write_text(json.dumps(
        {"format": "hapsuit-calibration/1", "heading_rad": 1.25, "mountings": {s: q for s in SEGMENTS}}))
    r = cmd("load_calibration", subject="ann")
    assert r["ok"] is True and "7 sensors" in r["message"]
    assert source.snapshot()["calibration"]["stage"] == "done"
    loaded = source.pipe.calibration()
    assert loaded["heading_rad"] == 1.25 and loaded["mountings"] == {s: q for s in SEGMENTS}
    assert cmd("save_calibration", subject="ann-2")["ok"] is True
    saved = json.loads((tmp_path / "cal" / "ann-2.json").read_text())
    assert saved["format"] == "hapsuit-calibration/1" and saved["mountings"] == loaded["mountings"]
    assert sorted(p.name for p in (tmp_path / "cal").iterdir()) == ["ann-2.json", "ann.json"], "nothing half-written"
    (tmp_path / "cal" / "bad.json").write_text(json.dumps({"format": "hapsuit-calibration/1", "heading_rad": 0,
                                                          "mountings": {"elbow": q}}))
    r = cmd("load_calibration", subject="bad")
    assert r["ok"] is False and "unknown segment 'elbow'" in r["message"]
    # A quick N-pose after a load starts capturing the N-pose (no suit here: it waits).
    r = cmd("recalibrate_n")
    assert r["ok"] is True
    time.sleep(0.05)  # a few ticks
    assert source.snapshot()["calibration"]["stage"] == "n"


def test_a_recording_starts_stops_and_is_listed(source, tmp_path):
    cmd = lambda name: source.command({"type": "command", "name": name})  # noqa: E731
    assert cmd("record_stop") == {"ok": False, "changed": False, "message": "not recording"}
    r = cmd("record_start")
    assert r["ok"] is True and r["changed"] is True
    assert cmd("record_start")["changed"] is False, "one recording at a time"
    assert source.snapshot()["recording"]["active"] is True
    r = cmd("record_stop")
    assert r["ok"] is True
    path = r["message"].removeprefix("recorded ")
    assert path.endswith(".mcap") and (tmp_path / "rec" / path.rsplit("/", 1)[-1]).is_file()
    rec = source.snapshot()["recording"]
    assert rec["active"] is False and rec["files"] == [path.rsplit("/", 1)[-1]]
    assert source.pipe.recording is not None


def test_the_boards_clock_drift_is_the_simulated_boards(tmp_path):
    """The status table's drift is the board clock's against the host's, as the simulated suit
    draws it (within ±50 ppm; + when the board gains, one sign everywhere: spec/protocol.md "Clock
    sync"): within 10 ppm (issue 21's bound, so of the right sign for any drift over 10 ppm) once
    the boards have been connected 30 s. (It once showed the opposite sign: the suit's boards
    stamped their pongs on the suit loop's steps, which fall behind a loaded machine's clock and
    catch up, and the host stamped its pings before a tick's work. The suit now stamps a ping's t2
    at its arrival and every packet when it leaves; the estimator's own error is held on virtual
    time by crates/hapsuit-simsuit/tests/clock_sync_truth/stepped.rs.)"""
    key, urdf, scene = bytes(range(32)), read_urdf(baxter_urdf_path()), assets_dir() / "scenes" / "pick_place.toml"
    pipe = _core.LivePipeline(urdf, key, port=0, clock_scale=3.0, objects=scene_objects(scene), host="127.0.0.1",
                              lengths_m=_core.sim_suit_subject_lengths(1))
    pipe.start(None)
    report = {}
    suit = threading.Thread(target=lambda: report.update(_core.sim_suit(
        host="127.0.0.1", port=pipe.port, key=key, scene_toml=scene.read_text(), urdf_text=urdf, seed=1,
        clock_scale=3.0, duration_s=36.0)))
    suit.start()
    source = LiveSource(pipe, record_dir=tmp_path / "rec", calibration_dir=tmp_path / "cal")
    shown = {}
    while suit.is_alive():
        shown = {b["id"]: b["clock_drift_ppm"] for b in source.snapshot()["boards"]}
        time.sleep(0.2)
    pipe.stop()
    truth = {BOARD_NAMES[b["board_id"]][0]: b["clock_drift_ppm"] for b in report["boards"]}
    assert set(truth) == set(BOARD_NAMES[i][0] for i in BOARD_NAMES)
    print("drift shown / true [ppm]:", ", ".join(f"{n} {shown[n]:+.1f} / {t:+.1f}" for n, t in truth.items()))
    for name, true_ppm in truth.items():
        assert shown[name] == pytest.approx(true_ppm, abs=10.0), f"{name}: shown {shown[name]} ppm, true {true_ppm} ppm"
