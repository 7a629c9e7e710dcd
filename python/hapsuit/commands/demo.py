"""``hapsuit demo``: the whole chain with no hardware. The simulated suit (``hapsuit sim-suit``, its
own process, real UDP packets in the wire format) plays an operator drawn from the seed (body,
mountings, reaction time, speed, precision) who does what the pipeline's prompts ask — warm-up,
N-, T-, F-pose — then presses its right pinch board's clutch (engaging the right arm only) and
picks and places three objects with the right hand; the live pipeline (``hapsuit run``'s, told
nothing of the operator's timing) teleoperates the simulated Baxter from it and renders the grip
back to the pinch devices. At the end: per-board rate and loss, latency, the wrist and finger
tracking error against the simulation's truth, grip forces, each object's placement (the paper's
50 cm / 5 cm), why an object was not placed, and
where the recording is; ``--json FILE`` writes the same as JSON. Exits 1 unless every object was
placed."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from hapsuit import _core
from hapsuit.arms_io import write_json_atomic
from hapsuit.commands import console
from hapsuit.commands.eval_haptics import evaluate_recording, summary_line
from hapsuit.commands.run import _status, summary
from hapsuit.robots.model import assets_dir, baxter_urdf_path, read_urdf
from hapsuit.sight import Eyes

SIDES = ("left", "right")
# The board whose clock the tracking samples are put on (the truth is on the simulation's time).
CLOCK_BOARD = "torso"


def scene_objects(path: Path) -> list[tuple[str, float, float, tuple[float, float]]]:
    """(name, x, y, (target x, y)) of each object of a scene file (assets/scenes/*.toml)."""
    with open(path, "rb") as f:
        scene = tomllib.load(f)["scene"]
    return [(o["name"], o["x_m"], o["y_m"], (o["target_x_m"], o["target_y_m"])) for o in scene["objects"]]


def demo_pipeline(key: bytes, seed: int, clock_scale: float, scene: Path, method: str = "hapsuit") -> "_core.LivePipeline":
    """The live pipeline as the demo builds it, for the simulated operator of `seed` (also what
    the fault matrix, ``hapsuit.fault_matrix``, runs its cells against)."""
    return _core.LivePipeline(read_urdf(baxter_urdf_path()), key, port=0, clock_scale=clock_scale,
                              objects=scene_objects(scene), lengths_m=_core.sim_suit_subject_lengths(seed),
                              method=method, host="127.0.0.1")


def tracking_sample(s: dict) -> dict | None:
    """The pipeline's wrist and finger estimates at its newest tick, with every board's clock at
    that tick, from a snapshot: None while it holds (no fresh estimate then)."""
    if s["hold"] is not None or s["calibration"]["stage"] != "done":
        return None
    return {"tick_t_us": s["tick_t_us"],
            "board_us": {b["id"]: b["board_us_at_tick"] for b in s["boards"] if b["board_us_at_tick"] is not None},
            "wrist_m": {side: s["arms"][side]["wrist_torso_m"] for side in SIDES},
            "x_f_m": {side: s["arms"][side]["pinch_x_f_m"] for side in SIDES}}


def read_truth(path: Path) -> dict[str, np.ndarray]:
    """The columns of the simulated suit's truth CSV (spec/sim-suit.md) as float arrays (the phase
    column left out)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    if not body:
        raise ValueError(f"{path}: no rows")
    cols = {}
    for i, name in enumerate(header):
        if name != "phase":
            try:
                cols[name] = np.array([float(r[i]) for r in body])
            except (ValueError, IndexError) as e:
                raise ValueError(f"{path}: column {name}: {e}") from None
    return cols


def _stats_mm(err_m: np.ndarray) -> dict:
    """The core's error summary (``_core.error_stats``, as ``hapsuit eval arms`` gives it) in mm."""
    s = _core.error_stats((np.asarray(err_m, dtype=float) * 1e3).tolist())
    if s is None:
        return {"samples": 0}
    return {"samples": s["samples"], "median_mm": s["median"], "p95_mm": s["p95"], "max_mm": s["max"], "rms_mm": s["rms"]}


def tracking_error(samples: list[dict], truth: dict[str, np.ndarray], report: dict) -> dict:
    """Per side: the wrist centre (shoulder-relative, torso axes) and the finger distance estimated
    by the pipeline against the truth at the same instants. A sample's simulation time comes from
    the clock board's time at its tick, through the simulated boards' clock model
    (``_core.sim_board_time_us``, with the board's offset and drift from the suit's report)."""
    board = next((b for b in report["boards"] if b["name"] == CLOCK_BOARD), None)
    if board is None:
        raise ValueError(f"the suit's report has no board {CLOCK_BOARD!r}")
    usable = [s for s in samples if board["board_id"] in s["board_us"]]
    t_us = np.array(_core.sim_board_time_us([float(s["board_us"][board["board_id"]]) for s in usable],
                                            board["clock_offset_us"], board["clock_drift_ppm"]))
    out = {}
    for side in SIDES:
        wrist = [(i, s["wrist_m"][side]) for i, s in enumerate(usable) if s["wrist_m"][side] is not None]
        idx = np.array([i for i, _ in wrist], dtype=int)
        est = np.array([w for _, w in wrist]).reshape(-1, 3)
        true = np.stack([np.interp(t_us[idx], truth["t_us"], truth[f"{side}_w{a}_m"]) for a in "xyz"], axis=1) if idx.size else est
        fingers = [(i, s["x_f_m"][side]) for i, s in enumerate(usable) if s["x_f_m"][side] is not None]
        fidx = np.array([i for i, _ in fingers], dtype=int)
        x_f = np.array([x for _, x in fingers])
        x_f_true = np.interp(t_us[fidx], truth["t_us"], truth[f"{side}_x_f_m"]) if fidx.size else x_f
        out[side] = {"wrist": _stats_mm(np.linalg.norm(est - true, axis=1)), "finger": _stats_mm(np.abs(x_f - x_f_true))}
    return out


def print_tracking(tracking: dict, console: Console) -> None:
    table = Table(title="tracking error against the simulation's truth [mm]")
    for col in ("arm", "what", "samples", "median", "p95", "max"):
        table.add_column(col, justify="right")
    for side, parts in tracking.items():
        for what, st in parts.items():
            cells = [f"{st[k]:.1f}" for k in ("median_mm", "p95_mm", "max_mm")] if st["samples"] else ["-"] * 3
            table.add_row(side, "wrist centre" if what == "wrist" else "finger distance", str(st["samples"]), *cells)
    console.print(table)


def why_not_placed(o: dict, final: dict, report: dict) -> str | None:
    """Why object ``o`` of the final snapshot was not placed (None if it was): the calibration, the
    operator, the grasp, the carry or the put-down."""
    if o.get("success"):
        return None
    cal = final["calibration"]
    if cal["stage"] != "done":
        return f"the calibration never completed ({cal['stage']}: {cal['message'] or 'no message'})"
    if report.get("task_start_s") is None:
        return "the operator never started its task (no clutch prompt reached it)"
    moved_cm = 100 * o.get("moved_m", 0.0)
    if o.get("held_by"):
        return f"still held by the {o['held_by']} gripper at the end (moved {moved_cm:.0f} cm)"
    if moved_cm < 5:
        return f"never grasped (moved {moved_cm:.1f} cm)"
    if moved_cm < 50:
        return f"dropped or let go early: moved only {moved_cm:.0f} cm of the 50 cm asked"
    if not report.get("task_done"):
        return "the operator did not finish its task before the suit stopped"
    return f"put down {100 * o['placement_error_m']:.1f} cm from its target (5 cm allowed)"


def run(args) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    key = os.urandom(32)
    key_file = out / "demo.key"
    key_file.write_text(key.hex() + "\n")
    key_file.chmod(0o600)
    scene = assets_dir() / "scenes" / "pick_place.toml"
    truth_path = out / "truth.csv"
    pipe = demo_pipeline(key, args.seed, args.clock_scale, scene, args.method)
    recording = out / "demo.mcap"
    pipe.record(recording)
    pipe.start(None)
    suit_cmd = [sys.executable, "-m", "hapsuit.cli", "sim-suit", "--key", str(key_file), "--port", str(pipe.port),
                "--seed", str(args.seed), "--clock-scale", str(args.clock_scale), "--scene", str(scene),
                "--truth", str(truth_path), "--loss", str(args.loss), "--see-stdin"]
    console.print(f"simulated suit → UDP 127.0.0.1:{pipe.port} → live pipeline → simulated Baxter "
                  f"(clock ×{args.clock_scale}, seed {args.seed}, loss {100 * args.loss:.0f} %)")
    suit = subprocess.Popen(suit_cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    # The operator watches the robot (spec/sim-suit.md, "Sight").
    eyes = Eyes(suit)
    samples: dict[int, dict] = {}
    grip_n = {side: 0.0 for side in SIDES}
    pinch_n = {side: 0.0 for side in SIDES}
    try:
        with Progress(console=console, transient=True) as bar:
            task = bar.add_task("starting", total=None)
            t0 = pipe.now_s
            while suit.poll() is None:
                s = pipe.snapshot()
                eyes.look(s)
                sample = tracking_sample(s)
                if sample is not None:
                    samples[sample["tick_t_us"]] = sample
                for side in SIDES:
                    grip_n[side] = max(grip_n[side], s["arms"][side].get("gripper_force_n", 0.0))
                    pinch_n[side] = max(pinch_n[side], abs(s["arms"][side]["pinch_force_n"]))
                placed = sum(1 for o in s["objects"] if o.get("success"))
                bar.update(task, description=f"{s['t_s'] - t0:5.1f} s: {_status(s)}; {placed}/{len(s['objects'])} placed")
                time.sleep(0.02)
        time.sleep(0.5)  # the last packets and the arm settling
    finally:
        if suit.poll() is None:
            suit.terminate()
        pipe.stop()
    if suit.returncode != 0:
        console.print(f"[red]the simulated suit failed ({suit.returncode}):[/red] {suit.stderr.read()}")
        return 1
    final = pipe.snapshot()
    summary(final, console)
    report = json.loads(truth_path.with_suffix(".json").read_text())
    tracking = tracking_error(list(samples.values()), read_truth(truth_path), report)
    print_tracking(tracking, console)
    console.print("largest grip force: " + ", ".join(f"{side} gripper {grip_n[side]:.2f} N, pinch device {pinch_n[side]:.2f} N"
                                                      for side in SIDES))
    recorded = pipe.recording or recording
    console.print(f"recording: {recorded}  (open in Foxglove); truth: {truth_path}")
    placed = [o for o in final["objects"] if o.get("success")]
    console.print(f"pick-and-place: {len(placed)} of {len(final['objects'])} objects placed")
    # How the pinch devices felt (hapsuit eval haptics, on the recording's contact truth).
    haptics = evaluate_recording(Path(recorded))
    for side, m in haptics.items():
        console.print("haptics, " + summary_line(side, m))
    failures = {o["name"]: why for o in final["objects"] if (why := why_not_placed(o, final, report))}
    for name, why in failures.items():
        console.print(f"[red]{name} not placed:[/red] {why}")
    if args.json:
        write_json_atomic(Path(args.json), {
            "calibration": final["calibration"], "boards": final["boards"], "latency_us": final["latency_us"],
            "hold_ticks": final["hold_ticks"], "ticks": final["ticks"], "tracking": tracking,
            "grip_force_max_n": grip_n, "pinch_force_max_n": pinch_n, "objects": final["objects"],
            "recording": str(recorded), "truth": str(truth_path), "suit": report, "haptics": haptics,
            "not_placed": failures})
    return 0 if len(placed) == len(final["objects"]) else 1


def register(subparsers) -> None:
    p = subparsers.add_parser("demo", help="the whole chain on the simulated suit and robot (what `make demo` runs)")
    p.add_argument("--out", default="out/demo", help="folder for the recording, truth and key (default out/demo)")
    p.add_argument("--seed", type=int, default=1,
                   help="the simulated operator: body, mountings, reaction, speed, precision (default 1)")
    p.add_argument("--clock-scale", type=float, default=1.5,
                   help="run the simulated world this many times faster than real time (default 1.5: about "
                        "a minute and a half)")
    p.add_argument("--loss", type=float, default=0.02, help="datagram loss of the simulated WiFi (default 0.02)")
    p.add_argument("--method", choices=["hapsuit", "paper"], default="hapsuit", help="orientation method")
    p.add_argument("--json", metavar="FILE", default=None, help="also write the summary as JSON here")
    p.set_defaults(func=run)
