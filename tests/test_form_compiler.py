"""The compiled batch path of `auscult.safety.elementwise.evaluate` (`form_compiler`) gives, element by element, exactly
what one robot's float path gives, for every closed form of the safety layer, NaN, inf and signed zeros included."""

from __future__ import annotations

import functools
import inspect
import os
import subprocess
import sys

import numpy as np
import pytest
from supervisor_bench import LIMITS

from auscult.safety import braking, force_filter, smoother, supervisor
from auscult.safety.elementwise import FloatOps, evaluate
from auscult.safety.form_compiler import run_batch

N = 300
BOOLS = {"controlled", "fresh", "finite", "trusted", "arrived", "end_of_travel", "prev_ok", "stop_pending", "joint_bad",
         "outside_xy", "ok", "initialised"}
COUNTS = {"hard_count", "torque_count"}
SPECIAL = np.array([0.0, -0.0, 1e-12, -1e-12, np.nan, np.inf, -np.inf, 5.0, -5.0, 0.002])

FORMS = [
    functools.partial(supervisor._sense_form, LIMITS),
    functools.partial(supervisor._checks_form, LIMITS),
    functools.partial(supervisor._kinematic_form, LIMITS),
    supervisor._at_rest_form,
    smoother._goal_form,
    smoother._accept_form,
    braking.excursion_form,
    braking.brake_form,
    braking.stoppable_form,
    force_filter._kalman_step,
]


def _inputs(form, rng: np.random.Generator) -> list[np.ndarray]:
    """N values per input: booleans, counters and states where the form takes them, else floats of several scales
    with special values mixed in (every input gets its own permutation, so specials meet ordinary values)."""
    function = form.func if isinstance(form, functools.partial) else form
    names = list(inspect.signature(function).parameters)[len(getattr(form, "args", ())) + 1:]
    inputs = []
    for name in names:
        if name in BOOLS:
            inputs.append(rng.random(N) < 0.5)
        elif name in COUNTS:
            inputs.append(rng.integers(0, 4, N))
        elif name == "state":
            inputs.append(rng.integers(0, 6, N).astype(np.int8))
        else:
            values = rng.choice([1e-3, 0.1, 1.0, 10.0, 1e3], N) * rng.normal(size=N)
            values[rng.permutation(N)[:SPECIAL.size * 3]] = np.tile(SPECIAL, 3)
            inputs.append(values)
    return inputs


def _as_tuple(result) -> tuple:
    return result if isinstance(result, tuple) else (result,)


@pytest.mark.parametrize("form", FORMS, ids=lambda f: getattr(f, "func", f).__name__)
def test_the_compiled_batch_equals_the_float_path_element_by_element(form):
    inputs = _inputs(form, np.random.default_rng(3))
    with np.errstate(all="ignore"):
        compiled = run_batch(form, N, inputs)
        assert compiled is not None, "the form ran on numpy, not compiled"
        batch = _as_tuple(compiled)
        numpy_path = _as_tuple(form(np, *inputs))
        exact = 0
        for i in range(N):
            scalars = [x[i].item() for x in inputs]
            try:
                one = _as_tuple(form(FloatOps, *scalars))
            except (ArithmeticError, ValueError):  # where floats raise, one robot runs numpy's path (its own cbrt)
                for b, s in zip(batch, _as_tuple(evaluate(form, *scalars))):
                    np.testing.assert_allclose(b[i], s, rtol=1e-12, atol=1e-12, equal_nan=True)
                continue
            exact += 1
            for b, s in zip(batch, one):
                same = np.isnan(s) if np.isnan(b[i]) else (b[i] == s and np.signbit(b[i]) == np.signbit(s))
                assert same, (i, b[i], s)  # a NaN's sign means nothing
    assert exact > N // 2
    assert [np.asarray(b).dtype for b in batch] == [np.asarray(x).dtype for x in numpy_path]


def test_evaluate_takes_the_compiled_path_for_a_batch_and_broadcasts_its_scalars():
    def affine(ops, x, scale, offset):
        return ops.maximum(x * scale + offset, 0.0)

    x = np.array([-1.0, 0.5, np.nan, 2.0])
    np.testing.assert_array_equal(evaluate(affine, x, 2.0, np.array([1.0])), [0.0, 2.0, np.nan, 5.0])
    np.testing.assert_array_equal(evaluate(affine, x[::2], 1.0, 0.0), [0.0, np.nan])  # a strided view


def test_limits_are_arguments_of_the_compiled_form_not_baked_into_it():
    """The fault checks bound to two limits files with different hard limits share one compiled form and still
    apply each its own limit."""
    force = LIMITS.force.model_copy(update={"hard_limit_n": LIMITS.force.soft_limit_n})
    strict = LIMITS.model_copy(update={"force": force})
    inputs = _inputs(functools.partial(supervisor._checks_form, LIMITS), np.random.default_rng(5))
    names = list(inspect.signature(supervisor._checks_form).parameters)[2:]
    raw = inputs[names.index("raw")]
    raw[:] = (LIMITS.force.soft_limit_n + LIMITS.force.hard_limit_n) / 2  # above the strict limit, below the shipped
    counts = {}
    for limits in (LIMITS, strict):
        with np.errstate(all="ignore"):
            result = run_batch(functools.partial(supervisor._checks_form, limits), N, inputs)
        counts[limits.force.hard_limit_n] = result[1]  # the hard-limit counter
    new = inputs[names.index("arrived")] & inputs[names.index("finite")]
    assert np.all(counts[LIMITS.force.hard_limit_n][new] == 0)
    np.testing.assert_array_equal(counts[strict.force.hard_limit_n][new], inputs[names.index("hard_count")][new] + 1)


