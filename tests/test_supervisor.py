"""The supervisor, rule by rule (docs/safety.md §1, §3, §4, §5, §6, §8) and fault by fault."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from supervisor_bench import DT_S, FLOOR_M, LIMITS, SITE_Z_M, TOP_M, Bench, limits_with, stack, step_limits

from auscult.safety.fault import DESCRIPTIONS, Fault, describe
from auscult.safety.limits import SafetyLimits
from auscult.safety.state import State
from auscult.safety.supervisor import (STILL_TOL_M, ControllerCommand, KinematicSample, SensorSample, Supervisor,
                                      SupervisorOutput)

HARD_N = LIMITS.force.hard_limit_n
SOFT_N = LIMITS.force.soft_limit_n
DETECT_N = LIMITS.approach.contact_detect_n
MAX_STEP_M = LIMITS.tracking.max_step_m
RETRACT = LIMITS.retract
K_MAX = LIMITS.patient.max_stiffness_n_per_m


def fault_of(out: SupervisorOutput, i: int = 0) -> Fault:
    return Fault(int(out.faults[i]))


def first(outs: list[SupervisorOutput], fault: Fault) -> int:
    """Index of the first output showing `fault`."""
    return next(k for k, out in enumerate(outs) if fault in fault_of(out))


def assert_within_mode_limits(limits: SafetyLimits, before: SupervisorOutput, outs: list) -> None:
    """Reported and finite-difference speed, acceleration and jerk within the limits of each step's mode."""
    z, v, a, state = (
        np.concatenate(([getattr(before, f)[0]], stack(outs, f)[:, 0]))
        for f in ("z_m", "speed_m_per_s", "accel_m_per_s2", "state")
    )
    for k in range(1, len(z)):
        speed, accel, jerk = (x * (1 + 1e-9) + 1e-12 for x in step_limits(limits, state[k - 1], state[k]))
        assert abs(v[k]) <= speed and abs(a[k]) <= accel, (k, State(int(state[k])), v[k], a[k])
        assert abs(z[k] - z[k - 1]) / DT_S <= max(speed, abs(v[k - 1])) * (1 + 1e-6) + 1e-12, k
        assert abs(a[k] - a[k - 1]) / DT_S <= jerk, (k, (a[k] - a[k - 1]) / DT_S)
        assert FLOOR_M <= z[k] <= TOP_M


def ramp_force(bench: Bench, to_n: float) -> None:
    """Raise the raw force in believable 0.5 N steps (a jump to the hard limit would be a lying sensor)."""
    for force in np.arange(5.0, to_n, 0.5):
        bench.tick(force_n=force, filtered_n=5.0)


def joints(**bad: Any) -> KinematicSample:
    """A kinematic report that passes every check, with the named fields replaced."""
    fields: dict[str, Any] = dict(
        q_cmd_rad=np.zeros(6),
        q_prev_cmd_rad=np.zeros(6),
        q_meas_rad=np.zeros(6),
        manipulability=0.05,
        xy_offset_m=np.zeros(2),
        orientation_error_rad=0.0,
    )
    return KinematicSample(**(fields | bad))


# -- approach and hand-over ------------------------------------------------------------------------------------------
def test_approach_descends_at_the_approach_speed_and_hands_over_at_the_contact_threshold() -> None:
    start = SITE_Z_M + 0.035  # high enough that the indentation limit, not the floor, bounds the contact
    bench = Bench().approach(start)
    outs = bench.run(100, force_n=0.0, dz_m=np.nan, issued_s=-1.0)  # the controller is not in charge yet
    assert all(out.state[0] == State.APPROACH and not out.controller_in_charge[0] for out in outs)
    assert outs[-1].speed_m_per_s[0] == pytest.approx(-LIMITS.approach.speed_m_per_s, rel=1e-12)
    assert_within_mode_limits(LIMITS, outs[0], outs[1:])
    below = bench.tick(force_n=math.nextafter(DETECT_N, 0.0))
    assert below.state[0] == State.APPROACH
    # Contact is the threshold held for contact_persist_s: a shorter excursion (a noisy sensor's) is not.
    persist_ticks = math.ceil(LIMITS.approach.contact_persist_s / DT_S)
    blip = bench.run(persist_ticks, force_n=DETECT_N)
    assert all(out.state[0] == State.APPROACH for out in blip)
    bench.tick(force_n=0.0)
    held = bench.run(persist_ticks, force_n=DETECT_N)
    assert all(out.state[0] == State.APPROACH for out in held)
    z_contact = bench.z_m[0]
    at = bench.tick(force_n=DETECT_N)
    assert at.state[0] == State.TRACK and at.controller_in_charge[0] and at.faults[0] == 0
    # The measured height at contact is the onset: the controller may go max_depth below it, not further.
    bench.tick(force_n=5.0, dz_m=-MAX_STEP_M)
    deep = z_contact - LIMITS.indentation.max_depth_m
    assert deep > FLOOR_M
    outs = bench.run(300, force_n=5.0, dz_m=-MAX_STEP_M)
    k = first(outs, Fault.INDENTATION)
    assert outs[k].state[0] == State.RETRACT and fault_of(outs[k]) == Fault.INDENTATION
    assert min(stack(outs, "z_m")[:, 0]) >= deep


def test_a_measured_height_far_above_the_setpoint_at_contact_retracts_at_once() -> None:
    bench = Bench().approach(SITE_Z_M + 0.01)
    bench.run(20, force_n=0.0)
    bench.run(math.ceil(LIMITS.approach.contact_persist_s / DT_S), force_n=DETECT_N)
    out = bench.tick(force_n=DETECT_N, z_m=bench.z_m[0] + LIMITS.indentation.max_depth_m + 1e-4)
    assert fault_of(out) == Fault.INDENTATION and out.state[0] == State.RETRACT


