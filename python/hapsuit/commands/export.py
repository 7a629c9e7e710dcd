"""``hapsuit export FILE --session DIR``: a live run's recording as a ``hapsuit-session/1`` folder
(SPEC.md), made by hapsuit-runtime from what the pipeline recorded (no key needed):
``session.toml`` (the operator's lengths, one sensor per segment, each board's device settings,
the live calibration's warm-up, N-, T- and F-pose windows and the task), ``imu.csv`` (every sample
each sensor's filter took, on the pipeline clock), ``arms.csv`` (the live estimates) and
``calibration.json`` (the live calibration, when it succeeded). The folder is written whole or not
at all (a temporary folder, then a rename). ``hapsuit process DIR`` reads it."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console

from hapsuit import _core
from hapsuit.arms_io import write_folder_atomic


def export(path: Path, session: Path) -> dict:
    """Writes the session folder ``session`` from the recording ``path``; returns what
    ``_core.export_recording`` made of it (files, samples per sensor, phases, arm rows)."""
    r = _core.export_recording(Path(path))
    write_folder_atomic(Path(session), r["files"])
    return r


def run(args) -> int:
    console = Console()
    try:
        with console.status(f"exporting {args.file}"):
            r = export(Path(args.file), Path(args.session))
    except (ValueError, FileNotFoundError, OSError) as e:
        console.print(f"[red]hapsuit export: {e}[/red]")
        return 1
    if not r["complete"]:
        console.print(f"[yellow]{args.file}: cut short (a crash or a kill): exported up to its last flushed chunk[/yellow]")
    samples = ", ".join(f"{name} {n}" for name, n in r["samples"].items())
    console.print(f"samples: {samples}")
    console.print("phases: " + (", ".join(f"{n} {(b - a) * 1e-6:.1f} s" for n, a, b in r["phases"]) or "none"))
    cal = "calibration.json" if "calibration.json" in r["files"] else "no calibration.json (the live calibration did not finish)"
    console.print(f"wrote {args.session}: session.toml, imu.csv, arms.csv ({r['arm_rows']} rows), {cal}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("export", help="write a recording as a hapsuit-session/1 folder", description=__doc__)
    p.add_argument("file", metavar="FILE", help="the recording (NAME.mcap or NAME.mcap.part)")
    p.add_argument("--session", required=True, metavar="DIR", help="the session folder to write")
    p.set_defaults(func=run)
