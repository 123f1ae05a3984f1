"""The chunked, caller-shared physics stepper: the numbers of one plain rollout call on any thread count, errors from
a helper reach the caller, a forked child steps with its own helpers, and a dropped stepper stops its threads; and
the core's read-out of the rollout's output."""

from __future__ import annotations

import gc
import multiprocessing
import threading
import time

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from auscult.sim.core import CONTROL_SPEC, AuscultationCore
from auscult.env_config import EnvConfig
from auscult.randomization import load_randomization
from auscult.robots import load_robot
from auscult.sim.world_stepper import WorldStepper

WORLDS = 13  # not a multiple of any chunk count


@pytest.fixture(scope="module")
def worlds():
    """13 randomised worlds in contact, and one control period's inputs recorded from the env."""
    core = AuscultationCore(load_robot("ur5e"), load_randomization("wide"), EnvConfig(), num_worlds=WORLDS, seed=5,
                            num_threads=1)
    rng = np.random.default_rng(0)
    for _ in range(50):
        core.step(rng.normal(0.0, 5e-5, WORLDS))
    return core, core._state.copy(), core._control.copy(), core._warmstart.copy()


def outputs(core: AuscultationCore) -> tuple[np.ndarray, np.ndarray]:
    return np.zeros_like(core._out_state), np.zeros_like(core._out_sensor)


def reference(core, state, control, warmstart):
    out_state, out_sensor = outputs(core)
    rollout.Rollout(nthread=0).rollout(core.models, [mujoco.MjData(core.nominal_model)], state, control,
                                       control_spec=CONTROL_SPEC, nstep=core.substeps, state=out_state,
                                       sensordata=out_sensor, initial_warmstart=warmstart)
    return out_state, out_sensor


def stepped(stepper: WorldStepper, core, state, control, warmstart):
    out_state, out_sensor = outputs(core)
    stepper.step(state, control, warmstart, core.substeps, out_state, out_sensor)
    return out_state, out_sensor


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_any_thread_count_gives_the_numbers_of_one_rollout_call(worlds, threads: int) -> None:
    core, *inputs = worlds
    expected = reference(core, *inputs)
    stepper = WorldStepper(core.models, core.nominal_model, threads, CONTROL_SPEC)
    for _ in range(3):  # the helpers are reused from call to call
        got = stepped(stepper, core, *inputs)
        for a, b in zip(got, expected):
            np.testing.assert_array_equal(a, b)
    assert np.abs(expected[0][:, -1] - inputs[0]).max() > 0  # the worlds did move


def test_an_error_in_a_helper_reaches_the_caller_and_the_stepper_recovers(worlds) -> None:
    core, *inputs = worlds
    stepper = WorldStepper(core.models, core.nominal_model, 2, CONTROL_SPEC)
    stepped(stepper, core, *inputs)
    crew = stepper._crew
    runner, data = crew.workers[1]

    class Broken:
        def rollout(self, *args, **kwargs):
            raise RuntimeError("helper failed")

    crew.workers[1] = (Broken(), data)
    # The caller may take every chunk before the helper wakes: try until the helper has taken one.
    with pytest.raises(RuntimeError, match="helper failed"):
        for _ in range(200):
            stepped(stepper, core, *inputs)
    crew.workers[1] = (runner, data)
    for a, b in zip(stepped(stepper, core, *inputs), reference(core, *inputs)):
        np.testing.assert_array_equal(a, b)


class Slow:
    """A runner that sleeps, then does the real work: makes the caller or a helper late on purpose."""

    def __init__(self, runner, delay_s: float):
        self.runner, self.delay_s = runner, delay_s

    def rollout(self, *args, **kwargs):
        time.sleep(self.delay_s)
        self.runner.rollout(*args, **kwargs)


def test_the_caller_waits_for_a_late_helper_s_chunks(worlds) -> None:
    """The caller takes a chunk every 20 ms, so the helper gets some, and each of them lands 100 ms later."""
    core, *inputs = worlds
    stepper = WorldStepper(core.models, core.nominal_model, 2, CONTROL_SPEC)
    stepped(stepper, core, *inputs)
    crew = stepper._crew
    (caller, caller_data), (helper, helper_data) = crew.workers
    crew.workers[0] = (Slow(caller, 0.02), caller_data)
    crew.workers[1] = (Slow(helper, 0.1), helper_data)
    for a, b in zip(stepped(stepper, core, *inputs), reference(core, *inputs)):
        np.testing.assert_array_equal(a, b)


