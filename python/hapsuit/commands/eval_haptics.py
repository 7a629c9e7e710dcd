"""``hapsuit eval haptics``: how the pinch devices felt in a recorded run, per side: in free motion
(the simulator's contact truth, ``/sim/<side>/gripper_contact``, says the gripper touches nothing)
the force's RMS and peak and its sign reversals per second (|F| > 0.2 N); in contact, from 0.1 s
after each touch, the lag at which the rendered force (``/haptic/<side>``) best follows the
gripper's own force estimate (``/robot/<side>/gripper``) and the RMS of their difference there;
and the passivity observer's energy given to the finger since the start (its largest value: ≤ 0
means never net energy to the finger), at the device's port and for the motor alone. The measures
are the core's (``hapsuit_core::haptics::evaluate``); ``--at-lag-ms`` adds the contact error at a
fixed lag (issue 14 asks for the force delayed by the link's one-way delay); ``--plot`` draws x_f,
x_g and the forces over time. Needs a recording of a simulated robot (the contact truth); see
spec/haptics.md."""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

from hapsuit import _core
from hapsuit.recording import read_messages

SIDES = ("left", "right")
# Issue 14's figures, shown beside the measures.
LIMITS = {"free_force_rms_n": 0.3, "free_reversals_per_s": 1.0, "contact_error_rms_n": 1.0,
          "contact_error_at_lag_rms_n": 1.0, "energy_max_j": 0.0}


def read_sides(path: Path) -> dict[str, dict[str, list]]:
    """Per side, the ticks at which the haptic signal, the gripper and its contact truth were all
    recorded: t_s, force_n, x_f_m, x_g_m, gripper_force_n, contact."""
    topics = {}
    for side in SIDES:
        topics[f"/haptic/{side}"] = (side, "haptic")
        topics[f"/robot/{side}/gripper"] = (side, "gripper")
        topics[f"/sim/{side}/gripper_contact"] = (side, "contact")
    ticks: dict[str, dict[int, dict]] = {side: {} for side in SIDES}
    for m in read_messages(path, topics=list(topics), decode=True):
        side, kind = topics[m.topic]
        row = ticks[side].setdefault(m.t_us, {})
        if kind == "haptic":
            row.update(force_n=m.decoded.force_n, x_f_m=m.decoded.x_f_m, x_g_m=m.decoded.x_g_m)
        elif kind == "gripper":
            row["gripper_force_n"] = m.decoded.effort[0] if m.decoded.effort else 0.0
        else:
            row["contact"] = bool(m.decoded.effort and m.decoded.effort[0] > 0.0)
    out = {}
    keys = ("force_n", "x_f_m", "x_g_m", "gripper_force_n", "contact")
    for side in SIDES:
        rows = sorted((t, r) for t, r in ticks[side].items() if all(k in r for k in keys))
        if rows:
            t0 = rows[0][0]
            out[side] = {"t_s": [(t - t0) * 1e-6 for t, _ in rows], **{k: [r[k] for _, r in rows] for k in keys}}
    return out


def evaluate_recording(path: Path) -> dict[str, dict]:
    """The measures per side with the truth recorded (empty: none, e.g. a real robot's run)."""
    return {side: _core.haptic_evaluate(s["t_s"], s["force_n"], s["x_f_m"], s["gripper_force_n"], s["contact"])
            for side, s in read_sides(path).items()}


def summary_line(side: str, m: dict) -> str:
    """One line of the measures (the demo's summary prints it)."""
    return (f"{side}: free motion {m['free_force_rms_n']:.2f} N RMS, peak {m['free_force_peak_n']:.2f} N, "
            f"{m['free_reversals_per_s']:.1f} reversals/s; in contact ({m['contacts']} touches) "
            f"{m['contact_error_rms_n']:.2f} N RMS off the gripper's force at {1000 * m['contact_lag_s']:.0f} ms lag; "
            f"energy to the finger at most {1000 * m['energy_max_j']:.1f} mJ")


