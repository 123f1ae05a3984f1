"""F/T sensor model: noise, latency, bandwidth, bias and drift each do exactly what the docstring says."""

from __future__ import annotations

import numpy as np


def step_with(model, wrench, rng):
    """Step with standard-normal draws from rng, as the core supplies them."""
    wrench = np.asarray(wrench, dtype=float)
    return model.step(wrench, rng.standard_normal(wrench.shape))
import pytest

from auscult.errors import ConfigError
from auscult.sim.sensor_model import FORCE_Z, BatchSensorModel, SensorParams

DT_S = 0.002


def make_params(n: int, **overrides: float) -> SensorParams:
    values = {**vars(SensorParams.ideal(1)), **{k: np.array([v]) for k, v in overrides.items()}}
    return SensorParams(**{k: np.repeat(v, n) for k, v in values.items()})


def make_model(params: SensorParams, initial: np.ndarray | None = None, max_latency_s: float = 0.02):
    n = params.bias_n.size
    model = BatchSensorModel(n, DT_S, max_latency_s=max_latency_s)
    model.reset(np.ones(n, bool), params, np.zeros((n, 6)) if initial is None else initial)
    return model


def test_noise_std_matches_per_axis_and_env():
    n, steps = 400, 250
    force_noise_n = np.where(np.arange(n) % 2 == 0, 0.3, 1.0)
    params = SensorParams(**{**vars(make_params(n)), "force_noise_n": force_noise_n,
                             "torque_noise_nm": np.full(n, 0.02)})
    model = make_model(params, initial=np.full((n, 6), 5.0))
    rng = np.random.default_rng(0)
    measured = np.stack([step_with(model, np.full((n, 6), 5.0), rng) for _ in range(steps)])
    error = measured - 5.0
    assert np.std(error[:, ::2, :3]) == pytest.approx(0.3, rel=0.02)
    assert np.std(error[:, 1::2, :3]) == pytest.approx(1.0, rel=0.02)
    assert np.std(error[:, :, 3:]) == pytest.approx(0.02, rel=0.02)
    assert abs(np.mean(error[:, :, :3])) < 0.01


@pytest.mark.parametrize(("latency_s", "steps"), [(0.0, 0), (0.002, 1), (0.0069, 3), (0.005, 3), (0.02, 10)])
def test_latency_delays_a_step_by_the_rounded_number_of_steps(latency_s, steps):
    model = make_model(make_params(1, latency_s=latency_s))
    np.testing.assert_array_equal(model.latency_steps, [steps])
    rng = np.random.default_rng(0)
    outputs = [step_with(model, np.full((1, 6), float(k >= 5)), rng)[0, FORCE_Z] for k in range(20)]
    assert outputs.index(1.0) == 5 + steps
    assert set(outputs) == {0.0, 1.0}


def test_per_env_latency_in_one_batch():
    latency_s = np.array([0.0, 0.004, 0.01, 0.002])
    model = make_model(SensorParams(**{**vars(make_params(4)), "latency_s": latency_s}))
    rng = np.random.default_rng(0)
    history = np.stack([step_with(model, np.full((4, 6), float(k)), rng) for k in range(30)])
    for env, steps in enumerate([0, 2, 5, 1]):
        np.testing.assert_array_equal(history[steps:, env, 0], np.arange(30 - steps))
        np.testing.assert_array_equal(history[:steps, env, 0], 0.0)  # the buffer starts full of the initial wrench


def test_low_pass_step_response_reaches_63_percent_at_time_constant():
    bandwidth_hz = np.array([2.0, 10.0, 30.0])
    model = make_model(SensorParams(**{**vars(make_params(3)), "bandwidth_hz": bandwidth_hz}))
    rng = np.random.default_rng(0)
    response = np.stack([step_with(model, np.ones((3, 6)), rng)[:, FORCE_Z] for _ in range(400)])
    t_s = DT_S * np.arange(1, 401)
    np.testing.assert_allclose(response, 1 - np.exp(-2 * np.pi * bandwidth_hz * t_s[:, None]), atol=1e-12)
    crossing_s = t_s[np.argmax(response >= 1 - np.exp(-1), axis=0)]
    np.testing.assert_allclose(crossing_s, 1 / (2 * np.pi * bandwidth_hz), atol=DT_S)


def test_bias_and_drift_exact_without_noise():
    model = make_model(make_params(2, bias_n=0.7, drift_n_per_s=-0.05, latency_s=0.004), initial=np.full((2, 6), 5.0))
    rng = np.random.default_rng(0)
    outputs = np.stack([step_with(model, np.full((2, 6), 5.0), rng) for _ in range(1000)])
    t_s = DT_S * np.arange(1, 1001)
    expected = np.repeat(5.0 + 0.7 - 0.05 * t_s[:, None], 2, axis=1)
    np.testing.assert_allclose(outputs[:, :, FORCE_Z], expected, rtol=0, atol=1e-12)
    others = [i for i in range(6) if i != FORCE_Z]
    np.testing.assert_array_equal(outputs[:, :, others], 5.0)


def test_masked_reset_only_touches_masked_envs():
    n = 5
    params = make_params(n, force_noise_n=0.2, bias_n=0.3, drift_n_per_s=0.01, bandwidth_hz=20.0, latency_s=0.006)
    a, b = make_model(params), make_model(params)
    rng_a, rng_b = np.random.default_rng(1), np.random.default_rng(1)
    wrench = np.random.default_rng(2).normal(size=(40, n, 6))
    for k in range(20):
        np.testing.assert_array_equal(step_with(a, wrench[k], rng_a), step_with(b, wrench[k], rng_b))
    mask = np.array([False, True, False, False, True])
    initial = np.full((n, 6), 4.0)
    a.reset(mask, make_params(n), initial)  # ideal sensor for the masked envs
    for k in range(20, 40):
        out_a, out_b = step_with(a, wrench[k], rng_a), step_with(b, wrench[k], rng_b)
        np.testing.assert_array_equal(out_a[~mask], out_b[~mask])
        np.testing.assert_array_equal(out_a[mask], wrench[k][mask])


def test_reset_starts_from_initial_wrench_without_a_jump():
    initial = np.array([[1.0, -2.0, 5.0, 0.1, 0.2, -0.3]])
    model = make_model(make_params(1, bandwidth_hz=5.0, latency_s=0.01), initial=initial)
    rng = np.random.default_rng(0)
    for _ in range(10):
        np.testing.assert_array_equal(step_with(model, initial, rng), initial)


def test_invalid_params_and_latency_beyond_buffer():
    with pytest.raises(ConfigError, match=r"bandwidth_hz.*> 0.*0\.0"):
        make_params(1, bandwidth_hz=0.0)
    with pytest.raises(ConfigError, match="max_latency_s"):
        make_model(make_params(1, latency_s=0.03))


def test_a_noise_draw_of_the_wrong_shape_is_refused_before_the_compiled_loop_reads_it():
    model = make_model(make_params(3))
    with pytest.raises(ValueError, match=r"unit_noise must have shape \(3, 6\)"):
        model.step(np.zeros((3, 6)), np.zeros((2, 6)))
