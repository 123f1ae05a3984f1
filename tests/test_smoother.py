"""Setpoint smoother: kinematic limits, workspace bounds, safe stop on Ruckig errors, batch == single, lag."""

import math

import numpy as np
import pytest
import ruckig
from hypothesis import given, settings
from hypothesis import strategies as st

from auscult.safety.braking import brake_step, stoppable_speed_m_per_s, stopping_excursion_m
from auscult.safety.smoother import AxisLimits, BatchSetpointSmoother, SetpointSmoother
from auscult.safety.smoother_metrics import tracking_lag

DT_S = 0.002
LIMITS = AxisLimits(max_speed_m_per_s=0.1, max_accel_m_per_s2=1.0, max_jerk_m_per_s3=50.0)
Z_MIN_M, Z_MAX_M = -0.02, 0.02
ACCEL, JERK = LIMITS.max_accel_m_per_s2, LIMITS.max_jerk_m_per_s3
FULL_SPEED_STOP_M = float(stopping_excursion_m(LIMITS.max_speed_m_per_s, 0.0, ACCEL, JERK)[1])


FIELDS = ("z_m", "speed_m_per_s", "accel_m_per_s2", "clamped", "fault")


def run(smoother, targets, speeds=None):
    """(z, speed, accel, clamped, fault) per cycle as arrays."""
    speeds = np.zeros(len(targets)) if speeds is None else speeds
    outs = [smoother.step(z, v) for z, v in zip(targets, speeds)]
    return tuple(np.array([getattr(out, field) for out in outs]) for field in FIELDS)


def assert_within_limits(z0_m, z, speed, accel):
    """Reported and finite-difference speed, acceleration and jerk stay within LIMITS every cycle."""
    slack = 1 + 1e-9
    max_speed, max_accel, max_jerk = LIMITS.max_speed_m_per_s, LIMITS.max_accel_m_per_s2, LIMITS.max_jerk_m_per_s3
    assert np.all(np.abs(speed) <= max_speed * slack)
    assert np.all(np.abs(accel) <= max_accel * slack)
    assert np.all(np.abs(np.diff(accel)) / DT_S <= max_jerk * slack)
    path = np.concatenate(([z0_m], z))
    assert np.all(np.abs(np.diff(path)) / DT_S <= max_speed * slack)
    assert np.all(np.abs(np.diff(path, 2)) / DT_S**2 <= max_accel * slack + 1e-6)
    assert np.all(np.abs(np.diff(path, 3)) / DT_S**3 <= max_jerk * slack + 1e-3)


def make(z0_m=0.0, speed_m_per_s=0.0):
    smoother = SetpointSmoother(DT_S, LIMITS, Z_MIN_M, Z_MAX_M)
    smoother.reset(z0_m, speed_m_per_s)
    return smoother


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_axis_limits_validated(bad):
    with pytest.raises(ValueError):
        AxisLimits(bad, 1.0, 1.0)
    with pytest.raises(ValueError):
        AxisLimits(1.0, 1.0, bad)


def test_step_before_reset_is_refused():
    with pytest.raises(RuntimeError):
        SetpointSmoother(DT_S, LIMITS, Z_MIN_M, Z_MAX_M).step(0.0)


# --- the braking profile the guard relies on ---------------------------------------------------------------------


def test_brake_matches_ruckig_velocity_interface():
    rng = np.random.default_rng(0)
    r = ruckig.Ruckig(1, DT_S)
    trajectory = ruckig.Trajectory(1)
    inp = ruckig.InputParameter(1)
    inp.control_interface = ruckig.ControlInterface.Velocity
    inp.current_position, inp.target_velocity, inp.target_acceleration = [0.0], [0.0], [0.0]
    inp.max_velocity = [1.0]
    inp.max_acceleration, inp.max_jerk = [ACCEL], [JERK]
    for k in range(300):
        speed = rng.uniform(-0.1, 0.1) * (0.02 if k % 3 == 0 else 1.0)
        accel = rng.uniform(-1.0, 1.0)
        inp.current_velocity, inp.current_acceleration = [speed], [accel]
        r.calculate(inp, trajectory)
        expected = [x[0] for x in trajectory.at_time(DT_S)]
        got = brake_step(speed, accel, DT_S, ACCEL, JERK)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
        lo, hi = stopping_excursion_m(speed, accel, ACCEL, JERK)
        extrema = trajectory.position_extrema[0]
        assert lo == pytest.approx(extrema.min, abs=1e-12) and hi == pytest.approx(extrema.max, abs=1e-12)
        # The rest of a stop is the stop from where it has got to, so a stop that fits keeps fitting.
        lo1, hi1 = stopping_excursion_m(got[1], got[2], ACCEL, JERK)
        assert lo - 1e-15 <= got[0] + lo1 and got[0] + hi1 <= hi + 1e-15


