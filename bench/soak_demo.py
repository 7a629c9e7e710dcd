"""``make soak-demo``: every operator, and the README's live commands, many times.

1. ``hapsuit demo --seed N`` for 30 seeds from ``--first-seed`` (each a different simulated operator
   drawn at random from its seed: body, mountings, reaction time, speed, precision), on the scaled clock: how many placed all three objects, and
   for each one that did not, which object and why (the demo's own summary).
2. The README's ``hapsuit run`` + ``hapsuit sim-suit`` commands, 10 times without and 10 times with
   the dashboard (``python/tests/readme_live.py``), at real time as the README runs them: how many
   calibrated and placed all three (``make soak`` runs these: ``--seeds 0``).

Exits 1 unless every run succeeded. ``--seeds``, ``--first-seed``, ``--readme-runs``,
``--clock-scale`` (the demo seeds'), ``--readme-clock-scale`` change it.
"""

from __future__ import annotations

import argparse
import json
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "python" / "tests"))
import readme_live  # noqa: E402


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def demo(seed: int, scale: float, folder: Path) -> tuple[bool, str]:
    out = folder / f"demo-{seed}"
    summary = out / "summary.json"
    cmd = readme_live.hapsuit("demo", "--seed", str(seed), "--clock-scale", f"{scale:g}", "--out", str(out), "--json", str(summary))
    t0 = time.monotonic()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=1200)
    took = time.monotonic() - t0
    if not summary.exists():
        return False, f"no summary ({done.returncode}): {done.stderr[-500:]}"
    s = json.loads(summary.read_text())
    placed = sum(1 for o in s["objects"] if o.get("success"))
    why = "; ".join(f"{name}: {reason}" for name, reason in s.get("not_placed", {}).items())
    cal = s["calibration"]
    return placed == len(s["objects"]), (f"{placed}/{len(s['objects'])} placed, calibration {cal['stage']}, "
                                         f"{took:.0f} s; {haptics_line(s['haptics'])}" + (f" — {why}" if why else ""))


def haptics_line(haptics: dict) -> str:
    """The pinch devices over both sides (issue 14's measures, from the demo's summary): the
    worst free-motion RMS and reversal rate, the worst contact error, the most energy given."""
    m = list(haptics.values())
    contact = [h["contact_error_rms_n"] for h in m if h["contacts"]]
    touch = f"contact ≤ {max(contact):.2f} N RMS" if contact else "no contact"
    return (f"haptics free ≤ {max(h['free_force_rms_n'] for h in m):.2f} N RMS, "
            f"≤ {max(h['free_reversals_per_s'] for h in m):.1f} reversals/s, {touch}, "
            f"energy to the finger ≤ {1000 * max(h['energy_max_j'] for h in m):.1f} mJ")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=30, help="how many demo seeds (default 30)")
    ap.add_argument("--first-seed", type=int, default=1, help="the first of them (default 1)")
    ap.add_argument("--readme-runs", type=int, default=10)
    ap.add_argument("--clock-scale", type=float, default=3.0, help="the demo seeds' clock (default 3)")
    ap.add_argument("--readme-clock-scale", type=float, default=1.0,
                    help="the README commands' clock (default 1: real time, as the README runs them)")
    args = ap.parse_args()
    failures = 0
    with tempfile.TemporaryDirectory(prefix="hapsuit-soak-") as tmp:
        folder = Path(tmp)
        ok = 0
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            good, line = demo(seed, args.clock_scale, folder)
            ok += good
            print(f"demo seed {seed:2d}: {'ok  ' if good else 'FAIL'} {line}", flush=True)
        print(f"demo: {ok} of {args.seeds} seeds placed all objects", flush=True)
        failures += args.seeds - ok
        for dashboard in (False, True):
            ok = 0
            for i in range(args.readme_runs):
                run_dir = folder / f"readme-{'dash' if dashboard else 'nodash'}-{i}"
                run_dir.mkdir()
                t0 = time.monotonic()
                try:
                    r = readme_live.run_once(run_dir, dashboard=dashboard, clock_scale=args.readme_clock_scale, port=free_udp_port())
                    good = "calibration: done" in r["run_output"] and r["placed"] == 3
                    line = f"calibration {'done' if 'calibration: done' in r['run_output'] else 'NOT done'}, {r['placed']}/3 placed"
                except (subprocess.TimeoutExpired, RuntimeError) as e:
                    good, line = False, str(e)[-300:]
                ok += good
                print(f"README commands (clock x{args.readme_clock_scale:g}), {'dashboard' if dashboard else 'no dashboard'}, run {i + 1}: "
                      f"{'ok  ' if good else 'FAIL'} {line} ({time.monotonic() - t0:.0f} s)", flush=True)
            print(f"README commands {'with' if dashboard else 'without'} the dashboard (clock x{args.readme_clock_scale:g}): "
                  f"{ok} of {args.readme_runs}", flush=True)
            failures += args.readme_runs - ok
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
