"""Compiled per-world loops for the batched simulator's own arithmetic (the physics is MuJoCo's).

At the training default of 64 worlds one control step's physics takes ~1.3 ms on 2 cores, and the simulator's
arithmetic around it (the servo stream, the sensor model, the period's sensor readout) was ~60 numpy calls whose
dispatch (~1-3 µs each, not the arithmetic) added ~0.3 ms a step. A loop over the worlds compiled by numba does the
same arithmetic, in the same order, in one call of a few µs. The safety layer stays plain numpy and Python floats,
where a reviewer reads it line by line.

Kernels compile on their first call and are cached beside their source (numba's `cache=True`), so a machine pays
the compile (~1 s a kernel) once. `error_model="numpy"` gives numpy's inf and NaN for a division by zero.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba


def kernel(function: Callable[..., Any]) -> Callable[..., Any]:
    """Compile `function` (plain loops over numpy arrays and floats) for the batched simulator."""
    return numba.njit(cache=True, error_model="numpy")(function)
