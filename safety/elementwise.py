"""The scalar arithmetic of the safety layer's closed forms, compiled by numba, and the arrays their kernels take.

Every closed form of the safety layer (the supervisor's checks, the smoother's guards, the braking stop, the Kalman
step) is written once, as a numba `kernel` that loops over per-robot arrays: the batched env calls it with (N,)
arrays, the robot with (1,) arrays, so one robot and every element of a batch run the same machine code and agree bit
for bit. On numpy the forms were ~300 calls a control step whose dispatch, not the arithmetic, cost ~0.33 ms of a
~2.3 ms env step at 64 worlds (~0.17 ms compiled, measured side by side); Python floats for one robot would be a
second path to keep equal to the batch's.

The helpers give the forms Python's float semantics, which the forms were written and checked against
(tests/test_elementwise.py): `maximum` and `minimum` are numpy's (NaN propagates; of two equal values, 0.0 and -0.0,
the second is returned); `power` is C's pow, as Python's `**` on floats (numba multiplies an integer exponent out,
which rounds differently); `cbrt` is libm's, as `math.cbrt` (numba's and numpy's own round differently).
"""

from __future__ import annotations

import functools
import hashlib
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.core.caching import (
    CompileResultCacheImpl,
    FunctionCache,
    InTreeCacheLocator,
    UserProvidedCacheLocator,
    UserWideCacheLocator,
)
from numba.extending import intrinsic
from numpy.typing import ArrayLike


@functools.cache
def package_digest(folder: Path = Path(__file__).parent) -> str:
    """A digest of the modules in folder (the safety layer's, by default)."""
    return hashlib.sha256(b"".join(p.read_bytes() for p in sorted(folder.glob("*.py")))).hexdigest()


class _PackageStamp:
    """Stamps a cached kernel with every module of the safety layer. numba stamps it with its own file only, but a
    kernel holds the code of the kernels it calls in other modules (`maximum`, `excursion_form`), which that stamp
    would keep after they changed (measured: a caller still returned its callee's old result)."""

    def get_source_stamp(self) -> str:
        return package_digest()


class _Cache(FunctionCache):
    class _impl_class(CompileResultCacheImpl):  # noqa: N801 (numba's name)
        _locator_classes = [type(f"Package{c.__name__}", (_PackageStamp, c), {})
                            for c in (UserProvidedCacheLocator, InTreeCacheLocator, UserWideCacheLocator)]


def kernel(function: Callable[..., Any]) -> Callable[..., Any]:
    """Compile `function` as `auscult.compiled.kernel` does, cached with the safety layer's stamp (`_PackageStamp`)."""
    dispatcher = numba.njit(error_model="numpy")(function)
    dispatcher._cache = _Cache(function)  # what `cache=True` sets up, with this cache class
    return dispatcher


@kernel
def maximum(a, b):
    return a if (a != a or a > b) else b  # a != a: a is NaN


@kernel
def minimum(a, b):
    return a if (a != a or a < b) else b


@kernel
def power(a, b):
    return math.pow(a, float(b))  # a float exponent: math.pow(x, 4) would be multiplied out too


@intrinsic
def _libm_cbrt(typingctx, x):
    """libm's cbrt, which `math.cbrt` calls."""

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.DoubleType(), [ir.DoubleType()])
        return builder.call(cgutils.get_or_insert_function(builder.module, fnty, "cbrt"), args)

    return types.float64(types.float64), codegen


@kernel
def cbrt(x):
    return _libm_cbrt(float(x))


def per_element(values: ArrayLike, n: int, *width: int, dtype: type = float) -> np.ndarray:
    """values as (N,) floats (or dtype), or (N, width) rows: the array itself when it has that shape, else a broadcast
    copy (np.full is several times cheaper than np.broadcast_to, and a reshape cheaper still for one value)."""
    array = np.asarray(values, dtype=dtype)
    shape = (n, *width)
    if array.shape == shape:
        return array
    return array.reshape(shape) if array.size == 1 == n and not width else np.full(shape, array)


def flat_inputs(*inputs: ArrayLike) -> tuple[tuple[int, ...], list[np.ndarray]]:
    """The inputs' broadcast shape (numpy's) and the inputs as flat float arrays of that many elements, for a kernel
    that loops over them; reshape its results to the shape."""
    arrays = [np.asarray(x, dtype=float) for x in inputs]
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    size = math.prod(shape)
    return shape, [a.reshape(-1) if a.shape == shape else np.full(size, a.reshape(-1)[0]) if a.size == 1
                   else np.broadcast_to(a, shape).reshape(-1) for a in arrays]