def test_stoppable_speed_inverts_the_stopping_distance():
    distance = np.linspace(0.0, 0.05, 41)  # spans both the triangular and the trapezoidal deceleration
    speed = stoppable_speed_m_per_s(distance, ACCEL, JERK)
    _, hi = stopping_excursion_m(speed, 0.0, ACCEL, JERK)
    np.testing.assert_allclose(hi, distance, atol=1e-15)


# --- limits and bounds ------------------------------------------------------------------------------------------


def test_respects_limits_on_random_targets():
    rng = np.random.default_rng(1)
    targets = np.repeat(rng.uniform(-0.05, 0.05, 40), 25)
    speeds = np.repeat(rng.uniform(-0.2, 0.2, 40), 25)
    z, speed, accel, clamped, fault = run(make(), targets, speeds)
    assert_within_limits(0.0, z, speed, accel)
    assert np.all((Z_MIN_M <= z) & (z <= Z_MAX_M))
    assert clamped.any() and not fault.any()


@pytest.mark.parametrize("beyond_m", [0.03, 1.0, math.inf])
def test_targets_beyond_the_bounds_stop_at_the_bound(beyond_m):
    targets = np.repeat([beyond_m, -beyond_m], 400)
    z, speed, accel, clamped, _ = run(make(), targets, np.repeat([0.1, -0.1], 400))
    assert np.all((Z_MIN_M <= z) & (z <= Z_MAX_M))
    # Reaches the bounds: the guard is not over-cautious.
    assert z[399] == pytest.approx(Z_MAX_M, abs=1e-12) and z[-1] == pytest.approx(Z_MIN_M, abs=1e-12)
    assert clamped.all()
    assert_within_limits(0.0, z, speed, accel)


def test_full_speed_toward_a_bound_stops_inside():
    # Seeded at full speed just outside its stopping distance, with the target beyond the bound at full speed.
    z0 = Z_MAX_M - FULL_SPEED_STOP_M - 1e-6
    z, speed, accel, _, _ = run(make(z0, LIMITS.max_speed_m_per_s), np.full(300, 1.0), np.full(300, 0.1))
    assert z.max() <= Z_MAX_M
    assert z[-1] == pytest.approx(Z_MAX_M, abs=1e-5) and speed[-1] == pytest.approx(0.0, abs=1e-12)
    assert_within_limits(z0, z, speed, accel)


def test_fed_speed_toward_a_bound_glides_to_it():
    # A target ramping through the bound at a fed speed: the capped target speed lets the plan decelerate once,
    # smoothly, instead of being overruled by the guard (which would brake, then resume: stop and go).
    t = np.arange(400) * DT_S
    z, speed, accel, _, _ = run(make(), 0.05 * t, np.full(t.size, 0.05))
    peak, arrive = int(np.argmax(speed)), int(np.argmax(z))
    assert np.all(np.diff(speed[peak:arrive]) <= 1e-12) and np.all(speed[:arrive] > 0)
    assert z.max() <= Z_MAX_M and z[-1] == pytest.approx(Z_MAX_M, abs=1e-12)
    assert_within_limits(0.0, z, speed, accel)


def test_too_close_to_stop_in_time_overshoots_no_more_than_braking_then_returns():
    z0 = Z_MAX_M - FULL_SPEED_STOP_M / 2  # seeded closer than the stopping distance: no command can stay inside
    z, speed, accel, clamped, _ = run(make(z0, LIMITS.max_speed_m_per_s), np.full(600, 0.0))
    assert z.max() <= z0 + FULL_SPEED_STOP_M + 1e-15
    assert z.max() > Z_MAX_M  # it does overshoot: nothing could have stopped in time
    assert clamped.any() and abs(z[-1]) < 1e-6
    assert_within_limits(z0, z, speed, accel)


def test_seeded_outside_the_bounds_comes_back_without_going_further_out():
    z, speed, accel, _, _ = run(make(Z_MAX_M + 0.005), np.full(500, 0.0))
    assert np.all(np.diff(np.concatenate(([Z_MAX_M + 0.005], z))) <= 1e-15)
    assert abs(z[-1]) < 1e-9
    assert_within_limits(Z_MAX_M + 0.005, z, speed, accel)


# --- Ruckig errors -----------------------------------------------------------------------------------------------


def test_nan_target_is_a_real_ruckig_error():
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [math.nan], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [0.0], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [0.1], [1.0], [50.0]
    with pytest.raises(ruckig.RuckigError):
        ruckig.Ruckig(1, DT_S).calculate(inp, ruckig.Trajectory(1))


