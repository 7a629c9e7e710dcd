"""The README's live commands as a new user runs them, each its own process: ``hapsuit pair --suit
sim``, then ``hapsuit run --robot sim --suit sim --no-dashboard`` (and with ``--dashboard``, nobody
connected) and ``hapsuit sim-suit --suit sim``. Both commands take ``--clock-scale``, so they run
scaled; each gets the same free port (the README's default, 47800, may be taken on a shared
machine). The calibration must complete by its prompts alone — the pipeline is told nothing of the
simulated operator's timing — and the robot must then be teleoperated (the operator's clutch
press engages it and it carries objects). How many it places is printed; that every operator
places all three is `test_demo_chain.py`'s and `make soak-demo`'s. Bounded in time."""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess

import pytest

import readme_live

#: Simulated seconds per real second for both processes.
SCALE = 1.5


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("dashboard", [False, True], ids=["no-dashboard", "dashboard"])
def test_the_readme_commands_calibrate_and_teleoperate(tmp_path, dashboard):
    result = readme_live.run_once(tmp_path, dashboard=dashboard, clock_scale=SCALE, port=free_udp_port())
    out = result["run_output"]
    # The console printed the prompts as they came, in the protocol's order.
    steps = [m.group(1) for m in re.finditer(r"^calibration (warm_up|n|t|f|done)\b", out, re.M)]
    assert steps and steps[0] == "warm_up", out
    for a, b in zip(("warm_up", "n", "t", "f"), ("n", "t", "f", "done")):
        assert steps.index(b) > steps.index(a), steps
    assert "calibration: done" in out, out
    assert "press the clutch to engage" in out and "teleoperating the" in out, out
    suit = result["suit"]
    assert suit["task_done"] and suit["clutch_presses_s"], json.dumps(suit, indent=1)[:2000]
    # Teleoperated: the robot carried objects of the table (moved ≥ 5 cm).
    assert max(result["moved_cm"], default=0) >= 5, out
    print(f"{'with' if dashboard else 'without'} the dashboard: {result['placed']} of 3 placed, "
          f"moved {result['moved_cm']} cm, {len(suit['clutch_presses_s'])} clutch presses")


def test_run_once_says_why_when_the_suit_never_comes(tmp_path):
    """A run whose suit never connects ends with the warm-up waiting for the sensors (the failure
    the soak reports), not with a calibration."""
    env = dict(os.environ, XDG_CONFIG_HOME=str(tmp_path / "config"))
    subprocess.run(readme_live.hapsuit("pair", "--suit", "sim"), env=env, check=True, capture_output=True)
    port = free_udp_port()
    cmd = readme_live.hapsuit("run", "--robot", "sim", "--suit", "sim", "--no-dashboard", "--port", str(port),
                              "--clock-scale", "10", "--duration-s", "5")
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "waiting for the suit's sensors" in done.stdout, done.stdout
    assert "calibration: warm_up" in done.stdout


def test_sigterm_ends_a_run_as_ctrl_c_does(tmp_path):
    """``kill`` (SIGTERM) ends ``hapsuit run`` cleanly: "interrupted", the summary, exit 0 — the way
    a service manager or a CI runner (whose children may have SIGINT ignored) stops it."""
    env = dict(os.environ, XDG_CONFIG_HOME=str(tmp_path / "config"), COLUMNS="400")
    subprocess.run(readme_live.hapsuit("pair", "--suit", "sim"), env=env, check=True, capture_output=True)
    cmd = readme_live.hapsuit("run", "--robot", "sim", "--suit", "sim", "--no-dashboard", "--port",
                              str(free_udp_port()))
    run = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        for line in run.stdout:  # running, calibration waiting for the boards: then the signal
            if "waiting for the suit's sensors" in line:
                break
        run.send_signal(signal.SIGTERM)
        out, _ = run.communicate(timeout=60)
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == 0, out
    assert "interrupted" in out and "calibration:" in out, out