def test_an_approach_that_finds_no_contact_stops_on_the_floor_and_retracts() -> None:
    bench = Bench().approach(SITE_Z_M)
    outs = bench.run(800, force_n=0.0)
    k = first(outs, Fault.NO_CONTACT_FOUND)
    assert outs[k - 1].z_m[0] == pytest.approx(FLOOR_M, abs=1e-12) and abs(outs[k - 1].speed_m_per_s[0]) < 1e-12
    # A floor reached without a force reading is no proof of "out of contact": retract, not hold.
    assert outs[k].state[0] == State.RETRACT
    assert min(stack(outs, "z_m")[:, 0]) >= FLOOR_M


# -- docs/safety.md §1: in contact, never freeze --------------------------------------------------------------------------
def test_a_fault_in_contact_retracts_faster_than_the_chest_and_clears_its_excursion() -> None:
    bench = Bench().tracking()
    bench.run(5)
    z_fault = bench.z_m[0]
    bench.sup.request_stop(True)
    outs = bench.run(300)
    assert outs[0].state[0] == State.RETRACT and Fault.STOP_REQUESTED in fault_of(outs[0])
    done = next(k for k, out in enumerate(outs) if out.state[0] == State.DONE)
    speeds = stack(outs, "speed_m_per_s")[:done, 0]
    assert np.all(speeds > 0)  # moving every cycle until it is over: never frozen
    assert speeds.max() == pytest.approx(RETRACT.max_speed_m_per_s)
    assert speeds.max() >= 1.5 * LIMITS.patient.peak_speed_m_per_s
    assert outs[done].z_m[0] - z_fault == pytest.approx(RETRACT.distance_m, abs=1e-9)
    assert RETRACT.distance_m >= 2 * LIMITS.patient.max_amplitude_m
    assert outs[-1].speed_m_per_s[0] == 0.0 and outs[-1].state[0] == State.DONE


MOUNT_DROP_M = 0.028
"""The shipped mount's drop: 15 N over 400 N/m is 37.5 mm, capped at its 28 mm travel."""


@pytest.mark.parametrize(("drop", "depth", "flagged"), [
    (0.0, 0.046, True), (MOUNT_DROP_M, 0.046, False), (MOUNT_DROP_M, 0.046 + MOUNT_DROP_M, True)])
def test_behind_a_spring_mount_the_indentation_limit_is_deeper_by_its_drop(drop, depth, flagged) -> None:
    """The spring's compression lowers the flange without pressing the chest harder."""
    bench = Bench(mount_drop_m=drop).tracking()
    out = bench.tick(z_m=SITE_Z_M - 0.001 - depth)
    assert (Fault.INDENTATION in fault_of(out)) == flagged


@pytest.mark.parametrize("drop", [0.0, MOUNT_DROP_M])
def test_behind_a_spring_mount_a_retract_rises_its_drop_further(drop) -> None:
    """Off the chest the spring extends again, so the head clears by the retract distance only if the flange rises
    that much more; the workspace top (and so the cap on a retract) stays where it is."""
    bench = Bench(mount_drop_m=drop).tracking()
    bench.run(5)
    start = bench.z_m[0]
    bench.sup.request_stop(True)
    outs = bench.run(400)
    assert outs[-1].state[0] == State.DONE
    assert outs[-1].z_m[0] - start == pytest.approx(RETRACT.distance_m + drop, abs=1e-9)
    assert outs[-1].z_m[0] < SITE_Z_M + LIMITS.workspace.z_max_m


@pytest.mark.parametrize("drop", [0.0, MOUNT_DROP_M])
def test_behind_a_spring_mount_an_approach_may_descend_its_drop_deeper(drop) -> None:
    bench = Bench(mount_drop_m=drop).approach()
    lowest = min(out.z_m[0] for out in bench.run(3000, force_n=0.0))
    assert lowest == pytest.approx(SITE_Z_M + LIMITS.workspace.z_min_m - drop, abs=1e-9)


def test_a_new_site_without_a_drop_keeps_the_mounts_drop() -> None:
    bench = Bench(mount_drop_m=MOUNT_DROP_M)
    bench.sup.reset(True, site_z_m=SITE_Z_M)
    lowest = min(out.z_m[0] for out in bench.approach().run(3000, force_n=0.0))
    assert lowest == pytest.approx(SITE_Z_M + LIMITS.workspace.z_min_m - MOUNT_DROP_M, abs=1e-9)


def test_a_negative_mount_drop_is_refused() -> None:
    with pytest.raises(ValueError, match="mount_drop_m"):
        Bench(mount_drop_m=-0.001)


