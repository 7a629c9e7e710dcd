"""Orientation speed: ns per sample of hapsuit's batch and online paths against vqf (its C++ batch
and its online update) and imufusion (x-io Fusion's C, online), on the same BROAD samples in one
run, medians of repeated runs, ratios printed. Also reads criterion's estimates of the Rust-only
benchmarks (bench/rust/benches/attitude.rs) if they were just run. Times are the thread's CPU
time (``time.thread_time_ns``, criterion's too): on a machine shared with other jobs, time spent
descheduled is not counted, so every row and ratio is a quiet machine's (within what other jobs
cost through shared caches and cores). The machine's load is printed with them.

    .venv/bin/python bench/orientation.py [--trial NAME] [--repeat N]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import time
from pathlib import Path

import numpy as np

import hapsuit
from hapsuit import broad

ROOT = Path(__file__).resolve().parent.parent
CRITERION_SAMPLES = 17_142  # SAMPLES in bench/rust/benches/attitude.rs
SENSORS = 7  # SENSORS there
GOALS = "goals: attitude filter ≤ 60 ns/update; 7 in SIMD lanes ≤ 15 ns per sensor update; estimate_orientation ≥ 6× faster than vqf's batch (issue 18); online update from Python < 1 µs"


def interleaved_medians(runs: dict[str, tuple], repeat: int) -> dict[str, float]:
    """{label: (run, samples)} -> {label: median ns per sample}. The runs take turns within each
    repeat, so a machine whose load changes slows every filter alike and the ratios hold."""
    times: dict[str, list[float]] = {label: [] for label in runs}
    for _ in range(repeat):
        for label, (run, n) in runs.items():
            t0 = time.thread_time_ns()
            run()
            times[label].append((time.thread_time_ns() - t0) / n)
    return {label: statistics.median(t) for label, t in times.items()}


def criterion_ns(name: str, updates_per_sample: int = 1) -> float | None:
    f = ROOT / "target" / "criterion" / "orientation" / name / "new" / "estimates.json"
    if not f.exists():
        return None
    return json.loads(f.read_text())["median"]["point_estimate"] / (CRITERION_SAMPLES * updates_per_sample)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trial", default="06_undisturbed_fast_rotation_A")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--online-samples", type=int, default=20_000)
    args = ap.parse_args()

    trial = broad.load_trial(broad.default_data_dir() / f"{args.trial}.mat")
    gyr, acc, mag, rate = trial.gyr_rad_s, trial.acc_m_s2, trial.mag_ut, trial.rate_hz
    n = len(gyr)
    m = min(args.online_samples, n)
    runs: dict[str, tuple] = {}

    for method in hapsuit.METHODS:
        runs[f"hapsuit {method}: estimate_orientation (batch)"] = (
            lambda method=method: hapsuit.estimate_orientation(gyr, acc, mag, rate, method=method), n)
    g_l, a_l, m_l = gyr[:m].tolist(), acc[:m].tolist(), mag[:m].tolist()

    def online_hapsuit():
        f = hapsuit.OrientationFilter(method="paper", rate_hz=rate)
        update = f.update
        for i in range(m):
            update(g_l[i], a_l[i], m_l[i])

    runs["hapsuit paper: OrientationFilter.update (online, Python lists)"] = (online_hapsuit, m)

    have_vqf = importlib.util.find_spec("vqf") is not None
    if have_vqf:
        from vqf import VQF

        runs["vqf: VQF.updateBatch (C++ batch)"] = (lambda: VQF(1.0 / rate).updateBatch(gyr, acc, mag), n)
        g_c, a_c, m_c = (np.ascontiguousarray(x[:m]) for x in (gyr, acc, mag))

        def online_vqf():
            v = VQF(1.0 / rate)
            for i in range(m):
                v.update(g_c[i], a_c[i], m_c[i])

        runs["vqf: VQF.update (online, numpy rows)"] = (online_vqf, m)
    have_fusion = importlib.util.find_spec("imufusion") is not None
    if have_fusion:
        import imufusion

        g_deg = np.ascontiguousarray(np.degrees(gyr[:m]))
        a_g = np.ascontiguousarray(acc[:m] / 9.80665)
        m_f = np.ascontiguousarray(mag[:m])

        def online_fusion():
            ahrs = imufusion.Ahrs()
            ahrs.set_sample_period(1.0 / rate)
            for i in range(m):
                ahrs.update(g_deg[i], a_g[i], m_f[i])

        runs["imufusion: Ahrs.update (online, numpy rows)"] = (online_fusion, m)
    rows = interleaved_medians(runs, args.repeat)

    for label, name, per in (("Rust: paper attitude filter alone (criterion)", "paper_attitude_filter", 1),
                             ("Rust: paper attitude filter, 7 sensors side by side, per update (criterion)",
                              "paper_attitude_filter_7_sensors", SENSORS),
                             ("Rust: paper attitude filter, 7 sensors in SIMD lanes (PaperLanes), per update (criterion)",
                              "paper_attitude_filter_7_lanes", SENSORS),
                             ("Rust: hard-iron calibration alone (criterion)", "hard_iron_calibration", 1),
                             ("Rust: paper method batch (criterion)", "paper_method_batch", 1)):
        ns = criterion_ns(name, per)
        if ns is not None:
            rows[label] = ns

    print(f"BROAD {trial.name}: {n} samples at {rate:.1f} Hz; online paths on the first {m}; "
          f"median of {args.repeat} interleaved runs (criterion's: its own run, just before); "
          f"thread CPU time; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    width = max(len(k) for k in rows)
    for label, ns in rows.items():
        print(f"  {label:<{width}}  {ns:9.1f} ns/sample")
    print(GOALS)
    ours_batch = rows["hapsuit paper: estimate_orientation (batch)"]
    ours_online = rows["hapsuit paper: OrientationFilter.update (online, Python lists)"]
    if have_vqf:
        print(f"  ratio vqf batch / hapsuit paper batch:           {rows['vqf: VQF.updateBatch (C++ batch)'] / ours_batch:6.2f}×  (goal ≥ 6)")
        print(f"  ratio vqf online / hapsuit paper online:         {rows['vqf: VQF.update (online, numpy rows)'] / ours_online:6.2f}×")
    if have_fusion:
        print(f"  ratio imufusion online / hapsuit paper online:   {rows['imufusion: Ahrs.update (online, numpy rows)'] / ours_online:6.2f}×")
    print(f"  hapsuit paper online update from Python:         {ours_online:6.0f} ns  (goal < 1000)")
    att = rows.get("Rust: paper attitude filter alone (criterion)")
    if att is not None:
        print(f"  paper attitude filter alone:                     {att:6.1f} ns  (goal ≤ 60)")
    side = rows.get("Rust: paper attitude filter, 7 sensors side by side, per update (criterion)")
    if side is not None:
        print(f"  paper attitude filter, 7 side by side, per update: {side:5.1f} ns")
    lanes = rows.get("Rust: paper attitude filter, 7 sensors in SIMD lanes (PaperLanes), per update (criterion)")
    if lanes is not None:
        print(f"  paper attitude filter, 7 in SIMD lanes, per update: {lanes:5.1f} ns  (goal ≤ 15)")
        if side is not None:
            print(f"  ratio 7 scalar filters / 7 SIMD lanes:            {side / lanes:6.2f}×")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
