"""Baxter, its electric grippers, a table and the pick-and-place objects as a MuJoCo model.

The arms come from the project's copy of Baxter's URDF (``assets/robots/baxter/``), read by
MuJoCo's own URDF importer, with the STL meshes shipped beside it as collision geometry (the URDF
names ``package://…`` DAE files; links without an STL — head, screen, pedestal — keep no geometry).
What the URDF lacks is added through MuJoCo's model-editing API (``mujoco.MjSpec``): each electric
gripper's two fingers as slide joints with contact and force-limited position servos, position
servos on the 14 arm joints with gravity compensation (Baxter compensates gravity itself), the
table, and the objects as free bodies. Every figure not read from the URDF is in ``GRIPPER``,
``OBJECTS`` and ``TABLE`` below with where it comes from (``assets/mujoco/README.md``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import mujoco

from hapsuit.robots.model import BAXTER_FINGERTIP_PAST_GRIPPER_M, assets_dir, baxter_urdf_path, read_urdf

SIDES = ("left", "right")
ARM_JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
#: Physics step [s]: stiff position servos and finger contacts want ≤ 2 ms.
TIMESTEP_S = 0.002
#: MuJoCo's no-slip solver passes: its soft contacts otherwise let a held object creep through
#: the fingers (≈ 3 mm/s at a light grip, whatever the friction), which a real grip does not do
#: (MuJoCo's documentation, "noslip_iterations").
NOSLIP_ITERATIONS = 10


@dataclass(frozen=True)
class GripperSpec:
    """Rethink's electric parallel gripper with ``extended_narrow`` fingers."""

    #: Fingertip opening from fully closed to fully open [m] (hapsuit.robots.baxter's default
    #: ``gripper_stroke_m``: 0.044 m with these fingers).
    stroke_m: float = 0.044
    #: Opening when fully closed [m]: the fingers sit in the slots of the gripper's mount that
    #: fit the task's objects (60–70 mm across) inside the stroke: 40 → 84 mm (our choice).
    closed_opening_m: float = 0.040
    #: Largest grip force [N] (the Baxter back end's ``gripper_max_force_n``: 35 N).
    max_force_n: float = 35.0
    #: Finger closing speed [m/s] (the kinematic simulator's ``GripperParams::speed_m_s``).
    speed_m_s: float = 0.10
    #: Finger pad: half sizes (across the grip, along the grip's width, along the approach) [m].
    pad_half_m: tuple[float, float, float] = (0.006, 0.011, 0.04)
    #: Mass of one finger [kg] (assumption: an aluminium finger of that size).
    finger_mass_kg: float = 0.05
    #: Friction of the finger pads (assumption: rubber pads, μ = 1.0; MuJoCo's sliding,
    #: torsional and rolling coefficients).
    friction: tuple[float, float, float] = (1.0, 0.01, 0.0001)


@dataclass(frozen=True)
class ObjectSpec:
    """An object of the pick-and-place task: a sphere (``radius_m``) or an upright cylinder."""

    name: str
    shape: str  # "sphere" | "cylinder"
    radius_m: float
    height_m: float
    mass_kg: float
    friction: float
    source: str
    #: Rolling friction [m]: the rolling-resistance coefficient times the radius (MuJoCo's third
    #: friction coefficient, a torque per newton of normal force; 0: none modelled).
    rolling_m: float = 0.0


#: Sizes as the kinematic simulator's presets (crates/hapsuit-sim/src/objects.rs); masses and
#: friction from the sources named.
OBJECTS = {
    "tennis_ball": ObjectSpec("tennis_ball", "sphere", 0.0335, 0.067, 0.058, 0.8,
                              "ITF rules of tennis, appendix I: 56.0–59.4 g, 6.54–6.86 cm; felt on rubber μ≈0.8 (assumption); "
                              "rolling resistance of felt on a table c_rr≈0.02 (assumption, of the order of soft balls on hard "
                              "floors) → 0.02 × 33.5 mm",
                              rolling_m=0.02 * 0.0335),
    "small_plastic_bottle": ObjectSpec("small_plastic_bottle", "cylinder", 0.030, 0.15, 0.25, 0.5,
                                       "a 250 ml PET bottle, full (assumption); PET on rubber μ≈0.5 (assumption)"),
    "glass": ObjectSpec("glass", "cylinder", 0.035, 0.10, 0.20, 0.6,
                        "a 7 cm tumbler, ~200 g (assumption); glass on rubber μ≈0.6 (assumption)"),
}


