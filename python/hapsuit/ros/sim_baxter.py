"""A simulated Baxter as a ROS 1 node, speaking exactly the real robot's topics and messages.

Runs under /usr/bin/python3 with the generated messages on PYTHONPATH (``make ros``)::

    python3 -m hapsuit_ros.sim_baxter --limits JSON --neutral-q-rad JSON --gripper JSON
        [--object-pct 40 --object-stiffness 200000]

What it models (enough to test a client against; the kinematics are not simulated, so it publishes
no endpoint state):
- ``/robot/state`` (AssemblyState, 20 Hz); ``/robot/set_super_enable`` (Bool) enables or disables,
  ``/robot/set_super_stop`` (Empty) stops (disabled until ``/robot/set_super_reset``);
- ``/robot/joint_states`` (JointState, every joint of the robot in the robot's alphabetical order,
  ``--rate`` Hz); each arm in position mode moves towards its JointCommand at
  speed_ratio × its velocity limit, within its position limits (both from the URDF, given as
  ``--limits``; the step is the core's, ``hapsuit.ros.limits``), and only when enabled; the arms
  start at Baxter's neutral pose, given by the main process as ``--neutral-q-rad`` (the core's
  ``BAXTER_NEUTRAL_Q_RAD``: this interpreter cannot load the core);
- the command timeout: an arm whose commands stop for longer than its
  ``joint_command_timeout`` (default 0.2 s) holds where it is;
- the electric grippers: ``calibrate`` (takes 0.2 s), then ``go`` {"position": 0..100} moves the
  fingers; ``configure`` {"holding_force": 0..100, ...} sets the force they squeeze with (100 %
  until configured); with ``--object-pct P --object-stiffness K`` an object P % of the stroke wide
  and K N/m stiff stands between the fingers (EndEffectorState, ``--rate`` Hz). The gripper is the
  simulated Baxter's own (``hapsuit_sim::gripper::SimGripper``: its drive's speed, the squeeze
  that stalls at the holding force, the motor's force estimate in 1 % steps) behind the % interface
  (``hapsuit_sim::gripper_percent::PercentGripper``), its constants given by the main process as
  ``--gripper`` (the core's ``SIM_GRIPPER_PARAMS``); ``hapsuit.ros.gripper_percent`` is its stdlib
  copy (this interpreter cannot load the core), tied to it by the shared vectors
  ``spec/vectors/gripper_percent_step.json``.
With ``--world SCENE.toml`` the arms, grippers and objects are instead the core's simulated Baxter
(``hapsuit.robots.sim.SimRobot``: servo lag, velocity limits, grippers that stop on and squeeze
the scene's objects, which they carry and put down); the speed ratio is then not modelled. It needs
the project's interpreter (the Rust extension and numpy) with Debian's ROS packages on its path:
``PYTHONPATH=build/ros/py:/usr/lib/python3/dist-packages .venv/bin/python -m hapsuit_ros.sim_baxter
--limits JSON --world assets/scenes/pick_place.toml``. The grippers' 0..100 % is
0..``--gripper-stroke-m`` (default the simulated gripper's opening range) of opening; the objects' final
positions go to stdout as one JSON line, ``objects: [...]``, when the node stops.
``--estop`` starts with the e-stop button pressed (it stays stopped: no button to release here).
What a test must know of the node's own view goes to stdout as ``event: {JSON}`` lines, each with
the wall clock ``t_unix_s`` when the node handled it: ``stop`` (``/robot/set_super_stop`` taken),
``disabled`` (the robot went from enabled to disabled), and at the end ``commands`` (per arm, the
JointCommands taken in all and after the last stop).
``--mismatch TYPE`` gives one message class (e.g. JointCommand) a wrong MD5 sum, as a robot with
another SDK version would, to test that clients refuse it clearly.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
import time

import rosgraph
import rospy
from baxter_core_msgs import msg as bmsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Empty, Float64

from . import node, topics
from .gripper_percent import MOVING_SPEED_M_S, Contact, GripperParams, PercentGripper
from .limits import parse_limits

GRIPPER_ID = 65538  # the id Baxter's electric gripper reports
CALIBRATION_S = 0.2


class SimArm:
    def __init__(self, side: str, limits, q0_rad: list[float], command_timeout_s: float):
        self.side = side
        self.names = topics.joint_names(side)
        self.limits = parse_limits(limits, self.names)
        self.q = [float(q) for q in q0_rad]
        self.dq = [0.0] * 7
        self.target = list(self.q)
        self.t_command = -1e9
        self.speed_ratio = 0.3
        self.command_timeout_s = command_timeout_s
        self.commands_received = 0

    def on_command(self, cmd) -> None:
        if cmd.mode != topics.POSITION_MODE:
            return  # velocity, torque and raw modes are not simulated
        by_name = dict(zip(cmd.names, cmd.command))
        self.target = [by_name.get(n, t) for n, t in zip(self.names, self.target)]
        self.t_command = time.monotonic()
        self.commands_received += 1

    def step(self, dt_s: float, enabled: bool) -> None:
        timed_out = time.monotonic() - self.t_command > self.command_timeout_s
        if timed_out or not enabled:
            self.target = list(self.q)  # the robot holds where it is
        q = [lim.step_towards(q_i, t_i, dt_s, self.speed_ratio)
             for lim, q_i, t_i in zip(self.limits, self.q, self.target)]
        self.dq = [(a - b) / dt_s for a, b in zip(q, self.q)]
        self.q = q


class SimGripper:
    """A gripper's ROS interface (calibration, commands, EndEffectorState) over its model in %."""

    def __init__(self, model: PercentGripper):
        self.model = model
        self.calibrated = False
        self.t_calibrate: float | None = None
        self.last_command = ""

    def on_command(self, cmd) -> None:
        self.last_command = cmd.command
        if cmd.command == "calibrate":
            self.t_calibrate = time.monotonic()
        elif cmd.command == "go" and self.calibrated:
            try:
                self.model.go(float(json.loads(cmd.args or "{}")["position"]))
            except (ValueError, KeyError, TypeError):
                return
        elif cmd.command == "configure":
            try:
                self.model.configure(float(json.loads(cmd.args or "{}")["holding_force"]))
            except (ValueError, KeyError, TypeError):
                return

    def _calibrate(self) -> None:
        if self.t_calibrate is not None and time.monotonic() - self.t_calibrate > CALIBRATION_S:
            self.calibrated, self.t_calibrate = True, None

    def step(self, dt_s: float) -> None:
        self._calibrate()
        self.model.step(dt_s)

    def position_pct(self) -> float:
        return self.model.position_pct()

    def force_pct(self) -> float:
        return self.model.force_pct()

    def moving(self) -> bool:
        return self.model.moving()

    def message(self):
        s = bmsg.EndEffectorState()
        s.timestamp = rospy.Time.now()
        s.id = GRIPPER_ID
        s.enabled = 1
        s.calibrated = int(self.calibrated)
        s.ready = int(self.calibrated and self.t_calibrate is None)
        s.moving = int(self.moving())
        s.gripping = int(self.force_pct() > 0.0 and not self.moving())  # stopped, and squeezing
        s.position = self.position_pct()
        s.force = self.force_pct()
        s.command = self.last_command
        return s


