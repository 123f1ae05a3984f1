"""The geometric second opinion on the force (docs/safety.md §8b): the flange's window-mean sinking, at the softest
chest, implies a force rise the sensed force must show."""

from __future__ import annotations

import numpy as np
import pytest
from supervisor_bench import DT_S, SITE_Z_M, Bench, limits_with

from auscult.safety.fault import Fault
from auscult.safety.state import State

# A 3 s window (the least the limits allow: two of the shortest 1.5 s breaths) of six 0.5 s blocks, 0.5 s after the
# hand-over; the hold budget far away.
LIMITS = limits_with(sensor_check__geometry_window_s=3.0, sensor_check__geometry_settle_s=0.5,
                     drift__force_budget_n=30.0)
K_MIN = LIMITS.patient.min_stiffness_n_per_m
TOL_N = LIMITS.sensor_check.geometry_tolerance_n
REFERENCE_S = 0.5 + 3.0
"""The reference window is complete at the block that ends 3.5 s after the hand-over."""
SINK_M_PER_S = 0.001


def run(force_per_m: float, seconds: float = 12.0, sink_m_per_s: float = SINK_M_PER_S):
    """Track with a perfect arm whose target sinks at sink_m_per_s once the reference is taken, the raw force rising
    by force_per_m for every metre it sank: (times, gaps, first SENSOR_LIE tick or None)."""
    bench = Bench(limits=LIMITS).tracking()
    z0, times, gaps = bench.z_m[0], [], []
    for k in range(int(seconds / DT_S)):
        t = (k + 1) * DT_S
        sink = sink_m_per_s * max(t - REFERENCE_S, 0.0)
        dz = -sink_m_per_s * DT_S if t > REFERENCE_S else 0.0
        out = bench.tick(force_n=5.0 + force_per_m * (z0 - bench.z_m[0]), dz_m=dz)
        times.append(t)
        gaps.append(bench.sup.geometry_gap_n[0])
        if out.faults[0]:
            assert Fault(int(out.faults[0])) == Fault.SENSOR_LIE and out.state[0] == State.RETRACT
            return np.array(times), np.array(gaps), k
        assert abs(bench.z_m[0] - (z0 - sink)) < 2e-4  # the arm follows the sinking target
    return np.array(times), np.array(gaps), None


def test_a_reading_that_does_not_rise_with_the_flanges_sinking_is_a_lie_once_the_gap_reaches_the_tolerance():
    times, gaps, lie = run(force_per_m=0.0)
    assert lie is not None
    # The gap is k_min × the window mean's sinking; the window's mean lags the sinking by half a window (1.5 s) and
    # a comparison comes every block: it trips at the first block end where k_min·v·(t − 3.5 − 1.5) ≥ tol.
    expected_s = REFERENCE_S + 1.5 + TOL_N / (K_MIN * SINK_M_PER_S)
    assert times[lie] == pytest.approx(expected_s, abs=0.5 + 2 * DT_S)
    assert gaps[lie] >= TOL_N and np.nanmax(gaps[:lie]) < TOL_N
    assert np.all(np.isnan(gaps[times < REFERENCE_S + 0.5]))  # no comparison before the reference and a block


def test_a_reading_that_rises_as_a_chest_at_least_as_stiff_as_the_softest_would_is_believed():
    # A slower sinking (0.9 mm over the run), so that even the stiff chest's force stays below the soft limit.
    times, gaps, lie = run(force_per_m=K_MIN, seconds=8.0, sink_m_per_s=2e-4)
    assert lie is None and np.nanmax(np.abs(gaps)) < 0.05
    times, gaps, lie_stiff = run(force_per_m=3 * K_MIN, seconds=8.0, sink_m_per_s=2e-4)
    assert lie_stiff is None and np.nanmax(gaps) < 0.0  # a stiffer chest only widens the margin


def test_a_new_contact_takes_a_new_reference():
    bench = Bench(limits=LIMITS).tracking()
    bench.run(int(5.0 / DT_S))
    assert np.isfinite(bench.sup.geometry_gap_n[0])
    bench.sup.reset(True)
    bench.sup.start_tracking(True, bench.now_s, SITE_Z_M - 0.001, 5.0)
    bench.run(10)
    assert np.isnan(bench.sup.geometry_gap_n[0])
