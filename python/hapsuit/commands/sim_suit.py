"""``hapsuit sim-suit``: the simulated suit as a separate process on the wire protocol.

The simulated operator follows the host's prompts (spec/protocol.md, "Prompt") through the
calibration protocol and then does the pick-and-place task of ``assets/scenes/pick_place.toml``,
pressing the clutch when asked; its seven IMU boards and two haptic boards each send from their
own UDP socket to the host, on their own clocks, through a network with the loss, jitter,
reordering and duplication asked for. Everything runs in Rust (``hapsuit._core.sim_suit``) on its
own thread; see spec/sim-suit.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from hapsuit import _core, pairing
from hapsuit.commands import end_on_sigterm_as_on_ctrl_c
from hapsuit.robots.model import assets_dir, baxter_urdf_path, read_urdf


def default_scene_path() -> Path:
    return assets_dir() / "scenes" / "pick_place.toml"


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sim-suit",
        help="run the simulated suit: its boards stream to a host over UDP",
        description="Plays the simulated operator (drawn from --seed: body, mountings, reaction, "
                    "speed) as one UDP sender per suit board, in the real wire format "
                    "(spec/protocol.md, spec/sim-suit.md): it does what the host's prompts ask "
                    "(warm-up, N-, T-, F-pose, the clutch), then pick-and-place with pinching. "
                    "Answers the host's handshake and reconnects when the host restarts. Prints a "
                    "per-board report at the end.",
    )
    p.add_argument("--host", default="127.0.0.1", help="the host's address (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=47800, help="the host's UDP port (default 47800)")
    who = p.add_mutually_exclusive_group()
    who.add_argument("--suit", metavar="NAME", default="sim",
                     help="the paired suit whose key to use (default: sim; see hapsuit pair)")
    who.add_argument("--key", metavar="FILE", type=Path, help="a key file (64 hex digits)")
    p.add_argument("--seed", type=int, default=1, help="the simulated subject and boards (default 1)")
    p.add_argument("--clock-scale", type=float, default=1.0,
                   help="simulated seconds per real second (default 1: real time)")
    p.add_argument("--duration-s", type=float, default=None,
                   help="stop after this much simulated time (default: once the operator has done its "
                        "task, at most 600 s)")
    p.add_argument("--loss", type=float, default=0.0, help="random datagram loss, 0..1")
    p.add_argument("--burst-per-s", type=float, default=0.0, help="loss bursts per second")
    p.add_argument("--burst-ms", type=float, default=50.0, help="length of a loss burst [ms]")
    p.add_argument("--jitter-ms", type=float, default=0.0, help="delay uniform in [0, J] ms")
    p.add_argument("--reorder", type=float, default=0.0,
                   help="probability a datagram is held back --reorder-ms (overtaken), 0..1")
    p.add_argument("--reorder-ms", type=float, default=25.0, help="hold-back of a reordered datagram [ms]")
    p.add_argument("--duplicate", type=float, default=0.0, help="probability a datagram arrives twice, 0..1")
    p.add_argument("--clock-offset-ms", type=float, default=5000.0,
                   help="each board's clock starts up to this long before time zero [ms]")
    p.add_argument("--drift-ppm", type=float, default=50.0, help="each board's clock drift, up to ± this [ppm]")
    p.add_argument("--errors", choices=["paper", "wide"], default="paper", help="the MPU-9250 error model")
    p.add_argument("--scene", type=Path, default=None, help="scene file (default assets/scenes/pick_place.toml)")
    p.add_argument("--truth", type=Path, default=None,
                   help="write the simulation's truth here (CSV), and the report next to it (.json)")
    p.add_argument("--see-stdin", action="store_true",
                   help="read what the operator sees of the robot from standard input, a line of JSON per "
                        "look (spec/sim-suit.md, \"Sight\"): after a hold it goes back to where it sees "
                        "the robot (default: where it remembers it stopped)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=run)


def _key(args: argparse.Namespace) -> bytes:
    if args.key is not None:
        return pairing.read_key(args.key)
    path = pairing.key_path(args.suit)
    if not path.exists():
        raise pairing.PairingError(f"suit {args.suit!r} is not paired ({path} missing): "
                                   f"run `hapsuit pair --suit {args.suit}` or pass --key FILE")
    return pairing.read_key(path)


def run(args: argparse.Namespace) -> int:
    # Stopped either way, the suit ends its loop and finishes the truth file (every row made).
    end_on_sigterm_as_on_ctrl_c()
    try:
        key = _key(args)
        scene_path = args.scene or default_scene_path()
        scene_toml = scene_path.read_text()
        urdf = read_urdf(baxter_urdf_path())
    except (pairing.PairingError, OSError) as e:
        print(f"hapsuit sim-suit: {e}", file=sys.stderr)
        return 1
    print(f"hapsuit sim-suit: 9 boards -> {args.host}:{args.port}, clock x{args.clock_scale:g}, "
          f"scene {scene_path}", file=sys.stderr, flush=True)
    try:
        report = _core.sim_suit(
            host=args.host, port=args.port, key=key, scene_toml=scene_toml, urdf_text=urdf,
            seed=args.seed, clock_scale=args.clock_scale, duration_s=args.duration_s,
            loss=args.loss, burst_per_s=args.burst_per_s, burst_ms=args.burst_ms,
            jitter_ms=args.jitter_ms, reorder=args.reorder, reorder_ms=args.reorder_ms,
            duplicate=args.duplicate, clock_offset_ms=args.clock_offset_ms,
            drift_ppm=args.drift_ppm, errors=args.errors,
            truth=str(args.truth) if args.truth else None, see_stdin=args.see_stdin,
        )
    except ValueError as e:
        print(f"hapsuit sim-suit: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("hapsuit sim-suit: interrupted", file=sys.stderr)
        return 130
    report["scene"] = str(scene_path)
    if args.truth:
        side = args.truth.with_suffix(".json")
        tmp = side.with_suffix(".json.part")
        tmp.write_text(json.dumps(report, indent=1))
        tmp.replace(side)
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        print(f"{'board':<13}{'id':>4}{'samples':>9}{'sent':>7}{'lost':>6}{'dup':>5}{'reord':>6}{'conn':>5}{'rx':>6}")
        for b in report["boards"]:
            print(f"{b['name']:<13}{b['board_id']:>4}{b['samples']:>9}{b['offered']:>7}{b['lost']:>6}"
                  f"{b['duplicated']:>5}{b['reordered']:>6}{b['connections']:>5}{b['rx_ok']:>6}")
        print(f"simulated {report['duration_s']:.1f} s; task "
              + ("done" if report["task_done"] else "not started" if report["task_start_s"] is None else "not finished"))
    return 0
