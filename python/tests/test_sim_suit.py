"""`hapsuit sim-suit` as a separate process against a plain UDP socket on 127.0.0.1: every board
announces itself from its own socket with an authentic Hello that `hapsuit._core.decode_packet`
reads; the truth file and the report are written. (The handshake and the data that follows are
tested in Rust against `HostLink`: crates/hapsuit-sim/tests/sim_suit_wire.rs.)"""

from __future__ import annotations

import csv
import json
import os
import socket
import subprocess
import sys
import time

from hapsuit import _core

IMU_IDS = {1, 2, 3, 4, 5, 6, 7}
HAPTIC_IDS = {16, 17}


def test_sim_suit_process_sends_authentic_hellos_and_writes_the_truth(tmp_path):
    key = bytes(range(32))
    key_file = tmp_path / "sim.key"
    key_file.write_text(key.hex() + "\n")
    host = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    host.bind(("127.0.0.1", 0))
    host.settimeout(0.2)
    port = host.getsockname()[1]
    truth = tmp_path / "truth.csv"
    proc = subprocess.Popen(
        [sys.executable, "-c", "import sys; from hapsuit.cli import main; sys.exit(main())", "sim-suit", "--port", str(port), "--key", str(key_file),
         "--duration-s", "2", "--clock-scale", "5", "--seed", "3", "--truth", str(truth), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    packets, sources = [], {}
    deadline = time.monotonic() + 120
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            try:
                data, addr = host.recvfrom(2048)
            except socket.timeout:
                continue
            p = _core.decode_packet(data, key)
            packets.append(p)
            sources.setdefault(p["header"]["board_id"], set()).add(addr)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
        host.close()
    assert proc.returncode == 0, err
    # Nobody answered: every board keeps saying Hello (every 500 ms of its clock), session 0.
    assert set(sources) == IMU_IDS | HAPTIC_IDS
    assert all(len(a) == 1 for a in sources.values())
    assert len({next(iter(a)) for a in sources.values()}) == 9, "one socket per board"
    assert all(p["payload"]["kind"] == "hello" and p["header"]["session"] == 0 for p in packets)
    for board in IMU_IDS | HAPTIC_IDS:
        hellos = [p for p in packets if p["header"]["board_id"] == board]
        assert 3 <= len(hellos) <= 6, (board, len(hellos))
        caps = hellos[0]["payload"]["capabilities"]
        assert ("imu" in caps) == (board in IMU_IDS) and ("haptic" in caps) == (board in HAPTIC_IDS)
        # Never welcomed, the board stays in its first discovery round: one nonce.
        assert len({p["payload"]["board_nonce"] for p in hellos}) == 1
    nonces = {p["header"]["board_id"]: p["payload"]["board_nonce"] for p in packets}
    assert len(set(nonces.values())) == 9, "each board has its own boot nonce"
    report = json.loads(out)
    assert report["duration_s"] == 2.0
    by_id = {b["board_id"]: b for b in report["boards"]}
    assert all(by_id[i]["samples"] in (200, 201) for i in IMU_IDS)
    assert all(by_id[i]["samples"] == 2001 for i in HAPTIC_IDS)
    assert all(b["connections"] == 0 for b in report["boards"])
    with truth.open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 201 and rows[0]["phase"] == "still"
    w = [float(rows[-1][c]) for c in ("torso_qw", "torso_qx", "torso_qy", "torso_qz")]
    assert abs(sum(v * v for v in w) - 1.0) < 1e-6
    assert abs(float(rows[0]["right_x_f_m"]) - 0.08) < 1e-6
    assert json.loads(truth.with_suffix(".json").read_text())["boards"] == report["boards"]


def test_the_truth_file_is_complete_when_the_suit_is_stopped_by_sigterm(tmp_path):
    """The rows are written as they are made (none kept in memory) and finished when the run is
    stopped: after SIGTERM the file is there under its name, one row per 10 ms from 0 with no gap
    up to where it stopped, every row whole. (Nobody listens: the boards only say Hello.)"""
    key_file = tmp_path / "sim.key"
    key_file.write_text(bytes(range(32)).hex() + "\n")
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as host:
        host.bind(("127.0.0.1", 0))
        truth = tmp_path / "truth.csv"
        proc = subprocess.Popen(
            [sys.executable, "-m", "hapsuit.cli", "sim-suit", "--port", str(host.getsockname()[1]), "--key", str(key_file),
             "--duration-s", "600", "--clock-scale", "5", "--truth", str(truth)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert "9 boards" in proc.stderr.readline()
            # Some rows written (the suit's loop runs at once), then stopped.
            deadline = time.monotonic() + 60
            while not truth.with_suffix(".csv.part").exists() and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(1.0)
            proc.terminate()
            _, err = proc.communicate(timeout=60)
        finally:
            if proc.poll() is None:
                proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err
    assert not truth.with_suffix(".csv.part").exists()
    with truth.open() as f:
        header = f.readline().strip().split(",")
        rows = [line.rstrip("\n").split(",") for line in f]
    assert len(rows) >= 2
    assert [int(r[0]) for r in rows] == [10_000 * i for i in range(len(rows))]
    assert all(len(r) == len(header) for r in rows)
    assert all(float(v) == float(v) for r in rows for v in r[2:])
