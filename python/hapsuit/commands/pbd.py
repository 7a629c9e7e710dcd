"""``hapsuit pbd``: programming by demonstration (spec/pbd.md).

  hapsuit pbd extract RECORDING... --out DEMOS   teleoperation recordings → demonstrations cut
                                                 into approach, grasp, transport, release, retreat
  hapsuit pbd learn DEMOS --out SKILL            a DMP per moving phase, the grip from the demos
  hapsuit pbd run SKILL --robot mujoco|sim|baxter --objects NAME@X,Y --targets NAME@X,Y [--dashboard]
                                                 the skill played for new object/target places,
                                                 under the pipeline's clutch and e-stop rules
                                                 (Ctrl-C is the e-stop; the dashboard's buttons too)
  hapsuit pbd demonstrate --out DIR --objects ... --targets ...
                                                 scripted demonstrations in MuJoCo, recorded as
                                                 teleoperation is (not simulated operators)
  hapsuit pbd evaluate --demos 5 --trials 30 --json FILE [--source operator|scripted]
                                                 in MuJoCo around a box between object and target:
                                                 demonstrations by simulated operators through the
                                                 suit, the live pipeline and the robot (or scripted),
                                                 then the skill beside a plain reach-and-place,
                                                 inside the demonstrated region and 10 cm outside it
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from rich.console import Console

from hapsuit.commands import console, print_error
from hapsuit.commands.teleop import _objects
from hapsuit.pbd import DEMO_SOURCES


def _extract(args, console: Console) -> int:
    from hapsuit.pbd.extract import extract

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for rec in args.recordings:
        demo = extract(Path(rec), side=args.side)
        name = Path(rec).name.split(".mcap")[0]
        demo.save(out / f"{name}.npz")
        console.print(f"{rec}: {demo.side} arm, grasp at {demo.grasp_t_s:.2f} s, release at {demo.release_t_s:.2f} s, "
                      f"holding {demo.holding_force_n:.1f} N, object at {demo.p_object_base_m[:2].round(3).tolist()}, "
                      f"target at {demo.p_target_base_m[:2].round(3).tolist()} → {out / (name + '.npz')}")
    return 0


def _learn(args, console: Console) -> int:
    from hapsuit.pbd.demos import load_demos
    from hapsuit.pbd.skill import learn

    skill = learn(load_demos(Path(args.demos)))
    skill.save(Path(args.out))
    durations = ", ".join(f"{n} {p.duration_s:.2f} s" for n, p in skill.primitives.items())
    console.print(f"learned from {skill.demos} demonstrations ({skill.library}): {durations}; "
                  f"holding {skill.holding_force_n:.1f} N → {args.out}")
    return 0


def _robot(args, objects: list[tuple[str, float, float]], side: str):
    """(robot, table top z [m], where(name) → the object's centre or None when unknown)."""
    if args.robot == "baxter":
        from hapsuit.robots.baxter import BaxterBackend, BaxterError
        from hapsuit.robots.mujoco_model import TABLE
        from hapsuit.ros.environment import RosSetupError

        try:
            robot = BaxterBackend(master_uri=args.master_uri, ros_ip=args.ros_ip, sides=[side],
                                  speed_ratio=args.speed_ratio)
        except (BaxterError, RosSetupError) as e:
            raise ValueError(f"--robot baxter: {e}") from None
        return robot, args.table_z_m if args.table_z_m is not None else TABLE.top_z_m, lambda name: None
    if args.robot == "mujoco":
        from hapsuit.robots.mujoco import MujocoRobot
        from hapsuit.robots.mujoco_model import TABLE

        robot = MujocoRobot(objects=objects)
        return robot, TABLE.top_z_m, lambda name: robot.object_position_m(name).tolist()
    from hapsuit.robots.sim import SimRobot

    robot = SimRobot()
    for name, x, y in objects:
        robot.add_object(name, x, y)

    def where(name):
        return list(next(o["position_m"] for o in robot.objects() if o["name"] == name))

    return robot, robot.table_z_m, where


def _run(args, console: Console) -> int:
    import signal
    import time

    from hapsuit.pbd.execute import run_skill
    from hapsuit.pbd.gate import SkillGate
    from hapsuit.pbd.skill import Skill
    from hapsuit.robots.sim import pick_and_place_succeeded

    skill = Skill.load(Path(args.skill))
    objects, targets = _objects(args.objects), _objects(args.targets)
    if len(objects) != 1 or len(targets) != 1:
        raise ValueError("--objects and --targets: give one object and one target, NAME@X,Y each")
    name, ox, oy = objects[0]
    robot, table_z, where = _robot(args, objects, skill.side)
    gate = SkillGate(robot, skill.side)
    gate.command({"name": "engage", "side": skill.side})  # the operator's start
    source = dash = None
    # Ctrl-C is the e-stop: both arms hold, the robot's own stop, nothing commanded after it.
    previous = signal.signal(signal.SIGINT, lambda *_: gate.request({"name": "estop"}))
    try:
        if args.dashboard:
            from hapsuit.dashboard import Dashboard
            from hapsuit.pbd.dashboard import SkillSource

            source = SkillSource(robot, gate, args.skill, (ox, oy), targets[0][1:])
            dash = Dashboard(source, port=args.dashboard_port).start_in_thread()
            for line in dash.dashboard.banner():
                console.print(line, markup=False, highlight=False, soft_wrap=True)  # a URL stays one line
        start = where(name)
        report = run_skill(skill, robot, (ox, oy), targets[0][1:], table_z, gate=gate,
                           speed_ratio=args.speed_ratio if args.robot == "baxter" else None,
                           monitor=source, realtime=source is not None)
        end = where(name)
    finally:
        signal.signal(signal.SIGINT, previous)
        if args.robot == "baxter":
            robot.close()
    result = {"robot": args.robot, "object": name, "start_m": start, "end_m": end,
              "completion_time_s": report.completion_time_s, "grasped": report.grasped,
              "grip_force_n": report.grip_force_n, "grasp_offset_m": report.grasp_offset_m,
              "settle_error_m": report.settle_error_m, "clamped_commands": report.clamped_commands,
              "stopped": report.stopped}
    ok = report.stopped is None and report.grasped
    if start is not None and end is not None:  # a simulated world: where the object went
        target = [targets[0][1], targets[0][2], end[2]]
        ok = ok and pick_and_place_succeeded(start, end, target)
        result.update(target_m=target, success=ok,
                      placed_error_m=float(((end[0] - target[0]) ** 2 + (end[1] - target[1]) ** 2) ** 0.5))
    console.print(json.dumps(result, indent=1))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1) + "\n")
    if dash is not None:
        console.print(f"the run is over; the dashboard stays for {args.dashboard_linger_s:g} s (Ctrl-C ends it)")
        try:
            time.sleep(max(0.0, args.dashboard_linger_s))
        except KeyboardInterrupt:
            pass
        dash.stop()
    return 0 if ok else 1