def plot(sides: dict[str, dict[str, list]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from hapsuit.arms_io import write_bytes_atomic

    fig, axes = plt.subplots(2, len(sides), figsize=(8 * len(sides), 6), sharex=True, squeeze=False)
    for col, (side, s) in enumerate(sides.items()):
        t = np.asarray(s["t_s"])
        contact = np.asarray(s["contact"])
        for ax in axes[:, col]:
            ax.fill_between(t, 0, 1, where=contact, transform=ax.get_xaxis_transform(), color="0.9", label="contact (truth)")
        axes[0][col].plot(t, np.asarray(s["x_f_m"]) * 1000, label="x_f (finger)")
        axes[0][col].plot(t, np.asarray(s["x_g_m"]) * 1000, label="x_g (gripper, finger space)")
        axes[0][col].set_ylabel("mm")
        axes[0][col].set_title(side)
        axes[1][col].plot(t, s["force_n"], label="F rendered")
        axes[1][col].plot(t, s["gripper_force_n"], label="gripper's force estimate")
        axes[1][col].set_ylabel("N")
        axes[1][col].set_xlabel("s")
        for ax in axes[:, col]:
            ax.legend(loc="upper right", fontsize="small")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    write_bytes_atomic(path, buf.getvalue())


def register(subparsers) -> None:
    p = subparsers.add_parser("haptics", help="how the pinch devices felt in a recorded run", description=__doc__)
    p.add_argument("recording", type=Path, metavar="RECORDING", help="a run's .mcap (of a simulated robot)")
    p.add_argument("--at-lag-ms", type=float, metavar="MS",
                   help="also the contact error with the rendered force taken MS ms behind the gripper's "
                        "(e.g. the link's one-way delay)")
    p.add_argument("--plot", type=Path, metavar="FILE.png", help="draw x_f, x_g and the forces over time")
    p.add_argument("--json", type=Path, metavar="FILE", help="also write the measures as JSON here")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from rich.table import Table

    from hapsuit.commands import console

    if not args.recording.is_file():
        print(f"hapsuit eval haptics: {args.recording}: no such recording", file=sys.stderr)
        return 2
    sides = read_sides(args.recording)
    if not sides:
        print(f"hapsuit eval haptics: {args.recording} has no /haptic/<side> with /sim/<side>/gripper_contact "
              "(the contact truth of a simulated robot)", file=sys.stderr)
        return 2
    results = {side: _core.haptic_evaluate(s["t_s"], s["force_n"], s["x_f_m"], s["gripper_force_n"], s["contact"])
               for side, s in sides.items()}
    if args.at_lag_ms is not None:
        if not 0.0 <= args.at_lag_ms <= 1000.0:
            print(f"hapsuit eval haptics: --at-lag-ms must be in 0..1000, got {args.at_lag_ms}", file=sys.stderr)
            return 2
        lag = args.at_lag_ms * 1e-3
        for side, s in sides.items():
            fixed = _core.haptic_evaluate(s["t_s"], s["force_n"], s["x_f_m"], s["gripper_force_n"], s["contact"],
                                          min_lag_s=lag, max_lag_s=lag)
            results[side]["contact_error_at_lag_rms_n"] = fixed["contact_error_rms_n"]
    table = Table(title=f"haptics: {args.recording.name}")
    table.add_column("measure")
    for side in results:
        table.add_column(side, justify="right")
    table.add_column("issue 14 asks", justify="right")
    rows = [("free motion [s]", "free_s", "{:.1f}"), ("  force RMS [N]", "free_force_rms_n", "{:.3f}"),
            ("  force peak [N]", "free_force_peak_n", "{:.2f}"), ("  sign reversals [1/s]", "free_reversals_per_s", "{:.2f}"),
            ("contact [s]", "contact_s", "{:.1f}"), ("  touches", "contacts", "{}"),
            ("  lag of F behind the gripper's [s]", "contact_lag_s", "{:.3f}"),
            ("  RMS of F − gripper's force [N]", "contact_error_rms_n", "{:.3f}"),
            *([(f"  the same at {args.at_lag_ms:g} ms lag [N]", "contact_error_at_lag_rms_n", "{:.3f}")]
              if args.at_lag_ms is not None else []),
            ("energy to the finger, most [J]", "energy_max_j", "{:.4f}"),
            ("  at the end [J]", "energy_end_j", "{:.4f}"), ("  motor's force alone, most [J]", "motor_energy_max_j", "{:.4f}")]
    for label, key, fmt in rows:
        limit = LIMITS.get(key)
        table.add_row(label, *(fmt.format(r[key]) for r in results.values()), "" if limit is None else f"≤ {limit}")
    console.print(table)
    if args.plot:
        plot(sides, args.plot)
    if args.json:
        from hapsuit.arms_io import write_json_atomic

        write_json_atomic(args.json, results)
    return 0
