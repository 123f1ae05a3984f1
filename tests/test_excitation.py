"""The calibration's excitation state (docs/safety.md §17): it follows the caller's Δz within the calibration's speed
and acceleration limits, never below the chest's highest reach plus the re-zero clearance, answers every fault by holding or retracting (both end
higher)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from supervisor_bench import DT_S, LIMITS, SITE_Z_M, TOP_M, Bench, stack
from test_supervisor import assert_within_mode_limits

from auscult.safety.fault import Fault
from auscult.safety.state import State
from auscult.safety.supervisor_checks import AT_REST_TOL

FLOOR_M = SITE_Z_M + 2 * LIMITS.patient.max_amplitude_m + LIMITS.drift.clearance_m
START_M = min(FLOOR_M + 0.02, TOP_M)


def exciting(z_m: float = START_M) -> Bench:
    bench = Bench()
    bench.sup.start_excitation(True, z_m)
    bench.z_m[:] = z_m
    return bench


def test_the_floor_is_the_highest_chest_plus_the_clearance_and_from_below_it_the_first_motion_is_a_rise() -> None:
    bench = Bench()
    assert bench.sup.excitation_floor_m[0] == pytest.approx(FLOOR_M)
    bench = exciting(SITE_Z_M + 0.02)  # the home pose's height, within a breath's reach
    rise_s = (FLOOR_M - SITE_Z_M - 0.02) / LIMITS.calibration.max_speed_m_per_s
    outs = bench.run(round(1.2 * rise_s / DT_S) + 200, force_n=0.0, dz_m=-1e-4)  # asked down: it rises first
    z = stack(outs, "z_m")[:, 0]
    assert np.all(np.diff(z) >= 0) and z[-1] == pytest.approx(FLOOR_M, abs=1e-9)
    assert all(o.state[0] == State.EXCITE and o.faults[0] == 0 for o in outs)


def test_it_follows_a_descent_within_the_calibration_limits_and_never_goes_below_its_floor() -> None:
    high_m = TOP_M - 0.002
    bench = exciting(high_m)
    t = np.arange(3000) * DT_S
    depth_m = 0.032  # deeper than the room down to the floor (23 mm): the floor clips it
    wanted = high_m - depth_m * (1 - np.cos(np.pi * np.minimum(t / 2.0, 1.0))) / 2  # 2 s down, then still
    before = bench.tick(force_n=0.0)
    outs = [bench.tick(force_n=0.0, dz_m=d) for d in np.diff(wanted)]
    assert_within_mode_limits(LIMITS, before, outs)
    z = stack(outs, "z_m")[:, 0]
    assert all(o.state[0] == State.EXCITE and o.faults[0] == 0 for o in outs)
    assert z.min() >= FLOOR_M and z.min() < FLOOR_M + 1e-3  # it reached the floor, and stayed on it
    assert outs[-1].speed_m_per_s[0] == 0.0


def test_a_touch_during_the_excitation_is_a_fault_and_the_response_rises() -> None:
    bench = exciting()
    bench.run(200, force_n=0.0, dz_m=-2e-5)  # descending at 10 mm/s
    touch_n = LIMITS.approach.contact_detect_n
    persist_ticks = math.ceil(LIMITS.approach.contact_persist_s / DT_S)
    blip = bench.run(persist_ticks - 1, force_n=touch_n)  # shorter than a contact's persistence: noise
    assert all(o.faults[0] == 0 for o in blip)
    bench.run(3, force_n=0.0, dz_m=-2e-5)
    outs = bench.run(persist_ticks + 1, force_n=touch_n)
    first = next(k for k, o in enumerate(outs) if o.faults[0])
    out = outs[first]
    assert first == persist_ticks and out.faults[0] == Fault.EXCITATION_CONTACT and out.state[0] == State.RETRACT
    z_fault = out.z_m[0]
    outs = bench.run(1500, force_n=touch_n)
    z = stack(outs, "z_m")[:, 0]
    # The descent's own stop is all it goes lower: a few millimetres, and never below the highest chest.
    assert z.min() > SITE_Z_M + 2 * LIMITS.patient.max_amplitude_m
    assert z[-1] > z_fault and outs[-1].state[0] == State.DONE


@pytest.mark.parametrize("fault", ["stop", "nan_dz"])
def test_other_faults_hold_out_of_reach(fault: str) -> None:
    bench = exciting()
    bench.run(100, force_n=0.0, dz_m=1e-5)
    if fault == "stop":
        bench.sup.request_stop(True)
        out = bench.tick(force_n=0.0)
        assert out.faults[0] & Fault.STOP_REQUESTED
    else:
        out = bench.tick(force_n=0.0, dz_m=math.nan)
        assert out.faults[0] & Fault.CONTROLLER_INVALID
    assert out.state[0] == State.HOLD
    outs = bench.run(500, force_n=0.0)
    assert abs(outs[-1].speed_m_per_s[0]) <= AT_REST_TOL and stack(outs, "z_m").min() >= FLOOR_M


