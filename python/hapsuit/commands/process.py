"""``hapsuit process``: a recorded session to ``arms.csv`` (both arms' wrist positions and joint
angles at a fixed rate) and ``calibration.json`` (heading, mountings, residuals per sensor)."""

from __future__ import annotations

import argparse
from pathlib import Path

from hapsuit.commands import print_error
from hapsuit import arms
from hapsuit.commands.eval_broad import parse_setting
from hapsuit.orientation import METHODS


def register(subparsers) -> None:
    p = subparsers.add_parser("process", help="process a recorded session into arms.csv", description=__doc__)
    p.add_argument("session", type=Path, metavar="SESSION", help="a hapsuit-session/1 folder")
    p.add_argument("--out", type=Path, required=True, metavar="DIR")
    p.add_argument("--method", choices=METHODS, default=arms.DEFAULT_METHOD,
                   help=f"orientation method (default {arms.DEFAULT_METHOD}, the more accurate offline)")
    p.add_argument("--set", dest="settings", metavar="NAME=VALUE", action="append", type=parse_setting,
                   default=[], help="an orientation method parameter (repeatable), e.g. --set beta_rad_s=0.02")
    p.add_argument("--geometry", choices=arms.GEOMETRIES, default=arms.DEFAULT_GEOMETRY,
                   help=f"how the arms' segment vectors are found (default {arms.DEFAULT_GEOMETRY}): functional = "
                        "the joint centres learnt from the warm-up's accelerations (each segment's vector scaled to "
                        "the stated length) and the shoulder girdle's rhythm; "
                        "poses = the paper's, the stated lengths on the three-pose mountings")
    p.add_argument("--rate-hz", type=float, default=100.0, help="output rate [Hz]")
    p.add_argument("--calibration", type=Path, metavar="FILE",
                   help="a saved calibration.json to use instead of this session's poses")
    p.add_argument("--recalibrate-n", action="store_true",
                   help="with --calibration: re-do the mountings from this session's N-pose, keeping the heading")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hapsuit.commands import console
    from rich.table import Table

    if args.recalibrate_n and args.calibration is None:
        console.print("[red]hapsuit process: --recalibrate-n needs --calibration FILE[/red]")
        return 2
    try:
        with console.status(f"processing {args.session}"):
            r = arms.process(args.session, args.out, args.method, dict(args.settings), args.rate_hz,
                             args.calibration, args.recalibrate_n, geometry=args.geometry)
    except (ValueError, FileNotFoundError) as e:
        print_error(console, f"hapsuit process: {e}")
        return 1
    cal = r["calibration"]
    table = Table(title=f"calibration (heading {cal['heading_rad']:.3f} rad)")
    for col in ("sensor", "segment", "residual N/T/F [°]", "gyro bias [°/s]", "clipped", "mag offset [µT]"):
        table.add_column(col)
    import math
    for name, s in r["sensors"].items():
        res = cal["residuals"].get(s["segment"])
        resid = " / ".join(f"{v:.1f}" for v in res["pose_deg"]) if res else "(saved)"
        bias = " ".join(f"{math.degrees(v):+.2f}" for v in s["gyro_bias_rad_s"])
        off = " ".join(f"{v:+.1f}" for v in s.get("mag_offset_ut", [])) or "-"
        table.add_row(name, s["segment"], resid, bias, str(s["gyro_saturated"] + s["accel_saturated"]), off)
    console.print(table)
    console.print(f"wrote {r['rows']} rows to {args.out / 'arms.csv'} and {args.out / 'calibration.json'}")
    return 0