@dataclass(frozen=True)
class TableSpec:
    top_z_m: float = -0.25  # the scene's table_z_m (assets/scenes/pick_place.toml)
    centre_xy_m: tuple[float, float] = (0.75, 0.0)
    half_xy_m: tuple[float, float] = (0.45, 0.9)
    thickness_m: float = 0.04


GRIPPER = GripperSpec()
TABLE = TableSpec()


def _urdf_for_mujoco(urdf_text: str, mesh_dir: Path) -> str:
    """The URDF with its DAE meshes pointed at the shipped STL files (elements whose mesh has no
    STL dropped), Gazebo's blocks removed, and MuJoCo's compiler told where the meshes are and to
    keep every link (fixed joints included) as a body of its own, so frames keep their names."""

    def stl(m: re.Match) -> str:
        name = Path(m.group(1)).stem
        return f'filename="{name}.STL"' if (mesh_dir / f"{name}.STL").exists() else 'filename="@none"'

    text = re.sub(r'filename="package://baxter_description/meshes/([^"]+)"', stl, urdf_text)
    text = re.sub(r"<(visual|collision)>(?:(?!</\1>).)*?@none(?:(?!</\1>).)*?</\1>", "", text, flags=re.S)
    text = re.sub(r"<gazebo.*?</gazebo>", "", text, flags=re.S)
    compiler = (f'<mujoco><compiler meshdir="{mesh_dir}" balanceinertia="true" discardvisual="true" '
                f'fusestatic="false" strippath="false"/></mujoco>')
    text, n = re.subn(r"(<robot\b[^>]*>)", lambda m: m.group(1) + compiler, text, count=1)
    if n != 1:
        raise ValueError("the URDF has no <robot> element")
    return text


def _add_gripper(spec: mujoco.MjSpec, side: str, g: GripperSpec) -> None:
    """Two fingers on slide joints across the gripper (its y axis), their pads' tips at the
    fingertip frame (BAXTER_FINGERTIP_PAST_GRIPPER_M along the gripper's z)."""
    base = spec.body(f"{side}_gripper")
    tip_z = BAXTER_FINGERTIP_PAST_GRIPPER_M
    px, py, pz = g.pad_half_m
    for k, sign in enumerate((+1, -1)):
        finger = base.add_body(name=f"{side}_finger_{k}", pos=[0, sign * g.closed_opening_m / 2, tip_z - pz])
        finger.add_joint(name=f"{side}_finger_{k}_slide", type=mujoco.mjtJoint.mjJNT_SLIDE,
                         axis=[0, sign, 0], range=[0, g.stroke_m / 2], limited=True, damping=5.0)
        # The pad's inner face sits at the joint's value from the grip's centre line.
        finger.add_geom(name=f"{side}_pad_{k}", type=mujoco.mjtGeom.mjGEOM_BOX, size=[py, px, pz],
                        pos=[0, sign * px, 0], mass=g.finger_mass_kg, friction=list(g.friction),
                        condim=4, solref=[0.004, 1.0], rgba=[0.2, 0.2, 0.2, 1])
        spec.add_actuator(name=f"{side}_finger_{k}", target=f"{side}_finger_{k}_slide",
                          trntype=mujoco.mjtTrn.mjTRN_JOINT, gaintype=mujoco.mjtGain.mjGAIN_FIXED,
                          biastype=mujoco.mjtBias.mjBIAS_AFFINE, gainprm=[4000] + [0] * 9,
                          biasprm=[0, -4000, -60] + [0] * 7, forcelimited=True,
                          forcerange=[-g.max_force_n, g.max_force_n], ctrllimited=True,
                          ctrlrange=[-0.01, g.stroke_m / 2])


def _robot_contacts_and_gravity(spec: mujoco.MjSpec) -> None:
    """The robot's own geometry touches the table and the objects but not itself (the URDF's
    collision shapes of neighbouring links overlap; keeping the arms apart is the dual-arm safety
    filter's job, as on the real robot), and Baxter compensates its own weight, grippers included.
    A pair collides when one's contype meets the other's conaffinity: robot 1/0, world 1/1."""
    for body in spec.bodies:
        body.gravcomp = 1.0
    for geom in spec.geoms:
        geom.contype, geom.conaffinity = 1, 0


