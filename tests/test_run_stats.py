"""The runtime's statistics in bounded memory agree with the same figures computed from every sample kept."""

import math

import numpy as np

from auscult.deploy.summary import HISTOGRAM_BIN_S, ForceStats, LoopStats, RunStats, RunSummary
from auscult.robots import load_robot
from auscult.safety.limits import load_safety_limits, shipped_limits_path
from auscult.safety.state import State

LIMITS = load_safety_limits(shipped_limits_path(load_robot("ur5e").name))


def _run(n: int, seed: int = 0) -> tuple[RunStats, dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed)
    rate = 500.0
    periods = rng.gamma(50.0, 1.0 / (50.0 * rate), n)
    periods[rng.integers(0, n, 20)] = 0.006  # a few overruns
    t = np.cumsum(periods)
    compute = rng.lognormal(math.log(4e-4), 0.4, n)
    forces = rng.normal(LIMITS.force.desired_n, 0.3, n)
    truth = forces + rng.normal(0.0, 0.05, n)
    truth[::97] = np.nan  # the twin's truth arrives at 100 Hz: some cycles have none yet
    settled = rng.random(n) > 0.2
    stats = RunStats(LIMITS, rate)
    for k in range(n):
        stats.tick(float(t[k]), float(compute[k]))
        stats.record(int(State.TRACK), float(forces[k]), float(truth[k]), bool(settled[k]))
    return stats, dict(t=t, compute=compute, forces=forces, truth=truth, settled=settled)


def test_loop_figures_match_the_kept_samples_to_a_bin():
    stats, s = _run(40_000)
    loop = LoopStats.of(stats.loop)
    period = np.diff(s["t"])
    assert math.isclose(loop.achieved_hz, 1.0 / period.mean(), rel_tol=1e-9)
    assert math.isclose(loop.jitter_std_ms, 1e3 * period.std(), rel_tol=1e-6)
    assert abs(loop.period_p99_ms - 1e3 * np.percentile(period, 99)) <= 1e3 * HISTOGRAM_BIN_S
    assert loop.period_max_ms == 1e3 * period.max()
    assert loop.overruns == int(np.sum(period > 1.5 / 500.0))
    for q, got in ((50, loop.compute_p50_ms), (99, loop.compute_p99_ms)):
        assert abs(got - 1e3 * np.percentile(s["compute"], q)) <= 1e3 * HISTOGRAM_BIN_S


def test_force_figures_match_the_kept_samples():
    stats, s = _run(5_000, seed=1)
    for acc, values in ((stats.filtered, s["forces"]), (stats.true, s["truth"])):
        f = values[s["settled"]]
        f = f[np.isfinite(f)]
        got = ForceStats.of(acc)
        assert math.isclose(got.mean_n, f.mean(), rel_tol=1e-9) and math.isclose(got.std_n, f.std(), rel_tol=1e-6)
        assert (got.min_n, got.max_n) == (f.min(), f.max())
        assert math.isclose(got.rmse_n, math.sqrt(np.mean((f - LIMITS.force.desired_n) ** 2)), rel_tol=1e-9)
        assert math.isclose(got.within_band_pct, 100 * np.mean(np.abs(f - LIMITS.force.desired_n)
                                                               <= LIMITS.force.success_band_n))
    assert stats.true_max_n == np.nanmax(s["truth"])


def test_memory_does_not_grow_with_the_run_and_minutes_are_split():
    short, _ = _run(1_000)
    long, s = _run(80_000)  # 160 s at 500 Hz: three minutes
    assert len(long.loop.period.counts) == len(short.loop.period.counts)
    summary = RunSummary.of(long)
    assert len(summary.loop_per_minute) == 3
    assert sum(m for m in (meter.ticks for meter in long.minutes)) == 80_000
    assert all(abs(m.achieved_hz - 500.0) < 10.0 for m in summary.loop_per_minute)
    assert summary.cycles == 80_000 and summary.states_visited == ["TRACK"]
    assert summary.time_in_state_s == {"TRACK": 160.0}