def test_a_retract_leaves_the_breathing_chest_at_the_envelope_behind_the_command_delay() -> None:
    """The patient envelope's chest (α_max, T_min, k_max), the UR's ~35 ms command delay, and a controller that
    leads the chest by that delay. A stop at the chest's fastest rise must not add force, and the head must leave
    the skin for good."""
    alpha, period, k = LIMITS.patient.max_amplitude_m, LIMITS.patient.min_period_s, K_MAX
    delay = 18  # cycles ≈ 35 ms
    chest = lambda t: SITE_Z_M + alpha * (1 - math.cos(2 * math.pi * t / period))  # noqa: E731
    z0 = chest(0.0) - 5.0 / k
    bench = Bench().tracking(z0)
    sent = [z0] * delay
    forces = []
    stop_at = round(period / 4 / DT_S)  # chest rising at its peak speed
    for step in range(stop_at + round(1.5 * period / DT_S)):
        t = bench.now_s
        flange = sent[-delay]
        force = k * max(chest(t) - flange, 0.0)
        forces.append(force)
        lead = t + delay * DT_S
        if step == stop_at:
            bench.sup.request_stop(True)
        out = bench.tick(force_n=force, z_m=flange, dz_m=chest(lead + DT_S) - chest(lead))
        sent.append(out.z_m[0])
    forces = np.array(forces)
    assert forces[:stop_at].max() < LIMITS.force.soft_limit_n  # tracking held the contact until the stop
    assert forces[stop_at:].max() <= forces[stop_at] + 0.5
    assert out.state[0] == State.DONE and out.z_m[0] >= SITE_Z_M + 2 * alpha
    leaves = stop_at + np.flatnonzero(forces[stop_at:] == 0)[0]
    assert np.all(forces[leaves:] == 0)  # a full breath later still clear of the skin


@pytest.mark.parametrize(
    "broken", [dict(force_n=np.nan), dict(filtered_n=np.inf), dict(z_m=np.nan), dict(received_s=0.0)]
)
def test_with_the_sensor_invalid_or_stale_the_retract_runs_on_position_alone(broken: dict) -> None:
    bench = Bench().tracking()
    bench.run(5)
    z_fault = bench.z_m[0]
    outs = bench.run(300, **broken)
    k = next(k for k, out in enumerate(outs) if out.state[0] != State.TRACK)
    assert outs[k].state[0] == State.RETRACT
    assert fault_of(outs[k]) & (Fault.SENSOR_INVALID | Fault.SENSOR_STALE)
    assert outs[-1].z_m[0] == pytest.approx(z_fault + RETRACT.distance_m, abs=1e-9)
    if "z_m" in broken:  # the setpoint is there, but nothing shows the arm is: not over until a measurement does
        assert outs[-1].state[0] == State.RETRACT and outs[-1].speed_m_per_s[0] == 0.0
        outs = bench.run(2, **{key: value for key, value in broken.items() if key != "z_m"})
    assert outs[-1].state[0] == State.DONE


def test_a_retract_near_the_top_stops_at_the_top() -> None:
    bench = Bench().tracking(TOP_M - 0.01)
    bench.sup.request_stop(True)
    outs = bench.run(300)
    assert outs[-1].state[0] == State.DONE and outs[-1].z_m[0] == TOP_M
    assert max(stack(outs, "z_m")[:, 0]) <= TOP_M


# -- docs/safety.md §3: time comes from the clock -------------------------------------------------------------------------
def test_a_missing_sample_is_noticed_by_the_tick_exactly_at_the_timeout() -> None:
    limits = limits_with(watchdog__sensor_timeout_s=4 * DT_S)
    bench = Bench(limits=limits).tracking()
    bench.run(3)
    last = bench.now_s
    ages = bench.run(4, received_s=last)  # no new sample; the clock goes on
    assert [out.faults[0] for out in ages] == [0, 0, 0, 0]  # ages 1..4 cycles: on the bound is allowed
    late = bench.tick(received_s=last)  # age 5 cycles
    assert fault_of(late) == Fault.SENSOR_STALE and late.state[0] == State.RETRACT


@pytest.mark.parametrize("received", [np.nan, -np.inf, "future"])
def test_a_sample_without_a_usable_receive_time_is_stale(received: Any) -> None:
    bench = Bench().tracking()
    out = bench.tick(received_s=bench.now_s + 2 * DT_S if received == "future" else received)
    assert fault_of(out) == Fault.SENSOR_STALE and out.state[0] == State.RETRACT


def test_the_clock_must_advance() -> None:
    bench = Bench().tracking()
    bench.tick()
    sample = SensorSample(bench.now_s, 5.0, 5.0, 0.0, bench.z_m)
    for now in (bench.now_s, bench.now_s - DT_S, np.nan):
        with pytest.raises(ValueError, match="strictly increasing"):
            bench.sup.tick(now, sample, ControllerCommand(0.0, bench.now_s))


# -- docs/safety.md §4: hard limit on raw debounced force, soft on filtered -----------------------------------------------
BELOW, ABOVE = math.nextafter(HARD_N, 0.0), math.nextafter(HARD_N, math.inf)


@pytest.mark.parametrize(
    ("debounce", "raw", "trips_at"),
    [
        (2, [BELOW] * 20, None),
        (2, [HARD_N, 14.5, HARD_N, 14.5], None),  # not consecutive
        (2, [HARD_N, HARD_N], 1),
        (2, [ABOVE, ABOVE], 1),
        (2, [BELOW, HARD_N, ABOVE], 2),
        (1, [BELOW] * 20, None),
        (1, [HARD_N], 0),
        (1, [ABOVE], 0),
    ],
)
def test_the_hard_limit_trips_on_raw_force_reached_on_debounced_samples(
    debounce: int, raw: list[float], trips_at: int | None
) -> None:
    bench = Bench(limits=limits_with(force__hard_limit_debounce_samples=debounce)).tracking()
    ramp_force(bench, 14.5)
    outs = [bench.tick(force_n=f, filtered_n=5.0) for f in raw]
    tripped = [k for k, out in enumerate(outs) if Fault.FORCE_HARD in fault_of(out)]
    assert (tripped[0] if tripped else None) == trips_at
    if trips_at is not None:
        assert outs[trips_at].state[0] == State.RETRACT


