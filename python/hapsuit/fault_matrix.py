"""The fault matrix: the whole live chain run from outside, through the fault proxy.

Each cell runs ``hapsuit sim-suit`` (its own process, no impairments of its own) → ``hapsuit
fault-proxy`` (its own process: the cell's impairments in both directions and its attacks) → the
live pipeline built as ``hapsuit demo`` builds it (``demo_pipeline``) → the simulated Baxter, and
checks, from outside:

- the calibration completes and every object of the scene is placed;
- the robot holds when the data stops: once every object is placed the proxy stops forwarding
  from the boards (``blackout``), and the pipeline must hold within its staleness limit plus one
  tick of the last sample it got, its commanded joints not moving after; then the data comes back
  (``resume``), the operator presses the clutch again as the pipeline asks, and finishes its task
  (the suit's report: a second press, the task done);
- no replayed or unauthenticated datagram is taken: no board's session restarts (pipeline and
  suit), no board has more packets accepted than the suit sent, and the attacks are counted
  (wrong-key and flood datagrams rejected, replays and duplicates dropped as such);
- nothing crashes (suit, proxy and pipeline end cleanly).

``python -m hapsuit.fault_matrix [CELL ...]`` runs cells (default: all) and prints a table;
``--soak-minutes N`` adds a run of N minutes at real time under every fault at once, with memory
(RSS of the pipeline, proxy and suit) and latency sampled every second and judged flat
(``soak_verdict``: least-squares RSS slopes after the first fifth, the latency's end against its
start), ``--plot PNG`` drawing them over time (``make soak``).

The simulated operator watches the robot (``hapsuit.sight``: the suit's ``--see-stdin``): after a
hold it goes back to where it sees the gripper and objects, not where it remembers them.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from hapsuit.commands.demo import demo_pipeline
from hapsuit.robots.model import assets_dir
from hapsuit.sight import Eyes

SCENE = assets_dir() / "scenes" / "pick_place.toml"
# The simulated suit's longest run without --duration-s (spec/sim-suit.md) [s of its clock].
SUIT_MAX_S = 600.0
# How long the data stops once every object is placed [s of the clock].
BLACKOUT_S = 0.6
ATTACK_RATE_PER_S = 200.0
ALL_ATTACKS = {a: ATTACK_RATE_PER_S for a in ("replay_per_s", "bit_flip_per_s", "wrong_key_per_s", "random_per_s", "flood_per_s")}


def both(**impairment) -> dict:
    """The same impairments board → host and host → board."""
    return {"to_host": dict(impairment), "to_board": dict(impairment)}


# Name → {"to_host": {...}, "to_board": {...}, "attacks": {...}} (hapsuit._core.FaultProxy's fields).
CELLS: dict[str, dict] = {
    "clean": {},
    "loss_30": both(loss=0.3),
    "bursts_200ms": both(burst_per_s=0.1, burst_ms=200.0),
    "jitter_20ms": both(jitter_ms=20.0),
    "reorder": both(reorder=0.05, reorder_ms=25.0, jitter_ms=2.0),
    "duplicate": both(duplicate=0.1),
    **{f"attack_{a.removesuffix('_per_s')}": {"attacks": {a: ATTACK_RATE_PER_S}} for a in ALL_ATTACKS},
    "attacks_all": {"attacks": ALL_ATTACKS},
    "network_all": both(loss=0.3, jitter_ms=20.0, reorder=0.05, duplicate=0.05),
    "everything": {**both(loss=0.3, jitter_ms=20.0, reorder=0.05, duplicate=0.05), "attacks": ALL_ATTACKS},
}
# The cells `make test` runs (scaled clock): the worst network, and every attack. (`everything`
# passed 5 of 5 runs since the operator watches the robot and keeps its pinch through a hold's
# resume. bursts_200ms was 4 of 5, every object approached ~2 cm off in the failing run: the
# pipeline's filter cut each burst's gap to 100 ms, dropping half the rotation across it, which
# the heading's 15 s time constant then takes that long to undo (found in the code and measured in
# sensor.rs's test, not traced in that run); with the gap bridged
# (hapsuit_runtime::pipeline::sensor) 10 of 10, seeds 1-10. Not in make test: ~1 min a run.)
QUICK = ["network_all", "attacks_all"]
# Bursts longer than the 100 ms staleness limit hold the robot by design: the simulated operator
# presses the clutch again when asked and the cell completes.


@dataclass
class CellResult:
    name: str
    failures: list[str] = field(default_factory=list)
    figures: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.failures


def proxy_args(spec: dict) -> list[str]:
    """The ``hapsuit fault-proxy`` options of a cell."""
    out = []
    for direction, prefix in (("to_host", "--"), ("to_board", "--back-")):
        for k, v in spec.get(direction, {}).items():
            out += [f"{prefix}{k.replace('_', '-')}", str(v)]
    for k, v in spec.get("attacks", {}).items():
        out += [f"--{k.replace('_', '-')}", str(v)]
    return out


def _rss_kib(pid: int | str = "self") -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def _hold_after_blackout(pipe, proxy, before: dict, clock_scale: float, eyes: Eyes) -> dict:
    """Stops the data (the proxy's blackout) and watches the pipeline hold: the hold's first tick
    against the newest sample it had, and the commanded joints after it (the operator watching
    the robot meanwhile)."""
    proxy.stdin.write("blackout\n")
    proxy.stdin.flush()
    snaps = []
    # Shorter than the boards' link timeout (1 s of the clock): the data comes back to the same
    # sessions, and any new session counts as a failure.
    deadline = time.monotonic() + BLACKOUT_S / clock_scale
    while time.monotonic() < deadline:
        snaps.append(pipe.snapshot())
        eyes.look(snaps[-1])
        time.sleep(0.005)
    held = [s for s in snaps if s["hold"] is not None]
    if not held:
        return {"held": False}
    first = held[0]
    period_us = (first["tick_t_us"] - before["tick_t_us"]) / max(1, first["ticks"] - before["ticks"])
    hold_start_us = first["tick_t_us"] - (first["hold_ticks"] - before["hold_ticks"] - 1) * period_us
    newest_us = max(first["t_s"] * 1e6 - s["age_s"] * 1e6 for s in first["sensors"] if s["age_s"] is not None)
    per_side = {side: {tuple(s["arms"][side]["q_cmd_rad"]) for s in held if s["arms"][side]["q_cmd_rad"] is not None}
                for side in ("left", "right")}
    return {"held": True, "reason": first["hold"], "hold_after_last_sample_ms": (hold_start_us - newest_us) / 1e3,
            "tick_ms": period_us / 1e3, "commanded_still": all(len(v) <= 1 for v in per_side.values()),
            "snapshots_held": len(held)}


def run_cell(name: str, spec: dict, *, seed: int = 1, clock_scale: float = 1.5, out: Path | None = None,
             duration_s: float | None = None, sample=None) -> CellResult:
    """Runs one cell; see the module documentation. `duration_s` makes the suit run longer than
    its protocol and task (the soak), `sample(pipe, pids)` is called every second."""
    result = CellResult(name)
    tmp = tempfile.TemporaryDirectory(prefix=f"hapsuit-fault-{name}-")
    out = out or Path(tmp.name)
    out.mkdir(parents=True, exist_ok=True)
    key = os.urandom(32)
    key_file = out / "suit.key"
    key_file.write_text(key.hex() + "\n")
    truth = out / "truth.csv"
    pipe = demo_pipeline(key, seed, clock_scale, SCENE)
    pipe.start(None)
    cli = [sys.executable, "-m", "hapsuit.cli"]
    # The suit ends 1 s after its task (at most SUIT_MAX_S of its clock) or after `duration_s`;
    # the proxy outlasts it, and the cell gives up at the suit's longest on the real clock.
    suit_s = duration_s or SUIT_MAX_S
    give_up = time.monotonic() + suit_s / clock_scale + 60.0
    proxy = subprocess.Popen(cli + ["fault-proxy", "--port", str(pipe.port), "--duration-s", str(suit_s + 120.0),
                                    "--clock-scale", str(clock_scale), "--seed", str(seed)] + proxy_args(spec),
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    suit = None
    try:
        line = proxy.stdout.readline()
        if not line.startswith("listening on "):
            result.failures.append(f"the proxy did not start: {line!r} {proxy.stderr.read()}")
            return result
        port = line.strip().rsplit(":", 1)[1]
        suit_cmd = cli + ["sim-suit", "--key", str(key_file), "--port", port, "--seed", str(seed),
                          "--clock-scale", str(clock_scale), "--scene", str(SCENE), "--truth", str(truth), "--see-stdin"]
        if duration_s:
            suit_cmd += ["--duration-s", str(duration_s)]
        suit = subprocess.Popen(suit_cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        # The operator watches the robot (spec/sim-suit.md, "Sight").
        eyes = Eyes(suit)
        t0, calibrated_s, hold, next_sample = time.monotonic(), None, None, 0.0
        while suit.poll() is None:
            if time.monotonic() > give_up:
                result.failures.append(f"the suit did not end within {suit_s:.0f} s of its clock")
                return result
            s = pipe.snapshot()
            eyes.look(s)
            if calibrated_s is None and s["calibration"]["stage"] == "done":
                calibrated_s = (time.monotonic() - t0) * clock_scale
            placed = sum(1 for o in s["objects"] if o.get("success"))
            if hold is None and placed == len(s["objects"]) and not duration_s:
                hold = _hold_after_blackout(pipe, proxy, s, clock_scale, eyes)
                proxy.stdin.write("resume\n")
                proxy.stdin.flush()
            if sample is not None and time.monotonic() >= next_sample:
                sample(pipe, {"proxy": proxy.pid, "suit": suit.pid})
                next_sample = time.monotonic() + 1.0
            time.sleep(0.02)
        proxy.stdin.write("stop\n")
        proxy.stdin.flush()
        proxy_out, proxy_err = proxy.communicate(timeout=60)
    finally:
        for p in (suit, proxy):
            if p is not None and p.poll() is None:
                p.kill()
                p.wait()
        final = pipe.snapshot()
        try:
            pipe.stop()
        except RuntimeError as e:
            result.failures.append(f"the pipeline crashed: {e}")
    if suit.returncode != 0:
        result.failures.append(f"the suit failed ({suit.returncode}): {suit.stderr.read()[-500:]}")
        return result
    if proxy.returncode != 0:
        result.failures.append(f"the proxy failed ({proxy.returncode}): {proxy_err[-500:]}")
        return result
    proxied = json.loads(proxy_out.strip().splitlines()[-1])
    report = json.loads(truth.with_suffix(".json").read_text())
    _check(result, final, report, proxied, hold, calibrated_s, duration_s is not None)
    tmp.cleanup()
    return result


def _check(result: CellResult, final: dict, report: dict, proxied: dict, hold: dict | None,
           calibrated_s: float | None, soak: bool) -> None:
    fail = result.failures.append
    placed = [o for o in final["objects"] if o.get("success")]
    result.figures.update({"calibrated_at_s": calibrated_s, "placed": f"{len(placed)}/{len(final['objects'])}",
                           "placement_error_cm": [round(o["placement_error_m"] * 100, 1) for o in final["objects"]],
                           "hold": hold, "proxy": proxied, "hold_ticks": final["hold_ticks"], "ticks": final["ticks"]})
    if final["calibration"]["stage"] != "done":
        fail(f"calibration: {final['calibration']['stage']}: {final['calibration']['message']}")
    if len(placed) != len(final["objects"]):
        missed = ", ".join(f"{o['name']} {o['placement_error_m'] * 100:.1f} cm from its target, moved {o['moved_m'] * 100:.1f} cm"
                           for o in final["objects"] if not o.get("success"))
        fail(f"placed {len(placed)} of {len(final['objects'])} ({missed})")
    if not soak:
        if not report["task_done"]:
            fail("the operator never finished its task (after the hold: no press the pipeline took)")
        elif hold is not None and hold.get("held") and len(report["clutch_presses_s"]) < 2:
            fail(f"the robot held, but the operator pressed the clutch only at {report['clutch_presses_s']}")
        if hold is None:
            fail("the data was never stopped (not every object placed)")
        elif not hold["held"]:
            fail("the robot did not hold when the data stopped")
        else:
            limit_ms = 100.0 + hold["tick_ms"]
            if hold["hold_after_last_sample_ms"] > limit_ms:
                fail(f"held {hold['hold_after_last_sample_ms']:.0f} ms after the last sample (limit {limit_ms:.0f} ms)")
            if not hold["commanded_still"]:
                fail("the commanded joints moved while holding")
    sent = {b["board_id"]: b for b in report["boards"]}
    boards = {b["id"]: b for b in final["boards"]}
    for bid, b in sent.items():
        got = boards.get(bid)
        if got is None:
            fail(f"board {b['name']}: never heard")
            continue
        if b["connections"] != 1 or got["sessions"] != 1:
            fail(f"board {b['name']}: {b['connections']} connections (suit), {got['sessions']} sessions (pipeline)")
        if got["accepted"] > b["offered"]:
            fail(f"board {b['name']}: {got['accepted']} accepted, but the suit sent {b['offered']}")
    attacks, to_host = proxied["attacks"], proxied["to_host"]
    rejected = sum(b["rejected"] for b in final["boards"])
    dropped = sum(b["duplicated"] + b["stale"] for b in final["boards"])
    must_reject = attacks["wrong_key"] + attacks["flood"]
    must_drop = attacks["replay"] + to_host["duplicated"]
    result.figures.update({"rejected": rejected, "dropped_as_replays": dropped,
                           "accepted": {sent[b]["name"]: boards[b]["accepted"] for b in sent if b in boards}})
    # A few forgeries of a board's Hello (before the board is known) are counted apart.
    if rejected < 0.95 * must_reject:
        fail(f"{rejected} datagrams rejected, but {must_reject} wrong-key and flood datagrams were sent")
    if dropped < 0.95 * must_drop:
        fail(f"{dropped} dropped as duplicates, but {must_drop} replays and duplicates were sent")


# The soak's verdict: flat when, after its first fifth (start-up, calibration, the task), each
# process's RSS grows by at most this much per 10 minutes (least squares) [KiB] — a leak of 16
# bytes per 100 Hz tick is 940 KiB per 10 min — ...
RSS_SLOPE_MAX_KIB_PER_10MIN = 1024.0
# ... the pipeline's cumulative arrival-to-command p99 at the end is within 2x (+1 ms) of its value
# a fifth of the way in, and the newest sample's age at the pipeline (median per fifth) grows by
# at most this much from the second fifth to the last [ms].
AGE_GROWTH_MAX_MS = 5.0


def _slope_per_10min(t_s: list[float], y: list[float]) -> float:
    """Least-squares slope of y over t, per 10 minutes."""
    n = len(t_s)
    mt, my = sum(t_s) / n, sum(y) / n
    var = sum((t - mt) ** 2 for t in t_s)
    return 600.0 * sum((t - mt) * (v - my) for t, v in zip(t_s, y)) / var if var > 0 else 0.0


def soak_verdict(samples: list[dict]) -> tuple[list[str], dict]:
    """Failures and figures of a soak's samples (one a second: t_s, rss_kib per process, the
    cumulative arrival-to-command (count, p50, p99, max) [us], the newest sample's age [ms])."""
    failures, figures = [], {}
    n = len(samples)
    if n < 50:
        return [f"only {n} samples"], figures
    fifth = n // 5
    late = samples[fifth:]
    for proc in samples[0]["rss_kib"]:
        rows = [(r["t_s"], r["rss_kib"][proc]) for r in late if proc in r["rss_kib"]]
        slope = _slope_per_10min([a for a, _ in rows], [b for _, b in rows])
        figures[f"rss_{proc}_kib"] = (samples[fifth]["rss_kib"].get(proc), samples[-1]["rss_kib"].get(proc))
        figures[f"rss_{proc}_kib_per_10min"] = round(slope, 1)
        if slope > RSS_SLOPE_MAX_KIB_PER_10MIN:
            failures.append(f"{proc}: RSS grows {slope:.0f} KiB per 10 min (at most {RSS_SLOPE_MAX_KIB_PER_10MIN:.0f})")
    lat = [r["latency_us"] for r in samples if r["latency_us"]]
    if lat:
        p99_early, p99_end = lat[len(lat) // 5][2], lat[-1][2]
        figures["arrival_to_command_p99_us"] = (p99_early, p99_end)
        if p99_end > 2 * max(p99_early, 1000):
            failures.append(f"arrival-to-command p99 grew from {p99_early} to {p99_end} us")
    ages = [[r["age_ms"] for r in part if r["age_ms"] is not None] for part in (samples[fifth:2 * fifth], samples[-fifth:])]
    if all(ages):
        med = [sorted(a)[len(a) // 2] for a in ages]
        figures["newest_sample_age_ms"] = (round(med[0], 1), round(med[1], 1))
        if med[1] > med[0] + AGE_GROWTH_MAX_MS:
            failures.append(f"the newest sample's age grew from {med[0]:.1f} to {med[1]:.1f} ms")
    return failures, figures


def plot_soak(samples: list[dict], path: Path) -> None:
    """RSS per process and the latency over the soak, one panel each."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_min = [r["t_s"] / 60.0 for r in samples]
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for proc in samples[0]["rss_kib"]:
        a.plot(t_min, [r["rss_kib"].get(proc, float("nan")) / 1024.0 for r in samples], label=proc)
    a.set_ylabel("RSS [MiB]")
    a.legend()
    b.plot(t_min, [r["latency_us"][2] / 1e3 if r["latency_us"] else float("nan") for r in samples], label="arrival to command, cumulative p99")
    b.plot(t_min, [r["latency_us"][1] / 1e3 if r["latency_us"] else float("nan") for r in samples], label="arrival to command, cumulative p50")
    b.plot(t_min, [r["age_ms"] if r["age_ms"] is not None else float("nan") for r in samples], ".", ms=2, label="newest sample's age")
    b.set_ylabel("[ms]")
    b.set_xlabel("time [min]")
    b.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def soak(minutes: float, seed: int = 1, plot: Path | None = None) -> CellResult:
    """`minutes` of the whole chain at real time under every fault at once, RSS of the three
    processes and the pipeline's latency sampled every second, judged by `soak_verdict`; the
    samples in the result's figures, and plotted to `plot`."""
    samples: list[dict] = []
    t0 = time.monotonic()

    def sample(pipe, pids):
        s = pipe.snapshot()
        row = {"t_s": round(time.monotonic() - t0, 2), "rss_kib": {"pipeline": _rss_kib()}}
        for name, pid in pids.items():
            try:
                row["rss_kib"][name] = _rss_kib(pid)
            except OSError:
                pass
        row["latency_us"] = s["latency_us"].get("arrival_to_command")
        ages = sorted(x["age_s"] for x in s["sensors"] if x["age_s"] is not None)
        row["age_ms"] = round(ages[len(ages) // 2] * 1e3, 2) if ages else None
        samples.append(row)

    result = run_cell("soak", CELLS["everything"], seed=seed, clock_scale=1.0, duration_s=minutes * 60.0, sample=sample)
    failures, figures = soak_verdict(samples)
    result.failures += failures
    result.figures.update(figures)
    result.figures["samples"] = samples
    if plot is not None and samples:
        plot_soak(samples, plot)
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m hapsuit.fault_matrix", description=__doc__.split("\n\n")[0])
    ap.add_argument("cells", nargs="*", help=f"cells to run (default: all): {', '.join(CELLS)}")
    ap.add_argument("--quick", action="store_true", help=f"only {', '.join(QUICK)} (what make test runs)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--clock-scale", type=float, default=1.5)
    ap.add_argument("--soak-minutes", type=float, default=0.0, help="then a run this long at real time (make soak: 30)")
    ap.add_argument("--json", metavar="FILE", help="write every cell's result here (the soak's samples too)")
    ap.add_argument("--plot", metavar="PNG", help="plot the soak's RSS and latency here")
    args = ap.parse_args(argv)
    names = QUICK if args.quick else (args.cells or list(CELLS))
    unknown = [n for n in names if n not in CELLS]
    if unknown:
        ap.error(f"unknown cells {unknown}; expected some of {list(CELLS)}")
    results = []
    for name in names:
        r = run_cell(name, CELLS[name], seed=args.seed, clock_scale=args.clock_scale)
        h = r.figures.get("hold") or {}
        print(f"{name:<20} {'ok  ' if r.ok else 'FAIL'} placed {r.figures.get('placed', '-')}, calibrated at "
              f"{r.figures.get('calibrated_at_s') or float('nan'):.1f} s, hold {h.get('hold_after_last_sample_ms', float('nan')):.0f} ms "
              f"after the last sample, rejected {r.figures.get('rejected', '-')}, dropped {r.figures.get('dropped_as_replays', '-')}"
              + "".join(f"\n    {f}" for f in r.failures), flush=True)
        results.append(r)
    if args.soak_minutes > 0:
        r = soak(args.soak_minutes, args.seed, Path(args.plot) if args.plot else None)
        print(f"soak {args.soak_minutes:g} min: {'ok' if r.ok else 'FAIL'} {json.dumps({k: v for k, v in r.figures.items() if k.startswith(('rss', 'arrival', 'newest'))})}"
              + "".join(f"\n    {f}" for f in r.failures), flush=True)
        results.append(r)
    if args.json:
        Path(args.json).write_text(json.dumps([{"name": r.name, "ok": r.ok, "failures": r.failures, "figures": r.figures}
                                               for r in results], indent=1, default=str))
    return 0 if all(r.ok for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
