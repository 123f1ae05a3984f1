"""Jerk-limited online smoothing of the z setpoint with Ruckig, kept inside the workspace.

Every control cycle the controller's target (and, optionally, its commanded rate) is re-planned from the current
smoothed state, so the arm never sees a step in position, speed or acceleration. Ruckig's community edition ignores
position limits (docs/reference.md §9), so the workspace is enforced here, in three layers:

1. the target is clamped into [z_min, z_max];
2. the target speed is capped so that the target itself can still stop before a bound, and below the speed limit
   by a margin to catch up with it;
3. a planned state is accepted only if its jerk-limited stop (`braking`) ends inside the bounds; otherwise the axis
   takes one cycle of that stop instead. Because a stop's remainder is again the time-optimal stop, a state whose
   stop fits keeps fitting, so the bound is never crossed. A state seeded outside that set (outside the bounds, or
   too fast to stop in time) is only allowed plans that end no further out than stopping now.

A Ruckig error is not raised out of `step()`: that cycle the axis follows its jerk-limited stop and reports
`fault=True`. The smoother does not latch faults; deciding what follows (retract, docs/safety.md §1) is the supervisor's
job.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import ruckig
from numpy.typing import ArrayLike, NDArray

from .braking import brake_step, excursion_form, stoppable_form, stopping_excursion_m
from .elementwise import kernel, maximum, minimum, per_element

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

# Share of max speed kept out of the fed target speed: a target moving at the full limit can never be caught up
# with once the axis trails it, and Ruckig rightly finds no plan.
_CATCH_UP_FRACTION = 0.1


@dataclass(frozen=True)
class AxisLimits:
    """Kinematic limits of one axis, as Ruckig takes them (symmetric in both directions)."""

    max_speed_m_per_s: float
    max_accel_m_per_s2: float
    max_jerk_m_per_s3: float

    def __post_init__(self) -> None:
        for name in ("max_speed_m_per_s", "max_accel_m_per_s2", "max_jerk_m_per_s3"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"AxisLimits.{name} must be positive and finite, got {value!r}")


@dataclass(frozen=True)
class SmootherOutput:
    """One cycle's setpoint: floats from `SetpointSmoother`, (N,) arrays from `BatchSetpointSmoother`.

    `clamped`: the target position or speed was limited, or the workspace guard took over this cycle.
    `fault`: Ruckig refused the input; the axis is following its jerk-limited stop.
    """

    z_m: float | Array
    speed_m_per_s: float | Array
    accel_m_per_s2: float | Array
    clamped: bool | BoolArray
    fault: bool | BoolArray


class _Planner:
    """Stateless Ruckig planning for `dofs` independent axes: one cycle of the way to rest at the origin.

    The caller works in the frame moving with its target, so "rest at the origin" means "on the target, moving at
    the target's speed". A fixed target state (z_t, v_t) would not do: an axis a hair ahead of z_t and moving with
    it can only reach it by turning back and passing z_t again (a 0.5 mm detour on a breathing target, measured).
    """

    def __init__(self, dofs: int, dt_s: float):
        self._dt_s = dt_s
        self._ruckig = ruckig.Ruckig(dofs, dt_s)
        self._trajectory = ruckig.Trajectory(dofs)
        self._input = ruckig.InputParameter(dofs)
        self._input.synchronization = ruckig.Synchronization.No
        self._input.target_position = self._input.target_velocity = self._input.target_acceleration = [0.0] * dofs

    def plan(
        self, state: Sequence[Array], speed_band: Sequence[Array], accel: Array, jerk: Array
    ) -> tuple[Array, ...] | None:
        """(z, speed, accel) after one cycle, or None where Ruckig rejects the input or fails to plan."""
        inp = self._input
        inp.current_position, inp.current_velocity, inp.current_acceleration = (x.tolist() for x in state)
        inp.min_velocity, inp.max_velocity = (x.tolist() for x in speed_band)
        inp.max_acceleration, inp.max_jerk = accel.tolist(), jerk.tolist()
        try:
            result = self._ruckig.calculate(inp, self._trajectory)
        except ruckig.RuckigError:
            return None
        if result not in (ruckig.Result.Working, ruckig.Result.Finished):
            return None
        return tuple(np.asarray(x, dtype=float) for x in self._trajectory.at_time(self._dt_s))


def _per_env(values: ArrayLike, n: int, name: str, mask: ArrayLike = True) -> Array:
    """values broadcast to (N,) and read at mask; they must be finite there."""
    array = np.broadcast_to(np.asarray(values, dtype=float), (n,))[np.broadcast_to(mask, (n,))]
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array


class BatchSetpointSmoother:
    """N independent smoothed z setpoints planned by one Ruckig call; limits and bounds may differ per env."""

    def __init__(
        self,
        n: int,
        dt_s: float,
        limits: AxisLimits | Sequence[AxisLimits],
        z_min_m: ArrayLike,
        z_max_m: ArrayLike,
    ):
        if n < 1 or not (math.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"need n >= 1 and a positive finite dt_s, got n={n}, dt_s={dt_s}")
        per_env = [limits] * n if isinstance(limits, AxisLimits) else list(limits)
        if len(per_env) != n:
            raise ValueError(f"expected {n} AxisLimits, got {len(per_env)}")
        self._n, self._dt_s = n, dt_s
        self._max_speed, self._max_accel, self._max_jerk = (
            np.array([getattr(lim, name) for lim in per_env])
            for name in ("max_speed_m_per_s", "max_accel_m_per_s2", "max_jerk_m_per_s3")
        )
        self._z_min, self._z_max = _per_env(z_min_m, n, "z_min_m"), _per_env(z_max_m, n, "z_max_m")
        if np.any(self._z_min >= self._z_max):
            raise ValueError("z_min_m must be below z_max_m")
        self._planners: dict[int, _Planner] = {}
        # Ruckig rejects a whole call for one bad DoF; re-planning per DoF keeps the other envs tracking.
        self._single_planner = _Planner(1, dt_s) if n > 1 else None
        self._z, self._speed, self._accel = np.zeros(n), np.zeros(n), np.zeros(n)
        # Lowest and highest z that stopping from the current state reaches.
        self._reach_lo_m, self._reach_hi_m = np.zeros(n), np.zeros(n)
        self._seeded = np.zeros(n, dtype=bool)

    @property
    def z_min_m(self) -> Array:
        """Lower workspace bound per env (N,), read-only view."""
        view = self._z_min.view()
        view.flags.writeable = False
        return view

    @property
    def z_max_m(self) -> Array:
        """Upper workspace bound per env (N,), read-only view."""
        view = self._z_max.view()
        view.flags.writeable = False
        return view

    def set_bounds(self, mask: ArrayLike, z_min_m: ArrayLike, z_max_m: ArrayLike) -> None:
        """Move the masked envs' workspace bounds (a new episode's contact site); call reset() after."""
        mask = np.broadcast_to(np.asarray(mask, dtype=bool), (self._n,))
        lo, hi = _per_env(z_min_m, self._n, "z_min_m", mask), _per_env(z_max_m, self._n, "z_max_m", mask)
        if np.any(lo >= hi):
            raise ValueError("z_min_m must be below z_max_m")
        self._z_min[mask], self._z_max[mask] = lo, hi

    def reset(
        self, mask: ArrayLike, z_m: ArrayLike, speed_m_per_s: ArrayLike = 0.0, accel_m_per_s2: ArrayLike = 0.0
    ) -> None:
        """Seed the masked envs from measurement (docs/safety.md §7); values broadcast to (N,) and are read at mask."""
        mask = np.broadcast_to(np.asarray(mask, dtype=bool), (self._n,))
        z, speed, accel = (
            _per_env(values, self._n, name, mask)
            for values, name in ((z_m, "z_m"), (speed_m_per_s, "speed_m_per_s"), (accel_m_per_s2, "accel_m_per_s2"))
        )
        if np.any(np.abs(accel) > self._max_accel[mask]):
            raise ValueError("the seed acceleration exceeds max_accel_m_per_s2")
        self._z[mask], self._speed[mask], self._accel[mask] = z, speed, accel
        lo, hi = stopping_excursion_m(speed, accel, self._max_accel[mask], self._max_jerk[mask])
        self._reach_lo_m[mask], self._reach_hi_m[mask] = z + lo, z + hi
        self._seeded[mask] = True

    def step(self, target_z_m: ArrayLike, target_speed_m_per_s: ArrayLike = 0.0) -> SmootherOutput:
        """Advance every env one cycle toward its target; NaN or other invalid targets give a fault and a stop."""
        if not self._seeded.all():
            raise RuntimeError("reset() every env from measurement before the first step()")
        n = self._n
        goal_z, goal_speed, clamped, relative, speed_band = _goal_form(
            per_element(target_z_m, n), per_element(target_speed_m_per_s, n), self._z, self._speed, self._accel,
            self._z_min, self._z_max, self._max_speed, self._max_accel, self._max_jerk, self._dt_s)
        planned, ok = self._plan(relative, speed_band)
        # Accept a plan whose stop ends inside the bounds, or at least no further out than stopping now.
        *new, inside, reach_lo, reach_hi = _accept_form(
            ok, *planned, goal_z, goal_speed, self._z_min, self._z_max, self._reach_lo_m, self._reach_hi_m,
            self._max_accel, self._max_jerk)
        if not inside.all():
            dz, speed, accel = brake_step(self._speed, self._accel, self._dt_s, self._max_accel, self._max_jerk)
            new = [np.where(inside, p, b) for p, b in zip(new, (self._z + dz, speed, accel))]
            lo, hi = stopping_excursion_m(new[1], new[2], self._max_accel, self._max_jerk)
            reach_lo, reach_hi = new[0] + lo, new[0] + hi
        self._z, self._speed, self._accel = new
        self._reach_lo_m, self._reach_hi_m = reach_lo, reach_hi
        return SmootherOutput(
            self._z.copy(), self._speed.copy(), self._accel.copy(), clamped | (ok & ~inside), ~ok
        )

    def _plan_rows(self, rows: Array, state: Sequence[Array], band: Sequence[Array]) -> tuple[Array, ...] | None:
        """Ruckig for the given rows only. Planners come in power-of-two sizes (made once each, so at most
        log2(N) + 1 of them); the spare axes are padded at rest on target, which plans to exactly zero."""
        k = rows.size
        size = 1 << (k - 1).bit_length()
        if size not in self._planners:
            self._planners[size] = _Planner(size, self._dt_s)
        accel, jerk = self._max_accel[rows], self._max_jerk[rows]
        pad = size - k
        if pad:
            state = [np.concatenate([x, np.zeros(pad)]) for x in state]
            band = [np.concatenate([x, np.full(pad, x[0])]) for x in band]
            accel, jerk = (np.concatenate([x, np.full(pad, x[0])]) for x in (accel, jerk))
        result = self._planners[size].plan(state, band, accel, jerk)
        return None if result is None else tuple(x[:k] for x in result)

    def _plan(self, relative: Array, speed_band: Array) -> tuple[tuple[Array, Array, Array], BoolArray]:
        """Ruckig's state after one cycle relative to the goal (see `_goal_form`) per env, and where it planned
        (elsewhere: NaN)."""
        # An axis already at rest on its target stays there exactly; only the others need Ruckig (in the batched
        # env most axes of the retract and approach smoothers are parked like this every cycle).
        moving = np.flatnonzero((relative[0] != 0.0) | (relative[1] != 0.0) | (relative[2] != 0.0))
        every = moving.size == self._n
        pick = (relative, speed_band) if every else ([x[moving] for x in relative], [x[moving] for x in speed_band])
        result = self._plan_rows(moving, *pick) if moving.size else None
        if every and result is not None:  # one robot tracking, say: no rows to scatter
            return result, np.ones(self._n, dtype=bool)
        planned = tuple(np.zeros(self._n) for _ in range(3))
        ok = np.ones(self._n, dtype=bool)
        if moving.size:
            if result is None:
                ok[moving] = False
                for out in planned:
                    out[moving] = np.nan
                if self._single_planner is not None:
                    for j, i in enumerate(moving):
                        one = self._single_planner.plan([x[j:j + 1] for x in pick[0]], [x[j:j + 1] for x in pick[1]],
                                                        self._max_accel[i:i + 1], self._max_jerk[i:i + 1])
                        if one is not None:
                            ok[i] = True
                            for out, value in zip(planned, one):
                                out[i] = value[0]
            else:
                for out, value in zip(planned, result):
                    out[moving] = value
        return planned, ok


@kernel
def _goal_form(target_z, target_speed, z, speed, accel, z_min, z_max, max_speed, max_accel, max_jerk, dt_s):
    """Layers 1 and 2 of the module docstring, and the state to plan from.

    Returns the goal (z, speed), whether it differs from the target, the axis state (z, speed, accel) relative to a
    reference that passes the goal z at the end of this cycle at the goal speed (so an axis that can reach its target
    within the cycle plans to exactly the target), and the speed band (min, max) in that moving frame.
    """
    n = z.size
    goal_z, goal_speed, clamped = np.empty(n), np.empty(n), np.empty(n, dtype=np.bool_)
    relative, band = np.empty((3, n)), np.empty((2, n))
    for i in range(n):
        gz = minimum(maximum(target_z[i], z_min[i]), z_max[i])
        cruise = (1 - _CATCH_UP_FRACTION) * max_speed[i]
        up = minimum(cruise, stoppable_form(z_max[i] - gz, max_accel[i], max_jerk[i]))
        down = minimum(cruise, stoppable_form(gz - z_min[i], max_accel[i], max_jerk[i]))
        gs = minimum(maximum(target_speed[i], -down), up)
        goal_z[i], goal_speed[i] = gz, gs
        clamped[i] = (gz != target_z[i]) | (gs != target_speed[i])
        relative[0, i], relative[1, i], relative[2, i] = z[i] - (gz - gs * dt_s), speed[i] - gs, accel[i]
        band[0, i], band[1, i] = -max_speed[i] - gs, max_speed[i] - gs
    return goal_z, goal_speed, clamped, relative, band


@kernel
def _accept_form(ok, z_rel, speed_rel, accel, goal_z, goal_speed, z_min, z_max, reach_lo, reach_hi, max_accel,
                 max_jerk):
    """Layer 3: the plan back in the base frame, whether its stop stays inside the bounds (or no further out than
    stopping now does), and the stop's reach from it."""
    n = ok.size
    z, speed, inside, lo, hi = np.empty(n), np.empty(n), np.empty(n, dtype=np.bool_), np.empty(n), np.empty(n)
    for i in range(n):
        z[i], speed[i] = goal_z[i] + z_rel[i], goal_speed[i] + speed_rel[i]
        low, high = excursion_form(speed[i], accel[i], max_accel[i], max_jerk[i])
        lo[i], hi[i] = z[i] + low, z[i] + high
        inside[i] = ok[i] & (lo[i] >= minimum(z_min[i], reach_lo[i])) & (hi[i] <= maximum(z_max[i], reach_hi[i]))
    return z, speed, accel.copy(), inside, lo, hi


class SetpointSmoother:
    """The per-robot smoother: one Ruckig DoF, with the same guards as the batch form (it is a batch of one)."""

    def __init__(self, dt_s: float, limits: AxisLimits, z_min_m: float, z_max_m: float):
        self._batch = BatchSetpointSmoother(1, dt_s, limits, z_min_m, z_max_m)

    def reset(self, z_m: float, speed_m_per_s: float = 0.0, accel_m_per_s2: float = 0.0) -> None:
        """Seed from the measured z (and speed, acceleration) so the arm never snaps to an old command."""
        self._batch.reset(True, z_m, speed_m_per_s, accel_m_per_s2)

    def step(self, target_z_m: float, target_speed_m_per_s: float = 0.0) -> SmootherOutput:
        """One control cycle toward target_z_m, arriving with target_speed_m_per_s (the controller's rate)."""
        out = self._batch.step(target_z_m, target_speed_m_per_s)
        return SmootherOutput(
            float(out.z_m[0]),
            float(out.speed_m_per_s[0]),
            float(out.accel_m_per_s2[0]),
            bool(out.clamped[0]),
            bool(out.fault[0]),
        )
