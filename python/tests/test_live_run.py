"""The live pipeline from Python: a board's Hello over UDP is answered with a Welcome, bad packets
never stop it, the state is readable while it runs, and ``hapsuit run`` prints its summary."""

from __future__ import annotations

import json
import re
import socket
from pathlib import Path

from hapsuit import _core, pairing
from hapsuit.cli import main
from hapsuit.recording import read_messages
from hapsuit.robots.model import baxter_urdf_path, read_urdf

VECTORS = Path(__file__).resolve().parents[2] / "spec" / "vectors" / "protocol" / "packets.json"


def _vectors() -> dict:
    return {v["name"]: v for v in json.loads(VECTORS.read_text())["vectors"]}


def test_a_board_is_welcomed_and_bad_packets_do_not_stop_the_pipeline():
    v = _vectors()
    key = bytes.fromhex(v["hello"]["key_hex"])
    pipe = _core.LivePipeline(read_urdf(baxter_urdf_path()), key, port=0, clock_scale=10.0, host="127.0.0.1")
    pipe.start(2.0)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.settimeout(5.0)
    try:
        for name in ("truncated_tail", "bad_mac_flipped_tag_bit", "forged_other_suit", "bad_magic"):
            sock.sendto(bytes.fromhex(v[name]["hex"]), ("127.0.0.1", pipe.port))
        sock.sendto(bytes.fromhex(v["hello"]["hex"]), ("127.0.0.1", pipe.port))
        data, _ = sock.recvfrom(512)
        welcome = _core.decode_packet(data, key)
        assert welcome["payload"]["kind"] == "welcome"
        assert welcome["header"]["board_id"] == 2
        assert pipe.running()
    finally:
        sock.close()
        pipe.stop()
    s = pipe.snapshot()
    assert [b["id"] for b in s["boards"]] == [2]
    assert s["hold"] == "no calibration yet"
    assert s["ticks"] > 0 and s["hold_ticks"] == s["ticks"]
    assert s["calibration"]["stage"] == "warm_up"
    assert {o["name"] for o in s["objects"]} == set()
    assert pipe.command({"type": "command", "name": "nonsense"})["ok"] is False
    assert pipe.command({"type": "command", "name": "estop"})["ok"] is True
    assert pipe.snapshot()["estop"] is True
    assert pipe.snapshot()["teleop"]["hold"] == {"left": "emergency stop", "right": "emergency stop"}


def test_arm_commands_name_their_arm_and_say_what_they_did():
    pipe = _core.LivePipeline(read_urdf(baxter_urdf_path()), bytes(32), port=0, host="127.0.0.1")
    cmd = lambda name, **kw: pipe.command({"type": "command", "name": name, **kw})  # noqa: E731
    for name in ("engage", "disengage", "toggle"):
        assert cmd(name) == {"type": "reply", "name": name, "ok": False, "changed": False,
                             "message": f'{name} needs a "side": "left" or "right"'}
        assert cmd(name, side="both")["message"] == f'{name} needs a "side": "left" or "right", got both'
    assert cmd("disengage", side="left") == {
        "type": "reply", "name": "disengage", "ok": True, "changed": False,
        "message": "the left arm is not engaged: nothing to disengage"}
    refused = cmd("engage", side="right")
    assert refused["ok"] is False and refused["message"] == "cannot engage the right arm: no calibration yet"
    assert cmd("estop")["changed"] is True and cmd("estop")["changed"] is False


def test_run_command_prints_its_summary(tmp_path, capsys):
    key_file = tmp_path / "suit.key"
    pairing.write_key(key_file, pairing.new_key())
    rc = main(["run", "--robot", "sim", "--port", "0", "--key", str(key_file), "--clock-scale", "20",
               "--duration-s", "1", "--targets", "glass@0.75,0.5", "--record", str(tmp_path / "rec")])
    out = capsys.readouterr().out
    assert rc == 0
    recordings = list((tmp_path / "rec").glob("run-*.mcap"))
    assert len(recordings) == 1 and f"recording: {recordings[0]}" in out.replace("\n", "")
    topics = {m.topic for m in read_messages(recordings[0])}
    assert {"/robot_description", "/robot/left/joint_states", "/robot/right/joint_states"} <= topics
    assert "latency" in out and "boards" in out
    assert "object glass" in out and "not placed" in out
    # No suit, so no calibration: every tick held.
    held, ticks = re.search(r"held (\d+) of (\d+) ticks", out).groups()
    assert held == ticks and int(ticks) > 0


def test_the_console_says_why_each_arm_holds_and_why_the_robot_cannot_be_driven():
    from hapsuit.commands.run import _robot_line, _status

    s = {"calibration": {"stage": "done"}, "teleop": {"hold": {"left": None, "right": "emergency stop"}},
         "robot": {"enabled": True, "error": None}}
    assert _status(s) == "left teleoperating; right holds: emergency stop"
    assert _robot_line(s) is None
    s["robot"]["enabled"] = False
    assert _robot_line(s).startswith("robot disabled (its e-stop, or another client): both arms hold")
    s["robot"]["error"] = "robot back end failed: ConnectionError: gone"
    assert _robot_line(s) == ("robot in error: robot back end failed: ConnectionError: gone; "
                              "both arms hold, engage again when it is well")
