"""``hapsuit teleop SESSION --robot sim``: replay a processed session's arm poses (and pinch.csv)
through the mapping, CLIK, the robot and the haptic loop; print the tracking and grip figures."""

from __future__ import annotations

from rich.markup import escape
from rich.progress import Progress
from rich.table import Table

from hapsuit import _core
from hapsuit.commands import console
from hapsuit.robots.sim import SIM_BAXTER_DEFAULTS, SimRobot
from hapsuit.teleop import HAPTIC_DEFAULTS, HapticSettings, plot_tracking, run_teleop
from hapsuit.processed_session import read_processed_session


def _objects(spec: str | None) -> list[tuple[str, float, float]]:
    """``name@x,y;name@x,y`` → [(name, x, y)]."""
    out = []
    for item in filter(None, (spec or "").split(";")):
        try:
            name, at = item.split("@")
            x, y = (float(v) for v in at.split(","))
        except ValueError:
            raise ValueError(f"--objects: cannot read {item!r}; expected NAME@X,Y (metres, robot base frame)") from None
        out.append((name.strip(), x, y))
    return out


def run(args) -> int:
    try:
        session = read_processed_session(args.session, args.arms)
        robot = SimRobot(servo_lag_s=args.servo_lag)
        for name, x, y in _objects(args.objects):
            robot.add_object(name, x, y)
        starts = [o["position_m"] for o in robot.objects()]
        haptics = HapticSettings(k_h_n_per_m=args.k_h, b_h_n_s_per_m=args.b_h, f_max_n=args.f_max)
        with Progress(console=console, transient=True) as bar:
            task = bar.add_task("teleoperating", total=None)
            result = run_teleop(session, robot, method=args.method, haptics=haptics, scale=args.scale,
                                progress=lambda done, total: bar.update(task, completed=done, total=total))
    except (ValueError, FileNotFoundError) as e:
        console.print(f"hapsuit teleop: {e}", style="red", markup=False)
        return 2
    table = Table(title=f"teleop {session.folder.name}: {args.method} CLIK on the simulated Baxter")
    for col in ("arm", "tracking RMS [mm]", "tracking max [mm]", "grip force max [N]", "finger force max [N]",
                "limit hits", "rate-limited", "bounded"):
        table.add_column(escape(col), justify="right")
    for side, log in result.arms.items():
        err_mm = _core.error_stats((log.tracking_error_m() * 1000).tolist())  # the core's summary, as eval arms'
        finger = max((abs(f) for f in log.finger_force_n), default=0.0)
        table.add_row(side, f"{err_mm['rms']:.1f}", f"{err_mm['max']:.1f}", f"{max(log.grip_force_n):.1f}",
                      f"{finger:.2f}" if log.finger_force_n else "-", str(log.limit_hits), str(log.rate_limited), str(log.bounded))
    console.print(table)
    console.print(f"safety filter shortened {result.safety_shortened} steps; {result.clamped_commands} commands clamped to joint limits")
    for o, start in zip(result.objects, starts):
        p = ", ".join(f"{v:.3f}" for v in o["position_m"])
        moved = sum((a - b) ** 2 for a, b in zip(o["position_m"][:2], start[:2])) ** 0.5
        console.print(f"object {o['name']}: at ({p}) m, moved {moved * 100:.1f} cm on the table, held by {o['held_by'] or 'nobody'}")
    if args.plot:
        plot_tracking(result, args.plot)
        console.print(f"plot written to {args.plot}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("teleop", help="teleoperate a robot from a processed session (arms.csv, pinch.csv)")
    p.add_argument("session", help="session folder with session.toml and arms.csv (and optionally pinch.csv)")
    p.add_argument("--arms", help="the arm poses to replay (default SESSION/arms.csv), e.g. `hapsuit process`'s "
                                   "arms.csv or a simulated session's truth.csv")
    p.add_argument("--robot", choices=["sim"], default="sim", help="robot back end (default: sim)")
    p.add_argument("--method", choices=["damped", "paper"], default="damped", help="CLIK method (default: damped)")
    p.add_argument("--objects", help="objects on the table, NAME@X,Y;... (tennis_ball, small_plastic_bottle, glass)")
    p.add_argument("--servo-lag", type=float, default=SIM_BAXTER_DEFAULTS["servo_lag_s"],
                   help=f"simulated servo lag [s] (default {SIM_BAXTER_DEFAULTS['servo_lag_s']:g})")
    p.add_argument("--scale", type=float, help="robot metres per operator metre (default: the robot's reach over the operator's)")
    p.add_argument("--k-h", type=float, default=HAPTIC_DEFAULTS["k_h_n_per_m"],
                   help=f"haptic stiffness K_h [N/m] (default {HAPTIC_DEFAULTS['k_h_n_per_m']:g}; refused unless passive)")
    p.add_argument("--b-h", type=float, default=HAPTIC_DEFAULTS["b_h_n_s_per_m"],
                   help=f"haptic damping B_h [N·s/m] (default {HAPTIC_DEFAULTS['b_h_n_s_per_m']:g})")
    p.add_argument("--f-max", type=float, default=HAPTIC_DEFAULTS["f_max_n"],
                   help=f"haptic force limit [N] (default {HAPTIC_DEFAULTS['f_max_n']:g})")
    p.add_argument("--plot", help="write the paper's Fig. 13 (hand target and end effector over time) to this PNG")
    p.set_defaults(func=run)
