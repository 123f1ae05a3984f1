"""Standard-DH forward kinematics, geometric Jacobian and damped-least-squares IK (numpy, and compiled loops over the
batch for the chain and the Jacobian, `auscult.compiled`).

Independent of MuJoCo on purpose: the deploy runtime turns Cartesian setpoints into joint commands with it (no physics
engine in that process), and the tests check it against the MJCF, so each catches the other's mistakes. Every function
is vectorised over any leading batch dimensions (`...`) so the batched training env can call it once per step.

Convention (UR's published DH table): joint i moves frame i−1 to frame i by Rz(θᵢ)·Tz(dᵢ)·Tx(aᵢ)·Rx(αᵢ); frame 0 is
the UR `base` frame, frame 6 the flange (`tool0`, z out of the flange).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from auscult.compiled import kernel

if TYPE_CHECKING:
    from auscult.robots.description import RobotDescription

# Below this rotation angle (rad) θ/sin θ is replaced by its series 1 + θ²/6 to avoid 0/0.
_SMALL_ANGLE_RAD = 1e-6
# Above π − this (rad) the antisymmetric part of R no longer fixes the axis; the symmetric part is used instead.
_NEAR_PI_RAD = 1e-3


@dataclass(frozen=True)
class DHTable:
    """Standard DH parameters of a 6-joint serial arm, one entry per joint (m, m, rad)."""

    d_m: np.ndarray
    a_m: np.ndarray
    alpha_rad: np.ndarray

    def __post_init__(self) -> None:
        for name in ("d_m", "a_m", "alpha_rad"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (6,):
                raise ValueError(f"DHTable.{name} must have 6 entries, got shape {value.shape}")
            object.__setattr__(self, name, value)

    @functools.cached_property
    def cos_alpha(self) -> np.ndarray:
        """cos αᵢ, computed once: the deploy cycle's forward kinematics reads it every 2 ms."""
        return np.cos(self.alpha_rad)

    @functools.cached_property
    def sin_alpha(self) -> np.ndarray:
        return np.sin(self.alpha_rad)

    @classmethod
    def from_description(cls, robot: RobotDescription) -> DHTable:
        """The DH table a robot description file states."""
        return cls(d_m=np.array(robot.dh.d_m), a_m=np.array(robot.dh.a_m), alpha_rad=np.array(robot.dh.alpha_rad))


