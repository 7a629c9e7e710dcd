"""``hapsuit simulate``: a simulated session (the subject through the calibration protocol and a
task, its IMUs with the MPU-9250's errors) as a ``hapsuit-session/1`` folder with ``truth.csv``."""

from __future__ import annotations

import argparse
from pathlib import Path

from hapsuit import arms


def register(subparsers) -> None:
    p = subparsers.add_parser("simulate", help="simulate a recorded session with ground truth",
                              description=__doc__)
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="the session folder to write")
    p.add_argument("--scenario", choices=arms.SCENARIOS, default="reach")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--duration-s", type=float, default=30.0, metavar="S",
                   help="the task's length after the calibration protocol (about 40 s) [s]")
    p.add_argument("--device", choices=arms.DEVICES, default="paper",
                   help="paper: the paper's Table 1 (±250 °/s, ±2 g); wide: ±2000 °/s, ±16 g")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hapsuit.commands import console

    if not args.duration_s > 0:
        raise SystemExit(f"hapsuit simulate: --duration-s must be positive, got {args.duration_s}")
    with console.status(f"simulating {args.scenario} (seed {args.seed})"):
        saturated = arms.simulate(args.out, args.scenario, args.seed, args.duration_s, args.device)
    clipped = sum(saturated.values())
    console.print(f"wrote {args.out} ({args.scenario}, seed {args.seed}, device {args.device}); "
                  f"samples at full scale: {clipped}" + (f" {saturated}" if clipped else ""))
    return 0
