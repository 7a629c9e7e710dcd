"""The ROS side of the Baxter back end: a child process under /usr/bin/python3 (one rospy node).

Started and supervised by ``hapsuit.robots.baxter.BaxterBackend``, never by hand::

    python3 -m hapsuit_ros.baxter_side --fd N --config JSON

It receives targets over the channel (``joints``, ``gripper``, ``hold``, ``enable``, ``estop``,
``release_estop``) and sends back ``state`` (on every /robot/joint_states, or every tick while the robot is silent),
``status`` (on change) and ``error`` frames. Its loop, at
``rate_hz`` (100 Hz by default), does for each engaged arm (one that has been commanded):
- take the newest target, or hold the measured joints when the target is older than
  ``stale_after_s`` or a hold was asked (the hold point is latched once, where the arm is);
- clamp it to the URDF's position limits, move the sent command towards it by at most the URDF's
  velocity limit × the tick, and publish it as a position-mode JointCommand;
- send the gripper ``go`` positions (at most every ``gripper_period_s``), never while holding;
  when a holding force was commanded and it changed by more than ``FORCE_DEADBAND_PCT``, a
  ``configure`` of the moving and holding force (``topics.gripper_force_args``) and the ``go``
  again after it.
It enables the robot (``/robot/set_super_enable`` until ``/robot/state`` says so) at the start and
when the robot comes back after falling silent, but not after someone else disabled it. ``estop``
publishes ``/robot/set_super_stop`` at once (from the channel's thread, not at the next tick) and
from then on no JointCommand and no gripper command until ``release_estop`` (which resets that
stop, ``/robot/set_super_reset``, and enables again) or ``enable``; it sets the
speed ratio and command timeout (latched topics, so a restarted robot gets them again) and
calibrates each gripper. When the robot falls silent it stops commanding, and when it returns the
hold point is taken afresh from where it is. When this process ends the robot's own command
timeout makes the arms hold position.
"""

from __future__ import annotations

import json
import sys
import threading
import time

import rospy
from baxter_core_msgs import msg as bmsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Empty, Float64

from . import node, topics
from .limits import parse_limits

CALIBRATE_RETRY_S = 1.0
ENABLE_RETRY_S = 0.2
CATCH_UP_PERIODS = 5  # a loop later than this many ticks restarts its schedule instead
FORCE_DEADBAND_PCT = 1.0  # a holding force is configured again when it changed by more [% of max]


class Arm:
    """One arm's command state in the loop."""

    def __init__(self, side: str, limits: dict):
        self.side = side
        self.names = topics.joint_names(side)
        self.limits = parse_limits(limits, self.names)
        self.target: list[float] | None = None
        self.t_target = -1e9
        self.hold_requested = False
        self.holding = True
        self.engaged = False
        self.sent: list[float] | None = None  # the last published command
        self.gripper_pct: float | None = None
        self.gripper_sent_pct: float | None = None
        self.gripper_force_pct: float | None = None  # None: the gripper's force settings left alone
        self.gripper_force_sent_pct: float | None = None
        self.t_gripper_sent = -1e9
        self.t_calibrate_sent = -1e9


