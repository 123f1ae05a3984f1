"""Writes one world's sampled physical parameters into its own copy of the compiled model.

mujoco.rollout takes one MjModel per world, so stiffness, damping, friction, tool mass, servo gain and tilt are set
on that world's model from the *nominal* compiled values each reset (mjlab's "abs/scale from defaults" practice), so
repeated resets never accumulate.
"""

from __future__ import annotations

import mujoco
import numpy as np

from auscult.sim.scene import SceneLayout


def tilt_quaternion(tilt_deg: float, azimuth_rad: float) -> np.ndarray:
    """Rotation by `tilt_deg` about the horizontal axis at `azimuth_rad`, as MuJoCo's (w, x, y, z)."""
    half = 0.5 * np.deg2rad(tilt_deg)
    return np.array([np.cos(half), np.sin(half) * np.cos(azimuth_rad), np.sin(half) * np.sin(azimuth_rad), 0.0])


def apply_world_params(model: mujoco.MjModel, nominal: mujoco.MjModel, layout: SceneLayout, params: dict[str, float],
                       tilt_azimuth_rad: float) -> None:
    """Set the model of one world from its sampled parameters (keys are RandomizationConfig field names)."""
    model.jnt_stiffness[layout.skin_joint_id] = params["stiffness_n_per_m"]
    model.dof_damping[layout.skin_dof_adr] = params["skin_damping_n_s_per_m"]
    model.pair_friction[layout.contact_pair_id, :2] = params["surface_friction"]
    if layout.mount_joint_id is not None:
        model.jnt_stiffness[layout.mount_joint_id] = params["mount_stiffness_n_per_m"]

    head = layout.tool_body_ids[0]
    mass_scale = params["tool_mass_kg"] / nominal.body_mass[head]
    model.body_mass[head] = nominal.body_mass[head] * mass_scale
    model.body_inertia[head] = nominal.body_inertia[head] * mass_scale

    gain = params["servo_gain_scale"]
    pos, vel = layout.pos_actuator_ids, layout.vel_actuator_ids
    model.actuator_gainprm[pos, 0] = nominal.actuator_gainprm[pos, 0] * gain
    model.actuator_biasprm[pos, 1] = nominal.actuator_biasprm[pos, 1] * gain
    model.actuator_gainprm[vel, 0] = nominal.actuator_gainprm[vel, 0] * gain
    model.actuator_biasprm[vel, 2] = nominal.actuator_biasprm[vel, 2] * gain

    model.body_quat[layout.tilt_body_id] = tilt_quaternion(params["surface_tilt_deg"], tilt_azimuth_rad)
