"""Offline teleoperation of a robot from a session: the operator's arm poses through the
end-effector mapping, CLIK and the dual-arm safety filter to the robot at 100 Hz, and the pinch
devices' 1 kHz haptic loop between the operator's fingers and the grippers.

The ticks are the Rust core's (``_core.teleop_offline``: hapsuit-simsuit's ``offline::run``, each
tick the live pipeline's own teleoperation step, hapsuit-runtime's ``pipeline::teleop``); this
module resamples the session at the robot's ticks and plots what the run logged.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hapsuit import _core
from hapsuit.robots.model import baxter_urdf_path, read_urdf
from hapsuit.robots.sim import SimRobot
from hapsuit.processed_session import ProcessedSession

#: The coupling's defaults, the paper's gains (the core's ``CouplingGains::PAPER``) and ramp.
HAPTIC_DEFAULTS = dict(_core.HAPTIC_DEFAULTS)


@dataclass(frozen=True)
class HapticSettings:
    """Gains of the pinch devices' coupling (checked for passivity when the loop is built)."""

    k_h_n_per_m: float = HAPTIC_DEFAULTS["k_h_n_per_m"]
    b_h_n_s_per_m: float = HAPTIC_DEFAULTS["b_h_n_s_per_m"]
    f_max_n: float = HAPTIC_DEFAULTS["f_max_n"]
    ramp_time_s: float = HAPTIC_DEFAULTS["ramp_time_s"]


@dataclass
class ArmLog:
    t_s: list[float] = field(default_factory=list)
    target_m: list[np.ndarray] = field(default_factory=list)
    tip_m: list[np.ndarray] = field(default_factory=list)
    finger_force_n: list[float] = field(default_factory=list)
    grip_force_n: list[float] = field(default_factory=list)
    limit_hits: int = 0
    bounded: int = 0
    rate_limited: int = 0

    def tracking_error_m(self) -> np.ndarray:
        return np.linalg.norm(np.array(self.tip_m) - np.array(self.target_m), axis=1)


@dataclass
class TeleopResult:
    method: str
    arms: dict[str, ArmLog]
    safety_shortened: int
    clamped_commands: int
    objects: list[dict]


def _interp_q(t_us: np.ndarray, track_t: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(t_us, track_t, values[:, k]) for k in range(values.shape[1])], axis=1)


def run_teleop(session: ProcessedSession, robot: SimRobot, method: str = "damped",
               haptics: HapticSettings = HapticSettings(), scale: float | None = None,
               progress=None) -> TeleopResult:
    """Replays ``session`` on ``robot``. ``scale`` overrides the mapping's reach-matching scale
    (robot metres per operator metre). ``progress(done, total)`` is called as it goes. Gains that
    are not passive on the pinch device raise ValueError before anything moves."""
    subj = session.subject
    sides = [s for s in robot.sides() if s in session.arms]
    if not sides:
        raise ValueError(f"{session.folder}: arms.csv has no arm the robot has ({robot.sides()})")
    t0 = max(int(session.arms[s].t_us[0]) for s in sides)
    t1 = min(int(session.arms[s].t_us[-1]) for s in sides)
    if session.task_us:
        t0, t1 = max(t0, session.task_us[0]), min(t1, session.task_us[1])
    period_us = int(round(1e6 / _core.OFFLINE_TELEOP_RATE_HZ))
    ticks_us = np.arange(t0, t1 + 1, period_us, dtype=np.int64)
    if len(ticks_us) < 2:
        raise ValueError(f"{session.folder}: arms.csv covers too short a time to teleoperate ({t0}..{t1} µs)")

    # Wrist and joint angles at the robot's ticks (angles unwrapped before interpolation), and the
    # finger distance the operator intends where pinch.csv has the side.
    arms = {}
    for s in sides:
        track = session.arms[s]
        pinch = np.interp(ticks_us, *session.pinch[s]) if s in session.pinch else None
        arms[s] = (_interp_q(ticks_us, track.t_us, track.wrist_m),
                   _interp_q(ticks_us, track.t_us, np.unwrap(track.q_rad, axis=0)), pinch)
    run = _core.teleop_offline(robot.core, read_urdf(baxter_urdf_path()), subj.upperarm_length_m,
                               subj.forearm_length_m, subj.hand_length_m, arms, len(ticks_us),
                               haptics.k_h_n_per_m, haptics.b_h_n_s_per_m, haptics.f_max_n, haptics.ramp_time_s,
                               method=method, scale=scale, progress=progress)
    robot.clamped_commands += run["clamped_commands"]
    t_s = ((ticks_us - t0) * 1e-6).tolist()
    logs = {}
    for s, a in run["arms"].items():
        logs[s] = ArmLog(t_s=list(t_s), target_m=list(a["target_m"]), tip_m=list(a["tip_m"]),
                         finger_force_n=a["finger_force_n"].tolist(), grip_force_n=a["grip_force_n"].tolist(),
                         limit_hits=a["limit_hits"], bounded=a["bounded"], rate_limited=a["rate_limited"])
    return TeleopResult(method, logs, run["safety_shortened"], robot.clamped_commands, robot.objects())


def plot_tracking(result: TeleopResult, path) -> None:
    """The paper's Fig. 13: hand target and robot end effector (x, y, z) over time, per arm."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from pathlib import Path

    sides = list(result.arms)
    fig, axes = plt.subplots(3, len(sides), figsize=(6 * len(sides), 7), sharex=True, squeeze=False)
    for j, s in enumerate(sides):
        log = result.arms[s]
        t, target, tip = np.array(log.t_s), np.array(log.target_m), np.array(log.tip_m)
        for i, axis in enumerate("xyz"):
            ax = axes[i][j]
            ax.plot(t, target[:, i], label="hand target", color="tab:blue")
            ax.plot(t, tip[:, i], label="robot end effector", color="tab:red", linestyle="--")
            ax.set_ylabel(f"{axis} [m]")
            ax.grid(alpha=0.3)
        axes[0][j].set_title(f"{s} arm ({result.method} CLIK)")
        axes[-1][j].set_xlabel("time [s]")
    axes[0][0].legend(loc="best")
    fig.tight_layout()
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)