def test_the_debounce_counts_samples_not_ticks() -> None:
    bench = Bench().tracking()
    ramp_force(bench, 14.5)
    bench.tick(force_n=HARD_N, filtered_n=5.0)
    same = bench.now_s
    repeated = bench.run(2, force_n=HARD_N, filtered_n=5.0, received_s=same)  # the same sample, seen again
    assert all(Fault.FORCE_HARD not in fault_of(out) for out in repeated)
    assert Fault.FORCE_HARD in fault_of(bench.tick(force_n=HARD_N, filtered_n=5.0))  # the second sample


def test_a_high_filtered_force_is_not_the_hard_limit_but_the_soft_one() -> None:
    bench = Bench().tracking()
    outs = bench.run(5, force_n=5.0, filtered_n=100.0)
    assert all(out.faults[0] == 0 and out.state[0] == State.TRACK for out in outs)
    assert outs[-1].interventions[0] == 5  # the soft limit restricted the controller every cycle


def test_the_soft_limit_stops_descent_and_lets_the_controller_lift() -> None:
    bench = Bench(limits=limits_with(force__soft_limit_persist_s=1.0)).tracking()
    bench.run(40, dz_m=-0.5 * MAX_STEP_M)  # descending at ~51 mm/s
    below = bench.run(3, filtered_n=math.nextafter(SOFT_N, 0.0), dz_m=-0.5 * MAX_STEP_M)
    assert below[-1].interventions[0] == 0 and below[-1].speed_m_per_s[0] < -0.05
    soft = bench.run(100, filtered_n=SOFT_N, dz_m=-0.5 * MAX_STEP_M)
    z = stack(soft, "z_m")[:, 0]
    stopped = np.flatnonzero(np.diff(z) >= 0)[0]  # a jerk-limited stop, then no further descent
    assert stopped < 20 and np.all(np.diff(z[stopped:]) >= 0)
    assert soft[-1].state[0] == State.TRACK and soft[-1].interventions[0] == 100
    lift = bench.run(20, filtered_n=SOFT_N, dz_m=MAX_STEP_M)
    assert lift[-1].speed_m_per_s[0] > 0.05 and all(out.faults[0] == 0 for out in lift)


def test_the_soft_limit_retracts_when_it_persists() -> None:
    persist_ticks = round(LIMITS.force.soft_limit_persist_s / DT_S)
    assert persist_ticks * DT_S == LIMITS.force.soft_limit_persist_s  # exact on this clock
    bench = Bench().tracking()
    held = bench.run(persist_ticks + 1, filtered_n=SOFT_N)
    assert held[persist_ticks - 1].faults[0] == 0 and held[persist_ticks - 1].state[0] == State.TRACK
    assert fault_of(held[persist_ticks]) == Fault.FORCE_SOFT and held[persist_ticks].state[0] == State.RETRACT


# -- docs/safety.md §5: a stop is a trajectory ----------------------------------------------------------------------------
@pytest.mark.parametrize("fault", ["stop", "nan_force", "hard"])
def test_a_stop_is_a_jerk_limited_trajectory_that_starts_in_the_fault_cycle(fault: str) -> None:
    bench = Bench().tracking(SITE_Z_M + 0.02)
    descend = dict(dz_m=-0.7 * MAX_STEP_M)  # ~72 mm/s down
    bench.run(60, **descend)
    if fault == "hard":
        for force in np.arange(5.0, HARD_N + 0.5, 0.5):  # the first sample at the limit; the injected one trips
            bench.tick(force_n=force, filtered_n=5.0, **descend)
    inject = {"stop": {}, "nan_force": {"force_n": np.nan}, "hard": {"force_n": HARD_N, "filtered_n": 5.0}}[fault]
    if fault == "stop":
        bench.sup.request_stop(True)
    prev = bench.out
    outs = [bench.tick(**inject, **descend)] + bench.run(300)
    assert prev.state[0] == State.TRACK and prev.speed_m_per_s[0] < -0.05
    assert outs[0].state[0] == State.RETRACT
    jerk = (outs[0].accel_m_per_s2[0] - prev.accel_m_per_s2[0]) / DT_S
    assert jerk == pytest.approx(RETRACT.max_jerk_m_per_s3, rel=1e-6)  # the retract's full jerk, this cycle
    assert_within_mode_limits(LIMITS, prev, outs)
    assert outs[-1].state[0] == State.DONE


# -- docs/safety.md §8: a lying sensor -------------------------------------------------------------------------------------
@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("motion_m", [0.0, 1e-4])
def test_a_force_step_without_matching_motion_is_a_lying_sensor(sign: float, motion_m: float) -> None:
    threshold = LIMITS.sensor_check.max_force_step_n
    explained = K_MAX * (motion_m + LIMITS.patient.peak_speed_m_per_s * DT_S)
    for excess, lies in ((-1e-6, False), (1e-9, True)):
        bench = Bench().tracking()
        bench.run(3, force_n=7.0)
        z = bench.z_m[0] - motion_m
        out = bench.tick(force_n=7.0 + sign * (threshold + explained + excess), filtered_n=7.0, z_m=z)
        assert (Fault.SENSOR_LIE in fault_of(out)) is lies
        assert out.state[0] == (State.RETRACT if lies else State.TRACK)


def test_a_force_step_explained_by_motion_is_believed() -> None:
    bench = Bench().tracking()
    bench.run(3, force_n=7.0)
    step_m = 2 * LIMITS.sensor_check.max_force_step_n / K_MAX  # pressing in that far explains the step
    out = bench.tick(force_n=7.0 + LIMITS.sensor_check.max_force_step_n, z_m=bench.z_m[0] - step_m)
    assert Fault.SENSOR_LIE not in fault_of(out)