class WorldArm:
    """One arm of the core's simulated Baxter, commanded as the robot's firmware would: position
    targets while commands keep coming and the robot is enabled, else hold where it is."""

    def __init__(self, side: str, robot, command_timeout_s: float):
        self.side, self.robot = side, robot
        self.names = topics.joint_names(side)
        self.target: list[float] | None = None
        self.t_command = -1e9
        self.speed_ratio = 1.0  # not modelled: the simulator moves at its own limits
        self.command_timeout_s = command_timeout_s
        self.commands_received = 0
        self._read()

    def _read(self) -> None:
        a = self.robot.read_state().arms[self.side]
        self.q, self.dq = a.q_rad.tolist(), a.dq_rad_s.tolist()

    def on_command(self, cmd) -> None:
        if self.target is None:
            self.target = list(self.q)  # the joints a partial command leaves out stay where they are
        SimArm.on_command(self, cmd)

    def step(self, dt_s: float, enabled: bool) -> None:
        timed_out = time.monotonic() - self.t_command > self.command_timeout_s
        if timed_out or not enabled or self.target is None:
            self.robot.hold(self.side)
            self.target = None
        else:
            self.robot.command_joints(self.side, self.target)

    def after_advance(self) -> None:
        self._read()


class WorldGripper(SimGripper):
    """The gripper's % interface over the simulated world's gripper, opening [m] and force [N]:
    the % model only takes the commands."""

    def __init__(self, side: str, robot, params: GripperParams):
        super().__init__(PercentGripper(params, None))
        self.side, self.robot = side, robot
        self.stroke_m, self.max_force_n = params.max_opening_m - params.min_opening_m, params.max_force_n
        self._state = None

    def step(self, dt_s: float) -> None:
        self._calibrate()
        g = self.model.gripper
        self.robot.command_gripper_holding(self.side, g.command_m, g.holding_force_n)

    def after_advance(self) -> None:
        self._state = self.robot.read_state().arms[self.side]

    def position_pct(self) -> float:
        return min(max(self._state.gripper_opening_m / self.stroke_m * 100.0, 0.0), 100.0)

    def force_pct(self) -> float:
        return min(100.0, self._state.gripper_force_n / self.max_force_n * 100.0)

    def moving(self) -> bool:
        return abs(self.robot.gripper_rate_m_s(self.side)) > MOVING_SPEED_M_S


