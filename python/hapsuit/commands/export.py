"""``hapsuit export SOURCE``: a recording or a processed folder in other tools' formats, one flag per
format (any together):

  --session DIR   a hapsuit-session/1 folder (SPEC.md), from a recording: session.toml (the
                  operator's lengths, one sensor per segment, each board's device settings, the
                  live calibration's warm-up, N-, T- and F-pose windows and the task), imu.csv
                  (every sample each sensor's filter took, on the pipeline clock), arms.csv (the
                  live estimates) and calibration.json (the live calibration, when it succeeded);
                  written whole or not at all. `hapsuit process DIR` reads it.
  --bvh FILE      BVH (Blender, MotionBuilder): the torso and both arms with the operator's
                  lengths, Y up, centimetres and degrees, rest pose the T-pose, at the source's
                  rate; from a recording or a processed folder (hapsuit process's arms.csv).
  --opensim DIR   OpenSim/OpenSense: NAME_orientations.sto (each sensor's quaternion in OpenSim's
                  ground, Y up; IMUs torso_imu, humerus_r_imu, radius_r_imu, hand_r_imu and _l_),
                  NAME_accelerometers.sto and NAME_gyroscopes.sto; from a recording.

SOURCE: a recording (NAME.mcap, or NAME.mcap.part, a run cut short) or a processed folder
(`hapsuit process`'s --out, with arms.csv; the lengths from its session.toml or --subject's).
Live streams are `hapsuit run --lsl` and `hapsuit run --foxglove [PORT]`."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console

from hapsuit.commands import console, print_error
from hapsuit import _core
from hapsuit.arms_io import write_folder_atomic


def export(path: Path, session: Path) -> dict:
    """Writes the session folder ``session`` from the recording ``path``; returns what
    ``_core.export_recording`` made of it (files, samples per sensor, phases, arm rows)."""
    r = _core.export_recording(Path(path))
    write_folder_atomic(Path(session), r["files"])
    return r


def _session(args, console: Console) -> None:
    with console.status(f"exporting {args.source}"):
        r = export(Path(args.source), Path(args.session))
    if not r["complete"]:
        console.print(f"[yellow]{args.source}: cut short (a crash or a kill): exported up to its last flushed chunk[/yellow]")
    samples = ", ".join(f"{name} {n}" for name, n in r["samples"].items())
    console.print(f"samples: {samples}")
    console.print("phases: " + (", ".join(f"{n} {(b - a) * 1e-6:.1f} s" for n, a, b in r["phases"]) or "none"))
    cal = "calibration.json" if "calibration.json" in r["files"] else "no calibration.json (the live calibration did not finish)"
    console.print(f"wrote {args.session}: session.toml, imu.csv, arms.csv ({r['arm_rows']} rows), {cal}")


def run(args) -> int:
    from hapsuit.export.motion import read_motion
    if not (args.session or args.bvh or args.opensim):
        console.print("[red]hapsuit export: give at least one format: --session DIR, --bvh FILE, --opensim DIR[/red]")
        return 2
    source = Path(args.source)
    try:
        if args.session:
            if source.is_dir():
                raise ValueError(f"{source}: --session needs a recording (NAME.mcap), not a folder")
            _session(args, console)
        if args.bvh or args.opensim:
            with console.status(f"reading {source}"):
                motion = read_motion(source, args.subject)
            if args.bvh:
                from hapsuit.export.bvh import write_bvh

                n = write_bvh(motion, Path(args.bvh))
                console.print(f"wrote {args.bvh}: {n} frames at {1 / motion.frame_time_s:.1f} Hz")
            if args.opensim:
                from hapsuit.export.opensim import write_opensense

                for name, rows in write_opensense(motion, Path(args.opensim)).items():
                    console.print(f"wrote {Path(args.opensim) / name}: {rows} rows")
    except (ValueError, FileNotFoundError, OSError) as e:
        print_error(console, f"hapsuit export: {e}")
        return 1
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("export", help="write a recording or processed folder as a session, BVH or OpenSim files",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("source", metavar="SOURCE", help="a recording (NAME.mcap or NAME.mcap.part) or a processed folder")
    p.add_argument("--session", metavar="DIR", help="write a hapsuit-session/1 folder (from a recording)")
    p.add_argument("--bvh", metavar="FILE", help="write a BVH file (Y up, cm, degrees, T-pose rest)")
    p.add_argument("--opensim", metavar="DIR", help="write OpenSense's NAME_orientations.sto and the raw tables (from a recording)")
    p.add_argument("--subject", type=Path, metavar="DIR",
                   help="the session folder whose session.toml gives the lengths of a processed folder (default: the folder itself)")
    p.set_defaults(func=run)
