"""Breathing waveform: the paper's sinusoid exactly, and the realistic extensions behaving as documented."""

from __future__ import annotations

import numpy as np


def rngs(seed: int, n: int = 64) -> list[np.random.Generator]:
    """One generator per environment, as the core gives them (extra entries are never read)."""
    return [np.random.default_rng([seed, i]) for i in range(n)]
import pytest

from auscult.sim.breathing import BatchBreathing, BreathingParams, peak_speed_m_per_s
from auscult.errors import ConfigError

DT_S = 0.002


def make_params(n: int, **overrides: float) -> BreathingParams:
    values = dict(amplitude_m=0.01, period_s=4.0, inhale_fraction=0.5, period_variability=0.0,
                  amplitude_variability=0.0, heartbeat_amplitude_m=0.0, heartbeat_rate_hz=0.0)
    values.update(overrides)
    return BreathingParams(**{k: np.full(n, v) for k, v in values.items()})


def run(breathing: BatchBreathing, duration_s: float, dt_s: float = DT_S, n_sub: int = 1) -> np.ndarray:
    """Concatenated sub-step displacements (N, steps·n_sub)."""
    return np.concatenate([breathing.advance(dt_s, n_sub) for _ in range(round(duration_s / dt_s))], axis=1)


@pytest.mark.parametrize("n_sub", [1, 4])
def test_paper_sinusoid_is_exact(n_sub):
    amplitude_m = np.array([0.01, 0.004, 0.02])
    period_s = np.array([4.0, 3.0, 5.0])
    b = BatchBreathing(3)
    b.reset(np.ones(3, bool), BreathingParams.sinusoid(3, amplitude_m, period_s), rngs(0, 3), phase=0.0)
    z = run(b, 12.0, n_sub=n_sub)
    t = DT_S / n_sub * np.arange(1, z.shape[1] + 1)
    expected = amplitude_m[:, None] * np.sin(2 * np.pi * t / period_s[:, None])
    np.testing.assert_allclose(z, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.time_s, 12.0, atol=1e-9)


def test_phase_offset_matches_shifted_sinusoid_and_is_reported():
    phase = np.array([0.0, 0.1, 0.5, 0.9])
    b = BatchBreathing(4)
    b.reset(np.ones(4, bool), BreathingParams.sinusoid(4, 0.01, 4.0), rngs(0, 4), phase=phase)
    np.testing.assert_allclose(b.phase, phase, atol=1e-15)
    z = run(b, 2.5)
    t = DT_S * np.arange(1, z.shape[1] + 1)
    np.testing.assert_allclose(z, 0.01 * np.sin(2 * np.pi * (t / 4.0 + phase[:, None])), atol=1e-12)
    np.testing.assert_allclose(b.phase, (phase + 2.5 / 4.0) % 1.0, atol=1e-12)
    assert np.all((b.phase >= 0) & (b.phase < 1))


def test_asymmetric_inhale_takes_inhale_fraction_of_period():
    f, period_s, dt_s = 0.35, 4.0, 0.001
    b = BatchBreathing(1)
    b.reset(np.ones(1, bool), make_params(1, inhale_fraction=f, period_s=period_s), rngs(0, 1))
    z = run(b, 3 * period_s, dt_s=0.02, n_sub=20)[0]
    t = dt_s * np.arange(1, z.size + 1)
    inner = slice(1, -1)
    troughs = t[inner][(z[inner] < z[:-2]) & (z[inner] <= z[2:])]
    peaks = t[inner][(z[inner] > z[:-2]) & (z[inner] >= z[2:])]
    assert np.max(z) == pytest.approx(0.01, abs=1e-9) and np.min(z) == pytest.approx(-0.01, abs=1e-9)
    rises = [peaks[peaks > tr][0] - tr for tr in troughs if np.any(peaks > tr)]
    assert len(rises) >= 2
    np.testing.assert_allclose(rises, f * period_s, atol=2 * dt_s)
    np.testing.assert_allclose(np.diff(troughs), period_s, atol=2 * dt_s)


def test_continuous_and_c1_under_variability():
    n, n_sub = 64, 20
    params = make_params(n, amplitude_m=0.005, period_s=2.0, inhale_fraction=0.35, period_variability=0.21,
                         amplitude_variability=0.33, heartbeat_amplitude_m=0.0005, heartbeat_rate_hz=1.5)
    b = BatchBreathing(n)
    b.reset(np.ones(n, bool), params, rngs(1, n))
    z = run(b, 20.0, dt_s=0.01, n_sub=n_sub)
    h = 0.01 / n_sub
    speed = peak_speed_m_per_s(params)
    assert np.all(np.abs(np.diff(z, axis=1)) <= speed[:, None] * h)
    # C¹: a slope jump of v would add ~v·h to a second difference; smooth motion keeps it within max|z''|·h².
    half_min_s = 0.35 * 0.4 * 2.0
    accel_max = 0.005 * (1 + 3 * 0.33) * (np.pi / half_min_s) ** 2 + 0.0005 * (2 * np.pi * 1.5) ** 2
    assert np.max(np.abs(np.diff(z, n=2, axis=1))) <= accel_max * h**2 * 1.01
    assert np.ptp(np.std(z, axis=1)) > 0  # the envs really differ