def _demonstrate(args, console: Console) -> int:
    from hapsuit.pbd.scripted import demonstrate

    objects, targets = _objects(args.objects), _objects(args.targets)
    if len(objects) != len(targets) or not objects:
        raise ValueError("--objects and --targets: one target per object, NAME@X,Y;... each")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for k, ((_, ox, oy), (_, tx, ty)) in enumerate(zip(objects, targets)):
        path, robot = demonstrate(out / f"demo{k:02d}.mcap", (ox, oy), (tx, ty))
        console.print(f"{path}: ball from ({ox}, {oy}) to ({tx}, {ty}), ended at "
                      f"{robot.object_position_m('tennis_ball')[:2].round(3).tolist()}")
    return 0


def _evaluate(args, console: Console) -> int:
    from hapsuit.pbd.evaluate import evaluate

    def progress(where, k, skill=None, base=None, demo=None):
        if where == "demo":
            console.print(f"demonstration {k + 1} ({args.source}): ball from "
                          f"{[round(v, 3) for v in demo['object_xy_m']]} to {[round(v, 3) for v in demo['target_xy_m']]}, "
                          f"{demo['duration_s']:.1f} s, over the box by {demo['box_clearance_m']:.3f} m"
                          if demo["box_clearance_m"] is not None else
                          f"demonstration {k + 1} ({args.source}): {demo['duration_s']:.1f} s, never over the box")
            return
        console.print(f"{where} trial {k + 1}: skill {'ok' if skill['success'] else 'failed'}"
                      f"{' (touched the box)' if skill['collision'] else ''}, baseline "
                      f"{'ok' if base['success'] else 'failed'}{' (touched the box)' if base['collision'] else ''}")

    result = evaluate(args.demos, args.trials, args.outside, args.seed, progress, source=args.source)
    text = json.dumps(result, indent=1)
    console.print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")
    return 0


