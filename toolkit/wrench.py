"""The one place where MuJoCo's flange force/torque sensor becomes the wrench convention the rest of auscult uses.

Convention (ARCHITECTURE.md, as the UR driver reports it): the external force/torque that the environment applies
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

from auscult.kinematics import cross

GRAVITY_W = np.array([0.0, 0.0, -9.81])


def gravity_in_frame(quat_wxyz: np.ndarray) -> np.ndarray:
    """Gravity (…, 3) expressed in frames with orientation quat (…, 4), MuJoCo's (w, x, y, z): Rᵀ·g.

    Only the world-z row of R matters since g is vertical, which keeps this cheap in the batched step.
    """
    quat = np.asarray(quat_wxyz, dtype=float)
    w, x, y, z = (quat[..., k] for k in range(4))
    world_z_row = np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1)
    return GRAVITY_W[2] * world_z_row


def external_wrench_tool(sensor_force: np.ndarray, sensor_torque: np.ndarray, site_quat_wxyz: np.ndarray,
                         tool_mass_kg: np.ndarray, tool_com_site_m: np.ndarray) -> np.ndarray:
    """Convert MuJoCo's flange sensor readings (…, 3) into the zeroed external tool wrench (…, 6) [N, N·m].

    The holding wrench is negated and the tool's weight (site frame) removed, as zeroing in free air does.
    """
    weight_site = gravity_in_frame(site_quat_wxyz) * np.asarray(tool_mass_kg, dtype=float)[..., None]
    weight_torque_site = cross(tool_com_site_m, weight_site)
    force = -sensor_force - weight_site
    torque = -sensor_torque - weight_torque_site
    return np.concatenate([force, torque], axis=-1)


def normal_force_n(wrench_tool: np.ndarray) -> np.ndarray:
    """Positive normal contact force from a tool-frame wrench (pressing gives Fz < 0)."""
    return -np.asarray(wrench_tool)[..., 2]
