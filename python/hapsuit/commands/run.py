"""``hapsuit run --robot sim``: the live pipeline (Rust, ``hapsuit._core.LivePipeline``) on a UDP
port, teleoperating the simulated Baxter from the suit's boards (or ``hapsuit sim-suit``), with a
progress display and an end-of-run summary."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from hapsuit import _core, pairing
from hapsuit.commands.teleop import _objects
from hapsuit.robot import baxter_urdf_path, read_urdf


def _key(args) -> bytes:
    if args.key:
        return pairing.read_key(Path(args.key))
    if args.suit:
        return pairing.read_key(pairing.key_path(args.suit))
    raise ValueError("give the suit's key: --key FILE or --suit NAME (`hapsuit pair --suit NAME` makes one)")


def build_pipeline(args) -> "_core.LivePipeline":
    targets = {name: (x, y) for name, x, y in _objects(args.targets)}
    objects = [(name, x, y, targets.get(name)) for name, x, y in _objects(args.objects)]
    unknown = set(targets) - {o[0] for o in objects}
    if unknown:
        raise ValueError(f"--targets names objects not on the table: {', '.join(sorted(unknown))}")
    return _core.LivePipeline(read_urdf(baxter_urdf_path()), _key(args), port=args.port, clock_scale=args.clock_scale,
                              objects=objects, method=args.method, host=args.host)


def _status(s: dict) -> str:
    cal = s["calibration"]
    if cal["phase"] not in ("done", "idle"):
        return f"calibration {cal['phase']}: {cal['message'] or ''} ({cal['countdown_s']:.1f} s)"
    return f"holding: {s['hold']}" if s["hold"] else "teleoperating"


def summary(s: dict, console: Console) -> None:
    """Per-board rate and loss, latency by stage, grip forces, objects (the paper's 50 cm / 5 cm)."""
    boards = Table(title="boards")
    for col in ("id", "state", "rate [Hz]", "accepted", "lost", "loss [%]", "duplicated", "late", "rejected"):
        boards.add_column(col, justify="right")
    for b in s["boards"]:
        total = b["accepted"] + b["lost"]
        boards.add_row(str(b["id"]), b["state"], f"{b['rate_hz']:.1f}", str(b["accepted"]), str(b["lost"]),
                       f"{100 * b['lost'] / total:.1f}" if total else "-", str(b["duplicated"]), str(b["late"]), str(b["rejected"]))
    console.print(boards)
    lat = Table(title="latency [µs]")
    for col in ("stage", "count", "p50", "p99", "max"):
        lat.add_column(col, justify="right")
    for stage, (count, p50, p99, mx) in s["latency_us"].items():
        lat.add_row(stage, str(count), str(p50), str(p99), str(mx))
    console.print(lat)
    cal = s["calibration"]
    console.print(f"calibration: {cal['phase']}" + (f" — {cal['message']}" if cal["message"] else ""))
    for side, a in s["arms"].items():
        console.print(f"{side} arm: engaged {a['engaged']}, gripper {a.get('gripper_opening_m', 0) * 1000:.1f} mm, "
                      f"grip force {a.get('gripper_force_n', 0):.2f} N, {a['setpoints_sent']} haptic set-points sent")
    console.print(f"held {s['hold_ticks']} of {s['ticks']} ticks; safety filter shortened {s['safety_shortened']} steps")
    for o in s["objects"]:
        line = f"object {o['name']}: at ({', '.join(f'{v:.3f}' for v in o['position_m'])}) m, held by {o['held_by'] or 'nobody'}"
        if "target_m" in o:
            line += (f"; moved {o['moved_m'] * 100:.0f} cm, placement error {o['placement_error_m'] * 100:.1f} cm: "
                     f"{'success' if o['success'] else 'not placed'} (≥ 50 cm moved, ≤ 5 cm from target)")
        console.print(line)


def run(args) -> int:
    console = Console()
    pipe = build_pipeline(args)
    console.print(f"listening for the suit on UDP port {pipe.port}")
    recording = None
    if args.record:
        folder = Path(args.record)
        folder.mkdir(parents=True, exist_ok=True)
        recording = folder / time.strftime("run-%Y%m%d-%H%M%S.mcap")
        pipe.record(recording)
    dash = None
    if args.dashboard:
        from hapsuit.dashboard import Dashboard
        from hapsuit.dashboard.live_source import LiveSource
        source = LiveSource(pipe, record_dir=Path(args.record) if args.record else None,
                            calibration_dir=Path(args.calibration_dir))
        source.recording_path = recording
        dash = Dashboard(source, host=args.dashboard_host, port=args.dashboard_port).start_in_thread()
        console.print(f"dashboard: {dash.dashboard.url}")
    pipe.start(args.duration_s)
    t0 = pipe.now_s
    try:
        with Progress(console=console, transient=True) as bar:
            task = bar.add_task("starting", total=args.duration_s)
            while pipe.running():
                s = pipe.snapshot()
                bar.update(task, completed=s["t_s"] - t0, description=_status(s))
                time.sleep(0.2)
    except KeyboardInterrupt:
        console.print("interrupted")
    finally:
        pipe.stop()
        if dash:
            dash.stop()
    summary(pipe.snapshot(), console)
    if pipe.recording:
        console.print(f"recording: {pipe.recording}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("run", help="run the live pipeline: suit → motion capture → robot, with haptic feedback")
    p.add_argument("--robot", choices=["sim"], default="sim", help="robot back end (default: sim)")
    p.add_argument("--port", type=int, default=47800, help="UDP port the boards send to (default 47800, spec/protocol.md; 0: any free port)")
    p.add_argument("--host", default="0.0.0.0", help="address to listen on (default: all)")
    p.add_argument("--key", help="the suit's key file")
    p.add_argument("--suit", help="the paired suit's name (its key from `hapsuit pair`)")
    p.add_argument("--clock-scale", type=float, help="run the pipeline clock this many times faster than real time")
    p.add_argument("--duration-s", type=float, help="stop after this long on the pipeline clock (default: until Ctrl-C)")
    p.add_argument("--method", choices=["hapsuit", "paper"], default="hapsuit", help="orientation method (default: hapsuit)")
    p.add_argument("--objects", default="tennis_ball@0.75,0.25;small_plastic_bottle@0.75,0.0;glass@0.75,-0.25",
                   help="objects on the table, NAME@X,Y;... [m, base frame]")
    p.add_argument("--targets", default="", help="where each object should end up, NAME@X,Y;...")
    p.add_argument("--record", metavar="DIR", help="write the run's MCAP recording into this folder")
    p.add_argument("--dashboard", action=argparse.BooleanOptionalAction, default=False, help="serve the dashboard")
    p.add_argument("--dashboard-port", type=int, default=8080, help="dashboard port (0: any free one)")
    p.add_argument("--dashboard-host", default="127.0.0.1",
                   help="address the dashboard listens on (default loopback only)")
    p.add_argument("--calibration-dir", default="calibrations",
                   help="where the dashboard saves and loads subjects' calibrations (default calibrations/)")
    p.set_defaults(func=run)