def _add_arm_servos(spec: mujoco.MjSpec) -> None:
    """Position servos on every arm joint, and the motors' reflected inertia (armature; the URDF
    has none): assumption, 0.1 kg·m² at the shoulder and elbow, 0.02 at the wrist, the order of
    a small motor's rotor through a 100:1 gear. Without it the light wrist links make stiff servos
    unstable at the physics step."""
    for side in SIDES:
        for j in ARM_JOINTS:
            name = f"{side}_{j}"
            lo, hi = spec.joint(name).range  # the URDF's limits, as the importer read them
            wrist = j.startswith("w")
            spec.joint(name).armature = 0.02 if wrist else 0.1
            kp, kv = (100.0, 6.0) if wrist else (800.0, 60.0)
            spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                              gaintype=mujoco.mjtGain.mjGAIN_FIXED, biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                              gainprm=[kp] + [0] * 9, biasprm=[0, -kp, -kv] + [0] * 7,
                              ctrllimited=True, ctrlrange=[lo, hi])


def _add_table(spec: mujoco.MjSpec, t: TableSpec) -> None:
    spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX,
                            size=[t.half_xy_m[0], t.half_xy_m[1], t.thickness_m / 2],
                            pos=[t.centre_xy_m[0], t.centre_xy_m[1], t.top_z_m - t.thickness_m / 2],
                            friction=[0.5, 0.01, 0.0001], rgba=[0.55, 0.4, 0.25, 1])


def _add_object(spec: mujoco.MjSpec, o: ObjectSpec, x_m: float, y_m: float, table_z_m: float) -> None:
    body = spec.worldbody.add_body(name=o.name, pos=[x_m, y_m, table_z_m + o.height_m / 2])
    body.add_freejoint(name=f"{o.name}_free")
    if o.shape == "sphere":
        # condim 6: sliding, torsional and rolling friction (a ball without rolling resistance
        # rolls on from any touch).
        body.add_geom(name=o.name, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[o.radius_m, 0, 0],
                      mass=o.mass_kg, friction=[o.friction, 0.01, max(o.rolling_m, 0.0001)], condim=6 if o.rolling_m else 4,
                      rgba=[0.8, 0.9, 0.2, 1])
    else:
        body.add_geom(name=o.name, type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[o.radius_m, o.height_m / 2, 0],
                      mass=o.mass_kg, friction=[o.friction, 0.01, 0.0001], condim=4, rgba=[0.6, 0.8, 1.0, 0.8])


def _add_box(spec: mujoco.MjSpec, name: str, x_m: float, y_m: float, half_m: tuple[float, float, float],
             table_z_m: float) -> None:
    """A fixed box (an obstacle) standing on the table, centred at (x, y)."""
    spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, size=list(half_m),
                            pos=[x_m, y_m, table_z_m + half_m[2]], friction=[0.5, 0.01, 0.0001],
                            rgba=[0.7, 0.3, 0.3, 1])


def build_model(objects: list[tuple[str, float, float]] = (), urdf_path: Path | None = None,
                table: TableSpec = TABLE, gripper: GripperSpec = GRIPPER,
                boxes: list[tuple[str, float, float, tuple[float, float, float]]] = ()) -> mujoco.MjModel:
    """The compiled model: Baxter from ``urdf_path`` (the shipped URDF by default), its grippers,
    the table, ``objects`` as (name of ``OBJECTS``, x, y) standing on the table [m, base frame]
    and fixed ``boxes`` as (geom name, x, y, half sizes) standing on it."""
    urdf_path = Path(urdf_path or baxter_urdf_path())
    mesh_dir = (assets_dir() / "robots/baxter/meshes").resolve()
    text = _urdf_for_mujoco(read_urdf(urdf_path), mesh_dir)
    spec = mujoco.MjSpec.from_string(text)
    spec.option.timestep = TIMESTEP_S
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.noslip_iterations = NOSLIP_ITERATIONS
    _add_arm_servos(spec)
    for side in SIDES:
        _add_gripper(spec, side, gripper)
    _robot_contacts_and_gravity(spec)  # before the world's own geometry is added
    _add_table(spec, table)
    for name, x_m, y_m in objects:
        if name not in OBJECTS:
            raise ValueError(f"unknown object {name!r}: expected one of {', '.join(OBJECTS)}")
        _add_object(spec, OBJECTS[name], x_m, y_m, table.top_z_m)
    for name, x_m, y_m, half_m in boxes:
        _add_box(spec, name, x_m, y_m, half_m, table.top_z_m)
    return spec.compile()
