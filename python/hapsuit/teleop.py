"""Offline teleoperation of a robot from a session: the operator's arm poses through the
end-effector mapping, CLIK and the dual-arm safety filter to the robot at 100 Hz, and the pinch
devices' 1 kHz haptic loop between the operator's fingers and the grippers.

Every algorithm is the Rust core's, and the robot's tick is the live pipeline's own step
(``_core.Teleop``, hapsuit-runtime's ``pipeline::teleop``); this module only sequences them over
time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hapsuit import _core
from hapsuit.robots.model import baxter_urdf_path, read_urdf
from hapsuit.robots.sim import SimRobot
from hapsuit.processed_session import ProcessedSession

ROBOT_RATE_HZ = 100.0
HAPTIC_TICKS_PER_ROBOT_TICK = 10  # 1 kHz
# The damped CLIK's null-space pull toward mid-range, per iteration. Stronger than the core's
# default: an operator's long session drifts the arm's self-motion toward joint limits, where the
# solver otherwise makes detours (on a simulated circle session, right arm: 202 mm RMS at 0.05,
# 42 mm at 0.5).
TELEOP_POSTURE_GAIN = 0.5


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
    dt = 1.0 / ROBOT_RATE_HZ
    ticks_us = np.arange(t0, t1 + 1, int(round(dt * 1e6)), dtype=np.int64)
    if len(ticks_us) < 2:
        raise ValueError(f"{session.folder}: arms.csv covers too short a time to teleoperate ({t0}..{t1} µs)")

    # Wrist and joint angles at the robot's ticks (angles unwrapped before interpolation).
    wrist = {s: _interp_q(ticks_us, session.arms[s].t_us, session.arms[s].wrist_m) for s in sides}
    q_h = {s: _interp_q(ticks_us, session.arms[s].t_us, np.unwrap(session.arms[s].q_rad, axis=0)) for s in sides}
    pinch = {s: np.interp(ticks_us, *session.pinch[s]) for s in sides if s in session.pinch}

    lengths = (subj.upperarm_length_m, subj.forearm_length_m, subj.hand_length_m)
    # The live pipeline's teleoperation step (mapping, CLIK, dual-arm safety), one tick at a time.
    teleop = _core.Teleop(read_urdf(baxter_urdf_path()), *lengths, robot.table_z_m, dt, method=method,
                          posture_gain=TELEOP_POSTURE_GAIN, scale=scale)
    stations = {s: _core.PinchStation(k_h_n_per_m=haptics.k_h_n_per_m, b_h_n_s_per_m=haptics.b_h_n_s_per_m,
                                      f_max_n=haptics.f_max_n, ramp_time_s=haptics.ramp_time_s,
                                      x_f0_m=float(pinch[s][0])) for s in pinch}
    logs = {s: ArmLog() for s in sides}

    for k, t_us in enumerate(ticks_us):
        hands = {s: _core.hand_pose_shoulder_torso(*lengths, wrist[s][k].tolist(), q_h[s][k].tolist()) for s in sides}
        if k == 0:
            state = robot.read_state()
            for s in sides:
                teleop.engage(s, hands[s], state.arms[s].q_rad)
        teleop.tick(hands.get("left"), hands.get("right"), dt)
        for s in sides:
            logs[s].t_s.append((t_us - t0) * 1e-6)
            logs[s].target_m.append(teleop.target(s)[:3, 3].copy())
            robot.command_joints(s, teleop.q_cmd(s))
        for s, station in stations.items():
            station.intent_m = float(pinch[s][k])
            state = robot.read_state().arms[s]
            out = station.run(HAPTIC_TICKS_PER_ROBOT_TICK, state.gripper_opening_m, robot.gripper_rate_m_s(s))
            robot.command_gripper(s, out["gripper_reference_m"])
            logs[s].finger_force_n.append(out["force_n"])
        robot.advance(dt)
        state = robot.read_state()
        for s in sides:
            logs[s].tip_m.append(robot.fingertip_pose(s)[:3, 3].copy())
            logs[s].grip_force_n.append(state.arms[s].gripper_force_n)
        if progress:
            progress(k + 1, len(ticks_us))
    # The session's data has stopped: the arms hold where they are.
    robot.hold()
    for s, log in logs.items():
        c = teleop.counters(s)
        log.limit_hits, log.bounded, log.rate_limited = c["limits_hit"], c["bounded"], c["rate_limited"]
    return TeleopResult(method, logs, teleop.safety_shortened, robot.clamped_commands, robot.objects())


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
