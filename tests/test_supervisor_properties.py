"""Properties of the supervisor over arbitrary inputs: NaN, inf, huge values, missing, late and future samples,
stale and wild commands, stop requests. Whatever arrives, the setpoint stays in the workspace, never jumps, and obeys
the speed, acceleration and jerk limits of its mode (the transition rule: `supervisor_bench.step_limits`)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from supervisor_bench import DT_S, FLOOR_M, LIMITS, SITE_Z_M, TOP_M, step_limits

from auscult.safety.state import State
from auscult.safety.supervisor import ControllerCommand, SensorSample, Supervisor

N = 3
MAX_STEP_M = LIMITS.tracking.max_step_m
ALLOWED = {
    State.APPROACH: {State.APPROACH, State.TRACK, State.HOLD, State.RETRACT},
    State.TRACK: {State.TRACK, State.RETRACT},
    State.HOLD: {State.HOLD, State.RETRACT},
    State.RETRACT: {State.RETRACT, State.DONE},
    State.DONE: {State.DONE},
}

# Mostly good inputs, so robots live long enough to reach every mode; the bad ones are drawn often enough to matter.
SAMPLE = st.sampled_from(["plant"] * 40 + ["nan", "inf", "huge", "negative", "missing", "late", "future", "spike"])
COMMAND = st.sampled_from(["controller"] * 40 + [np.nan, np.inf, -np.inf, 1e300, -1e9, "stale", "too big"])
PERTURBATION_M = st.floats(-0.5 * MAX_STEP_M, 0.5 * MAX_STEP_M)
STOP = st.sampled_from([False] * 80 + [True])
TICK = st.lists(st.tuples(SAMPLE, COMMAND, PERTURBATION_M, STOP), min_size=N, max_size=N)
ROBOT = st.fixed_dictionaries(
    {
        "approach": st.booleans(),
        "z0_m": st.floats(FLOOR_M + 0.001, TOP_M - 0.001),
        "stiffness_n_per_m": st.floats(1500.0, LIMITS.patient.max_stiffness_n_per_m),
        "amplitude_m": st.floats(0.0, LIMITS.patient.max_amplitude_m),
        "period_s": st.floats(LIMITS.patient.min_period_s, 6.0),
    }
)


def skin_m(robot: dict, t: float) -> float:
    """The breathing skin under the head, as the flange height at which the head touches it. A robot that starts
    tracking starts at 5 N; one that approaches meets the chest at the site."""
    rest = robot["z0_m"] + 5.0 / robot["stiffness_n_per_m"] if not robot["approach"] else SITE_Z_M
    return rest + robot["amplitude_m"] * (1 - math.cos(2 * math.pi * t / robot["period_s"]))


def reading(kind: str, robot: dict, now: float, flange: float, last: float) -> tuple[float, float, float, float]:
    """(received, raw force, torque, z) of one robot's sample of `kind`, with the flange where it was sent."""
    force = robot["stiffness_n_per_m"] * max(skin_m(robot, now) - flange, 0.0)
    return {
        "plant": (now, force, 0.1, flange),
        "nan": (now, np.nan, 0.1, flange),
        "inf": (now, force, np.inf, flange),
        "huge": (now, 1e300, 0.1, -1e300),
        "negative": (now, -50.0, 0.1, flange),
        "missing": (last, force, 0.1, flange),
        "late": (now - 3 * DT_S, force, 0.1, flange),
        "future": (now + DT_S, force, 0.1, flange),
        "spike": (now, force + 30.0, 5.0, flange),
    }[kind]


def command(kind: object, perturbation_m: float, force_n: float, now: float) -> tuple[float, float]:
    """(Δz, issued time): a proportional force controller plus a perturbation, or a bad command."""
    if kind == "controller":
        wanted = 2e-5 * (force_n - 5.0) if math.isfinite(force_n) else 0.0
        return float(np.clip(wanted + perturbation_m, -MAX_STEP_M, MAX_STEP_M)), now
    if kind == "stale":
        return 0.0, now - 1.0
    if kind == "too big":
        return 1.01 * MAX_STEP_M, now
    return float(kind), now  # type: ignore[arg-type]


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(robots=st.lists(ROBOT, min_size=N, max_size=N), ticks=st.lists(TICK, min_size=60, max_size=200))
def test_the_setpoint_stays_in_the_workspace_and_within_its_mode_limits(robots: list[dict], ticks: list) -> None:
    sup = Supervisor(N, LIMITS, DT_S, SITE_Z_M)
    approach = np.array([r["approach"] for r in robots])
    z0 = np.array([r["z0_m"] for r in robots])
    sup.start(approach, z0)
    sup.start_tracking(~approach, 0.0, z0, 5.0)
    z, a = z0.copy(), np.zeros(N)
    state = np.where(approach, State.APPROACH, State.TRACK)
    faults = np.zeros(N, dtype=np.int64)
    last = np.zeros(N)
    filtered = np.where(approach, 0.0, 5.0)
    seen: set[State] = set()
    for k, events in enumerate(ticks, start=1):
        now = k * DT_S
        rows = [reading(event[0], robot, now, z[i], last[i]) for i, (robot, event) in enumerate(zip(robots, events))]
        received, raw, torque, z_meas = (np.array(column) for column in zip(*rows))
        last = np.where(received <= now, received, last)
        filtered = np.where(np.isfinite(raw), 0.9 * filtered + 0.1 * np.nan_to_num(raw), raw)
        dz, issued = (np.array(c) for c in zip(*(command(e[1], e[2], f, now) for e, f in zip(events, raw))))
        sup.request_stop(np.array([event[3] for event in events]))
        out = sup.tick(now, SensorSample(received, raw, filtered, torque, z_meas), ControllerCommand(dz, issued))

        assert np.all(np.isfinite(out.z_m) & np.isfinite(out.speed_m_per_s) & np.isfinite(out.accel_m_per_s2))
        assert np.all((out.z_m >= FLOOR_M) & (out.z_m <= TOP_M)), (k, out.z_m)
        for i in range(N):
            prev_state, new_state = State(int(state[i])), State(int(out.state[i]))
            assert new_state in ALLOWED[prev_state], (k, i, prev_state, new_state)
            speed, accel, jerk = (x * (1 + 1e-9) + 1e-12 for x in step_limits(LIMITS, prev_state, new_state))
            assert abs(out.speed_m_per_s[i]) <= speed, (k, i, new_state, out.speed_m_per_s[i])
            assert abs(out.accel_m_per_s2[i]) <= accel, (k, i, new_state, out.accel_m_per_s2[i])
            assert abs(out.accel_m_per_s2[i] - a[i]) / DT_S <= jerk, (k, i, prev_state, new_state)
            assert abs(out.z_m[i] - z[i]) / DT_S <= speed, (k, i, new_state)  # no jump
        assert np.all(out.faults & faults == faults)  # faults latch
        assert np.all(out.controller_in_charge == (out.state == State.TRACK))
        moving_on_its_own = (out.state == State.APPROACH) | (out.state == State.TRACK)
        assert np.all(moving_on_its_own | (out.faults != 0))  # every stop has a recorded reason
        z, a = out.z_m, out.accel_m_per_s2
        state, faults = out.state, out.faults
        seen |= {State(int(x)) for x in state}
    for mode in seen:
        event(f"reached {mode.name}")  # shown by --hypothesis-show-statistics: the modes the inputs explored