def _frames(q: np.ndarray, dh: DHTable) -> np.ndarray:
    """(..., 7, 4, 4): frames 0 … 6 in the base frame."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (6,):
        raise ValueError(f"q must have shape (..., 6), got {q.shape}")
    frames = np.empty(q.shape[:-1] + (7, 4, 4))
    _chain(q.reshape(-1, 6), dh.d_m, dh.a_m, dh.cos_alpha, dh.sin_alpha, frames.reshape(-1, 7, 4, 4))
    return frames


@kernel
def _chain(q, d_m, a_m, cos_alpha, sin_alpha, frames):
    """frames[m, i + 1] = frames[m, i] · Rz(θᵢ)·Tz(dᵢ)·Tx(aᵢ)·Rx(αᵢ), from frames[m, 0] = I, for each row m of q."""
    for m in range(q.shape[0]):
        f = frames[m]
        f[0] = 0.0
        for r in range(4):
            f[0, r, r] = 1.0
        for i in range(6):
            ct, st = math.cos(q[m, i]), math.sin(q[m, i])
            ca, sa = cos_alpha[i], sin_alpha[i]
            # The joint's transform, row by row: [ct, −st·ca, st·sa, a·ct], [st, ct·ca, −ct·sa, a·st], [0, sa, ca, d].
            for r in range(3):
                p0, p1, p2, p3 = f[i, r, 0], f[i, r, 1], f[i, r, 2], f[i, r, 3]
                f[i + 1, r, 0] = p0 * ct + p1 * st
                f[i + 1, r, 1] = -p0 * st * ca + p1 * ct * ca + p2 * sa
                f[i + 1, r, 2] = p0 * st * sa - p1 * ct * sa + p2 * ca
                f[i + 1, r, 3] = a_m[i] * (p0 * ct + p1 * st) + p2 * d_m[i] + p3
            f[i + 1, 3, 0] = f[i + 1, 3, 1] = f[i + 1, 3, 2] = 0.0
            f[i + 1, 3, 3] = 1.0


def dh_forward(q: np.ndarray, dh: DHTable) -> np.ndarray:
    """Flange (tool0) pose in the base frame, (..., 4, 4), for joint angles q (..., 6) in rad."""
    return _frames(q, dh)[..., 6, :, :]


def _jacobian_from_frames(frames: np.ndarray) -> np.ndarray:
    jac = np.empty(frames.shape[:-3] + (6, 6))
    _jacobian(frames.reshape(-1, 7, 4, 4), jac.reshape(-1, 6, 6))
    return jac


@kernel
def _jacobian(frames, jac):
    """Column i: (zᵢ₋₁ × (o₆ − oᵢ₋₁), zᵢ₋₁), the joint axes z and the points o on them read from the frames."""
    for m in range(frames.shape[0]):
        f = frames[m]
        for i in range(6):
            zx, zy, zz = f[i, 0, 2], f[i, 1, 2], f[i, 2, 2]
            lx, ly, lz = f[6, 0, 3] - f[i, 0, 3], f[6, 1, 3] - f[i, 1, 3], f[6, 2, 3] - f[i, 2, 3]
            jac[m, 0, i], jac[m, 1, i], jac[m, 2, i] = zy * lz - zz * ly, zz * lx - zx * lz, zx * ly - zy * lx
            jac[m, 3, i], jac[m, 4, i], jac[m, 5, i] = zx, zy, zz


def geometric_jacobian(q: np.ndarray, dh: DHTable) -> np.ndarray:
    """(..., 6, 6) geometric Jacobian of the flange origin: rows 0–2 linear (m/rad), rows 3–5 angular, base frame."""
    return _jacobian_from_frames(_frames(q, dh))


def flange_pose_and_jacobian(q: np.ndarray, dh: DHTable) -> tuple[np.ndarray, np.ndarray]:
    """(`dh_forward`, `geometric_jacobian`) of q from one pass over the joints, for a caller that needs both."""
    frames = _frames(q, dh)
    return frames[..., 6, :, :], _jacobian_from_frames(frames)


def rotation_log(rot: np.ndarray) -> np.ndarray:
    """Rotation vector (..., 3), angle·axis in rad, of rotation matrices (..., 3, 3); exact at all angles up to π."""
    rot = np.asarray(rot, dtype=float)
    vee = 0.5 * np.stack(
        [rot[..., 2, 1] - rot[..., 1, 2], rot[..., 0, 2] - rot[..., 2, 0], rot[..., 1, 0] - rot[..., 0, 1]], axis=-1
    )  # sin θ · axis
    sin_angle = np.linalg.norm(vee, axis=-1)
    cos_angle = 0.5 * (np.trace(rot, axis1=-2, axis2=-1) - 1.0)
    angle = np.arctan2(sin_angle, cos_angle)
    small = angle < _SMALL_ANGLE_RAD
    scale = np.where(small, 1.0 + angle**2 / 6.0, angle / np.where(small, 1.0, sin_angle))
    result = vee * scale[..., None]

    near_pi = angle > np.pi - _NEAR_PI_RAD
    if np.any(near_pi):
        # (R + Rᵀ)/4 + I/2 = cos²(θ/2)·I + sin²(θ/2)·axis·axisᵀ → axis·axisᵀ at π: its largest column gives the
        # axis, the vee part its sign.
        r = rot[near_pi]
        sym = 0.25 * (r + np.swapaxes(r, -1, -2)) + 0.5 * np.eye(3)
        col = np.argmax(np.diagonal(sym, axis1=-2, axis2=-1), axis=-1)
        axis = np.take_along_axis(sym, col[:, None, None], axis=-1)[..., 0]
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        sign = np.where(np.sum(axis * vee[near_pi], axis=-1) < 0.0, -1.0, 1.0)
        result[near_pi] = axis * (sign * angle[near_pi])[:, None]
    return result


def _error_to_target(pose: np.ndarray, target_pos: np.ndarray, target_rot: np.ndarray) -> np.ndarray:
    err = np.empty(pose.shape[:-2] + (6,))
    err[..., :3] = np.asarray(target_pos) - pose[..., :3, 3]
    err[..., 3:] = rotation_log(np.asarray(target_rot) @ np.swapaxes(pose[..., :3, :3], -1, -2))
    return err


def pose_error(q: np.ndarray, target_pos: np.ndarray, target_rot: np.ndarray, dh: DHTable) -> np.ndarray:
    """(..., 6) error of the flange toward a target pose, base frame: position (m) then rotation vector (rad)."""
    return _error_to_target(dh_forward(q, dh), target_pos, target_rot)


def ik_newton_step(
    q: np.ndarray, target_pos: np.ndarray, target_rot: np.ndarray, dh: DHTable, damping: float = 1e-6
) -> np.ndarray:
    """One damped-least-squares (Levenberg–Marquardt) step of q (..., 6) toward the full 6-D flange pose.

    Δq = Jᵀ (J Jᵀ + damping·I)⁻¹ e, with e the `pose_error` (m, rad) and `damping` in the squared units of J. Near a
    well-conditioned pose this is a Newton step: its error after one step is quadratic in the setpoint change (about
    1e-12 m for a micrometre move) plus the damping bias ≈ damping/σ_min² of it, which is why the 2 ms control cycle
    can call it once from the previous command. The damping keeps the step bounded close to singularities.
    """
    q = np.asarray(q, dtype=float)
    frames = _frames(q, dh)
    jac = _jacobian_from_frames(frames)
    err = _error_to_target(frames[..., 6, :, :], target_pos, target_rot)
    jjt = jac @ np.swapaxes(jac, -1, -2) + damping * np.eye(6)
    return q + np.einsum("...ji,...j->...i", jac, np.linalg.solve(jjt, err[..., None])[..., 0])


def solve_ik(
    q0: np.ndarray,
    target_pos: np.ndarray,
    target_rot: np.ndarray,
    dh: DHTable,
    iters: int = 50,
    max_step_rad: float = 0.2,
    damping: float = 1e-6,
) -> np.ndarray:
    """Joint angles (..., 6) reaching a flange pose from the seed q0, by repeated `ik_newton_step`.

    Each step is shortened to at most `max_step_rad` (joint-space norm) so that a distant seed approaches the target
    instead of jumping across branches; the solution is the one nearest the seed's branch. Check `pose_error` on the
    result: an unreachable target returns the closest pose found, not an exception.
    """
    q = np.asarray(q0, dtype=float)
    for _ in range(iters):
        step = ik_newton_step(q, target_pos, target_rot, dh, damping) - q
        norm = np.linalg.norm(step, axis=-1, keepdims=True)
        q = q + step * np.minimum(1.0, max_step_rad / np.maximum(norm, 1e-300))
    return q
