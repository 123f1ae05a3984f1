"""The hold budget's re-zero cycle (docs/safety.md §16): when it starts, where it goes, when it asks for a zeroing,
how it comes back, and that a fault inside it latches like any other."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from supervisor_bench import DT_S, SITE_Z_M, Bench, limits_with, stack
from test_supervisor import assert_within_mode_limits

from auscult.errors import ConfigError
from auscult.safety.fault import Fault
from auscult.safety.limits import load_safety_limits
from auscult.safety.state import State

# 10 N at 1 N/s: a 10 s hold budget (twice the 4.5 s re-approach, the least the limits allow), so a test sees whole
# cycles.
LIMITS = limits_with(drift__sensor_rate_n_per_s=1.0, drift__force_budget_n=10.0, drift__clearance_m=0.005)
HOLD_TICKS = round(LIMITS.drift.hold_s / DT_S)
STILL_TICKS = math.ceil(LIMITS.drift.still_s / DT_S)  # the first tick at or past still_s
POSE_M = SITE_Z_M + 2 * LIMITS.patient.max_amplitude_m + LIMITS.drift.clearance_m


def test_the_hold_budget_is_the_force_budget_over_the_declared_rate() -> None:
    assert LIMITS.drift.hold_s == pytest.approx(10.0)
    shipped = limits_with()
    assert shipped.drift.hold_s == pytest.approx(shipped.drift.force_budget_n / shipped.drift.sensor_rate_n_per_s)


def run_to_zero_request(bench: Bench, max_ticks: int = HOLD_TICKS + 1000) -> list:
    """Tick (sensor reading no contact off the chest) until the supervisor asks for a zeroing."""
    outs = []
    for _ in range(max_ticks):
        outs.append(bench.tick(force_n=5.0 if bench.out is not None and bench.out.state[0] == State.TRACK else 0.0))
        if outs[-1].zero_requested[0]:
            return outs
    raise AssertionError("no zeroing was requested")


def test_a_spent_hold_budget_rises_to_the_pose_waits_still_asks_for_a_zeroing_and_comes_back() -> None:
    bench = Bench(limits=LIMITS).tracking()
    outs = bench.run(HOLD_TICKS - 1)
    assert all(o.state[0] == State.TRACK and not o.in_cycle[0] for o in outs)
    start = bench.tick()
    assert start.state[0] == State.REZERO_RISE and start.in_cycle[0] and not start.controller_in_charge[0]
    assert start.faults[0] == 0 and start.interventions[0] == 0  # planned: not a fault, not an override
    outs = [start] + run_to_zero_request(bench)
    assert_within_mode_limits(LIMITS, outs[0], outs[1:])
    waits = [k for k, o in enumerate(outs) if o.state[0] == State.REZERO_WAIT]
    assert outs[waits[0]].z_m[0] == POSE_M and not outs[waits[0]].zero_requested[0]
    # Asked once the arm was still for still_s: the still clock starts on the first tick at the pose.
    assert len(outs) - 1 - waits[0] == STILL_TICKS
    # Nothing moves on until the caller reports the zeroing.
    held = bench.run(50, force_n=0.0)
    assert all(o.state[0] == State.REZERO_WAIT and o.zero_requested[0] and o.z_m[0] == POSE_M for o in held)
    t_zero = bench.now_s
    assert bench.sup.sensor_zeroed(True, t_zero)[0]
    outs = bench.run(2000, force_n=0.0)
    assert all(o.state[0] == State.APPROACH and o.in_cycle[0] and o.rezeros[0] == 1 for o in outs)
    assert outs[-1].speed_m_per_s[0] == pytest.approx(-LIMITS.approach.speed_m_per_s)
    bench.run(math.ceil(LIMITS.approach.contact_persist_s / DT_S), force_n=LIMITS.approach.contact_detect_n)
    back = bench.tick(force_n=LIMITS.approach.contact_detect_n)
    assert back.state[0] == State.TRACK and back.controller_in_charge[0] and not back.in_cycle[0]
    # The next hold counts from the zeroing, not from the new contact.
    ticks = 0
    while bench.tick().state[0] == State.TRACK:
        ticks += 1
    assert bench.out.state[0] == State.REZERO_RISE
    assert bench.now_s - t_zero == pytest.approx(LIMITS.drift.hold_s, abs=DT_S)


def test_an_arm_that_is_not_still_at_the_pose_is_never_zeroed() -> None:
    bench = Bench(limits=LIMITS).tracking()
    bench.run(HOLD_TICKS + 400)  # the rise takes ~250 ticks: well into the wait
    assert bench.out.state[0] == State.REZERO_WAIT
    shaking = [bench.tick(force_n=0.0, z_m=POSE_M + 0.001 * (-1) ** k) for k in range(400)]
    assert not any(o.zero_requested[0] for o in shaking)
    assert not bench.sup.sensor_zeroed(True, bench.now_s)[0]
    assert bench.out.state[0] == State.REZERO_WAIT


def test_a_fault_inside_the_cycle_latches_holds_out_of_reach_and_ignores_a_late_zeroing() -> None:
    bench = Bench(limits=LIMITS).tracking()
    run_to_zero_request(bench)
    bench.sup.request_stop(True)
    out = bench.tick(force_n=0.0)
    assert out.state[0] == State.HOLD and Fault.STOP_REQUESTED in Fault(int(out.faults[0]))
    assert not out.in_cycle[0] and not out.zero_requested[0]
    # The zeroing the caller had already asked for arrives late: the latched fault keeps the arm where it is.
    assert not bench.sup.sensor_zeroed(True, bench.now_s)[0]
    outs = bench.run(200, force_n=0.0)
    assert all(o.state[0] == State.HOLD and o.rezeros[0] == 0 for o in outs)
    bench.sup.reset(True)  # only the operator's re-arm clears it
    assert bench.tick(force_n=0.0).state[0] == State.IDLE


def test_a_fault_early_in_the_rise_still_near_the_chest_retracts() -> None:
    bench = Bench(limits=LIMITS).tracking()
    bench.run(HOLD_TICKS + 3)
    assert bench.out.state[0] == State.REZERO_RISE
    out = bench.tick(force_n=np.nan)
    assert out.state[0] == State.RETRACT and Fault.SENSOR_INVALID in Fault(int(out.faults[0]))


def test_robots_cycle_independently() -> None:
    bench = Bench(n=2, limits=LIMITS)
    bench.sup.start_tracking([True, False], 0.0, SITE_Z_M - 0.001, 5.0)
    bench.z_m[:] = SITE_Z_M - 0.001
    bench.run(HOLD_TICKS // 2, force_n=5.0)
    bench.sup.start_tracking([False, True], bench.now_s, SITE_Z_M - 0.001, 5.0)
    outs = bench.run(HOLD_TICKS, force_n=5.0)
    states = stack(outs, "state")
    first_rise = [int(np.flatnonzero(states[:, i] == State.REZERO_RISE)[0]) for i in range(2)]
    assert first_rise[1] - first_rise[0] == pytest.approx(HOLD_TICKS // 2, abs=1)


@pytest.mark.parametrize("changes, message", [
    ({"clearance_m": 0.05}, r"drift\.clearance_m: .*re-zero pose 0\.09 m above the site .* above workspace\.z_max_m"),
    ({"force_budget_n": 0.5}, r"drift\.force_budget_n: a hold budget of 5 s .* less than twice the re-approach"),
    ({"sensor_rate_n_per_s": 0.0}, r"drift\.sensor_rate_n_per_s: Input should be greater than 0"),
])
def test_a_cycle_that_cannot_work_is_refused(tmp_path, changes, message) -> None:
    data = limits_with().model_dump()
    data["drift"].update(changes)
    path = tmp_path / "limits.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=message):
        load_safety_limits(path)