def run(args) -> int:
    steps = {"extract": _extract, "learn": _learn, "run": _run, "demonstrate": _demonstrate, "evaluate": _evaluate}
    try:
        return steps[args.pbd](args, console)
    except (ValueError, FileNotFoundError) as e:
        print_error(console, f"hapsuit pbd {args.pbd}: {e}")
        return 2


def register(sub) -> None:
    p = sub.add_parser("pbd", help="programming by demonstration: recordings → demos → skill → robot",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.set_defaults(func=run)
    s = p.add_subparsers(dest="pbd", metavar="STEP", required=True)
    e = s.add_parser("extract", help="demonstrations (hapsuit-pbd-demo/1 .npz) from recordings")
    e.add_argument("recordings", nargs="+", metavar="RECORDING", help="NAME.mcap (or .mcap.part)")
    e.add_argument("--out", required=True, metavar="DEMOS", help="folder for the demonstrations")
    e.add_argument("--side", choices=("left", "right"), help="the arm (default: the one that held the most force)")
    lrn = s.add_parser("learn", help="a skill (hapsuit-pbd-skill/1 JSON) from demonstrations")
    lrn.add_argument("demos", metavar="DEMOS", help="folder of .npz demonstrations")
    lrn.add_argument("--out", required=True, metavar="SKILL", help="the skill file (.json)")
    r = s.add_parser("run", help="play a skill for new object and target places")
    r.add_argument("skill", metavar="SKILL")
    r.add_argument("--robot", choices=("mujoco", "sim", "baxter"), default="mujoco",
                   help="MuJoCo physics, the kinematic simulator, or the real Baxter over ROS 1 (default mujoco)")
    r.add_argument("--objects", required=True, help="the object, NAME@X,Y [m, base frame]")
    r.add_argument("--targets", required=True, help="where it goes, NAME@X,Y [m, base frame]")
    r.add_argument("--json", metavar="FILE", help="also write the result there")
    r.add_argument("--dashboard", action="store_true",
                   help="serve the dashboard (loopback; the URL with this run's token is printed): the robot, "
                        "the skill's phase, the clutch and the e-stop; a simulated world then runs in real time")
    r.add_argument("--dashboard-port", type=int, default=8080, help="dashboard port (default 8080; 0: any free one)")
    r.add_argument("--dashboard-linger-s", type=float, default=10.0,
                   help="how long the dashboard stays after the run (default 10 s)")
    ros = r.add_argument_group("ROS 1 (--robot baxter)")
    ros.add_argument("--master-uri", help="ROS_MASTER_URI (default: the environment's)")
    ros.add_argument("--ros-ip", help="ROS_IP: this machine's address on the robot's network (default: the environment's)")
    ros.add_argument("--speed-ratio", type=float, default=0.3, help="Baxter's joint speed ratio, 0..1 (default 0.3)")
    ros.add_argument("--table-z-m", type=float, help="the table top's height in Baxter's base frame [m] "
                     "(default the MuJoCo world's, -0.25)")
    d = s.add_parser("demonstrate", help="scripted demonstrations in MuJoCo, recorded as MCAP")
    d.add_argument("--out", required=True, metavar="DIR")
    d.add_argument("--objects", required=True, help="the ball's start of each demonstration, NAME@X,Y;...")
    d.add_argument("--targets", required=True, help="its target in each, NAME@X,Y;...")
    v = s.add_parser("evaluate", help="the skill beside a plain reach-and-place in MuJoCo, around a box",
                     description="Demonstrations over a box on the table (by default simulated operators "
                                 "through suit → live pipeline → MuJoCo robot), extracted and learned; then the "
                                 "skill beside a plain reach-and-place at new places inside the demonstrated "
                                 "region and 10 cm outside it (spec/pbd.md). The defaults took 7–10 min of wall "
                                 "time on a shared 2-core machine, the five demonstrations about 3 of them.")
    v.add_argument("--demos", type=int, default=5, help="demonstrations to learn from (default 5)")
    v.add_argument("--source", choices=DEMO_SOURCES, default=DEMO_SOURCES[0],
                   help="who demonstrates: simulated operators through suit → live pipeline → MuJoCo robot "
                        "(operator, the default; 20-50 s of wall time each) or the robot scripted through waypoints (scripted)")
    v.add_argument("--trials", type=int, default=30, help="new places inside the demonstrated region (default 30)")
    v.add_argument("--outside", type=int, default=10, help="new places 10 cm outside it (default 10)")
    v.add_argument("--seed", type=int, default=0, help="of the places, speeds and operators drawn (default 0)")
    v.add_argument("--json", metavar="FILE", help="write the result there")
