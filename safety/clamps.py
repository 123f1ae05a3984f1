"""Last-line clamps on commands: a bounded step and a bounded position, never NaN.

Vectorised over environments and equally usable on scalars (scalars in, NumPy scalars out). Each returns the
clamped value and a flag saying it had to act, so callers can count or latch interventions. A NaN has no
direction, so it is never passed on: a non-finite step becomes no step at all.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def clamp_step(dz_m: ArrayLike, max_step_m: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Limit each per-cycle increment to ±max_step_m; NaN/inf increments become 0 and are flagged."""
    dz, limit = np.asarray(dz_m, dtype=float), np.asarray(max_step_m, dtype=float)
    if not np.all(np.isfinite(limit) & (limit >= 0)):
        raise ValueError(f"max_step_m must be finite and non-negative, got {max_step_m!r}")
    finite = np.isfinite(dz)
    clamped = np.clip(np.where(finite, dz, 0.0), -limit, limit)
    return clamped[()], (~finite | (clamped != dz))[()]


def clamp_to_workspace(
    z_m: ArrayLike, z_min_m: ArrayLike, z_max_m: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Keep each z inside [z_min_m, z_max_m]; ±inf go to the bound they point at, NaN to z_max_m.

    z_max_m is the bound away from the patient (z up, the chest below), so a NaN position retracts rather than
    presses; it is a target for the smoother, which makes the move itself jerk-limited.
    """
    z, low, high = (np.asarray(x, dtype=float) for x in (z_m, z_min_m, z_max_m))
    if not np.all(np.isfinite(low) & np.isfinite(high) & (low <= high)):
        raise ValueError(f"need finite bounds with z_min_m <= z_max_m, got [{z_min_m!r}, {z_max_m!r}]")
    clamped = np.where(np.isnan(z), high, np.clip(z, low, high))
    return clamped[()], (clamped != z)[()]