# -- every fault kind, in contact (retract) and out of contact (hold) ------------------------------------------------
Before = Callable[[Bench], None]
CASES: list[tuple[str, dict, Before | None, dict, Fault]] = [
    ("stale sensor", {}, None, dict(received_s=DT_S), Fault.SENSOR_STALE),
    ("NaN raw force", {}, None, dict(force_n=np.nan, filtered_n=5.0), Fault.SENSOR_INVALID),
    ("inf filtered force", {}, None, dict(filtered_n=-np.inf), Fault.SENSOR_INVALID),
    ("NaN torque", {}, None, dict(torque_n_m=np.nan), Fault.SENSOR_INVALID),
    ("NaN flange z", {}, None, dict(z_m=np.nan), Fault.SENSOR_INVALID),
    ("force step", {}, None, dict(force_n=13.0, filtered_n=5.0), Fault.SENSOR_LIE),
    ("huge force", {}, None, dict(force_n=1e9, filtered_n=5.0), Fault.SENSOR_LIE),
    ("hard force", {}, lambda b: ramp_force(b, 14.5), dict(force_n=HARD_N, filtered_n=5.0), Fault.FORCE_HARD),
    ("torque", {}, None, dict(torque_n_m=LIMITS.force.torque_limit_n_m), Fault.TORQUE),
    ("soft force held", dict(force__soft_limit_persist_s=8 * DT_S), None, dict(filtered_n=SOFT_N), Fault.FORCE_SOFT),
    ("stale command", {}, None, dict(issued_s=0.0), Fault.CONTROLLER_STALE),
    ("command from the future", {}, None, dict(issued_s=1.0), Fault.CONTROLLER_STALE),
    ("NaN command", {}, None, dict(dz_m=np.nan), Fault.CONTROLLER_INVALID),
    ("inf command", {}, None, dict(dz_m=-np.inf), Fault.CONTROLLER_INVALID),
    ("huge command", {}, None, dict(dz_m=-1e9), Fault.CONTROLLER_RANGE),
    ("command just too big", {}, None, dict(dz_m=math.nextafter(MAX_STEP_M, 1.0)), Fault.CONTROLLER_RANGE),
    ("target above the workspace", {}, None, dict(dz_m=MAX_STEP_M), Fault.WORKSPACE),
    ("flange outside the x extent", {}, None, dict(kinematics=joints(xy_offset_m=[0.0, -0.0101])), Fault.WORKSPACE),
    ("flange too deep", {}, None, dict(z_m=SITE_Z_M - 0.047), Fault.INDENTATION),
    ("contact lost", dict(contact__lost_duration_s=8 * DT_S), None, dict(force_n=0.2), Fault.LOST_CONTACT),
    ("contact too long", dict(contact__max_duration_s=16 * DT_S), None, {}, Fault.CONTACT_TIMEOUT),
    ("joint tracking error", {}, None, dict(kinematics=joints(q_meas_rad=[0, 0, 0.031, 0, 0, 0])), Fault.JOINT_COMMAND),
    ("joint step", {}, None, dict(kinematics=joints(q_prev_cmd_rad=[0.006, 0, 0, 0, 0, 0])), Fault.JOINT_COMMAND),
    ("singular pose", {}, None, dict(kinematics=joints(manipulability=0.009)), Fault.JOINT_COMMAND),
    ("xy drift", {}, None, dict(kinematics=joints(xy_offset_m=[0.0025, 0.0025])), Fault.JOINT_COMMAND),
    ("orientation drift", {}, None, dict(kinematics=joints(orientation_error_rad=0.04)), Fault.JOINT_COMMAND),
    ("NaN joints", {}, None, dict(kinematics=joints(q_cmd_rad=np.full(6, np.nan))), Fault.JOINT_COMMAND),
    ("stop request", {}, lambda b: b.sup.request_stop(True), {}, Fault.STOP_REQUESTED),
    ("foreign publisher", {}, lambda b: b.sup.request_stop(True, Fault.FOREIGN_PUBLISHER), {}, Fault.FOREIGN_PUBLISHER),
    # The switch reads the force on its own: it trips with the F/T sensor reading a calm 5 N (docs/safety.md §8).
    ("end-of-travel switch", {}, None, dict(end_of_travel=True), Fault.END_OF_TRAVEL),
    ("end-of-travel switch, sensor stale", {}, None, dict(end_of_travel=True, received_s=-1.0), Fault.END_OF_TRAVEL),
]


