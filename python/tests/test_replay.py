"""``hapsuit replay`` and ``hapsuit export`` on recordings of the live pipeline: a live run over UDP
on a scaled clock (the simulated suit streaming to ``LivePipeline``) and the simulated subject on a
stepped clock (calibration, engaging each arm, emergency stop, teleoperation) both replay to the same
estimates within 1e-9; a run killed mid-way replays up to its last flushed chunk and says so; an
export is a session ``hapsuit process`` reads, whose arms agree with the live ones; bad files and
the wrong key get errors that name the file and what was expected."""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from hapsuit import _core, pairing
from hapsuit.arms import task_window
from hapsuit.cli import main
from hapsuit.commands.demo import scene_objects
from hapsuit.recording import read_info, read_messages
from hapsuit.robots.model import assets_dir, baxter_urdf_path, read_urdf

KEY = bytes(range(32))
TOLERANCE = 1e-9


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("replay")
    pairing.write_key(d / "suit.key", KEY)
    return d


@pytest.fixture(scope="module")
def stepped(work) -> Path:
    """The simulated subject through the in-process pipeline, 8 s of task after the protocol."""
    r = _core.record_stepped_run(work / "stepped.mcap", KEY, read_urdf(baxter_urdf_path()), seed=5, task_s=8.0)
    assert r["calibrated_at_s"] is not None and min(r["commanded_ticks"]) > 100, r
    return r["recording"]


def _replay_json(path: Path, work: Path, *extra: str, capsys) -> tuple[int, dict]:
    rc = main(["replay", str(path), "--key", str(work / "suit.key"), "--json", *extra])
    return rc, json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def _assert_same(r: dict) -> None:
    assert r["same"] is True, r
    for name, k in r["kinds"].items():
        assert k["only_recorded"] == 0, (name, k)
        assert k["max_abs"] <= TOLERANCE, (name, k)


def test_a_live_udp_run_replays_to_the_same_estimates(work, capsys):
    """The demo's path: the simulated suit (its own boards, clocks, 2 % loss) over UDP into the
    threaded pipeline on a ×5 clock, recorded; the replay takes arrival times and ticks from it."""
    scene = assets_dir() / "scenes" / "pick_place.toml"
    urdf = read_urdf(baxter_urdf_path())
    pipe = _core.LivePipeline(urdf, KEY, port=0, clock_scale=5.0, objects=scene_objects(scene),
                              lengths_m=_core.sim_suit_subject_lengths(1), host="127.0.0.1")
    pipe.record(work / "live.mcap")
    pipe.start(None)
    try:
        _core.sim_suit(host="127.0.0.1", port=pipe.port, key=KEY, scene_toml=scene.read_text(), urdf_text=urdf,
                       seed=1, clock_scale=5.0, duration_s=20.0, loss=0.02)
        pipe.command({"type": "command", "name": "estop"})
        pipe.command({"type": "command", "name": "release_estop"})
    finally:
        pipe.stop()
    rc, r = _replay_json(pipe.recording, work, capsys=capsys)
    assert rc == 0
    assert r["complete"] and r["note"] is None and r["params_warning"] is None
    assert r["datagrams"] > 5_000 and r["ticks"] > 1_500
    _assert_same(r)
    assert r["kinds"]["sensor_quaternions"]["matched"] > 5_000
    print(f"live UDP run: {r['datagrams']} datagrams, {r['ticks']} ticks, "
          f"{r['kinds']['sensor_quaternions']['matched']} sensor estimates, largest difference {r['max_abs']:.1e}")


def test_a_stepped_run_replays_every_estimate_and_another_method_is_compared(stepped, work, capsys):
    rc, r = _replay_json(stepped, work, capsys=capsys)
    assert rc == 0
    _assert_same(r)
    for name, k in r["kinds"].items():
        assert k["matched"] > 900, (name, k)
    print({name: (k["matched"], k["max_abs"]) for name, k in r["kinds"].items()})

    out = work / "paper.mcap"
    rc, r = _replay_json(stepped, work, "--method", "paper", "--out", str(out), capsys=capsys)
    assert rc == 0 and r["same"] is None
    assert (r["recorded_method"], r["method"]) == ("hapsuit", "paper")
    assert r["kinds"]["sensor_quaternions"]["max_angle_deg"] > 0.01
    info = read_info(out)
    assert info.complete and "/imu/torso" in info.topics and "/hapsuit/params" in info.topics
    print(f"paper against hapsuit: orientations up to {r['kinds']['sensor_quaternions']['max_angle_deg']:.2f}° apart")


KILLED = textwrap.dedent("""
    import os, signal
    from hapsuit import _core
    from hapsuit.robots.model import baxter_urdf_path, read_urdf
    def on_tick(tick, ticks):
        if tick == 4000:  # during the task, past the calibration (at 35 s)
            os.kill(os.getpid(), signal.SIGKILL)
    _core.record_stepped_run({path!r}, bytes(range(32)), read_urdf(baxter_urdf_path()), seed=5, task_s=8.0,
                             on_tick=on_tick)
""")


def test_a_killed_run_replays_up_to_its_last_chunk(work, capsys):
    path = work / "killed.mcap"
    child = subprocess.run([sys.executable, "-c", KILLED.format(path=str(path))], timeout=120)
    assert child.returncode == -9
    part = work / "killed.mcap.part"
    assert part.exists() and not path.exists()
    rc, r = _replay_json(part, work, capsys=capsys)
    assert rc == 0 and not r["complete"]
    assert "killed.mcap.part: cut short" in r["note"] and "last flushed chunk" in r["note"]
    assert 3_400 < r["ticks"] < 4_000
    _assert_same(r)
    rc = main(["replay", str(part), "--key", str(work / "suit.key")])
    out = capsys.readouterr().out
    assert rc == 0 and "cut short" in out and "the same estimates" in out


