"""Inverse kinematics along the one line the task uses: the flange moving vertically at fixed orientation.

Auscultation moves the tool only along base z, at a fixed xy and orientation, so the joint solution is a smooth
curve q(z). Solving it once with the Newton IK (auscult.kinematics) on a fine grid and interpolating with cubic
Hermite splines (values and exact slopes dq/dz = J⁻¹·e_z) makes the 2 ms step a table lookup for any number of
worlds, accurate to ~1e-12 rad (tests/test_line_ik.py checks it against the Newton solution).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auscult.compiled import kernel
from auscult.kinematics import DHTable, dh_forward, geometric_jacobian, pose_error, solve_ik
from auscult.robots import RobotDescription

GRID_SPACING_M = 5e-4
IK_MARGIN_M = 0.01
"""An IK table extends this far beyond the heights it must serve, so rounding at a bound never leaves it."""


@dataclass(frozen=True)
class ToolLine:
    """The line of a robot description: base z above the site's xy, at the home pose's orientation.

    Training's core, the deploy runtime, the watchdog and the twin build it here, so they agree on the joint command
    for a height; each asks `ik` for the heights it must serve.
    """

    dh: DHTable
    home_q: np.ndarray
    rotation: np.ndarray
    """The flange's orientation all along the line (the home pose's)."""
    xy_m: np.ndarray
    home_z_m: float

    @classmethod
    def of(cls, robot: RobotDescription, xy_m: np.ndarray) -> ToolLine:
        dh = DHTable.from_description(robot)
        home_q = np.asarray(robot.home_joint_positions_rad, dtype=float)
        home = dh_forward(home_q, dh)
        return cls(dh, home_q, home[:3, :3].copy(), np.asarray(xy_m, dtype=float)[:2].copy(), float(home[2, 3]))

    def ik(self, low_m: float, high_m: float) -> VerticalLineIK:
        """The IK table serving flange heights [low_m, high_m], `IK_MARGIN_M` beyond either end."""
        return VerticalLineIK(self.dh, self.home_q, self.xy_m, self.rotation, low_m - IK_MARGIN_M,
                              high_m + IK_MARGIN_M)


class VerticalLineIK:
    """q(z) for the flange at (x, y, z) with rotation `rot`, z within [z_min_m, z_max_m]."""

    def __init__(self, dh: DHTable, q_seed: np.ndarray, xy_m: np.ndarray, rot: np.ndarray,
                 z_min_m: float, z_max_m: float, spacing_m: float = GRID_SPACING_M):
        self.z_min_m, self.z_max_m = float(z_min_m), float(z_max_m)
        count = int(np.ceil((self.z_max_m - self.z_min_m) / spacing_m)) + 1
        self._z = np.linspace(self.z_min_m, self.z_max_m, count)
        self._h = self._z[1] - self._z[0]
        targets = np.column_stack([np.broadcast_to(xy_m, (count, 2)), self._z])
        q = solve_ik(np.tile(np.asarray(q_seed, dtype=float), (count, 1)), targets, rot, dh, iters=30)
        residual = np.abs(pose_error(q, targets, rot, dh))
        # Every grid point must sit on the seed's branch: neighbours a grid step apart, not a branch apart.
        if residual.max() > 1e-9 or np.abs(np.diff(q, axis=0)).max() > 50 * spacing_m:
            raise ValueError(f"vertical line z ∈ [{z_min_m}, {z_max_m}] m is not reachable at this pose "
                             f"(IK residual {residual.max():.2e})")
        e_z = np.zeros(6)
        e_z[2] = 1.0
        dqdz = np.linalg.solve(geometric_jacobian(q, dh), np.broadcast_to(e_z, (count, 6))[..., None])[..., 0]
        # Each segment's Hermite cubic in power form, q = c0 + t·(c1 + t·(c2 + t·c3)) for t ∈ [0, 1]: the lookup is
        # then one row gather and a Horner evaluation, a third of the array operations of the Hermite basis.
        p0, p1, m0, m1 = q[:-1], q[1:], self._h * dqdz[:-1], self._h * dqdz[1:]
        self._coef = np.stack([p0, m0, 3 * (p1 - p0) - 2 * m0 - m1, 2 * (p0 - p1) + m0 + m1], axis=-2)

    def __call__(self, z_m: np.ndarray) -> np.ndarray:
        """Joint angles (..., 6) for flange heights z_m (...); heights outside the table are an error."""
        z = np.asarray(z_m, dtype=float)
        if not ((z >= self.z_min_m) & (z <= self.z_max_m)).all():  # NaN fails both comparisons
            raise ValueError(f"flange height outside the IK table [{self.z_min_m}, {self.z_max_m}] m")
        q = np.empty((*z.shape, 6))
        _lookup(self._coef, self.z_min_m, self._h, z.reshape(-1), q.reshape(-1, 6))
        return q


@kernel
def _lookup(coef, z_min_m, h_m, z_m, q):
    """q[k] = the Horner evaluation of z_m[k]'s segment cubic (one table row gather per height)."""
    last = coef.shape[0] - 1
    for k in range(z_m.shape[0]):
        s = (z_m[k] - z_min_m) / h_m
        i = min(int(s), last)
        t = s - i
        c = coef[i]
        for j in range(6):
            q[k, j] = c[0, j] + t * (c[1, j] + t * (c[2, j] + t * c[3, j]))