@pytest.mark.parametrize(("changes", "before", "inject", "fault"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_each_fault_in_contact_starts_a_retract_in_the_cycle_it_is_detected(
    changes: dict, before: Before | None, inject: dict, fault: Fault
) -> None:
    onset = TOP_M - 0.01 if fault == Fault.WORKSPACE else SITE_Z_M
    bench = Bench(limits=limits_with(**changes) if changes else LIMITS).tracking(onset)
    bench.run(3)
    if before:
        before(bench)
    outs = bench.run(60 if fault == Fault.WORKSPACE else 20, **inject)
    k = first(outs, fault)
    assert all(out.state[0] == State.TRACK and out.faults[0] == 0 for out in outs[:k])
    assert outs[k].state[0] == State.RETRACT and not outs[k].controller_in_charge[0]
    prev_accel = outs[k - 1].accel_m_per_s2[0] if k else 0.0
    assert outs[k].accel_m_per_s2[0] > prev_accel  # the upward retract has begun in this very cycle
    assert outs[k].interventions[0] == outs[k - 1].interventions[0] + 1 if k else 1


HOLDS = ["stop request", "flange outside the x extent"] + [c[0] for c in CASES if c[4] == Fault.JOINT_COMMAND]
ABOVE_REACH_M = SITE_Z_M + 2 * LIMITS.patient.max_amplitude_m + 0.01
"""An approach 10 mm above the patient envelope's highest chest: where a hold is allowed."""


@pytest.mark.parametrize("case", [c for c in CASES if c[0] in HOLDS], ids=HOLDS)
def test_out_of_contact_a_fault_holds_with_a_jerk_limited_stop(case: tuple) -> None:
    _, _, before, inject, fault = case
    bench = Bench().approach(ABOVE_REACH_M)
    bench.run(100, force_n=0.0)
    prev = bench.out
    if before:
        before(bench)
    outs = bench.run(200, force_n=0.0, **inject)
    assert outs[0].state[0] == State.HOLD and fault in fault_of(outs[0])
    assert outs[0].speed_m_per_s[0] > prev.speed_m_per_s[0]  # braking from this cycle on
    assert_within_mode_limits(LIMITS, prev, outs)
    assert outs[-1].speed_m_per_s[0] == 0.0 and outs[-1].state[0] == State.HOLD


def test_a_foreign_publisher_out_of_contact_retracts_where_a_stop_request_holds() -> None:
    """docs/safety.md §14: with a second wrench stream the reading cannot prove the head is off the skin, so the
    approach that a plain stop request would hold (above every breath's reach) retracts instead."""
    responses = {}
    for fault in (Fault.STOP_REQUESTED, Fault.FOREIGN_PUBLISHER):
        bench = Bench().approach(ABOVE_REACH_M)
        bench.run(100, force_n=0.0)
        bench.sup.request_stop(True, fault)
        out = bench.run(1, force_n=0.0)[0]
        assert fault_of(out) == fault
        responses[fault] = State(out.state[0])
    assert responses == {Fault.STOP_REQUESTED: State.HOLD, Fault.FOREIGN_PUBLISHER: State.RETRACT}


@pytest.mark.parametrize(
    "inject",
    [dict(received_s=0.0), dict(force_n=np.nan), dict(force_n=HARD_N, filtered_n=0.0), dict(force_n=DETECT_N),
     dict(force_n=0.0, end_of_travel=True)],
    ids=["stale", "NaN", "hard spike", "contact", "end-of-travel switch"],
)
def test_a_held_robot_retracts_once_the_sensor_no_longer_proves_it_is_out_of_contact(inject: dict) -> None:
    bench = Bench().approach(ABOVE_REACH_M)
    bench.run(10, force_n=0.0)
    bench.sup.request_stop(True)
    held = bench.run(100, force_n=0.0)
    assert held[-1].state[0] == State.HOLD and held[-1].speed_m_per_s[0] == 0.0
    outs = bench.run(3, **inject)
    k = next(k for k, out in enumerate(outs) if out.state[0] != State.HOLD)
    assert outs[k].state[0] == State.RETRACT and outs[k].accel_m_per_s2[0] > 0


@pytest.mark.parametrize(
    "inject",
    [dict(received_s=0.0), dict(force_n=np.inf), dict(force_n=HARD_N, filtered_n=0.0),
     dict(force_n=0.0, end_of_travel=True)],
    ids=["stale", "inf", "hard spike", "end-of-travel switch"],
)
def test_out_of_contact_a_sensor_fault_retracts_because_contact_is_not_ruled_out(inject: dict) -> None:
    bench = Bench().approach(ABOVE_REACH_M)
    bench.run(10, force_n=0.0)
    outs = bench.run(3, **inject)
    k = next(k for k, out in enumerate(outs) if out.state[0] != State.APPROACH)
    assert outs[k].state[0] == State.RETRACT


@pytest.mark.parametrize("depth_below_m", [0.0, 0.015, 0.03])
def test_out_of_contact_within_a_breath_s_reach_a_fault_retracts(depth_below_m: float) -> None:
    """A hold there is a frozen setpoint the next inhale presses into, after the runtime has gone (docs/safety.md §1-2)."""
    top = SITE_Z_M + 2 * LIMITS.patient.max_amplitude_m
    bench = Bench().approach(top - depth_below_m)
    bench.run(10, force_n=0.0)
    bench.sup.request_stop(True)
    outs = bench.run(600, force_n=0.0)
    assert outs[0].state[0] == State.RETRACT and outs[0].accel_m_per_s2[0] > 0
    assert outs[-1].state[0] == State.DONE and outs[-1].z_m[0] > top


def test_a_planner_failure_is_latched_and_retracts_on_the_next_cycle(monkeypatch: pytest.MonkeyPatch) -> None:
    bench = Bench().tracking()
    bench.run(3)
    smoother = bench.sup._track
    step = smoother.step
    monkeypatch.setattr(smoother, "step", lambda *a: dataclasses.replace(step(*a), fault=np.ones(1, dtype=bool)))
    failed = bench.tick()  # that cycle the smoother itself took its jerk-limited stop
    assert fault_of(failed) == Fault.PLANNER and failed.state[0] == State.TRACK
    assert bench.tick().state[0] == State.RETRACT


# -- closed ranges: on the bound is allowed --------------------------------------------------------------------------
@pytest.mark.parametrize(
    "inject",
    [
        dict(dz_m=-MAX_STEP_M),
        dict(kinematics=joints(q_meas_rad=[0, 0, 0, 0, 0, LIMITS.joint_command.max_tracking_error_rad])),
        dict(kinematics=joints(q_prev_cmd_rad=[-LIMITS.joint_command.max_step_rad, 0, 0, 0, 0, 0])),
        dict(kinematics=joints(manipulability=LIMITS.joint_command.min_manipulability)),
        dict(kinematics=joints(xy_offset_m=[0.0, LIMITS.joint_command.max_xy_drift_m])),
        dict(kinematics=joints(orientation_error_rad=LIMITS.joint_command.max_orientation_drift_rad)),
        dict(torque_n_m=math.nextafter(LIMITS.force.torque_limit_n_m, 0.0)),
    ],
)
def test_values_on_an_allowed_bound_do_not_trip(inject: dict) -> None:
    bench = Bench().tracking()
    assert all(out.faults[0] == 0 for out in bench.run(5, **inject))


# -- latching, reset, start ------------------------------------------------------------------------------------------
def test_a_fault_latches_until_reset_and_start_requires_reset() -> None:
    bench = Bench().tracking()
    bench.tick(force_n=np.nan)
    outs = bench.run(300)  # the sensor is fine again
    assert all(fault_of(out) == Fault.SENSOR_INVALID for out in outs)
    assert outs[-1].state[0] == State.DONE
    with pytest.raises(RuntimeError, match="reset"):
        bench.sup.start(True, SITE_Z_M)
    bench.sup.reset(True)
    idle = bench.tick(z_m=SITE_Z_M + 0.03)
    assert idle.state[0] == State.IDLE and idle.faults[0] == 0 and idle.interventions[0] == 0
    assert idle.z_m[0] == SITE_Z_M + 0.03  # IDLE echoes the measured height (docs/safety.md §7)
    bench.approach(SITE_Z_M + 0.03)
    assert bench.tick(force_n=0.0).state[0] == State.APPROACH


def test_a_stop_requested_before_start_applies_on_the_first_tick() -> None:
    bench = Bench()
    bench.sup.request_stop(True)
    bench.approach(ABOVE_REACH_M)
    out = bench.tick(force_n=0.0)
    assert out.state[0] == State.HOLD and fault_of(out) == Fault.STOP_REQUESTED


@pytest.mark.parametrize("z", [np.nan, FLOOR_M - 1e-6, TOP_M + 1e-6])
def test_start_refuses_a_height_that_is_not_finite_and_inside_the_workspace(z: float) -> None:
    sup = Supervisor(1, LIMITS, DT_S, SITE_Z_M)
    with pytest.raises(ValueError, match="inside the workspace"):
        sup.start(True, z)
    with pytest.raises(ValueError, match="inside the workspace"):
        sup.start_tracking(True, 0.0, z, 5.0)


@pytest.mark.parametrize(("now", "force"), [(np.nan, 5.0), (0.0, np.inf)])
def test_start_tracking_refuses_a_time_or_force_that_is_not_finite(now: float, force: float) -> None:
    with pytest.raises(ValueError, match="finite time and measured force"):
        Supervisor(1, LIMITS, DT_S, SITE_Z_M).start_tracking(True, now, SITE_Z_M, force)


def test_reset_moves_the_workspace_to_a_new_site() -> None:
    bench = Bench().tracking()
    bench.sup.reset(True, site_z_m=SITE_Z_M + 0.5)
    with pytest.raises(ValueError):
        bench.sup.start(True, TOP_M)  # inside the old box, below the new one
    bench.sup.start(True, SITE_Z_M + 0.55)


def test_timeouts_shorter_than_a_cycle_are_refused() -> None:
    with pytest.raises(ValueError, match="one control cycle"):
        Supervisor(1, LIMITS, 0.01, SITE_Z_M)


def test_every_fault_has_a_description() -> None:
    assert set(DESCRIPTIONS) == set(Fault) and all(DESCRIPTIONS.values())
    assert describe(int(Fault.TORQUE | Fault.SENSOR_STALE)) == [
        f"SENSOR_STALE: {DESCRIPTIONS[Fault.SENSOR_STALE]}",
        f"TORQUE: {DESCRIPTIONS[Fault.TORQUE]}",
    ]


# -- vectorised --------------------------------------------------------------------------------------------------------
def test_n_robots_in_one_supervisor_equal_n_independent_supervisors() -> None:
    n, ticks = 6, 400
    rng = np.random.default_rng(7)
    force = 5.0 + rng.normal(0.0, 0.3, (ticks, n))
    force[100, 1] = np.nan  # robot 1: invalid sample
    force[190:215, 2] = np.linspace(5.0, 17.0, 25)  # robot 2: a believable rise to the hard limit
    force[:, 4] = np.where(np.arange(ticks) < 200, 0.0, 2.0)  # robot 4: approach, contact at tick 200
    dz = 0.3 * MAX_STEP_M * np.sin(np.arange(ticks)[:, None] * 0.02 + np.arange(n))
    dz[150, 3] = np.inf  # robot 3: invalid command
    received = np.tile(np.arange(1, ticks + 1)[:, None] * DT_S, (1, n))
    received[250:, 0] = received[249, 0]  # robot 0: samples stop
    switch = np.zeros((ticks, n), dtype=bool)
    switch[120:, 5] = True  # robot 5: the mount's end-of-travel switch closes, the F/T sensor reads a calm 5 N
    tracking = np.array([True, True, True, True, False, True])
    z0 = SITE_Z_M + np.array([0.0, -0.002, 0.003, 0.001, 0.002, -0.001])

    def run(sup: Supervisor, cols: slice) -> list[SupervisorOutput]:
        sup.start_tracking(tracking[cols], 0.0, z0[cols], 5.0)
        sup.start(~tracking[cols], z0[cols])
        z = z0[cols].copy()
        outs = []
        for k in range(ticks):
            now = (k + 1) * DT_S
            sample = SensorSample(received[k, cols], force[k, cols], force[k, cols], 0.0, z, switch[k, cols])
            outs.append(sup.tick(now, sample, ControllerCommand(dz[k, cols], now)))
            z = outs[-1].z_m
        return outs

    together = run(Supervisor(n, LIMITS, DT_S, SITE_Z_M), slice(None))
    alone = [run(Supervisor(1, LIMITS, DT_S, SITE_Z_M), slice(i, i + 1)) for i in range(n)]
    for field in (f.name for f in dataclasses.fields(SupervisorOutput)):
        batch = stack(together, field)
        single = np.concatenate([stack(outs, field) for outs in alone], axis=1)
        np.testing.assert_array_equal(batch, single, err_msg=field)
    # The scenarios did diverge.
    assert [fault_of(together[-1], i) for i in range(n)] == [
        Fault.SENSOR_STALE,
        Fault.SENSOR_INVALID,
        Fault.FORCE_HARD,
        Fault.CONTROLLER_INVALID,
        Fault(0),
        Fault.END_OF_TRAVEL,
    ]
    assert together[-1].state[4] == State.TRACK


def test_noise_crossing_the_lost_force_does_not_hide_a_lost_contact() -> None:
    lost_n, detect_n = LIMITS.contact.lost_force_n, LIMITS.approach.contact_detect_n
    duration = 8 * DT_S
    limits = limits_with(contact__lost_duration_s=duration)
    # Off the skin, the filtered force of a 0.3 N sensor flickers across lost_force_n but never reaches detect.
    flicker = [lost_n - 0.3, lost_n + 0.2] * 10
    assert max(flicker) < detect_n
    bench = Bench(limits=limits).tracking()
    bench.run(3)
    outs = [bench.tick(force_n=f, filtered_n=f) for f in flicker]
    k = first(outs, Fault.LOST_CONTACT)
    assert k == round(duration / DT_S)
    # Back at the contact-detect force the clock stops: the same flicker after a real contact restarts it.
    bench = Bench(limits=limits).tracking()
    bench.run(3)
    outs = [bench.tick(force_n=f, filtered_n=f) for f in flicker[:6] + [detect_n] + flicker[:6]]
    assert all(Fault.LOST_CONTACT not in fault_of(o) for o in outs)


def test_the_joint_command_checks_agree_for_one_robot_and_a_batch() -> None:
    """docs/safety.md §6's checks run on floats for one robot and on arrays for a batch: the same verdicts, at and
    around every limit and for NaN, robot by robot."""
    lim, ws = LIMITS.joint_command, LIMITS.workspace
    rng = np.random.default_rng(3)
    n = 64
    scale = rng.choice([0.0, 0.999, 1.0, 1.001, 2.0], size=(n, 6))
    q_meas = np.where(rng.random((n, 6)) < 0.2, scale * lim.max_tracking_error_rad, 0.0)
    q_prev = np.where(rng.random((n, 6)) < 0.2, -scale * lim.max_step_rad, 0.0)
    q_meas[5, 3] = q_prev[6, 0] = np.nan
    xy = rng.choice([0.0, 0.6, 0.7071, 1.0, 1.2], size=(n, 2)) * lim.max_xy_drift_m * rng.choice([-1, 1], (n, 2))
    xy[7] = [0.0, ws.half_width_x_m * 1.01]
    xy[8, 0] = np.nan
    kin = KinematicSample(np.zeros((n, 6)), q_prev, q_meas,
                          rng.choice([0.5, 1.0, 2.0], n) * lim.min_manipulability, xy,
                          rng.choice([0.5, 1.0, 1.01], n) * lim.max_orientation_drift_rad, np.full(n, SITE_Z_M))

    def faults(sup: Supervisor, rows: slice) -> np.ndarray:
        count = rows.stop - rows.start
        sup.start_tracking(True, 0.0, SITE_Z_M, 5.0)
        sample = SensorSample(DT_S, 5.0, 5.0, 0.0, SITE_Z_M)
        report = KinematicSample(*(np.asarray(getattr(kin, f.name))[rows] for f in dataclasses.fields(kin)))
        return sup.tick(DT_S, sample, ControllerCommand(np.zeros(count), DT_S), report).faults

    batch = faults(Supervisor(n, LIMITS, DT_S, SITE_Z_M), slice(0, n))
    single = np.concatenate([faults(Supervisor(1, LIMITS, DT_S, SITE_Z_M), slice(i, i + 1)) for i in range(n)])
    np.testing.assert_array_equal(batch, single)
    joint_bad, outside = (batch & int(Fault.JOINT_COMMAND)) != 0, (batch & int(Fault.WORKSPACE)) != 0
    assert 5 < joint_bad.sum() < n and outside[[7, 8]].all() and joint_bad[[5, 6, 8]].all()


def test_a_retract_is_over_where_the_arm_measures_its_goal() -> None:
    """The setpoint at the goal and at rest is not enough: while the measured flange lags more than STILL_TOL_M
    behind (its commands accepted, the arm slow), the retract goes on; it is DONE in the tick the flange arrives."""
    bench = Bench().tracking()
    z_fault = bench.z_m[0]
    bench.sup.request_stop(True)
    goal = z_fault + RETRACT.distance_m
    lagging = goal - 2 * STILL_TOL_M
    outs = bench.run(400, z_m=lagging)
    assert outs[-1].z_m[0] == pytest.approx(goal, abs=1e-9) and outs[-1].speed_m_per_s[0] == 0.0
    assert all(out.state[0] == State.RETRACT for out in outs)
    assert bench.tick(z_m=goal - 0.5 * STILL_TOL_M).state[0] == State.DONE
