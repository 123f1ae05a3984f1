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

GRAVITY_W = np.array([0.0, 0.0, -9.81])


def quat_to_matrix(quat_wxyz: np.ndarray) -> np.ndarray:
    """Batched unit quaternion (…, 4) in MuJoCo's (w, x, y, z) order to rotation matrices (…, 3, 3)."""
    w, x, y, z = np.moveaxis(np.asarray(quat_wxyz, dtype=float), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def external_wrench_tool(sensor_force: np.ndarray, sensor_torque: np.ndarray, site_quat_wxyz: np.ndarray,
                         tool_mass_kg: np.ndarray, tool_com_site_m: np.ndarray) -> np.ndarray:
    """Convert MuJoCo's flange sensor readings (…, 3) into the zeroed external tool wrench (…, 6) [N, N·m].

    The holding wrench is negated and the tool's weight (site frame) removed, as zeroing in free air does.
    """
    rot = quat_to_matrix(site_quat_wxyz)
    weight_site = np.einsum("...ji,j->...i", rot, GRAVITY_W) * np.asarray(tool_mass_kg, dtype=float)[..., None]
    weight_torque_site = np.cross(tool_com_site_m, weight_site)
    force = -sensor_force - weight_site
    torque = -sensor_torque - weight_torque_site
    return np.concatenate([force, torque], axis=-1)


def normal_force_n(wrench_tool: np.ndarray) -> np.ndarray:
    """Positive normal contact force from a tool-frame wrench (pressing gives Fz < 0)."""
    return -np.asarray(wrench_tool)[..., 2]
