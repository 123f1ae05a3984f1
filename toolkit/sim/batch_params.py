"""Validation shared by the per-world parameter dataclasses (breathing, sensor): (N,) float arrays, checked and frozen."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import fields

import numpy as np

from auscult.errors import ConfigError

Check = tuple[Callable[[np.ndarray], np.ndarray], str]


def finite_and(condition: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    """A check that also requires finite values."""
    return lambda a: np.isfinite(a) & condition(a)


def freeze_validated_arrays(obj: object, checks: Mapping[str, Check]) -> None:
    """Store every field of the frozen dataclass `obj` as a read-only float (N,) array, or raise one ConfigError
    listing each field that breaks its check (with the first offending values and their indices)."""
    cls_name = type(obj).__name__
    arrays = {f.name: np.array(getattr(obj, f.name), dtype=float) for f in fields(obj)}
    problems = []
    shapes = {name: a.shape for name, a in arrays.items()}
    if len(set(shapes.values())) != 1 or next(iter(arrays.values())).ndim != 1:
        problems.append(f"{cls_name}: every field must be a 1-D array of one length, got shapes {shapes}")
    for name, (ok, expectation) in checks.items():
        bad = ~ok(arrays[name])
        if bad.any():
            problems.append(f"{cls_name}.{name}: must be {expectation}, got {arrays[name][bad][:3].tolist()} "
                            f"at index {np.flatnonzero(bad)[:3].tolist()}")
    if problems:
        raise ConfigError(problems)
    for name, a in arrays.items():
        a.setflags(write=False)
        object.__setattr__(obj, name, a)