@pytest.mark.parametrize("bad_input", ["position", "speed"])
def test_ruckig_error_becomes_a_jerk_limited_stop(bad_input):
    smoother = SetpointSmoother(DT_S, LIMITS, -1.0, 1.0)
    smoother.reset(0.0)
    moving = run(smoother, np.full(150, 0.5))  # accelerate toward a far target
    v0, a0 = moving[1][-1], moving[2][-1]
    assert v0 > 0.05
    bad = np.full(200, math.nan)
    good = np.full(200, 0.5)
    if bad_input == "position":
        z, speed, accel, _, fault = run(smoother, bad)
    else:
        z, speed, accel, _, fault = run(smoother, good, bad)
    assert fault.all()
    assert np.all(np.isfinite(z) & np.isfinite(speed) & np.isfinite(accel))
    assert np.all(np.diff(np.concatenate(([v0], speed))) <= 1e-15)  # decelerates, never speeds up
    assert speed[-1] == 0.0 and accel[-1] == 0.0
    dz, v1, a1 = brake_step(v0, a0, DT_S, ACCEL, JERK)
    np.testing.assert_allclose((z[0] - moving[0][-1], speed[0], accel[0]), (dz, v1, a1), rtol=0, atol=1e-15)
    assert_within_limits(moving[0][-1], z, speed, accel)
    resumed = smoother.step(z[-1] + 0.001)
    assert not resumed.fault and abs(resumed.speed_m_per_s) <= ACCEL * DT_S  # resumes from rest, no jump


# --- batch form --------------------------------------------------------------------------------------------------


def test_batch_matches_independent_smoothers():
    n, steps = 6, 300
    rng = np.random.default_rng(2)
    limits = [AxisLimits(rng.uniform(0.05, 0.2), rng.uniform(0.5, 2.0), rng.uniform(20.0, 100.0)) for _ in range(n)]
    z_min, z_max = -rng.uniform(0.01, 0.03, n), rng.uniform(0.01, 0.03, n)
    singles = [SetpointSmoother(DT_S, lim, lo, hi) for lim, lo, hi in zip(limits, z_min, z_max)]
    batch = BatchSetpointSmoother(n, DT_S, limits, z_min, z_max)
    z0 = rng.uniform(z_min, z_max)
    batch.reset(True, z0)
    for single, z in zip(singles, z0):
        single.reset(z)
    targets = np.repeat(rng.uniform(-0.05, 0.05, (steps // 20, n)), 20, axis=0)
    speeds = np.repeat(rng.uniform(-0.3, 0.3, (steps // 20, n)), 20, axis=0)
    targets[rng.random((steps, n)) < 0.01] = np.nan  # one bad env must not stop the others
    seen = {"fault": False, "clamped": False}
    for k in range(steps):
        if k % 100 == 50:
            mask = rng.random(n) < 0.5
            seeds = rng.uniform(z_min, z_max)
            batch.reset(mask, seeds)
            for i in np.flatnonzero(mask):
                singles[i].reset(seeds[i])
        out = batch.step(targets[k], speeds[k])
        for i, single in enumerate(singles):
            expected = single.step(targets[k, i], speeds[k, i])
            for field in ("z_m", "speed_m_per_s", "accel_m_per_s2"):
                assert getattr(out, field)[i] == pytest.approx(getattr(expected, field), rel=1e-12, abs=1e-12)
            assert (out.clamped[i], out.fault[i]) == (expected.clamped, expected.fault)
        seen["fault"] |= bool(out.fault.any() and not out.fault.all())
        seen["clamped"] |= bool(out.clamped.any())
    assert all(seen.values())


# --- lag ---------------------------------------------------------------------------------------------------------


def test_feeding_the_target_speed_removes_the_lag():
    lag_plain, chatter_plain = tracking_lag(LIMITS, 0.01, 4.0, feed_velocity=False)
    lag_fed, chatter_fed = tracking_lag(LIMITS, 0.01, 4.0, feed_velocity=True)
    assert lag_plain > 5e-3  # arriving at rest every cycle trails the breath by several cycles
    assert abs(lag_fed) < 0.1 * lag_plain
    assert chatter_plain < 1e-3 and chatter_fed < 1e-3


# --- property ----------------------------------------------------------------------------------------------------

segment = st.tuples(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(1, 25),
)


@settings(max_examples=25, deadline=None)
@given(z0=st.floats(Z_MIN_M, Z_MAX_M), segments=st.lists(segment, min_size=1, max_size=8))
def test_any_target_sequence_stays_within_bounds_and_limits(z0, segments):
    targets = np.concatenate([np.full(hold, z) for z, _, hold in segments])
    speeds = np.concatenate([np.full(hold, v) for _, v, hold in segments])
    z, speed, accel, _, _ = run(make(z0), targets, speeds)
    assert np.all((Z_MIN_M - 1e-12 <= z) & (z <= Z_MAX_M + 1e-12))  # float rounding only (3.5e-18 m seen)
    assert_within_limits(z0, z, speed, accel)
