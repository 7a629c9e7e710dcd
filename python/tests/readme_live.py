"""Runs the README's live commands once, as subprocesses, exactly as written there (plus the clock
scale both offer and a port): ``hapsuit pair --suit sim``, ``hapsuit run --robot sim --suit sim
--no-dashboard`` (or ``--dashboard``) and ``hapsuit sim-suit --suit sim``. For
``test_readme_live.py`` and the soak (``bench/soak_demo.py``)."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path


def hapsuit(*args: str) -> list[str]:
    """The ``hapsuit`` command line (the installed CLI's module, under this interpreter)."""
    return [sys.executable, "-m", "hapsuit.cli", *args]


def _ctrl_c_as_a_terminal_delivers_it() -> None:
    """In the child before it starts: SIGINT at its default, so Python turns it into
    KeyboardInterrupt. A harness started in the background by a shell without job control (a CI
    runner's ``make test &``) has SIGINT ignored, and the child would inherit that: the Ctrl-C this
    harness sends would then do nothing."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def run_once(folder: Path, *, dashboard: bool, clock_scale: float, port: int, seed: int | None = None,
             timeout_s: float = 600.0) -> dict:
    """Pairs a suit ``sim`` under ``folder``, starts ``hapsuit run``, then ``hapsuit sim-suit`` until
    its operator has done the task, then stops the run (Ctrl-C, as a user would). Returns the run's
    console output, the simulated suit's report and how many objects the run's summary says were
    placed; raises ``subprocess.TimeoutExpired`` past ``timeout_s`` and ``RuntimeError`` (with the run's
    last lines) when the run does not end within 120 s of its Ctrl-C (both processes killed)."""
    # Wide enough that the console's lines (rich) are never wrapped.
    env = dict(os.environ, XDG_CONFIG_HOME=str(folder / "config"), COLUMNS="400")
    subprocess.run(hapsuit("pair", "--suit", "sim"), env=env, check=True, capture_output=True, timeout=60)
    scale = ["--clock-scale", f"{clock_scale:g}"]
    run_cmd = hapsuit("run", "--robot", "sim", "--suit", "sim", "--dashboard" if dashboard else "--no-dashboard",
                      "--port", str(port), *scale)
    if dashboard:
        run_cmd += ["--dashboard-port", "0"]
    suit_cmd = hapsuit("sim-suit", "--suit", "sim", "--port", str(port), *scale, "--json")
    if seed is not None:
        suit_cmd += ["--seed", str(seed)]
    log = open(folder / "run.log", "w+")
    pipe = subprocess.Popen(run_cmd, env=env, stdout=log, stderr=subprocess.STDOUT, text=True, cwd=folder,
                            preexec_fn=_ctrl_c_as_a_terminal_delivers_it)
    hung = None
    try:
        suit = subprocess.run(suit_cmd, env=env, capture_output=True, text=True, timeout=timeout_s, cwd=folder)
        pipe.send_signal(signal.SIGINT)
        try:
            pipe.wait(timeout=120)
        except subprocess.TimeoutExpired as e:
            hung = e
    finally:
        if pipe.poll() is None:
            pipe.kill()
            pipe.wait()
    log.seek(0)
    out = log.read()
    log.close()
    if hung is not None:  # what the run and the suit were doing, not a bare timeout
        tail = "\n".join(out.splitlines()[-40:])
        raise RuntimeError(f"hapsuit run did not end within 120 s of Ctrl-C (the suit's operator was done: "
                           f"sim-suit exit {suit.returncode}, report {suit.stdout[-600:]!r}); "
                           f"the run's last lines:\n{tail}") from hung
    if suit.returncode != 0:
        raise RuntimeError(f"hapsuit sim-suit failed ({suit.returncode}): {suit.stderr}")
    placed = len(re.findall(r"^object \w+: .*: success", out, re.M))
    moved_cm = [float(m) for m in re.findall(r"^object \w+: .*; moved (\d+) cm", out, re.M)]
    return {"run_output": out, "suit": json.loads(suit.stdout), "placed": placed, "moved_cm": moved_cm,
            "run_returncode": pipe.returncode}
