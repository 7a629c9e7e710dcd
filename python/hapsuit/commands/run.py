"""``hapsuit run``: the live pipeline (Rust, ``hapsuit._core.LivePipeline``) on a UDP port,
teleoperating the simulated Baxter (``--robot sim``) or the real one over ROS 1 (``--robot baxter``,
``hapsuit.robots.baxter.BaxterBackend``) from the suit's boards (or ``hapsuit sim-suit``), with a
progress display and an end-of-run summary; ``--ros-bridge`` also puts the suit's state on ROS
topics (``hapsuit.ros.live``)."""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from hapsuit import _core, live_out, pairing
from hapsuit.commands import console, end_on_sigterm_as_on_ctrl_c
from hapsuit.commands.teleop import _objects
from hapsuit.ros import topics
from hapsuit.robots.model import assets_dir, baxter_urdf_path, read_urdf


def _key(args) -> bytes:
    if args.key:
        return pairing.read_key(Path(args.key))
    if args.suit:
        return pairing.read_key(pairing.key_path(args.suit))
    raise ValueError("give the suit's key: --key FILE or --suit NAME (`hapsuit pair --suit NAME` makes one)")


#: The table when neither --objects nor --targets is given: the shipped scene's (the one
#: ``hapsuit sim-suit``'s operator works on), with its targets.
DEFAULT_SCENE = "assets/scenes/pick_place.toml"


def _table(args) -> list[tuple[str, float, float, tuple[float, float] | None]]:
    """The simulated robot's table: (name, x, y, target) of each object of ``--objects`` and
    ``--targets``, else of the shipped scene (its targets unless ``--targets`` moves them)."""
    from hapsuit.commands.demo import scene_objects

    targets = {name: (x, y) for name, x, y in _objects(args.targets or "")}
    if args.objects:
        objects = [(name, x, y, targets.get(name)) for name, x, y in _objects(args.objects)]
    else:
        objects = [(name, x, y, targets.get(name, target))
                   for name, x, y, target in scene_objects(assets_dir() / DEFAULT_SCENE.removeprefix("assets/"))]
    unknown = set(targets) - {o[0] for o in objects}
    if unknown:
        raise ValueError(f"--targets names objects not on the table: {', '.join(sorted(unknown))}")
    return objects


def build_pipeline(args, robot=None) -> "_core.LivePipeline":
    """The pipeline for ``args``; ``robot``: a Python back end (None: the simulated Baxter)."""
    if robot is not None:
        return _core.LivePipeline(read_urdf(baxter_urdf_path()), _key(args), port=args.port,
                                  clock_scale=args.clock_scale, method=args.method, host=args.host, robot=robot)
    return _core.LivePipeline(read_urdf(baxter_urdf_path()), _key(args), port=args.port, clock_scale=args.clock_scale,
                              objects=_table(args), method=args.method, host=args.host)


def _arms(text: str) -> list[str]:
    arms = [a.strip() for a in text.split(",") if a.strip()]
    bad = [a for a in arms if a not in ("left", "right")]
    if bad or not arms or len(set(arms)) != len(arms):
        raise ValueError(f"--arms must be left, right or left,right; got {text!r}")
    return arms


def baxter_backend(args):
    """The real Baxter (over ROS 1) with the command's settings; BaxterError if it cannot be used."""
    from hapsuit.robots.baxter import BaxterBackend

    return BaxterBackend(master_uri=args.master_uri, ros_ip=args.ros_ip, sides=_arms(args.arms),
                         rate_hz=args.rate_hz, speed_ratio=args.speed_ratio,
                         gripper_stroke_m=args.gripper_stroke_m)


def _status(s: dict) -> str:
    cal = s["calibration"]
    if cal["stage"] not in ("done", "idle"):
        return f"calibration {cal['stage']}: {cal['message'] or ''} ({cal['countdown_s']:.1f} s)"
    return "; ".join(f"{side} {'teleoperating' if why is None else 'holds: ' + why}"
                     for side, why in s["teleop"]["hold"].items())


def _robot_line(s: dict) -> str | None:
    """Why the robot cannot be driven, as the console prints it (None while it is well)."""
    robot = s["robot"]
    if robot["error"]:
        return f"robot in error: {robot['error']}; both arms hold, engage again when it is well"
    if not robot["enabled"]:
        return "robot disabled (its e-stop, or another client): both arms hold, engage again once enabled"
    return None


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
    console.print(f"calibration: {cal['stage']}" + (f" — {cal['message']}" if cal["message"] else ""))
    for side, a in s["arms"].items():
        console.print(f"{side} arm: engaged {a['engaged']}, hold {s['teleop']['hold'][side] or 'none'}, gripper {a.get('gripper_opening_m', 0) * 1000:.1f} mm, "
                      f"grip force {a.get('gripper_force_n', 0):.2f} N, {a['setpoints_sent']} haptic set-points sent")
    console.print(f"held {s['hold_ticks']} of {s['ticks']} ticks; safety filter shortened {s['safety_shortened']} steps")
    for o in s["objects"]:
        line = f"object {o['name']}: at ({', '.join(f'{v:.3f}' for v in o['position_m'])}) m, held by {o['held_by'] or 'nobody'}"
        if "target_m" in o:
            line += (f"; moved {o['moved_m'] * 100:.0f} cm, placement error {o['placement_error_m'] * 100:.1f} cm: "
                     f"{'success' if o['success'] else 'not placed'} (≥ 50 cm moved, ≤ 5 cm from target)")
        console.print(line)


