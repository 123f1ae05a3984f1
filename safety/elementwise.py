"""Small-N numerics: run an elementwise closed form on Python floats for one robot, and the same compiled for a batch.

The batched env calls the safety layer's closed forms on (N,) arrays; the robot calls the same ones at N = 1, where
numpy's per-call dispatch (~1-2 µs a call on a 2-core machine, measured) is the whole cost: the ~80 operations of a
stopping-distance formula took ~120 µs as (1,) arrays, a sizeable share of the 2 ms control cycle. A closed form is
written once against an `ops` namespace (`where`, `maximum`, `minimum`, `abs`, `sqrt`, `cbrt`: numpy's names and
semantics) plus plain arithmetic and comparisons; `evaluate` runs it on floats (and bools) when every input holds one
value, on a 1-D batch as that float path compiled into one loop over the elements (`form_compiler`: the same
results as floats, with numpy's inf and NaN where floats would raise), and on numpy arrays otherwise. Float arithmetic
that would raise where numpy returns inf or NaN (division by zero, overflow, the square root of a negative number)
falls back to the array path, so NaN propagation and edge cases stay numpy's (its own `cbrt` rounds differently from
libm's, which floats and the compiled loop use).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike


class FloatOps:
    """numpy's elementwise functions for Python floats: NaN propagates, and of two equal values (0.0 and -0.0) the
    second is returned, as numpy does."""

    @staticmethod
    def where(condition: bool, a: float, b: float) -> float:
        return a if condition else b

    @staticmethod
    def maximum(a: float, b: float) -> float:
        return a if (a != a or a > b) else b  # a != a: a is NaN

    @staticmethod
    def minimum(a: float, b: float) -> float:
        return a if (a != a or a < b) else b

    abs = staticmethod(abs)
    sqrt = staticmethod(math.sqrt)
    cbrt = staticmethod(math.cbrt)
    isfinite = staticmethod(math.isfinite)
    isnan = staticmethod(math.isnan)
    logical_not = staticmethod(operator.not_)  # a closed form never uses `~`: on a Python bool it is an int


def evaluate(closed_form: Callable[..., Any], *inputs: ArrayLike) -> Any:
    """closed_form(ops, *inputs) with numpy's result shapes: an array, or a tuple of them, as the closed form returns.

    Booleans and integers keep their type (for `&`, `|` and counters in the closed form); anything else is a float.
    """
    scalars, ndim = [], 0
    for x in inputs:
        kind = type(x)
        if kind is np.ndarray:
            if x.size != 1:
                break
            scalars.append(x.item())  # the Python float, int or bool of the array's kind
            if x.ndim > ndim:
                ndim = x.ndim
        elif kind is float or kind is bool or kind is int:
            scalars.append(x)
        elif isinstance(x, np.generic | float | int):
            scalars.append(np.asarray(x).item())  # np.float64 too: its arithmetic warns where a float's raises
        else:
            break
    else:
        try:
            result = closed_form(FloatOps, *scalars)
        except (ArithmeticError, ValueError):
            pass
        else:
            if isinstance(result, tuple):
                return tuple(_one_element(value, ndim) for value in result)
            return _one_element(result, ndim)
    batch = _batch_inputs(inputs)
    if batch is not None:
        from .form_compiler import run_batch  # it compiles `FloatOps` code, so it imports this module

        result = run_batch(closed_form, *batch)
        if result is not None:  # None: a form it cannot compile (a lambda, say), or not for these types
            return result
    return closed_form(np, *(_as_array(x) for x in inputs))


def _batch_inputs(inputs: tuple[ArrayLike, ...]) -> tuple[int, list[np.ndarray]] | None:
    """(n, inputs as 1-D arrays of n elements or of one) where every input is a number or a 1-D array, and the
    arrays have one length n > 1 (or one element); None otherwise (numpy's broadcasting then decides)."""
    n, arrays = 1, []
    for x in inputs:
        kind = type(x)
        if kind is float or kind is bool or kind is int:
            arrays.append(np.array([x]))
            continue
        array = _as_array(x)
        if array.ndim > 1:
            return None
        if array.ndim == 0 or not array.flags.c_contiguous:
            array = np.ascontiguousarray(array).reshape(-1)
        size = array.shape[0]
        if size != 1:
            if n != 1 and size != n:
                return None
            n = size
        arrays.append(array)
    return (n, arrays) if n > 1 else None


def _as_array(x: ArrayLike) -> np.ndarray:
    array = np.asarray(x)
    return array if array.dtype.kind in "biu" or array.dtype == np.float64 else array.astype(float)


def _one_element(value: float | bool, ndim: int) -> np.ndarray:
    """value as an array of shape (1,) * ndim (np.array of a list is ~3x cheaper than np.full at this size)."""
    array = np.array([value]) if ndim else np.array(value)
    return array.reshape((1,) * ndim) if ndim > 1 else array


def per_element(values: ArrayLike, n: int, *width: int) -> np.ndarray:
    """values as (N,) floats, or (N, width) rows: the array itself when it has that shape, else a broadcast copy
    (np.full is several times cheaper than np.broadcast_to, and a reshape cheaper still for one value)."""
    array = np.asarray(values, dtype=float)
    shape = (n, *width)
    if array.shape == shape:
        return array
    return array.reshape(shape) if array.size == 1 == n and not width else np.full(shape, array)
