"""The one line the stethoscope moves on, as the deploy side knows it: from the robot description alone.

The flange moves along base z above the auscultation site with the home pose's orientation (the same line the training
env's IK uses: `auscult.line_ik.ToolLine`). The runtime, the watchdog and the twin all build it here so they agree on the joint
command for a height, on the measured height of a joint state and on the workspace reference.

Workspace reference (`reference_z_m`): the flange height at which the head touches the resting chest at the site —
the description's `auscultation_site_m` plus head radius plus tool length. The safety workspace (limits file) is
measured from it; with a spring mount fitted its floor sits lower by the mount's compression at the hard limit, at
most its travel (`mount_drop_m`, as in training). On a real patient it is where the operator placed the site; the
twin puts its chest there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auscult.kinematics import flange_pose_and_jacobian, geometric_jacobian
from auscult.line_ik import ToolLine
from auscult.robots import RobotDescription
from auscult.robots.description import mount_workspace_drop_m
from auscult.safety.limits import SafetyLimits

@dataclass(frozen=True)
class FlangeState:
    """What a joint measurement says about the flange: height, vertical speed, offset from the line, tilt."""

    z_m: float
    vz_m_per_s: float
    xy_offset_m: np.ndarray
    orientation_error_rad: float


class DeployLine:
    """Vertical-line kinematics of one robot (see the module docstring)."""

    def __init__(self, robot: RobotDescription, limits: SafetyLimits):
        self.robot = robot
        site = np.asarray(robot.auscultation_site_m, dtype=float)
        line = ToolLine.of(robot, site[:2])
        self.dh, self.home_q, self.rotation, self.xy_m, self.home_z_m = (line.dh, line.home_q, line.rotation,
                                                                        line.xy_m, line.home_z_m)
        self.reference_z_m = float(site[2] + robot.tool.head_radius_m + robot.tool.length_m)
        mount = robot.tool.spring_mount
        drop = (float(mount_workspace_drop_m(limits.force.hard_limit_n, mount.stiffness_n_per_m, mount.travel_m))
                if mount.fitted else 0.0)
        self.mount_drop_m = drop
        self.floor_m, self.top_m = limits.workspace.z_box_m(self.reference_z_m, drop)
        self.ik = line.ik(min(self.floor_m, self.home_z_m), max(self.top_m, self.home_z_m))
        low, high = self.ik.z_min_m, self.ik.z_max_m
        # Manipulability along the line: q_cmd is always ik(z), so a table over z is exact at its grid points.
        self._grid_z = np.linspace(low, high, int(np.ceil((high - low) / 1e-3)) + 1)
        jac = geometric_jacobian(self.ik(self._grid_z), self.dh)
        self._grid_manip = np.sqrt(np.abs(np.linalg.det(jac @ np.swapaxes(jac, -1, -2))))

    def joints_at(self, z_m: float) -> np.ndarray:
        """Joint command (6,) for a flange height on the line [rad]."""
        return self.ik(np.asarray(z_m, dtype=float))

    def manipulability_at(self, z_m: float) -> float:
        """Yoshikawa manipulability √det(J Jᵀ) of ik(z) [m³]."""
        return float(np.interp(z_m, self._grid_z, self._grid_manip))

    def flange(self, q_rad: np.ndarray, qdot_rad_per_s: np.ndarray | None = None) -> FlangeState:
        """Flange height, vertical speed (from joint velocities, 0 without them), xy offset and tilt for joint angles."""
        pose, jac = flange_pose_and_jacobian(np.asarray(q_rad, dtype=float), self.dh)
        vz = 0.0 if qdot_rad_per_s is None else float(jac[2] @ np.asarray(qdot_rad_per_s, dtype=float))
        # The angle of R_homeᵀ·R from its trace, which is the elementwise product's sum.
        trace = float(np.vdot(self.rotation, pose[:3, :3]))
        angle = math.acos(min(max(0.5 * (trace - 1.0), -1.0), 1.0))
        return FlangeState(float(pose[2, 3]), vz, pose[:2, 3] - self.xy_m, angle)