def test_export_makes_a_session_that_process_reads(stepped, work, capsys):
    session = work / "session"
    assert main(["export", str(stepped), "--session", str(session)]) == 0
    # The warm-up lasts until the magnetometers are calibrated; each pose's window is 1 s.
    assert re.search(r"phases: warmup \d+\.\d s, N 1\.0 s, T 1\.0 s, F 1\.0 s, task", capsys.readouterr().out.replace("\n", " "))
    assert sorted(p.name for p in session.iterdir()) == ["arms.csv", "calibration.json", "imu.csv", "session.toml"]
    start, end = task_window(session)
    for args, name in (([], "poses"), (["--calibration", str(session / "calibration.json")], "live calibration")):
        out = work / f"processed-{len(args)}"
        assert main(["process", str(session), "--out", str(out), *args]) == 0
        capsys.readouterr()
        # The batch estimates (process's default method, smoothed) against the live ones over the
        # task. Measured 9-13 mm p95 (paper's method 7-10 mm); 149-213 mm before the offline pass
        # started from the still phase and took the hard iron from the whole session.
        for arm in _core.evaluate_arms((out / "arms.csv").read_bytes(), (session / "arms.csv").read_bytes(), start, end):
            print(f"{name}: {arm['side']} wrist batch vs live p95 {arm['wrist_p95_m'] * 1000:.0f} mm over {arm['samples']}")
            assert arm["samples"] > 1000 and arm["wrist_p95_m"] < 0.03, arm
    # Exported again: the folder is replaced whole.
    (session / "stale.txt").write_text("x")
    assert main(["export", str(stepped), "--session", str(session)]) == 0
    assert not (session / "stale.txt").exists()


def test_bad_files_and_keys_are_named(work, stepped, capsys):
    def error(*args: str) -> str:
        assert main(list(args)) == 1
        return capsys.readouterr().out.replace("\n", "")

    key = ["--key", str(work / "suit.key")]
    text = work / "notes.mcap"
    text.write_text("not a recording")
    assert "notes.mcap: not an MCAP file" in error("replay", str(text), *key)
    assert "notes.mcap: not an MCAP file" in error("export", str(text), "--session", str(work / "s2"))
    assert "missing.mcap" in error("replay", str(work / "missing.mcap"), *key)
    bare = _core.Recorder(work / "bare.mcap")
    bare.robot_description(0, "<robot/>")
    bare.finish()
    msg = error("replay", str(work / "bare.mcap"), *key)
    assert "bare.mcap: no /hapsuit/params message" in msg
    # A recording started while the pipeline was running cannot be replayed from its start.
    pipe = _core.LivePipeline(read_urdf(baxter_urdf_path()), KEY, port=0, clock_scale=10.0, host="127.0.0.1")
    pipe.start(None)
    time.sleep(0.2)
    pipe.record(work / "late.mcap")
    time.sleep(0.1)
    pipe.stop()
    assert "late.mcap: the recording began after the pipeline had run" in error("replay", str(work / "late.mcap"), *key)
    other = work / "other.key"
    pairing.write_key(other, bytes(32))
    msg = error("replay", str(stepped), "--key", str(other))
    assert "stepped.mcap: recorded with the suit key whose id is" in msg and "--suit NAME or --key FILE" in msg
    assert "must end in .mcap" in error("replay", str(stepped), *key, "--out", str(work / "out.bag"))
    overwrite = error("replay", str(stepped), *key, "--out", str(stepped))
    assert "would overwrite the recording" in overwrite and "replayed" in overwrite, overwrite
    assert stepped.exists()
    assert not (work / "s2").exists()


def test_the_recording_lists_what_a_replay_needs(stepped):
    info = read_info(stepped)
    for topic in ("/hapsuit/params", "/hapsuit/raw_packets", "/hapsuit/tick", "/hapsuit/events", "/hapsuit/calibration",
                  "/robot_description", "/imu/torso", "/imu/torso/mag", "/imu/torso/device", "/human/left/wrist",
                  "/robot/left/joint_states", "/robot/left/gripper", "/robot/left/command"):
        assert topic in info.topics, topic
    # 4686 before the live calibration's stillness was the core's rest detector: the poses are
    # captured 30-390 ms later, the calibration done 0.39 s (39 ticks) later.
    assert info.topics["/hapsuit/tick"] == ("hapsuit_msgs/Tick", 4725)
    # The calibration start, estop on, estop off (the operator's clutch presses are the pinch
    # boards' heartbeats, among the raw packets); what the operator was prompted for.
    assert info.topics["/hapsuit/events"] == ("std_msgs/String", 3)
    assert info.topics["/hapsuit/prompts"][0] == "std_msgs/String"
    params = json.loads(next(read_messages(stepped, topics=["/hapsuit/params"], decode=True)).decoded.data)
    assert params["format"] == "hapsuit-run/2" and params["method"] == "hapsuit"
    assert KEY.hex() not in json.dumps(params)
    assert params["key_id"] == hashlib.blake2s(b"hapsuit key id", key=KEY, digest_size=16).hexdigest()[:16]
