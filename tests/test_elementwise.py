"""The safety layer's closed forms (`auscult.safety.elementwise`): each is one compiled kernel, so the robot (N = 1)
and every element of a batch get the same bits, and that kernel computes what its own Python source computes, edge
cases (NaN, inf, signed zeros) included."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from supervisor_bench import LIMITS

from auscult.safety import braking, force_filter, smoother, supervisor_checks
from auscult.safety.braking import brake_step, stoppable_speed_m_per_s, stopping_excursion_m
from auscult.safety.elementwise import cbrt, flat_inputs, maximum, minimum, package_digest, power

SPECIAL = [0.0, -0.0, 1.0, -1.0, 1e-12, -3.5e-3, 0.2, np.nan, np.inf, -np.inf]
N = 300
CHECK_LIMITS = supervisor_checks.CheckLimits.of(LIMITS)
KERNELS = {
    "excursion": (braking._excursions, ["float"] * 4),
    "brake": (braking._brake_steps, ["float"] * 5),
    "stoppable": (braking._stoppable_speeds, ["float"] * 3),
    "goal": (smoother._goal_form, ["float"] * 10 + ["dt"]),
    "accept": (smoother._accept_form, ["bool"] + ["float"] * 11),
    "kalman": (force_filter._kalman_step, ["float"] * 6 + ["bool"] + ["float"] * 3 + ["dt"]),
    "sense": (supervisor_checks.sense, [CHECK_LIMITS, "now", "state", supervisor_checks.Reading, "float", "float",
                                        "float"]),
    "checks": (supervisor_checks.checks, [CHECK_LIMITS, "now", "state", supervisor_checks.Reading, supervisor_checks.Sensed,
                                    supervisor_checks.SensorMemory, supervisor_checks.Motion, supervisor_checks.Contact,
                                    supervisor_checks.Command, supervisor_checks.Requests]),
    "kinematic": (supervisor_checks.kinematic, [CHECK_LIMITS] + ["float"] * 6),
    "at_rest": (supervisor_checks.at_rest, ["float"] * 4),
}
"""Every kernel of the safety layer (but `geometry`, whose block ring is (N, blocks): tests/test_geometry_check.py)
and what each argument holds: per-robot floats, masks, counters or states, a
group of them (a NamedTuple, by its fields' annotations), or one value for all (limits, the clock, the period)."""
_KIND_OF_ANNOTATION = {"BoolArray": "bool", "NDArray[np.int64]": "count", "Array": "float"}


def _values(kind, rng: np.random.Generator):
    if isinstance(kind, type) and issubclass(kind, tuple):
        fields = kind.__annotations__.values()  # ForwardRefs of the supervisor's type aliases
        return kind(*(_values(_KIND_OF_ANNOTATION[a.__forward_arg__], rng) for a in fields))
    if not isinstance(kind, str):
        return kind
    if kind in ("now", "dt"):
        return 0.5 if kind == "now" else 0.002
    if kind == "bool":
        return rng.random(N) < 0.5
    if kind == "count":
        return rng.integers(0, 4, N)
    if kind == "state":
        return rng.integers(0, 6, N).astype(np.int8)
    values = rng.choice([1e-3, 0.1, 1.0, 10.0, 1e3], N) * rng.normal(size=N)
    values[rng.permutation(N)[:len(SPECIAL) * 3]] = np.tile(SPECIAL, 3)
    return values


def _at(value, i: int | None):
    """One robot's share of an argument (element i as a 1-element array), or a copy of the whole batch (None)."""
    if isinstance(value, tuple) and hasattr(value, "_fields"):
        return type(value)(*(_at(v, i) for v in value))
    if isinstance(value, np.ndarray):
        return value.copy() if i is None else value[..., i:i + 1].copy()
    return value


def _arrays(value) -> list[np.ndarray]:
    """Every array in a result or an argument, in order (an argument's arrays may be written in place)."""
    if isinstance(value, tuple):
        return [a for v in value for a in _arrays(v)]
    return [value] if isinstance(value, np.ndarray) else []


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal values with equal signs of zero; NaN where NaN (a NaN's sign and payload mean nothing)."""
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind != "f":
        return bool(np.array_equal(a, b))
    nan = np.isnan(a)
    return bool(np.array_equal(nan, np.isnan(b)) and np.array_equal(a[~nan], b[~nan])
                and np.array_equal(np.signbit(a[~nan]), np.signbit(b[~nan])))


@pytest.mark.parametrize("name", KERNELS)
def test_one_robot_gets_the_batch_bits_and_the_python_source_computes_them_too(name):
    kernel, kinds = KERNELS[name]
    args = [_values(kind, np.random.default_rng(3)) for kind in kinds]
    batch_args = [_at(a, None) for a in args]
    batch = _arrays(kernel(*batch_args)) + _arrays(tuple(batch_args))
    exact = 0
    with np.errstate(all="ignore"):
        for i in range(N):
            one_args = [_at(a, i) for a in args]
            one = _arrays(kernel(*one_args)) + _arrays(tuple(one_args))
            element = [b[..., i:i + 1] for b in batch]
            assert all(_same_bits(b, o) for b, o in zip(element, one, strict=True)), (name, i)
            python_args = [_at(a, i) for a in args]
            try:
                python = _arrays(kernel.py_func(*python_args)) + _arrays(tuple(python_args))
            except ValueError:  # math.sqrt of a negative number raises in Python; compiled, it is NaN
                continue
            exact += 1
            assert all(_same_bits(p, o) for p, o in zip(python, one, strict=True)), (name, i)
    assert exact > N // 2


SCALAR_FORMS = {f: n for f, n in [(braking._advance, 5), (braking._mirrored, 3), (braking._segments, 4),
                                   (braking.excursion_form, 4), (braking.brake_form, 5), (braking.stoppable_form, 3),
                                   (supervisor_checks.at_rest_form, 4)]}
"""The scalar kernels the batch kernels call, and how many floats each takes."""


@pytest.mark.parametrize("form", SCALAR_FORMS, ids=lambda f: f.__name__)
def test_scalar_forms_compute_what_their_python_source_computes(form):
    inputs = [_values("float", np.random.default_rng(5)).tolist() for _ in range(SCALAR_FORMS[form])]
    exact = 0
    with np.errstate(all="ignore"):
        for args in zip(*inputs):
            try:
                python = form.py_func(*args)
            except (ArithmeticError, ValueError):  # where Python raises, compiled code gives numpy's inf or NaN
                continue
            exact += 1
            assert _same_bits(np.array(form(*args), dtype=float), np.array(python, dtype=float)), (form, args)
    assert exact > N // 2


def test_cbrt_and_power_are_the_c_library_functions_python_uses():
    """numba's and numpy's own cbrt, and numba's `**` with an integer exponent, round differently from Python."""
    rng = np.random.default_rng(11)
    values = np.concatenate([rng.uniform(-1e3, 1e3, 2000), 10.0 ** rng.uniform(-12, 6, 2000), SPECIAL]).tolist()
    for x in values:
        assert _same_bits(np.array(cbrt(x)), np.array(math.cbrt(x))), x
        for exponent in (2, 3, 4):
            try:
                want = x ** exponent
            except OverflowError:
                continue
            assert _same_bits(np.array(power(x, exponent)), np.array(want)), (x, exponent)


def test_maximum_and_minimum_propagate_nan_like_numpy():
    for a in SPECIAL:
        for b in SPECIAL:
            for ours, numpy in ((maximum, np.maximum), (minimum, np.minimum)):
                assert _same_bits(np.array(ours(a, b)), np.array(numpy(a, b))), (ours, a, b)


@pytest.mark.parametrize("accel_limit, jerk_limit", [(1.0, 50.0), (0.3, 5.0), (4.0, 400.0)])
def test_one_robot_stop_matches_the_batch_form_element_by_element(accel_limit, jerk_limit):
    rng = np.random.default_rng(7)
    speed = np.concatenate([rng.uniform(-0.3, 0.3, 400), SPECIAL])
    accel = np.concatenate([rng.uniform(-4.0, 4.0, 400), rng.permutation(SPECIAL)])
    with np.errstate(all="ignore"):
        batch = [*stopping_excursion_m(speed, accel, accel_limit, jerk_limit),
                 *brake_step(speed, accel, 0.002, accel_limit, jerk_limit),
                 stoppable_speed_m_per_s(np.abs(speed), accel_limit, jerk_limit)]
        for i in range(speed.size):
            one = (np.array([speed[i]]), np.array([accel[i]]))
            single = [*stopping_excursion_m(*one, accel_limit, jerk_limit),
                      *brake_step(*one, 0.002, accel_limit, jerk_limit),
                      stoppable_speed_m_per_s(np.abs(one[0]), accel_limit, jerk_limit)]
            assert all(_same_bits(b[i:i + 1], s) for b, s in zip(batch, single)), i


def test_inputs_broadcast_to_numpy_shapes():
    shape, inputs = flat_inputs(np.array([1.0, 2.0]), 2, np.array([[3.0], [4.0]]))
    assert shape == (2, 2) and [x.tolist() for x in inputs] == [[1.0, 2.0, 1.0, 2.0], [2.0] * 4, [3.0, 3.0, 4.0, 4.0]]
    assert flat_inputs(1.0, 2.0)[0] == ()
    assert [r.shape for r in stopping_excursion_m(0.1, 0.0, 1.0, 50.0)] == [(), ()]
    assert [r.shape for r in brake_step(np.array([0.1]), 0.0, 0.002, 1.0, 50.0)] == [(1,)] * 3


def test_a_kernel_cache_goes_stale_when_any_module_of_the_safety_layer_changes(tmp_path):
    """A kernel's cached code holds its callees' from other modules, so its stamp covers them all."""
    for name in ("a.py", "b.py"):
        (tmp_path / name).write_text("x = 1\n")
    before = package_digest.__wrapped__(tmp_path)
    (tmp_path / "b.py").write_text("x = 2\n")
    assert package_digest.__wrapped__(tmp_path) != before
    kernels = [k for k, _ in KERNELS.values()] + list(SCALAR_FORMS) + [cbrt, power, maximum, minimum]
    assert {k._cache._impl.locator.get_source_stamp() for k in kernels} == {package_digest()}


FAULT_RESPONSES = """
import sys
sys.path.insert(0, "tests")
from supervisor_bench import SITE_Z_M, Bench
from auscult.safety import braking, elementwise, force_filter, smoother, supervisor_checks
from auscult.safety.state import State
kernels = [v for m in (braking, elementwise, force_filter, smoother, supervisor_checks) for v in vars(m).values()
           if hasattr(v, "signatures")]
hold_above_m = float(Bench().sup._hold_above_m[0])  # where a stop out of contact may hold
for start_m, fault_state in ((hold_above_m + 0.003, State.HOLD), (SITE_Z_M + 0.001, State.RETRACT)):
    bench = Bench().approach(start_m)
    bench.tick(force_n=0.0)
    compiled = {k: len(k.signatures) for k in kernels}
    bench.sup.request_stop(True)
    states = {int(bench.tick(force_n=0.0).state[0]) for _ in range(400)}
    assert int(fault_state) in states, states
    assert {k: len(k.signatures) for k in kernels} == compiled, "a fault response compiled a kernel"
"""


def test_a_fault_response_compiles_no_kernel_the_first_tick_has_not(tmp_path):
    """A robot's first hold or retract must not stall its control cycle on a compile or a cache load."""
    subprocess.run([sys.executable, "-c", FAULT_RESPONSES], check=True, timeout=600, cwd=Path(__file__).parent.parent)
