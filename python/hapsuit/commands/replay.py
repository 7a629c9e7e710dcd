"""``hapsuit replay FILE``: re-runs the live pipeline (Rust, ``hapsuit-runtime``'s replay) on a
recording: the recorded datagrams at their recorded arrival times, the operator's commands where
they happened, the body solver's ticks at their recorded times and the robot's recorded state at
each tick (so no simulated Baxter is needed, and a real Baxter's run replays alike). It then
compares the new estimates (sensor quaternions, joint angles, wrist positions, robot commands)
with the recorded ones. With the recorded method they must be the same (within 1e-9; the exit
status is 1 if not); with another ``--method`` the comparison shows how far the methods differ,
and ``--out`` keeps the new estimates as a recording.

The datagrams are authenticated again, so the suit's key is needed (``--suit``/``--key``, as for
``hapsuit run``); the recording holds the key's id, never the key."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from rich.progress import Progress
from rich.table import Table

from hapsuit.commands import console, print_error
from hapsuit import _core
from hapsuit.commands.run import _key

#: Largest difference a replay with the recorded method may show.
SAME_TOLERANCE = 1e-9


def replay(path: Path, key: bytes, out: Path | None = None, method: str | None = None,
           progress=None) -> dict:
    """Replays ``path`` (``NAME.mcap`` or a cut-short ``NAME.mcap.part``); the new recording goes
    to ``out`` (a temporary file, removed after, when None). Returns the report of
    ``_core.replay_recording``, plus ``same``: whether the estimates equal the recorded ones within
    :data:`SAME_TOLERANCE` (None with another method)."""
    with tempfile.TemporaryDirectory(prefix="hapsuit-replay-") as tmp:
        target = Path(out) if out is not None else Path(tmp) / "replay.mcap"
        r = _core.replay_recording(Path(path), key, target, method, progress)
        if out is None:
            r["out"] = None
    if r["method"] == r["recorded_method"]:
        r["same"] = r["max_abs"] <= SAME_TOLERANCE and all(k["only_recorded"] == 0 for k in r["kinds"].values())
    else:
        r["same"] = None
    return r


def _table(r: dict) -> Table:
    t = Table(title=f"replay ({r['method']}) against the recording ({r['recorded_method']})")
    for col in ("estimates", "matched", "only recorded", "only replayed", "max |Δ|", "RMS Δ", "max angle [°]"):
        t.add_column(col, justify="right")
    for name, k in r["kinds"].items():
        angle = f"{k['max_angle_deg']:.3g}" if name == "sensor_quaternions" else "-"
        t.add_row(name, str(k["matched"]), str(k["only_recorded"]), str(k["only_replayed"]),
                  f"{k['max_abs']:.3g}", f"{k['rms']:.3g}", angle)
    return t


def run(args) -> int:
    try:
        key = _key(args)
        with Progress(console=console, transient=True) as bar:
            task = bar.add_task(f"replaying {args.file}", total=None)
            r = replay(Path(args.file), key, Path(args.out) if args.out else None, args.method,
                       lambda done, total: bar.update(task, completed=done, total=total))
    except (ValueError, FileNotFoundError) as e:
        print_error(console, f"hapsuit replay: {e}")
        return 1
    if args.json:
        print(json.dumps({**r, "out": str(r["out"]) if r["out"] else None}))
    else:
        if r["note"]:
            console.print(f"[yellow]{r['note']}[/yellow]")
        if r["params_warning"]:
            console.print(f"[yellow]{r['params_warning']}[/yellow]")
        console.print(f"{r['datagrams']} datagrams, {r['ticks']} ticks replayed")
        console.print(_table(r))
        if r["same"] is not None:
            verdict = "the same estimates" if r["same"] else "[red]estimates differ from the recording[/red]"
            console.print(f"{verdict}: largest difference {r['max_abs']:.3g} (tolerance {SAME_TOLERANCE:g})")
        if r["out"]:
            console.print(f"new recording: {r['out']}")
    return 1 if r["same"] is False else 0


def register(subparsers) -> None:
    p = subparsers.add_parser("replay", help="re-run the live pipeline on a recording and compare the estimates",
                              description=__doc__)
    p.add_argument("file", metavar="FILE", help="the recording (NAME.mcap, or NAME.mcap.part of a run cut short)")
    p.add_argument("--method", choices=["paper", "hapsuit"], default=None,
                   help="orientation method (default: the recorded one)")
    p.add_argument("--out", metavar="NEW.mcap", help="keep the replay's own recording here")
    p.add_argument("--key", help="the suit's key file")
    p.add_argument("--suit", help="the paired suit's name (its key from `hapsuit pair`)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=run)
