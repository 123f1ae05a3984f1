"""The one place where MuJoCo's flange force/torque sensor becomes the wrench convention the rest of auscult uses.

Convention (docs/architecture.md, as the UR driver reports it): the external force/torque that the environment applies
to the tool, expressed in the tool frame (tool0: z out of the flange, toward the patient), with the tool's weight
removed — what a sensor zeroed with the tool hanging in free air reads. Pressing on the skin therefore gives a
negative Fz; the positive normal contact force is `normal_force_n = -Fz`.

MuJoCo's force/torque sensors report, in the site frame, what the parent body (the wrist) exerts on the site's body
subtree (flange + tool): the force that holds the tool. In equilibrium hold + weight + external = 0, so the external
wrench is −(hold) − weight (verified in tests/test_scene.py against the skin's contact force). Zeroing removes the
weight; the tool's inertia stays in, as on a real sensor.
"""

from __future__ import annotations

import numpy as np

from auscult.compiled import kernel

GRAVITY_W = np.array([0.0, 0.0, -9.81])


def gravity_in_frame(quat_wxyz: np.ndarray) -> np.ndarray:
    """Gravity (…, 3) expressed in frames with orientation quat (…, 4), MuJoCo's (w, x, y, z): Rᵀ·g."""
    quat = np.asarray(quat_wxyz, dtype=float)
    if quat.shape[-1:] != (4,):
        raise ValueError(f"gravity_in_frame: need quaternions (..., 4), got {quat.shape}")
    gravity = np.empty((*quat.shape[:-1], 3))
    _gravity_rows(quat.reshape(-1, 4), gravity.reshape(-1, 3))
    return gravity


@kernel
def _gravity(quat):
    """Rᵀ·g for one (w, x, y, z) quaternion: only the world-z row of R matters since g is vertical."""
    w, x, y, z = quat[0], quat[1], quat[2], quat[3]
    g = GRAVITY_W[2]
    return g * (2 * (x * z - w * y)), g * (2 * (y * z + w * x)), g * (1 - 2 * (x * x + y * y))


@kernel
def _gravity_rows(quat, gravity):
    for i in range(quat.shape[0]):
        gravity[i, 0], gravity[i, 1], gravity[i, 2] = _gravity(quat[i])


def external_wrench_tool(sensor_force: np.ndarray, sensor_torque: np.ndarray, site_quat_wxyz: np.ndarray,
                         tool_mass_kg: np.ndarray, tool_com_site_m: np.ndarray) -> np.ndarray:
    """Convert MuJoCo's flange sensor readings (…, 3) into the zeroed external tool wrench (…, 6) [N, N·m].

    The holding wrench is negated and the tool's weight (site frame) removed, as zeroing in free air does.
    """
    force, torque, quat, com = (np.asarray(x, dtype=float) for x in (sensor_force, sensor_torque, site_quat_wxyz,
                                                                      tool_com_site_m))
    rows = force.shape[:-1]
    if force.shape[-1:] != (3,) or torque.shape != force.shape or quat.shape != (*rows, 4) or com.shape != (3,):
        raise ValueError(f"external_wrench_tool: need force and torque (..., 3), quat (..., 4) and com (3,), got "
                         f"{force.shape}, {torque.shape}, {quat.shape} and {com.shape}")
    wrench = np.empty((*rows, 6))
    _external_wrench(force.reshape(-1, 3), torque.reshape(-1, 3), quat.reshape(-1, 4),
                     np.broadcast_to(np.asarray(tool_mass_kg, dtype=float), rows).reshape(-1), com,
                     wrench.reshape(-1, 6))
    return wrench


@kernel
def _external_wrench(force, torque, quat, mass_kg, com_m, wrench):
    """`external_wrench_tool` row by row into `wrench` (M, 6)."""
    for i in range(force.shape[0]):
        gx, gy, gz = _gravity(quat[i])
        weight = (gx * mass_kg[i], gy * mass_kg[i], gz * mass_kg[i])
        wrench[i, 0] = -force[i, 0] - weight[0]
        wrench[i, 1] = -force[i, 1] - weight[1]
        wrench[i, 2] = -force[i, 2] - weight[2]
        wrench[i, 3] = -torque[i, 0] - (com_m[1] * weight[2] - com_m[2] * weight[1])
        wrench[i, 4] = -torque[i, 1] - (com_m[2] * weight[0] - com_m[0] * weight[2])
        wrench[i, 5] = -torque[i, 2] - (com_m[0] * weight[1] - com_m[1] * weight[0])


def normal_force_n(wrench_tool: np.ndarray) -> np.ndarray:
    """Positive normal contact force from a tool-frame wrench (pressing gives Fz < 0)."""
    return -np.asarray(wrench_tool)[..., 2]