def event(name: str, **fields) -> None:
    """One ``event:`` line on stdout, stamped with the wall clock."""
    print("event: " + json.dumps({"name": name, "t_unix_s": time.time(), **fields}), flush=True)


def world(scene_path: str):
    """The core's simulated Baxter with the scene's objects on its table."""
    from hapsuit.commands.demo import scene_objects
    from hapsuit.robots.sim import SimRobot

    robot = SimRobot()
    for name, x, y, _target in scene_objects(scene_path):
        robot.add_object(name, x, y)
    return robot


def _with_wrong_md5(cls):
    return type(cls.__name__, (cls,), {"_md5sum": "0" * 32})


class SimBaxter:
    def __init__(self, args):
        sides = list(topics.SIDES)
        limits = json.loads(args.limits)
        self.lock = threading.Lock()
        self.world = world(args.world) if args.world else None
        if self.world is None:
            self.arms = {s: SimArm(s, limits, args.neutral_q_rad, args.command_timeout) for s in sides}
            params = GripperParams(**args.gripper)
            contact = None if args.object_pct is None else Contact(
                params.min_opening_m + args.object_pct / 100.0 * (params.max_opening_m - params.min_opening_m),
                args.object_stiffness)
            self.grippers = {s: SimGripper(PercentGripper(params, contact)) for s in sides}
        else:
            self.arms = {s: WorldArm(s, self.world, args.command_timeout) for s in sides}
            from hapsuit import _core

            # The world's gripper, its 0..100 % over 0..--gripper-stroke-m if given.
            params = dict(_core.SIM_GRIPPER_PARAMS)
            if args.gripper_stroke_m is not None:
                params.update(min_opening_m=0.0, max_opening_m=args.gripper_stroke_m)
            self.grippers = {s: WorldGripper(s, self.world, GripperParams(**params)) for s in sides}
        self.enabled = False  # as the real robot after boot: the client enables it
        self.stopped = args.estop
        self.estop_button = 1 if args.estop else 0  # ESTOP_BUTTON_PRESSED
        self.rate_hz = args.rate
        self.t_stop: float | None = None  # the last /robot/set_super_stop
        self.after_stop = dict.fromkeys(sides, 0)  # JointCommands per arm since then
        self.stop = threading.Event()
        types = {name: getattr(bmsg, name) for name in ("JointCommand", "EndEffectorCommand",
                                                         "EndEffectorState", "AssemblyState")}
        if args.mismatch:
            types[args.mismatch] = _with_wrong_md5(types[args.mismatch])
        self.types = types
        self.pub_joints = rospy.Publisher(topics.JOINT_STATES, JointState, queue_size=1, tcp_nodelay=True)
        self.pub_state = rospy.Publisher(topics.ROBOT_STATE, types["AssemblyState"], queue_size=1)
        self.pub_gripper = {s: rospy.Publisher(topics.gripper_state(s), types["EndEffectorState"],
                                               queue_size=1, tcp_nodelay=True) for s in sides}
        rospy.Subscriber(topics.SET_SUPER_ENABLE, Bool, self._on_enable)
        rospy.Subscriber(topics.SET_SUPER_STOP, Empty, self._on_stop)
        rospy.Subscriber(topics.SET_SUPER_RESET, Empty, self._on_reset)
        for s in sides:
            arm, grip = self.arms[s], self.grippers[s]
            rospy.Subscriber(topics.joint_command(s), types["JointCommand"],
                             self._locked(lambda m, s=s: self._on_command(s, m)), tcp_nodelay=True)
            rospy.Subscriber(topics.speed_ratio(s), Float64,
                             self._locked(lambda m, a=arm: setattr(a, "speed_ratio", min(max(m.data, 0.0), 1.0))))
            rospy.Subscriber(topics.command_timeout(s), Float64,
                             self._locked(lambda m, a=arm: setattr(a, "command_timeout_s", max(m.data, 0.0))))
            rospy.Subscriber(topics.gripper_command(s), types["EndEffectorCommand"],
                             self._locked(grip.on_command))

    def _locked(self, fn):
        def call(msg):
            with self.lock:
                fn(msg)
        return call

    def _on_enable(self, msg) -> None:
        with self.lock:
            was, self.enabled = self.enabled, bool(msg.data) and not self.stopped
        if was and not self.enabled:
            event("disabled")

    def _on_stop(self, _msg) -> None:
        with self.lock:
            self.stopped, self.enabled = True, False
            self.t_stop = time.monotonic()
            self.after_stop = dict.fromkeys(self.arms, 0)
        event("stop")

    def _on_command(self, side: str, msg) -> None:
        """An arm's JointCommand (under the lock), counted after a stop."""
        if self.t_stop is not None:
            self.after_stop[side] += 1
        self.arms[side].on_command(msg)

    def _on_reset(self, _msg) -> None:
        with self.lock:
            self.stopped = self.estop_button == 1  # a pressed button keeps it stopped

    def _assembly_state(self):
        s = self.types["AssemblyState"]()
        s.enabled = s.ready = self.enabled
        s.stopped = self.stopped
        s.estop_button = self.estop_button
        # the button (USER) or a software stop (as baxter_interface's stop(): BRAIN)
        s.estop_source = 0 if not self.stopped else 1 if self.estop_button else 4
        return s

    def run(self) -> None:
        dt_s = 1.0 / self.rate_hz
        names = sorted(["head_nod", "head_pan", "torso_t0"]
                       + [n for a in self.arms.values() for n in a.names])
        tick, t_next = 0, time.monotonic()
        while not self.stop.is_set():
            with self.lock:
                for arm in self.arms.values():
                    arm.step(dt_s, self.enabled)
                for grip in self.grippers.values():
                    grip.step(dt_s)
                if self.world is not None:
                    self.world.advance(dt_s)
                    for part in [*self.arms.values(), *self.grippers.values()]:
                        part.after_advance()
                pos = {"head_nod": 0.0, "head_pan": 0.0, "torso_t0": 0.0}
                vel = dict.fromkeys(pos, 0.0)
                for arm in self.arms.values():
                    pos.update(zip(arm.names, arm.q))
                    vel.update(zip(arm.names, arm.dq))
                js = JointState(name=names, position=[pos[n] for n in names],
                                velocity=[vel[n] for n in names], effort=[0.0] * len(names))
                grippers = {s: g.message() for s, g in self.grippers.items()}
                state = self._assembly_state() if tick % max(1, round(self.rate_hz / 20)) == 0 else None
            js.header.stamp = rospy.Time.now()
            self.pub_joints.publish(js)
            for s, m in grippers.items():
                self.pub_gripper[s].publish(m)
            if state is not None:
                self.pub_state.publish(state)
            tick += 1
            t_next += dt_s
            self.stop.wait(max(0.0, t_next - time.monotonic()))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="sim_baxter", description=__doc__.split("\n")[0])
    p.add_argument("--limits", required=True, help="JSON {joint: [lower, upper, velocity]}, as "
                   "hapsuit.robots.baxter.joint_limits() gives from the URDF")
    p.add_argument("--neutral-q-rad", metavar="JSON", type=json.loads, help="the arms' start (s0, s1, e0, e1, w0, w1, w2) "
                   "[rad], as hapsuit.robots.model.BAXTER_NEUTRAL_Q_RAD gives from the core (needed without --world)")
    p.add_argument("--rate", type=float, default=100.0, help="joint and gripper state rate [Hz]")
    p.add_argument("--command-timeout", type=float, default=0.2, help="initial command timeout [s]")
    p.add_argument("--gripper", metavar="JSON", type=json.loads, help="the gripper's constants {min_opening_m, "
                   "max_opening_m, speed_m_s, servo_stiffness_n_per_m, max_force_n, friction_n, estimate_tau_s}, as "
                   "hapsuit._core.SIM_GRIPPER_PARAMS gives from the core (needed without --world)")
    p.add_argument("--object-pct", type=float, default=None, help="an object between the fingers, this wide [%% of the stroke]")
    p.add_argument("--object-stiffness", type=float, default=None, help="its stiffness across the grasp [N/m] (needed with --object-pct)")
    p.add_argument("--world", metavar="SCENE_TOML", help="simulate with the core's simulated Baxter "
                   "and this scene's objects (needs the project's interpreter, see above)")
    p.add_argument("--gripper-stroke-m", type=float, default=None,
                   help="with --world: the opening [m] at 100 %% (default the simulated gripper's largest)")
    p.add_argument("--estop", action="store_true", help="start with the e-stop button pressed")
    p.add_argument("--mismatch", choices=["JointCommand", "EndEffectorCommand", "EndEffectorState",
                                          "AssemblyState"], help="give this type a wrong MD5 sum")
    args = p.parse_args(argv)
    if not args.world and (not isinstance(args.neutral_q_rad, list) or len(args.neutral_q_rad) != len(topics.JOINTS)):
        p.error(f"--neutral-q-rad: a JSON list of {len(topics.JOINTS)} angles is needed without --world")
    if not args.world and not isinstance(args.gripper, dict):
        p.error("--gripper: a JSON object of the gripper's constants is needed without --world")
    if (args.object_pct is None) != (args.object_stiffness is None):
        p.error("--object-pct and --object-stiffness go together")
    if not rosgraph.is_master_online():
        print(f"sim_baxter: no ROS master at {rosgraph.get_master_uri()}", file=sys.stderr)
        return 3
    rospy.init_node("robot", anonymous=False, disable_signals=True)
    sim = SimBaxter(args)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: sim.stop.set())
    print("sim_baxter: up", flush=True)
    sim.run()
    with sim.lock:
        event("commands", received={s: a.commands_received for s, a in sim.arms.items()},
              after_stop=dict(sim.after_stop))
    if sim.world is not None:
        print("objects: " + json.dumps(sim.world.objects()), flush=True)
    node.shutdown_and_exit(0, "sim_baxter stopped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