def run(args) -> int:
    if args.robot == "sim":
        return _run(args, console, None)
    if args.robot == "mujoco":
        return _run_mujoco(args, console)
    if args.objects or args.targets:
        print("hapsuit run --robot baxter: --objects and --targets set the simulated robot's table "
              "(--robot sim)", file=sys.stderr)
        return 2
    from hapsuit.robots.baxter import BaxterError
    from hapsuit.ros.environment import RosSetupError

    try:
        robot = baxter_backend(args)
    except (BaxterError, RosSetupError, ValueError) as e:  # ValueError: a bad --arms, --rate-hz, ...
        print(f"hapsuit run --robot baxter: {e}", file=sys.stderr)
        return 2
    with robot:
        console.print(f"Baxter ready: arms {', '.join(robot.sides())}, JointCommand at {args.rate_hz:g} Hz")
        return _run(args, console, robot)


def _run_mujoco(args, console: Console) -> int:
    """Baxter in MuJoCo (hapsuit.robots.mujoco) with the table's objects; their final places."""
    from hapsuit.robots.mujoco import MujocoRobot

    try:
        table = [(name, x, y) for name, x, y, _ in _table(args)]
        robot = MujocoRobot(objects=table)
    except ValueError as e:
        print(f"hapsuit run --robot mujoco: {e}", file=sys.stderr)
        return 2
    code = _run(args, console, robot)
    for name, x, y in table:
        p = robot.object_position_m(name)
        console.print(f"object {name} (MuJoCo): from ({x:.3f}, {y:.3f}) to ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m")
    return code


def prompt_line(s: dict) -> tuple[tuple, str]:
    """What the operator is asked for in snapshot ``s``, as a key that changes with each new
    prompt (step, attempt, arms, calibration stage, arms engaged) and the console's line for it."""
    p, cal = s["prompt"], s["calibration"]
    key = (p["step"], p["attempt"], tuple(p["sides"]), cal["stage"], tuple(s["teleop"]["engaged"].values()))
    if p["step"] in ("warm_up", "pose_n", "pose_t", "pose_f") or cal["stage"] == "refused":
        return key, f"calibration {cal['stage']}: {cal['message'] or ''}".rstrip(": ")
    arms = " and ".join(p["sides"]) or "robot"
    engaged = " and ".join(side for side, on in s["teleop"]["engaged"].items() if on)
    if p["step"] == "press_clutch" and engaged:
        # Each arm has its own clutch: one may be teleoperated while the other waits for its own.
        text = f"teleoperating the {engaged} arm; press the clutch to engage the {arms} arm"
    elif p["step"] == "press_clutch":
        text = f"press the clutch to engage the {arms} arm"
    elif p["step"] == "teleoperate":
        text = f"teleoperating the {arms} arm"
    else:
        text = f"wait: {s['hold'] or p['step']}"
    return key, (f"calibration done: {text}" if cal["stage"] == "done" and p["step"] == "press_clutch" and not engaged else text)


def _new_errors(what: str, source, seen: int, console: Console) -> int:
    """Prints the (code, message) errors of a ROS side (``source.errors``) reported since the first
    ``seen``; returns how many there are."""
    errors = list(getattr(source, "errors", []))
    for code, message in errors[seen:]:
        console.print(f"[yellow]{what}: {code}: {message}[/yellow]")
    return len(errors)


