"""`hapsuit ros-bridge`: the suit's data on ROS 1 topics (topics and frames: hapsuit.ros.bridge).

The live pipeline publishes its snapshots through the same :class:`hapsuit.ros.bridge.RosBridge`
with ``hapsuit run --ros-bridge`` (``hapsuit.ros.live``); this command replays recorded data, to set up and check the ROS side
(rviz, rostopic, a recorder) without the suit. Today's source is a BROAD trial's raw IMU samples,
published as one sensor (``--sensor``) in real time (``--speed`` to scale), without an orientation
estimate (orientation_covariance[0] = -1).
"""

from __future__ import annotations

import time
from pathlib import Path

from rich.progress import Progress


def register(subparsers) -> None:
    p = subparsers.add_parser("ros-bridge", help="publish the suit's data on ROS 1 topics",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--broad", required=True, metavar="TRIAL",
                   help="a BROAD trial to replay: a .mat path or a name such as 01_undisturbed_slow_rotation_A")
    p.add_argument("--sensor", default="lfa", help="the sensor name to publish it as (default lfa)")
    p.add_argument("--speed", type=float, default=1.0, help="replay speed, 1 = real time")
    p.add_argument("--seconds", type=float, default=None, help="replay only the trial's first seconds")
    p.add_argument("--max-rate", type=float, default=100.0, help="at most this many snapshots/s [Hz]")
    p.add_argument("--master-uri", help="ROS_MASTER_URI (default: the environment's)")
    p.add_argument("--ros-ip", help="ROS_IP: this machine's address as the other nodes reach it")
    p.add_argument("--ns", default="/hapsuit", help="topic namespace (default /hapsuit)")
    p.set_defaults(func=run)


def _trial_path(name: str) -> Path:
    from hapsuit import broad

    path = Path(name)
    if path.suffix == ".mat":
        return path
    for candidate in broad.trial_paths():
        if candidate.stem == name:
            return candidate
    raise ValueError(f"no BROAD trial named {name!r} in {broad.default_data_dir()}")


def run(args) -> int:
    from hapsuit import broad
    from hapsuit.ros.bridge import ImuReading, RosBridge, SuitSnapshot

    if args.speed <= 0:
        raise SystemExit("ros-bridge: --speed must be > 0")
    trial = broad.load_trial(_trial_path(args.broad))
    n = len(trial.gyr_rad_s)
    if args.seconds is not None:
        n = min(n, int(args.seconds * trial.rate_hz))
    with RosBridge(master_uri=args.master_uri, ros_ip=args.ros_ip, ns=args.ns,
                   max_rate_hz=args.max_rate) as bridge, Progress() as progress:
        task = progress.add_task(f"{trial.name} -> {args.ns}/imu/{args.sensor}", total=n)
        t0 = time.monotonic()
        for i in range(n):
            t_s = i / trial.rate_hz
            time.sleep(max(0.0, t0 + t_s / args.speed - time.monotonic()))
            bridge.publish(SuitSnapshot(t_us=int(t_s * 1e6), imus={args.sensor: ImuReading(
                gyr_rad_s=trial.gyr_rad_s[i], acc_m_s2=trial.acc_m_s2[i], mag_ut=trial.mag_ut[i])}))
            if i % 100 == 0:
                progress.update(task, completed=i)
        progress.update(task, completed=n)
        for code, message in bridge.errors:
            print(f"ros-bridge: {code}: {message}")
    return 0 if not bridge.errors else 1