class BaxterSide:
    def __init__(self, parent: node.Parent, cfg: dict):
        self.parent, self.cfg = parent, cfg
        self.rate_hz = float(cfg["rate_hz"])
        sides = cfg["sides"]
        self.lock = threading.Lock()
        self.arms = {s: Arm(s, cfg["limits"]) for s in sides}
        self.joints: dict[str, tuple[float, float, float]] = {}
        self.t_joints = -1e9
        self.robot = None  # the newest AssemblyState
        self.t_robot = -1e9
        self.grippers: dict[str, object] = {}
        self.t_grippers: dict[str, float] = {}
        self.endpoints: dict[str, object] = {}
        self.want_enabled = bool(cfg.get("enable", True))
        # Our e-stop: no command is published while it is on; `reset_requested`: reset that stop
        # at the next tick (a release). `publish_lock` orders the stop against the loop's commands.
        self.estopped = False
        self.reset_requested = False
        self.publish_lock = threading.Lock()
        self.t_enable_sent = -1e9
        self.t_enable_started: float | None = None
        self.not_enabled_reported = False
        self.status: dict = {}
        self.published = {s: 0 for s in sides}
        self.overruns = 0
        self.sequence = 0
        self._connect(sides)

    # --- ROS wiring -------------------------------------------------------------------------
    def _connect(self, sides) -> None:
        nd = True
        rospy.Subscriber(topics.JOINT_STATES, JointState, self._on_joints, queue_size=1, tcp_nodelay=nd)
        rospy.Subscriber(topics.ROBOT_STATE, bmsg.AssemblyState, self._on_robot, queue_size=1)
        self.pub_enable = rospy.Publisher(topics.SET_SUPER_ENABLE, Bool, queue_size=1)
        self.pub_stop = rospy.Publisher(topics.SET_SUPER_STOP, Empty, queue_size=1)
        self.pub_reset = rospy.Publisher(topics.SET_SUPER_RESET, Empty, queue_size=1)
        self.pub_cmd, self.pub_grip = {}, {}
        for s in sides:
            self.pub_cmd[s] = rospy.Publisher(topics.joint_command(s), bmsg.JointCommand,
                                              queue_size=1, tcp_nodelay=nd)
            rospy.Publisher(topics.speed_ratio(s), Float64, queue_size=1, latch=True).publish(
                Float64(float(self.cfg["speed_ratio"])))
            rospy.Publisher(topics.command_timeout(s), Float64, queue_size=1, latch=True).publish(
                Float64(float(self.cfg["command_timeout_s"])))
            if self.cfg.get("grippers", True):
                self.pub_grip[s] = rospy.Publisher(topics.gripper_command(s), bmsg.EndEffectorCommand,
                                                   queue_size=10)
                rospy.Subscriber(topics.gripper_state(s), bmsg.EndEffectorState,
                                 lambda m, s=s: self._on_gripper(s, m), queue_size=1, tcp_nodelay=nd)
            rospy.Subscriber(topics.endpoint_state(s), bmsg.EndpointState,
                             lambda m, s=s: self._on_endpoint(s, m), queue_size=1, tcp_nodelay=nd)

    def _on_joints(self, msg) -> None:
        n = len(msg.name)
        vel = msg.velocity if len(msg.velocity) == n else [0.0] * n
        eff = msg.effort if len(msg.effort) == n else [0.0] * n
        with self.lock:
            self.joints.update({name: (p, v, e) for name, p, v, e in zip(msg.name, msg.position, vel, eff)})
            self.t_joints = time.monotonic()
            frame = self._state_frame(self.t_joints, True)
        self.parent.send(frame)  # at once, not at the next tick: one tick less of latency

    def _on_robot(self, msg) -> None:
        with self.lock:
            was = self.robot
            now = time.monotonic()
            live = now - self.t_robot <= float(self.cfg["robot_silent_s"])
            if live and was is not None and was.enabled and not msg.enabled and self.want_enabled:
                # disabled by its e-stop or by another client: respect that until enable()
                self.want_enabled = False
                self.parent.error("disabled", "the robot was disabled (e-stop or another client); "
                                  "hapsuit holds and will not enable it again until enable()")
            self.robot, self.t_robot = msg, now

    def _on_gripper(self, side: str, msg) -> None:
        with self.lock:
            self.grippers[side], self.t_grippers[side] = msg, time.monotonic()

    def _on_endpoint(self, side: str, msg) -> None:
        with self.lock:
            self.endpoints[side] = msg

    # --- frames from the parent -------------------------------------------------------------
    def on_frame(self, frame: dict) -> None:
        kind = frame["type"]
        if kind == "estop":
            self._estop()
            return
        with self.lock:
            arm = self.arms.get(frame.get("side"))
            if kind == "joints" and arm is not None:
                arm.target = [float(x) for x in frame["q_rad"]]
                arm.t_target, arm.hold_requested, arm.engaged = time.monotonic(), False, True
            elif kind == "gripper" and arm is not None:
                arm.gripper_pct = min(max(float(frame["position_pct"]), 0.0), 100.0)
                if frame.get("force_pct") is not None:
                    arm.gripper_force_pct = min(max(float(frame["force_pct"]), 0.0), 100.0)
            elif kind == "hold":
                for a in self.arms.values() if arm is None else [arm]:
                    a.hold_requested, a.engaged = True, True
            elif kind in ("enable", "release_estop"):
                self.want_enabled = kind == "release_estop" or bool(frame.get("on", True))
                self.reset_requested = kind == "release_estop" and self.estopped
                self.estopped = False
                self.t_enable_started, self.not_enabled_reported = None, False

    def _estop(self) -> None:
        """The robot's own stop, now: commands cease (the loop checks `estopped` under
        `publish_lock` before it publishes), then /robot/set_super_stop."""
        with self.lock:
            self.estopped, self.want_enabled, self.reset_requested = True, False, False
            for a in self.arms.values():
                a.hold_requested, a.engaged, a.holding = True, True, True
        with self.publish_lock:
            self.pub_stop.publish(Empty())

    # --- the loop ---------------------------------------------------------------------------
    def _measured(self, arm: Arm) -> list[float] | None:
        try:
            return [self.joints[n][0] for n in arm.names]
        except KeyError:
            return None

    def _arm_command(self, arm: Arm, now: float, robot_live: bool) -> list[float] | None:
        """The command to publish for one arm this tick, or None to publish nothing."""
        q = self._measured(arm)
        if self.estopped:
            arm.sent = None  # after the release, the hold point is taken afresh where it is
            return None
        if not arm.engaged or q is None:
            return None
        if not robot_live:
            arm.sent = None  # re-latched from the measured joints when the robot is back
            return None
        fresh = now - arm.t_target <= float(self.cfg["stale_after_s"])
        want_hold = arm.hold_requested or arm.target is None or not fresh
        if arm.sent is None or (want_hold and not arm.holding):
            arm.sent = list(q)  # hold where the arm is, not where the last command pointed
        arm.holding = want_hold
        goal = arm.sent if want_hold else arm.target
        dt_s = 1.0 / self.rate_hz
        arm.sent = [lim.step_towards(q_i, g_i, dt_s) for lim, q_i, g_i in zip(arm.limits, arm.sent, goal)]
        return list(arm.sent)

    def _gripper_commands(self, arm: Arm, now: float) -> list[tuple]:
        """The gripper commands to publish this tick, in order: (id, command, args) each."""
        state = self.grippers.get(arm.side)
        if state is None or arm.side not in self.pub_grip:
            return []
        if self.pub_grip[arm.side].get_num_connections() == 0:
            return []  # a message published before the robot has connected would be lost
        if state.calibrated != 1:
            if now - arm.t_calibrate_sent > CALIBRATE_RETRY_S:
                arm.t_calibrate_sent = now
                return [(state.id, "calibrate", "")]
            return []
        if arm.holding or arm.gripper_pct is None or self.estopped:
            return []  # the gripper command stops while the arm holds: it keeps its grip
        if now - arm.t_gripper_sent < float(self.cfg["gripper_period_s"]):
            return []
        out = []
        force = arm.gripper_force_pct
        if force is not None and (arm.gripper_force_sent_pct is None
                                  or abs(force - arm.gripper_force_sent_pct) > FORCE_DEADBAND_PCT):
            arm.gripper_force_sent_pct = force
            out.append((state.id, "configure", json.dumps(topics.gripper_force_args(force))))
        # after a new force the go again (the holding force is what a move ends with), as well
        # as for a new position
        if out or arm.gripper_sent_pct is None or abs(arm.gripper_pct - arm.gripper_sent_pct) > 0.05:
            arm.gripper_sent_pct = arm.gripper_pct
            out.append((state.id, "go", json.dumps({"position": round(arm.gripper_pct, 2)})))
        if out:
            arm.t_gripper_sent = now
        return out

    def _enable_action(self, now: float):
        """What to publish to keep the robot in the wanted state: 'reset' (our stop released),
        'enable', or None."""
        if self.reset_requested:
            self.reset_requested = False
            return "reset"
        robot = self.robot
        if not self.want_enabled or robot is None or robot.enabled:
            self.t_enable_started = None
            return None
        if self.t_enable_started is None:
            self.t_enable_started = now
        if (now - self.t_enable_started > float(self.cfg["enable_timeout_s"])
                and not self.not_enabled_reported):
            self.not_enabled_reported = True
            why = (f"stopped (e-stop button state {robot.estop_button}, source {robot.estop_source}):"
                   f" release the e-stop, then enable again") if robot.stopped else (
                   "in error: see the robot's own log" if robot.error else
                   "not answering /robot/set_super_enable")
            self.parent.error("not_enabled", f"the robot is not enabled after "
                              f"{self.cfg['enable_timeout_s']} s: it is {why}")
        if now - self.t_enable_sent >= ENABLE_RETRY_S:
            self.t_enable_sent = now
            return "enable"
        return None

    def _state_frame(self, now: float, robot_live: bool) -> dict:
        arms = {}
        for side, arm in self.arms.items():
            q = self._measured(arm)
            g = self.grippers.get(side)
            ep = self.endpoints.get(side)
            arms[side] = {
                "q_rad": q,
                "dq_rad_s": None if q is None else [self.joints[n][1] for n in arm.names],
                "effort_nm": None if q is None else [self.joints[n][2] for n in arm.names],
                "engaged": arm.engaged, "holding": arm.holding,
                "gripper": None if g is None else {
                    "position_pct": g.position, "force_pct": g.force, "calibrated": g.calibrated == 1,
                    "gripping": g.gripping == 1, "ready": g.ready == 1, "error": g.error == 1,
                    "age_s": now - self.t_grippers[side]},
                "endpoint": None if ep is None else {
                    "p_base_m": [ep.pose.position.x, ep.pose.position.y, ep.pose.position.z],
                    "q_base_wxyz": [ep.pose.orientation.w, ep.pose.orientation.x,
                                    ep.pose.orientation.y, ep.pose.orientation.z]},
            }
        r = self.robot
        return {"type": "state", "joints_age_s": now - self.t_joints, "robot_live": robot_live,
                "robot": None if r is None else {"enabled": r.enabled, "stopped": r.stopped,
                                                 "error": r.error, "ready": r.ready},
                "arms": arms, "published": dict(self.published), "overruns": self.overruns,
                # the robot has connected to each arm's JointCommand publisher: the handshake, MD5
                # sum included, passed (a mismatch fails it and is reported instead)
                "commands_linked": all(p.get_num_connections() > 0 for p in self.pub_cmd.values())}

    def _set_status(self, **status) -> None:
        if status != self.status:
            self.status = status
            self.parent.send({"type": "status", **status})

    def run(self) -> None:
        dt_s = 1.0 / self.rate_hz
        silent_s = float(self.cfg["robot_silent_s"])
        t_next = time.monotonic()
        while not rospy.is_shutdown():
            now = time.monotonic()
            with self.lock:
                robot_live = now - self.t_joints <= silent_s
                enable = self._enable_action(now)
                commands = {s: self._arm_command(a, now, robot_live) for s, a in self.arms.items()}
                grips = {s: self._gripper_commands(a, now) for s, a in self.arms.items()}
                frame = None if robot_live else self._state_frame(now, robot_live)
                enabled = bool(self.robot and self.robot.enabled)
            if enable == "enable":
                self.pub_enable.publish(Bool(True))
            elif enable == "reset":
                self.pub_reset.publish(Empty())
            with self.publish_lock:
                if self.estopped:  # stopped since they were computed: the stop came first
                    commands, grips = {}, {}
                for side, cmd in commands.items():
                    if cmd is not None:
                        self.pub_cmd[side].publish(bmsg.JointCommand(
                            mode=topics.POSITION_MODE, command=cmd, names=self.arms[side].names))
                        self.published[side] += 1
                for side, cmds in grips.items():
                    for g in cmds:
                        self.sequence += 1
                        self.pub_grip[side].publish(bmsg.EndEffectorCommand(
                            id=g[0], command=g[1], args=g[2], sender="hapsuit", sequence=self.sequence))
            if frame is not None:  # while the robot is silent, the loop reports that
                self.parent.send(frame)
            self._set_status(robot="silent" if not robot_live else
                             "enabled" if enabled else "disabled")
            t_next += dt_s
            delay = t_next - time.monotonic()
            if delay < 0:
                # late (a loaded machine): catch up on a short stall, so the robot still gets
                # rate_hz commands on average; after a long one, start the schedule afresh
                self.overruns += 1
                if -delay > CATCH_UP_PERIODS * dt_s:
                    t_next = time.monotonic()
            else:
                time.sleep(delay)


def main(argv: list[str] | None = None) -> int:
    return node.run_child(argv, "hapsuit_ros.baxter_side", "hapsuit_baxter", BaxterSide,
                          greeting={"type": "status", "robot": "connecting"})


if __name__ == "__main__":
    sys.exit(main())
