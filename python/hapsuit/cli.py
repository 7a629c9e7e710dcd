"""The ``hapsuit`` command line: one sub-command per module in ``hapsuit.commands``.

Each command module exposes ``register(subparsers)``, which adds its parser and sets
``func`` to the function that runs it and returns the process exit code.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from hapsuit import __version__

# The command modules, in the order `hapsuit --help` lists them.
COMMAND_MODULES = [
    # --- orientation ---
    "hapsuit.commands.eval",

    # --- arm motion capture ---
    "hapsuit.commands.simulate",
    "hapsuit.commands.simulate_mujoco",
    "hapsuit.commands.process",

    # --- robot, teleoperation ---
    "hapsuit.commands.teleop",

    # --- live system ---
    "hapsuit.commands.ros_bridge",
    "hapsuit.commands.pair",
    "hapsuit.commands.run",
    "hapsuit.commands.sim_suit",
    "hapsuit.commands.fault_proxy",
    "hapsuit.commands.demo",
    "hapsuit.commands.replay",
    "hapsuit.commands.export",
    "hapsuit.commands.study",

    # --- programming by demonstration ---
    "hapsuit.commands.pbd",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hapsuit",
        description="Wearable haptic suit: motion capture and robot teleoperation.",
    )
    parser.add_argument("--version", action="version", version=f"hapsuit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