def test_period_statistics_match_variability():
    n, period_s, variability = 200, 1.0, 0.1
    b = BatchBreathing(n)
    b.reset(np.ones(n, bool), make_params(n, period_s=period_s, period_variability=variability),
            rngs(2, n))
    z = run(b, 40.0, dt_s=0.05, n_sub=50)
    dt_s = 0.001
    periods = []
    for row in z:
        inner = row[1:-1]
        trough_t = dt_s * (1 + np.flatnonzero((inner < row[:-2]) & (inner <= row[2:])))
        periods.append(np.diff(trough_t))
    periods = np.concatenate(periods)
    assert periods.size > 5000
    assert np.mean(periods) == pytest.approx(period_s, rel=0.01)
    assert np.std(periods) == pytest.approx(variability * period_s, rel=0.05)


def test_heartbeat_frequency_and_amplitude_by_fft():
    rate_hz, amplitude_m, duration_s = 1.25, 0.001, 20.0
    b = BatchBreathing(1)
    b.reset(np.ones(1, bool), make_params(1, heartbeat_amplitude_m=amplitude_m, heartbeat_rate_hz=rate_hz),
            rngs(3, 1))
    z = run(b, duration_s, dt_s=0.02, n_sub=10)[0]
    spectrum = np.abs(np.fft.rfft(z)) * 2 / z.size
    freqs = np.fft.rfftfreq(z.size, DT_S)
    band = freqs > 0.6  # above the 0.25 Hz breathing and its leakage
    assert freqs[band][np.argmax(spectrum[band])] == pytest.approx(rate_hz, abs=1e-9)
    assert np.max(spectrum[band]) == pytest.approx(amplitude_m, rel=0.02)


def test_deterministic_under_seed():
    n = 16
    params = make_params(n, period_variability=0.2, amplitude_variability=0.3, heartbeat_amplitude_m=0.001,
                         heartbeat_rate_hz=1.2, period_s=1.0)

    def trace(seed):
        b = BatchBreathing(n)
        b.reset(np.ones(n, bool), params, rngs(seed, n))
        return run(b, 5.0, dt_s=0.01, n_sub=5)

    np.testing.assert_array_equal(trace(7), trace(7))
    assert not np.allclose(trace(7), trace(8))


def test_masked_reset_only_touches_masked_envs():
    n = 6
    params = make_params(n, heartbeat_amplitude_m=0.001, heartbeat_rate_hz=1.3, inhale_fraction=0.4)
    a, b = BatchBreathing(n), BatchBreathing(n)
    for x in (a, b):
        x.reset(np.ones(n, bool), params, rngs(4, n))
        run(x, 1.0)
    mask = np.array([True, False, True, False, False, True])
    new = make_params(n, amplitude_m=0.02, period_s=3.0)
    a.reset(mask, new, rngs(5, n), phase=0.0)
    np.testing.assert_array_equal(a.time_s[mask], 0.0)
    np.testing.assert_array_equal(a.time_s[~mask], b.time_s[~mask])
    za, zb = run(a, 6.0, dt_s=0.01, n_sub=5), run(b, 6.0, dt_s=0.01, n_sub=5)
    np.testing.assert_array_equal(za[~mask], zb[~mask])
    t = DT_S * np.arange(1, za.shape[1] + 1)
    np.testing.assert_allclose(za[mask], np.broadcast_to(0.02 * np.sin(2 * np.pi * t / 3.0), (3, t.size)),
                               atol=1e-12)


def test_peak_speed_of_paper_sinusoid_is_two_pi_alpha_over_t():
    params = BreathingParams.sinusoid(2, 0.01, 4.0)
    np.testing.assert_allclose(peak_speed_m_per_s(params), 2 * np.pi * 0.01 / 4.0, rtol=1e-15)


def test_invalid_params_name_field_and_value():
    with pytest.raises(ConfigError, match=r"inhale_fraction.*in \(0, 1\).*1\.2"):
        make_params(2, inhale_fraction=1.2)
    b = BatchBreathing(2)
    with pytest.raises(ValueError, match="phase"):
        b.reset(np.ones(2, bool), make_params(2), rngs(0, 2), phase=1.0)
