"""The auscultation scene: the robot's MJCF plus the stethoscope on its flange, the breathing patient and the sensors.

The arm comes from robots/ (written from UR's DH and mass data); everything task-specific is added here with MjSpec
so the robot file stays a plain robot description. Contact compliance comes from the patient's skin (a spring-damper
slide joint under a stiff contact) and the optional spring mount, never from the arm. The chest base that carries
the skin is welded to a mocap breathing target rather than being the mocap body (CHEST_WELD_TIMECONST_S says why).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from auscult.errors import ConfigError
from auscult.robots import RobotDescription

SKIN_MASS_KG = 0.02
"""Moving mass of the skin patch (assumption). Tissue under a probe is nearly massless: a heavier patch rings and
bounces off a stiff arm. The skin spring sets the contact force (measured in tests/test_scene.py)."""
SKIN_HALF_SIZE_M = (0.12, 0.12, 0.01)
CONTACT_TIMECONST_S = 0.004
"""MuJoCo contact time constant. Stiffer (down to MuJoCo's 2x-timestep floor of 1 ms) makes the light skin patch
chatter on the stiff arm (the head loses contact for single substeps, 9 % of substeps at 1 ms against 2 % at 4 ms
under a force loop); at 4 ms the contact is still far stiffer than any skin in the randomisation."""
CHEST_WELD_TIMECONST_S = 0.002
"""Time constant of the weld that makes the chest base follow its breathing target. MuJoCo moves a mocap body by
teleporting it each substep with zero velocity, so a skin patch riding on it meets the head with a velocity MuJoCo
does not know: with the chest breathing and the arm following it exactly, that rang the head-skin contact at ~80 Hz
by 0.34 N rms (none when the arm made the same motion over a still chest). A real body welded to the mocap target
moves with a real velocity; 2 ms (4 substeps, critically damped) follows a breath to within micrometres."""
CHEST_BASE_MASS_KG = 10.0
"""Mass of the welded chest base: heavy next to the skin's few newtons, so they do not move it measurably."""
SKIN_TRAVEL_M = 0.05
"""Skin deformation range before the slide joint hits its limit (far beyond any safe indentation)."""


@dataclass(frozen=True)
class SceneLayout:
    """Addresses into the compiled scene, resolved once by name so no other module depends on MJCF ordering."""

    arm_qpos_adr: np.ndarray
    arm_dof_adr: np.ndarray
    pos_actuator_ids: np.ndarray
    vel_actuator_ids: np.ndarray
    skin_qpos_adr: int
    skin_dof_adr: int
    skin_joint_id: int
    mount_qpos_adr: int | None
    mount_joint_id: int | None
    tool_body_ids: np.ndarray
    tilt_body_id: int
    chest_mocap_id: int
    """The breathing target the chest base is welded to (CHEST_WELD_TIMECONST_S)."""
    chest_qpos_adr: int
    """Start of the chest base's free joint (position, then quaternion)."""
    contact_pair_id: int
    sensor_ft_force: slice
    sensor_ft_torque: slice
    sensor_contact_force: slice
    sensor_flange_pos: slice
    sensor_flange_linvel: slice
    sensor_flange_quat: slice
    chest_base_pos_m: np.ndarray
    tool_length_m: float
    head_radius_m: float
    nominal_tool_mass_kg: float


def _sensor_slice(model: mujoco.MjModel, name: str) -> slice:
    sid = model.sensor(name).id
    adr = int(model.sensor_adr[sid])
    return slice(adr, adr + int(model.sensor_dim[sid]))


def _first_line(exc: Exception) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def build_scene(robot: RobotDescription, spring_mount: bool | None = None) -> tuple[mujoco.MjModel, SceneLayout]:
    """Compile the scene; `spring_mount` overrides the description's `tool.spring_mount.fitted`."""
    path = robot.mjcf_path
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:  # MuJoCo's XML and schema errors
        raise ConfigError(f"{path}: not a loadable MJCF ({_first_line(exc)})") from None
    tool = robot.tool
    mount = tool.spring_mount
    fitted = mount.fitted if spring_mount is None else spring_mount

    for geom in spec.geoms:
        geom.contype = 0
        geom.conaffinity = 0

    flange = spec.body("flange")
    if flange is None:
        raise ConfigError(f"{path}: no body named 'flange' (the tool and its F/T sensor attach to it)")
    parent = flange
    if fitted:
        # Passive series spring between flange and head (docs/architecture.md): compresses toward the flange (−z_tool).
        parent = flange.add_body(name="mount_slider", pos=[0, 0, 0])
        parent.add_joint(
            name="mount_joint", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], range=[-mount.travel_m, 0.0],
            stiffness=mount.stiffness_n_per_m, damping=2.0, armature=0.0,
        )
        parent.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.005, 0, 0], mass=0.01, contype=0, conaffinity=0)
    head_z = tool.length_m
    stethoscope = parent.add_body(name="stethoscope", pos=[0, 0, 0])
    stethoscope.add_geom(
        name="stethoscope_shaft", type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, 0, 0, head_z - tool.head_radius_m],
        size=[0.008, 0, 0], mass=0.0, density=0.0, contype=0, conaffinity=0, rgba=[0.7, 0.7, 0.75, 1],
    )
    stethoscope.add_geom(
        name="stethoscope_head", type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=[0, 0, head_z], size=[tool.head_radius_m, 0, 0],
        mass=tool.mass_kg, contype=0, conaffinity=0, rgba=[0.8, 0.8, 0.85, 1],
    )

    site = np.asarray(robot.auscultation_site_m, dtype=float)
    spec.worldbody.add_body(name="chest_target", mocap=True, pos=site.tolist())
    chest = spec.worldbody.add_body(name="chest_base", pos=site.tolist(), gravcomp=1.0)
    chest.add_freejoint(name="chest_free")
    chest.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], mass=CHEST_BASE_MASS_KG, contype=0,
                   conaffinity=0)
    weld = spec.add_equality(name="chest_follows_target", type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY,
                             name1="chest_base", name2="chest_target")
    weld.solref = [CHEST_WELD_TIMECONST_S, 1.0]
    # Anchor at the base's origin, target pose = the base's own (MjSpec's default anchor sits 1 m off in y, which lets
    # the base swing about it: 5 N moved it by 15 mm).
    weld.data = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    tilt = chest.add_body(name="chest_tilt", pos=[0, 0, 0])
    skin = tilt.add_body(name="skin", pos=[0, 0, 0], gravcomp=1.0)
    skin.add_joint(
        name="skin_joint", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], range=[-SKIN_TRAVEL_M, SKIN_TRAVEL_M],
        stiffness=3800.0, damping=20.0,
    )
    hx, hy, hz = SKIN_HALF_SIZE_M
    skin.add_geom(
        name="skin_geom", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 0, -hz], size=[hx, hy, hz], mass=SKIN_MASS_KG,
        contype=0, conaffinity=0, rgba=[0.85, 0.6, 0.5, 1],
    )
    skin.add_site(name="skin_touch", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 0, 0], size=[hx, hy, 0.02])

    pair = spec.add_pair(name="head_skin", geomname1="stethoscope_head", geomname2="skin_geom", condim=3)
    pair.solref = [CONTACT_TIMECONST_S, 1.0]
    pair.friction = [0.5, 0.5, 0.005, 0.0001, 0.0001]

    sensors = {  # name: (type, site)
        "ft_force": (mujoco.mjtSensor.mjSENS_FORCE, "flange_site"),
        "ft_torque": (mujoco.mjtSensor.mjSENS_TORQUE, "flange_site"),
        "contact_force": (mujoco.mjtSensor.mjSENS_TOUCH, "skin_touch"),
        "flange_pos": (mujoco.mjtSensor.mjSENS_FRAMEPOS, "flange_site"),
        "flange_linvel": (mujoco.mjtSensor.mjSENS_FRAMELINVEL, "flange_site"),
        "flange_quat": (mujoco.mjtSensor.mjSENS_FRAMEQUAT, "flange_site"),
    }
    for name, (sensor_type, site_name) in sensors.items():
        spec.add_sensor(name=name, type=sensor_type, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=site_name)

    try:
        model = spec.compile()
    except ValueError as exc:
        raise ConfigError(f"{path}: the scene built on this MJCF does not compile ({_first_line(exc)})") from None
    joints = robot.joint_names
    tool_bodies = ["stethoscope"] + (["mount_slider"] if fitted else [])
    layout = SceneLayout(
        arm_qpos_adr=np.array([model.joint(j).qposadr[0] for j in joints]),
        arm_dof_adr=np.array([model.joint(j).dofadr[0] for j in joints]),
        pos_actuator_ids=np.array([model.actuator(f"{j}_pos").id for j in joints]),
        vel_actuator_ids=np.array([model.actuator(f"{j}_vel").id for j in joints]),
        skin_qpos_adr=int(model.joint("skin_joint").qposadr[0]),
        skin_dof_adr=int(model.joint("skin_joint").dofadr[0]),
        skin_joint_id=int(model.joint("skin_joint").id),
        mount_qpos_adr=int(model.joint("mount_joint").qposadr[0]) if fitted else None,
        mount_joint_id=int(model.joint("mount_joint").id) if fitted else None,
        tool_body_ids=np.array([model.body(b).id for b in tool_bodies]),
        tilt_body_id=int(model.body("chest_tilt").id),
        chest_mocap_id=int(model.body("chest_target").mocapid[0]),
        chest_qpos_adr=int(model.joint("chest_free").qposadr[0]),
        contact_pair_id=int(model.pair("head_skin").id),
        sensor_ft_force=_sensor_slice(model, "ft_force"),
        sensor_ft_torque=_sensor_slice(model, "ft_torque"),
        sensor_contact_force=_sensor_slice(model, "contact_force"),
        sensor_flange_pos=_sensor_slice(model, "flange_pos"),
        sensor_flange_linvel=_sensor_slice(model, "flange_linvel"),
        sensor_flange_quat=_sensor_slice(model, "flange_quat"),
        chest_base_pos_m=site.copy(),
        tool_length_m=float(tool.length_m),
        head_radius_m=float(tool.head_radius_m),
        nominal_tool_mass_kg=float(tool.mass_kg),
    )
    return model, layout