def test_after_a_stop_the_caller_steps_alone(worlds) -> None:
    """At exit the finalizer stops the helpers; a step that comes later (an atexit hook) must not wait for them."""
    core, *inputs = worlds
    stepper = WorldStepper(core.models, core.nominal_model, 2, CONTROL_SPEC)
    stepped(stepper, core, *inputs)
    stepper._crew.stop()
    assert not any(t.is_alive() for t in stepper._crew.threads)
    for a, b in zip(stepped(stepper, core, *inputs), reference(core, *inputs)):
        np.testing.assert_array_equal(a, b)


def test_outputs_that_rollout_would_copy_are_refused(worlds) -> None:
    core, state, control, warmstart = worlds
    out_state, out_sensor = outputs(core)
    stepper = WorldStepper(core.models, core.nominal_model, 2, CONTROL_SPEC)
    with pytest.raises(ValueError, match="C-contiguous"):
        stepper.step(state, control, warmstart, core.substeps, np.asfortranarray(out_state), out_sensor)
    with pytest.raises(ValueError, match="at least one world"):
        WorldStepper([], core.nominal_model, 2, CONTROL_SPEC)


def _child_digest(stepper, core, inputs, queue) -> None:
    out_state, _ = stepped(stepper, core, *inputs)
    queue.put((float(out_state.sum()), [t.name for t in threading.enumerate()]))


def test_a_forked_child_steps_with_its_own_helpers(worlds) -> None:
    core, *inputs = worlds
    stepper = WorldStepper(core.models, core.nominal_model, 2, CONTROL_SPEC)
    expected = float(stepped(stepper, core, *inputs)[0].sum())  # the parent's helper exists before the fork
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_child_digest, args=(stepper, core, inputs, queue), daemon=True)
    child.start()
    try:
        digest, threads = queue.get(timeout=30)
        child.join(timeout=10)
    finally:
        if child.is_alive():
            child.kill()
    assert child.exitcode == 0
    assert digest == expected
    assert "auscult-physics-1" in threads


def test_a_dropped_stepper_stops_its_helper_threads(worlds) -> None:
    core, *inputs = worlds

    def helpers() -> set[threading.Thread]:
        return {t for t in threading.enumerate() if t.name.startswith("auscult-physics") and t.is_alive()}

    # Only this stepper's threads: a collection below may also stop other objects' helpers (a flaky count).
    before = helpers()
    stepper = WorldStepper(core.models, core.nominal_model, 3, CONTROL_SPEC)
    stepped(stepper, core, *inputs)
    own = helpers() - before
    assert len(own) == 2
    del stepper
    gc.collect()
    assert not any(t.is_alive() for t in own)


def test_the_core_reads_a_period_as_its_mean_force_and_warm_starts_from_the_last_velocity_change() -> None:
    """`AuscultationCore.advance`'s compiled read-out against the rollout output it reads (numpy)."""
    core = AuscultationCore(load_robot("ur5e"), load_randomization("wide"), EnvConfig(), num_worlds=3, seed=2,
                            num_threads=1)
    for _ in range(30):
        result = core.step(np.zeros(3))
    lay, out_state, out_sensor = core.layout, core._out_state, core._out_sensor
    period = out_sensor.mean(axis=1)
    assert np.any(np.ptp(out_sensor[:, :, lay.sensor_contact_force][:, :, 0], axis=1) > 0.005)  # substeps differ
    np.testing.assert_allclose(result.info["contact_force_n"], period[:, lay.sensor_contact_force][:, 0], rtol=1e-12)
    np.testing.assert_allclose(core.flange_vz_m_per_s, out_sensor[:, -1, lay.sensor_flange_linvel][:, 2], rtol=0)
    np.testing.assert_array_equal(core._state, out_state[:, -1])
    qvel = out_state[:, :, core._qvel_cols]
    np.testing.assert_allclose(core._warmstart, (qvel[:, -1] - qvel[:, -2]) / core.physics_dt_s, rtol=1e-12)
