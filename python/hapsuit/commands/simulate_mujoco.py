"""``hapsuit simulate-mujoco``: sessions of the MuJoCo subjects (an upper body with a shoulder
girdle, a carrying angle, an offset forearm axis and soft tissue under the straps, moved by
MuJoCo's dynamics, read by MuJoCo's sensors with the MPU-9250's errors) as ``hapsuit-session/1``
folders with ``truth.csv``, one per subject and variant: reach, circle, mixed (2 % packet loss)
and fast with the paper's ranges (±250 °/s, ±2 g), and fast with the wide ones (±2000 °/s,
±16 g). Subjects 0–19 are for tuning, 20–29 for the report. A session already in OUT with the
same parameter hash is kept (docs/mujoco-subjects.md)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from hapsuit.commands import print_error
from hapsuit.mujoco_body import motion, session
from hapsuit.mujoco_body.body import FEATURES
from hapsuit.mujoco_body.sweep import generate, parse_subjects, selected_variants, specs


def register(subparsers) -> None:
    p = subparsers.add_parser("simulate-mujoco", help="sessions of the MuJoCo subjects (independent ground truth)",
                              description=__doc__)
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="the folder of the session folders")
    p.add_argument("--subjects", default="tuning", metavar="LIST",
                   help="tuning (0-19, the default), report (20-29), all, or numbers and ranges: 0,3,20-22")
    p.add_argument("--scenario", choices=motion.SCENARIOS, action="append",
                   help="only this scenario (repeatable; default: all)")
    p.add_argument("--device", choices=session.DEVICES, action="append",
                   help="only these device ranges (repeatable; default: paper for all scenarios, and wide for fast)")
    p.add_argument("--without", choices=FEATURES, action="append", default=[],
                   help="take this feature of the body away (repeatable; an ablation, the sessions named for it)")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), metavar="N", help="parallel workers")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hapsuit.commands import console
    try:
        subjects = parse_subjects(args.subjects)
    except ValueError as e:
        print_error(console, f"hapsuit simulate-mujoco: {e}")
        return 2
    todo = specs(subjects, selected_variants(args.scenario, args.device), without=tuple(args.without))
    with console.status(f"simulating {len(todo)} sessions with {args.jobs} workers"):
        folders = generate(todo, args.out, max(1, args.jobs))
    console.print(f"wrote {len(folders)} sessions under {args.out}")
    return 0