CACHED_RUN = """
import numpy as np
from auscult.safety import braking, form_compiler
braking.stoppable_speed_m_per_s(np.linspace(0.0, 0.01, 8), 1.0, 50.0)
batch = form_compiler._compiled_function(braking.stoppable_form, 0)[0]
print(sum(batch.stats.cache_hits.values()), sum(batch.stats.cache_misses.values()))
"""


def test_a_second_process_loads_the_compiled_form_from_the_cache(tmp_path):
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", CACHED_RUN], capture_output=True, text=True, env=env, check=True,
                           timeout=120).stdout.split() for _ in range(2)]
    assert runs == [["0", "1"], ["1", "0"]]  # compiled once, then loaded
    assert list((tmp_path / "auscult" / "closed_forms").glob("braking__stoppable_form_*.py"))


def test_an_unusable_cache_folder_falls_back_to_a_temporary_one(tmp_path, monkeypatch):
    from auscult.safety import form_compiler

    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))  # mkdir under a file fails
    folder = form_compiler._cache_dir()
    assert folder.is_dir() and blocker not in folder.parents


def twice(ops, x):
    return 2.0 * x


def _twice(ops, x):
    return 3.0 * x


def _both(ops, x):
    return twice(ops, x) + _twice(ops, x)


def _powers(ops, x, k):
    y = x
    y **= 3
    return y, k ** 2


def test_rewrites_keep_names_apart_and_powers_as_python_computes_them():
    x = np.linspace(-2.0, 2.0, 7)
    np.testing.assert_array_equal(run_batch(_both, 7, [x]), 2.0 * x + 3.0 * x)  # `twice`, `_twice`: two functions
    k = np.arange(7, dtype=np.int64) + 3_000_000_000  # k ** 2 overflows a float's 53 bits, not an int64
    cubes, squares = run_batch(_powers, 7, [x, k])
    assert cubes.tolist() == [v ** 3 for v in x.tolist()]  # C's pow, also for `**=`
    assert squares.dtype == np.int64 and squares.tolist() == [v ** 2 for v in k.tolist()]


def test_forms_the_rewrite_cannot_take_run_on_numpy():
    scale = 3.0

    def closure(ops, x):  # reads a closure variable, which the rewrite would take for a global
        return scale * x

    x = np.array([1.0, 2.0])
    for form in (closure, lambda ops, x: ops.maximum(x, 1.5), functools.partial(_powers, k=2)):
        assert run_batch(form, 2, [x]) is None
    np.testing.assert_array_equal(evaluate(closure, x), [3.0, 6.0])
    np.testing.assert_array_equal(evaluate(lambda ops, x: ops.maximum(x, 1.5), x), [1.5, 2.0])
    # Limits given as Python ints: numba cannot type the stop's segment tuple, so numpy's path runs it.
    np.testing.assert_allclose(braking.brake_step(np.array([0.1, -0.1]), 0.0, 0.002, 10, 50),
                               braking.brake_step(np.array([0.1, -0.1]), 0.0, 0.002, 10.0, 50.0), rtol=1e-12)


def test_a_form_without_source_runs_on_numpy():
    namespace = {}
    exec("def made(ops, x):\n    return ops.maximum(x, 0.5)\n", namespace)  # noqa: S102 (no file to read it from)
    x = np.array([0.0, 1.0])
    assert run_batch(namespace["made"], 2, [x]) is None
    np.testing.assert_array_equal(evaluate(namespace["made"], x), [0.5, 1.0])


def test_a_cached_file_is_imported_only_if_it_holds_the_generated_source(tmp_path, monkeypatch):
    from auscult.safety import form_compiler

    monkeypatch.setattr(form_compiler, "_cache_dir", lambda: tmp_path)
    source = "VALUE = 1\n"
    planted = tmp_path / f"probe_{form_compiler.hashlib.sha256(source.encode()).hexdigest()[:16]}.py"
    planted.write_text("VALUE = 666\n")  # the expected name, other code
    assert form_compiler._load(source, "probe").VALUE == 1
    assert planted.read_text() == source


def test_other_versions_are_pruned_only_after_a_week(tmp_path):
    from auscult.safety import form_compiler

    keep, recent, old = (tmp_path / f"probe_{c * 16}.py" for c in "abc")
    for path in (keep, recent, old):
        path.write_text("")
    week = form_compiler.PRUNE_AFTER_S
    os.utime(old, (os.path.getatime(old) - week - 60, os.path.getmtime(old) - week - 60))
    (tmp_path / "__pycache__").mkdir()
    stale_cache = tmp_path / "__pycache__" / f"{old.stem}.f-1.py311.nbi"
    stale_cache.write_text("")
    form_compiler._prune(tmp_path, "probe", keep=keep)
    assert keep.exists() and recent.exists() and not old.exists() and not stale_cache.exists()


def test_a_temp_fallback_folder_others_can_write_is_not_used(tmp_path, monkeypatch):
    from auscult.safety import form_compiler

    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    monkeypatch.setattr(form_compiler.tempfile, "gettempdir", lambda: str(tmp_path))
    shared = tmp_path / f"auscult-closed-forms-{os.getuid()}"
    shared.mkdir()
    shared.chmod(0o777)
    folder = form_compiler._cache_dir()
    assert folder != shared and folder.parent == tmp_path and not folder.stat().st_mode & 0o022
