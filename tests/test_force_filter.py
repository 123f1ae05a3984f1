"""Force Kalman filter: accuracy against analytic bounds, NaN handling, and batch == filterpy."""

import math

import numpy as np
import pytest

from auscult.safety.force_filter import BatchForceKalmanFilter, ForceKalmanFilter, KalmanNoise

DT_S = 0.002
SIGMA_N = 0.2
# The paper's training scenario (docs/reference.md §1): 3800 N/m, ±1 cm, T = 4 s.
NOISE = KalmanNoise.for_breathing(SIGMA_N, stiffness_n_per_m=3800.0, amplitude_m=0.01, period_s=4.0)


def steady_state_covariance(noise: KalmanNoise, dt_s: float) -> np.ndarray:
    """Posterior covariance the filter converges to, by iterating the Riccati recursion independently."""
    f = np.array([[1.0, dt_s], [0.0, 1.0]])
    q = noise.force_rate_noise_n_per_s2**2 * np.array([[dt_s**3 / 3, dt_s**2 / 2], [dt_s**2 / 2, dt_s]])
    r = noise.measurement_noise_n**2
    p = np.eye(2)
    for _ in range(3000):
        p = f @ p @ f.T + q
        k = p[:, :1] / (p[0, 0] + r)
        p = p - k @ p[:1, :]
    return p


def run(true_force_n: np.ndarray, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    kf = ForceKalmanFilter(DT_S, NOISE)
    outputs = [kf.update(z) for z in true_force_n + SIGMA_N * rng.standard_normal(true_force_n.size)]
    return np.array([[o.force_n, o.rate_n_per_s] for o in outputs])


def test_for_breathing_follows_the_scenario_numbers():
    omega = 2 * math.pi / 4.0
    assert NOISE.initial_rate_std_n_per_s == pytest.approx(3800 * 0.01 * omega)
    assert NOISE.force_rate_noise_n_per_s2 == pytest.approx(3800 * 0.01 * omega**2 / math.sqrt(omega))


def test_noise_validation():
    with pytest.raises(ValueError):
        KalmanNoise(0.0, 1.0, 1.0)
    with pytest.raises(ValueError):
        KalmanNoise(0.1, math.inf, 1.0)
    with pytest.raises(ValueError):
        KalmanNoise(0.1, 1.0, math.nan)


def test_tracks_a_constant_with_less_than_raw_variance():
    est = run(np.full(6000, 5.0))[1000:]
    error = est[:, 0] - 5.0
    p_ss = steady_state_covariance(NOISE, DT_S)
    assert abs(error.mean()) < 0.02
    # On a constant the real process noise is zero, so the error variance must not exceed the filter's own P11.
    assert error.var() < p_ss[0, 0] < SIGMA_N**2
    assert abs(est[:, 1].mean()) < 3 * math.sqrt(p_ss[1, 1]) / 10


def test_tracks_a_ramp_without_lag():
    slope_n_per_s = 20.0
    t = np.arange(6000) * DT_S
    est = run(5.0 + slope_n_per_s * t, seed=1)[1000:]
    error = est[:, 0] - (5.0 + slope_n_per_s * t[1000:])
    # A constant-rate model has no steady-state bias on a ramp; a filter without the rate state would lag by
    # slope / bandwidth ≈ 20 N/s · 10 ms = 0.2 N here.
    assert abs(error.mean()) < 0.02
    assert error.var() < SIGMA_N**2
    assert est[:, 1].mean() == pytest.approx(slope_n_per_s, abs=1.0)


def test_follows_the_breathing_force_better_than_the_raw_sensor():
    t = np.arange(6000) * DT_S
    true = 5.0 + 3800 * 0.01 * np.sin(2 * math.pi * t / 4.0)
    est = run(true, seed=2)[1000:]
    assert np.sqrt(np.mean((est[:, 0] - true[1000:]) ** 2)) < 0.6 * SIGMA_N


def test_first_valid_sample_initialises():
    kf = ForceKalmanFilter(DT_S, NOISE)
    out = kf.update(math.nan)
    assert not out.valid and math.isfinite(out.force_n) and math.isfinite(out.rate_n_per_s)
    out = kf.update(3.0)
    assert out.valid and out.force_n == 3.0 and out.rate_n_per_s == 0.0


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_invalid_sample_predicts_then_next_valid_sample_reinitialises(bad):
    kf = ForceKalmanFilter(DT_S, NOISE)
    kf.reset(5.0)
    for k in range(200):
        last = kf.update(5.0 + 10.0 * k * DT_S)
    out = kf.update(bad)
    assert not out.valid
    assert out.force_n == pytest.approx(last.force_n + DT_S * last.rate_n_per_s, abs=1e-12)
    assert out.rate_n_per_s == last.rate_n_per_s
    out = kf.update(bad)
    assert not out.valid and math.isfinite(out.force_n)
    out = kf.update(7.5)
    assert out.valid and out.force_n == 7.5 and out.rate_n_per_s == 0.0
    # Initialised again: the following sample is filtered, not copied.
    assert kf.update(8.5).force_n < 8.5


def test_reset_rejects_non_finite():
    with pytest.raises(ValueError):
        ForceKalmanFilter(DT_S, NOISE).reset(math.nan)
    with pytest.raises(ValueError):
        BatchForceKalmanFilter(2, DT_S, NOISE).reset([True, False], [math.nan, 0.0])


@pytest.mark.parametrize("n", [7, 1])  # 1: the robot's call of the kernel (auscult.safety.elementwise)
def test_batch_matches_filterpy(n):
    steps = 600
    rng = np.random.default_rng(3)
    noises = [
        KalmanNoise(rng.uniform(0.05, 1.0), rng.uniform(5.0, 200.0), rng.uniform(1.0, 80.0)) for _ in range(n)
    ]
    singles = [ForceKalmanFilter(DT_S, noise) for noise in noises]
    batch = BatchForceKalmanFilter(n, DT_S, noises)
    true = 5.0 + np.cumsum(rng.normal(0.0, 0.05, (steps, n)), axis=0)
    measured = true + rng.normal(0.0, 0.3, (steps, n))
    measured[rng.random((steps, n)) < 0.05] = np.nan
    measured[rng.random((steps, n)) < 0.01] = np.inf
    measured[:3, 0] = np.nan  # env 0 starts with invalid samples before any initialisation
    checked_invalid = 0
    for k in range(steps):
        if k % 97 == 50:
            mask = rng.random(n) < 0.5
            forces = rng.uniform(0.0, 10.0, n)
            batch.reset(mask, forces)
            for i in np.flatnonzero(mask):
                singles[i].reset(forces[i])
        out = batch.update(measured[k])
        for i, single in enumerate(singles):
            expected = single.update(measured[k, i])
            assert out.valid[i] == expected.valid
            assert out.force_n[i] == pytest.approx(expected.force_n, rel=1e-9, abs=1e-9)
            assert out.rate_n_per_s[i] == pytest.approx(expected.rate_n_per_s, rel=1e-9, abs=1e-9)
        checked_invalid += int((~out.valid).sum())
    assert checked_invalid > 0.04 * n * steps
