"""Baxter's ROS 1 interface (SDK 1.x): topic names, joint names, gripper scale. Stdlib only.

Shared by the back end (main process), its ROS child and the simulated Baxter node, so all three
speak exactly the robot's names (../shared/robots/baxter/README.md).
"""

from __future__ import annotations

SIDES = ("left", "right")
JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")

JOINT_STATES = "/robot/joint_states"  # sensor_msgs/JointState, every joint of the robot
ROBOT_STATE = "/robot/state"  # baxter_core_msgs/AssemblyState
SET_SUPER_ENABLE = "/robot/set_super_enable"  # std_msgs/Bool
SET_SUPER_STOP = "/robot/set_super_stop"  # std_msgs/Empty: software e-stop (baxter_interface)
SET_SUPER_RESET = "/robot/set_super_reset"  # std_msgs/Empty: clears a stop

POSITION_MODE = 1  # JointCommand.POSITION_MODE

# The electric gripper reports and takes positions in % of its travel (0 closed, 100 open) and its
# force in % of the maximum. These default scales turn them into the interface's metres and
# newtons; they are assumptions (not measured here) and BaxterBackend takes both as parameters.
GRIPPER_STROKE_M = 0.044
GRIPPER_MAX_FORCE_N = 35.0
# The electric gripper's parameters (EndEffectorCommand "configure", JSON args, each 0..100 %):
# velocity, moving_force (the force at which a move stops), holding_force (the force it goes on
# squeezing with after the move ended, on the object or at the position) and dead_zone.
# baxter_interface's Gripper sends all four together (its defaults 50, 40, 30, 5 after
# calibrating); hapsuit sets both forces to the holding force it is commanded
# (RobotBackend.command_gripper_holding) and keeps the SDK's velocity and dead zone.
GRIPPER_VELOCITY_PCT = 50.0
GRIPPER_DEAD_ZONE_PCT = 5.0


def gripper_force_args(force_pct: float) -> dict:
    """The "configure" arguments for a gripper that moves and holds with ``force_pct`` % of its
    largest force."""
    pct = round(min(max(float(force_pct), 0.0), 100.0), 2)
    return {"velocity": GRIPPER_VELOCITY_PCT, "moving_force": pct, "holding_force": pct,
            "dead_zone": GRIPPER_DEAD_ZONE_PCT}


def joint_names(side: str) -> list[str]:
    """The arm's joints as the robot names them, e.g. ``left_s0`` .. ``left_w2``."""
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, got {side!r}")
    return [f"{side}_{j}" for j in JOINTS]


def joint_command(side: str) -> str:
    return f"/robot/limb/{side}/joint_command"  # baxter_core_msgs/JointCommand


def speed_ratio(side: str) -> str:
    return f"/robot/limb/{side}/set_speed_ratio"  # std_msgs/Float64, 0..1


def command_timeout(side: str) -> str:
    return f"/robot/limb/{side}/joint_command_timeout"  # std_msgs/Float64 [s]


def endpoint_state(side: str) -> str:
    return f"/robot/limb/{side}/endpoint_state"  # baxter_core_msgs/EndpointState


def gripper_command(side: str) -> str:
    return f"/robot/end_effector/{side}_gripper/command"  # baxter_core_msgs/EndEffectorCommand


def gripper_state(side: str) -> str:
    return f"/robot/end_effector/{side}_gripper/state"  # baxter_core_msgs/EndEffectorState
