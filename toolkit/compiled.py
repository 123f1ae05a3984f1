"""Compiled loops over a batch for the small arithmetic that runs every control step (the physics is MuJoCo's).

At the training default of 64 worlds one control step's physics takes ~1.3 ms on 2 cores, and the simulator's
arithmetic around it (the servo stream, the sensor model, the period's sensor readout, the line IK) was ~70 numpy
calls whose dispatch (~1-3 µs each, not the arithmetic) added ~0.3 ms a step; the robot's 2 ms cycle paid the same
dispatch for one arm's forward kinematics. A loop compiled by numba does the same arithmetic in one call of a few
µs. The safety layer's closed forms are kernels too (`auscult.safety.elementwise`: called with (1,) arrays for one
robot, so the robot runs the batch's code; their cache is stamped with every module of the safety layer, since they
call kernels across its modules and numba stamps a kernel with its own file only).

Kernels compile on their first call and are cached beside their source (numba's `cache=True`), so a machine pays
the compile (~1 s a kernel) once. `error_model="numpy"` gives numpy's inf and NaN for a division by zero.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba


def kernel(function: Callable[..., Any]) -> Callable[..., Any]:
    """Compile `function`: plain loops over numpy arrays and floats."""
    return numba.njit(cache=True, error_model="numpy")(function)