def _run(args, console: Console, robot) -> int:
    end_on_sigterm_as_on_ctrl_c()
    try:
        pipe = build_pipeline(args, robot)
    except ValueError as e:  # no key, a bad --objects, ...
        print(f"hapsuit run: {e}", file=sys.stderr)
        return 2
    console.print(f"listening for the suit on UDP port {pipe.port}")
    recording = None
    if args.record:
        folder = Path(args.record)
        folder.mkdir(parents=True, exist_ok=True)
        recording = folder / time.strftime("run-%Y%m%d-%H%M%S.mcap")
        from hapsuit.dashboard.scene_state import scene_json

        # The MuJoCo world's table and objects as markers beside the robot (Foxglove's 3-D panel).
        pipe.record(recording, scene_json=scene_json(robot))
    dash = None
    if args.dashboard:
        from hapsuit.dashboard import Dashboard
        from hapsuit.dashboard.live_source import LiveSource
        source = LiveSource(pipe, record_dir=Path(args.record) if args.record else None,
                            calibration_dir=Path(args.calibration_dir))
        source.recording_path = recording
        dash = Dashboard(source, host=args.dashboard_host, port=args.dashboard_port,
                         viewers=args.dashboard_viewers).start_in_thread()
        for line in dash.dashboard.banner():
            console.print(line, markup=False, highlight=False, soft_wrap=True)  # a URL stays one line
    bridge = contextlib.nullcontext()
    if args.ros_bridge:
        from hapsuit.ros.live import LiveBridge

        bridge = LiveBridge(pipe, master_uri=args.master_uri, ros_ip=args.ros_ip, rate_hz=args.ros_bridge_rate)
        console.print(f"suit on ROS topics (/hapsuit/...) at up to {args.ros_bridge_rate:g} Hz")
    seen = {"robot": 0, "ros bridge": 0}
    robot_said = None
    prompted = None
    try:
        with bridge, live_out.open_outputs(pipe, args, console), Progress(console=console, transient=True) as bar:
            pipe.start(args.duration_s)
            t0 = pipe.now_s
            task = bar.add_task("starting", total=args.duration_s)
            while pipe.running():
                s = pipe.snapshot()
                bar.update(task, completed=s["t_s"] - t0, description=_status(s))
                if (line := _robot_line(s)) != robot_said:
                    robot_said = line
                    console.print(f"[red]{line}[/red]" if line else "robot enabled again")
                key, line = prompt_line(s)
                if key != prompted:
                    prompted = key
                    console.print(line)
                for what, source in (("robot", robot), ("ros bridge", getattr(bridge, "bridge", None))):
                    seen[what] = _new_errors(what, source, seen[what], console)
                time.sleep(0.2)
    except KeyboardInterrupt:
        console.print("interrupted")
    except live_out.LiveOutputError as e:
        print(f"hapsuit run: {e}", file=sys.stderr)
        return 2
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
    p.add_argument("--robot", choices=["sim", "mujoco", "baxter"], default="sim",
                   help="robot back end: the simulated Baxter (default), Baxter in the MuJoCo physics engine, "
                        "or the real one over ROS 1 (README)")
    p.add_argument("--port", type=int, default=47800, help="UDP port the boards send to (default 47800, spec/protocol.md; 0: any free port)")
    p.add_argument("--host", default="0.0.0.0", help="address to listen on (default: all)")
    p.add_argument("--key", help="the suit's key file")
    p.add_argument("--suit", help="the paired suit's name (its key from `hapsuit pair`)")
    p.add_argument("--clock-scale", type=float, help="run the pipeline clock this many times faster than real time")
    p.add_argument("--duration-s", type=float, help="stop after this long on the pipeline clock (default: until Ctrl-C)")
    p.add_argument("--method", choices=["hapsuit", "paper"], default="hapsuit", help="orientation method (default: hapsuit)")
    p.add_argument("--objects", help=f"the simulated robot's objects on the table, NAME@X,Y;... [m, base frame] "
                   f"(default: the objects and targets of {DEFAULT_SCENE}, where hapsuit sim-suit's operator works)")
    p.add_argument("--targets", help="where each object should end up, NAME@X,Y;... (default: the scene's targets)")
    p.add_argument("--record", metavar="DIR", help="write the run's MCAP recording into this folder")
    p.add_argument("--dashboard", action=argparse.BooleanOptionalAction, default=False, help="serve the dashboard")
    p.add_argument("--dashboard-port", type=int, default=8080, help="dashboard port (0: any free one)")
    p.add_argument("--dashboard-host", default="127.0.0.1",
                   help="address the dashboard listens on (default loopback only; off loopback it is still "
                   "reached only with the run's token, over plain HTTP)")
    p.add_argument("--dashboard-viewers", action=argparse.BooleanOptionalAction, default=False,
                   help="also print a viewer's URL (a second token): its pages watch, and may give the e-stop, "
                   "nothing else")
    p.add_argument("--calibration-dir", default="calibrations",
                   help="where the dashboard saves and loads subjects' calibrations (default calibrations/)")
    live_out.add_arguments(p)
    ros = p.add_argument_group("ROS 1 (--robot baxter, --ros-bridge)")
    ros.add_argument("--master-uri", help="ROS_MASTER_URI, e.g. http://011303P0017.local:11311 (default: the environment's)")
    ros.add_argument("--ros-ip", help="ROS_IP: this machine's address on the robot's network (default: the environment's)")
    ros.add_argument("--arms", default="left,right", help="Baxter's arms to drive: left, right or left,right (default both)")
    ros.add_argument("--rate-hz", type=float, default=100.0, help="JointCommand rate [Hz] (default 100; Baxter needs >= 5)")
    ros.add_argument("--speed-ratio", type=float, default=0.3, help="Baxter's joint speed ratio, 0..1 (default 0.3)")
    ros.add_argument("--gripper-stroke-m", type=float, default=topics.GRIPPER_STROKE_M,
                     help=f"the electric gripper's fingertip travel from 0 to 100 %% [m] (default {topics.GRIPPER_STROKE_M}; "
                     f"the fingers' slot sets it)")
    ros.add_argument("--ros-bridge", action="store_true", help="publish the suit's state on ROS topics (hapsuit.ros.bridge's table)")
    ros.add_argument("--ros-bridge-rate", type=float, default=100.0, help="snapshots per second on the topics (default 100)")
    p.set_defaults(func=run)
