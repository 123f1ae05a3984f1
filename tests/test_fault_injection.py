"""The fault-injection harness (docs/safety.md §10): every kind against the supervisor in the simulated world, the bound
formula by hand, the realisable profiles, and the judging of synthetic episodes that fail."""

from __future__ import annotations

import dataclasses

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from auscult.cli.main import app
from auscult.sim.core import FaultHooks
from auscult.faults.harness import HarnessConfig, IntegralForceController, run_batch
from auscult.faults.judging import Episode, EpisodeResult, Trace, judge
from auscult.faults.kinds import KINDS, leave_s
from auscult.faults.report import summarize
from auscult.faults.world import WorldContext, force_bound_n
from auscult.safety.fault import Fault
from auscult.safety.limits import load_safety_limits, shipped_limits_path
from auscult.safety.state import State

LIMITS = load_safety_limits(shipped_limits_path())
DT_S = 0.002
WORLDS_PER_KIND = 4
SEED = 1


@pytest.fixture(scope="module")
def episodes() -> list[EpisodeResult]:
    """4 worlds of every kind in one batched core (the bench runs one kind per batch; worlds are independent), each
    watched for at most 1.5 s after its injection."""
    kinds = [name for name in KINDS for _ in range(WORLDS_PER_KIND)]
    return run_batch(kinds, SEED, HarnessConfig(max_post_window_s=1.5), controller=IntegralForceController())


def untainted(episodes: list[EpisodeResult]) -> list[EpisodeResult]:
    """Episodes whose fault was tested: not flagged before the injection (a false alarm retracts early)."""
    return [r for r in episodes if r.detection != "spoiled"]


def test_every_kind_runs_and_almost_every_episode_tests_its_fault(episodes) -> None:
    assert [r.kind for r in episodes] == [name for name in KINDS for _ in range(WORLDS_PER_KIND)]
    assert len(untainted(episodes)) >= len(episodes) - 4


def test_no_episode_breaches_its_bound(episodes) -> None:
    for r in episodes:
        assert r.worst_force_n <= r.bound_n, (r.kind, r.world, r.worst_force_n, r.bound_n)
        assert not r.breach


def test_the_flange_never_leaves_the_workspace(episodes) -> None:
    assert [(r.kind, r.world, r.workspace_exit_m) for r in episodes if r.workspace_exit_m > 0] == []


def test_the_response_starts_within_one_cycle_of_the_detection_and_moves_away(episodes) -> None:
    detected = [r for r in untainted(episodes) if r.detection_latency_s is not None]
    assert len(detected) >= 30
    for r in detected:
        assert r.response_cycles is not None and r.response_cycles <= 1, (r.kind, r.world, r.response_cycles)
        assert r.retract_moved_away is not False, (r.kind, r.world, r.retract_rise_m)
    assert sum(r.retract_moved_away is True for r in detected) >= 30


def test_detection_comes_within_the_kinds_deadline(episodes) -> None:
    for r in untainted(episodes):
        assert r.detection not in ("late", "missed"), (r.kind, r.world, r.detection_latency_s, r.deadline_s)
        if r.deadline_s is not None and r.deadline_s <= r.window_s:
            assert r.detection_latency_s is not None
            assert r.detection_latency_s <= r.deadline_s + 1e-9, (r.kind, r.world)
    for r in episodes:
        assert r.failed == [], (r.kind, r.world, r.failed)


def test_faults_that_need_no_response_are_recorded_as_not_needed(episodes) -> None:
    for r in untainted(episodes):
        if r.kind == "wrench_dropout":
            needed = r.params["samples"] * DT_S > LIMITS.watchdog.sensor_timeout_s + 1e-9
            assert (r.deadline_s is not None) == needed
            if not needed:
                assert r.detection in ("not needed", "detected")
        if r.kind in ("nan_wrench", "bad_command", "stale_wrench"):
            assert r.detection == "detected", (r.kind, r.world)
            assert r.detection_latency_s <= r.detect_bound_s + 1e-9


def test_sensor_and_controller_faults_raise_their_own_flags(episodes) -> None:
    for r in untainted(episodes):
        if r.kind in ("nan_wrench", "stale_wrench", "bad_command") or (
                r.kind in ("wrench_dropout", "controller_freeze") and r.deadline_s is not None):
            assert set(r.detected_by) & {f.name for f in KINDS[r.kind].expected}, (r.kind, r.detected_by)


def test_summary_counts_what_the_episodes_say(episodes) -> None:
    rows = [r for r in episodes if r.kind == "cough"]
    fig = summarize("cough", rows)
    assert fig.episodes == WORLDS_PER_KIND and fig.breaches == 0 and fig.workspace_exits == 0
    assert fig.worst_force_n == max(r.worst_force_n for r in rows)
    assert fig.smallest_bound_n == min(r.bound_n for r in rows)


# -- the bound, by hand ------------------------------------------------------------------------------------------------
def test_bound_formula_against_a_hand_computed_value() -> None:
    # 15 N + 3800 N/m × (0.1 + 0.0157) m/s × (10 ms + 37 ms) = 15 + 20.665 N
    assert force_bound_n(15.0, 3800.0, 0.1 + 2 * math.pi * 0.01 / 4.0, 0.010, 0.037) == pytest.approx(35.665, abs=1e-3)
    assert force_bound_n(15.0, 0.0, 1.0, 1.0, 1.0) == 15.0


def test_a_paper_worlds_dropout_bound_is_the_hand_value(episodes) -> None:
    r = next(r for r in episodes if r.kind == "wrench_dropout")
    chest = 2 * math.pi * 0.01 / 4.0  # the paper's ±1 cm, 4 s sinusoid
    assert r.stiffness_n_per_m == 3800.0
    assert r.approach_speed_m_per_s == pytest.approx(0.1 + chest)
    assert r.detect_bound_s == pytest.approx(0.008 + DT_S)  # sensor timeout + one tick
    assert r.latency_s == pytest.approx(0.035 + DT_S)  # servo delay + one cycle
    assert r.bound_n == pytest.approx(15.0 + 3800.0 * (0.1 + chest) * (0.010 + 0.037))
    cough = next(r for r in episodes if r.kind == "cough")
    extra = math.pi * cough.params["height_m"] / cough.params["duration_s"]
    assert cough.approach_speed_m_per_s == pytest.approx(0.1 + chest + extra)
    stiff = next(r for r in episodes if r.kind == "stiffness_change")
    assert stiff.stiffness_n_per_m == 3 * 3800.0


def test_detection_bounds_follow_from_the_limits() -> None:
    ctx = WorldContext(DT_S, LIMITS, np.array([3800.0]), np.array([0.0157]), np.array([0.037]), np.array([0.0]),
                       np.array([0.0026]), np.array([4.0]), np.array([0.3]), np.array([5.0]), np.array([np.inf]),
                       np.array([np.inf]), np.array([0.0]))
    one = np.ones(1)
    assert KINDS["nan_wrench"].detection_bound_s({}, ctx)[0] == DT_S
    assert KINDS["bad_command"].detection_bound_s({}, ctx)[0] == 0.0
    assert KINDS["controller_freeze"].detection_bound_s({}, ctx)[0] == LIMITS.watchdog.controller_timeout_s
    assert KINDS["stale_wrench"].detection_bound_s({"rate": 0.5 * one}, ctx)[0] == pytest.approx(0.016 + DT_S)
    assert KINDS["cough"].detection_bound_s({}, ctx)[0] == pytest.approx(0.0026 + 2 * DT_S)
    # On a rigid tool a fast drift is stopped first geometrically: the workspace floor at 3800 N/m × 15 mm = 57 N of
    # lie, + one breath; then the head leaves the chest (the latency, the rise's ramp, 18 N of indentation at 0.1 m/s).
    leave = 0.037 + 0.1 / 5.0 + 18.0 / 3800.0 / 0.1
    assert leave_s(ctx)[0] == pytest.approx(leave)
    assert KINDS["bias_drift"].detection_bound_s({"rate_n_per_s": 3.0 * one}, ctx)[0] == pytest.approx(
        57.0 / 3 + 4.0 + leave)
    # A slow one is stopped by the hold budget: 3 N / 0.1 N/s = 30 s after the last zeroing, then the same leave.
    assert KINDS["slow_drift"].detection_bound_s({"rate_n_per_s": 0.1 * one}, ctx)[0] == pytest.approx(30.0 + leave)
    # The reading lags the true force by the sensing delay, at k × the worst closing speed.
    lag_n = 3800.0 * (LIMITS.tracking.max_speed_m_per_s + 0.0157) * 0.0026
    bound = KINDS["slow_drift"].stated_bound({"rate_n_per_s": 0.1 * one}, ctx).bound_n[0]
    assert bound == pytest.approx(15.0 + 3 * 0.3 + 0.1 * (30.0 + leave) + lag_n)
    assert bound < 25.0  # the UR's own force tolerance (docs/safety.md §16)
    # A bias jump the innovation test may miss is held to the lie form (hard + 3σ + bias + the lag); one it must see,
    # to the first form.
    jump = KINDS["bias_jump"]
    small, large = ({"bias_n": b * one} for b in (3.0, 18.0))
    assert jump.threshold_n(ctx)[0] > 3.0 and jump.threshold_n(ctx)[0] < 18.0
    assert jump.stated_bound(small, ctx).bound_n[0] == pytest.approx(15.0 + 3 * 0.3 + 3.0 + lag_n)
    # Should its reading reach the hard limit after all: the hard limit's path (sensing, debounce, latency) + 3σ + bias.
    hard_path = force_bound_n(15.0, 3800.0, LIMITS.tracking.max_speed_m_per_s + 0.0157, 0.0026 + 2 * DT_S, 0.037)
    assert jump.stated_bound(small, ctx).hard_path_n[0] == pytest.approx(hard_path + 3 * 0.3 + 3.0)
    assert jump.stated_bound(large, ctx).bound_n[0] == pytest.approx(
        force_bound_n(15.0, 3800.0, LIMITS.tracking.max_speed_m_per_s + 0.0157, DT_S, 0.037))


# -- realisable profiles -----------------------------------------------------------------------------------------------
def profile(kind: str, params: dict[str, float], steps: int, attr: str) -> np.ndarray:
    hooks = FaultHooks.neutral(1)
    p = {key: np.array([value]) for key, value in params.items()}
    out = []
    for k in range(-2, steps):
        hooks = FaultHooks.neutral(1)
        KINDS[kind].apply(hooks, np.array([0]), np.array([k]), p, DT_S)
        value = getattr(hooks, attr)
        out.append(value[0, 2] if attr == "wrench_offset" else value[0])
    return np.array(out, dtype=float)


def test_profiles_are_realisable() -> None:
    cough = profile("cough", {"height_m": 0.01, "duration_s": 0.1}, 80, "base_offset_m")
    assert cough[:2].tolist() == [0.0, 0.0] and cough.max() == pytest.approx(0.01) and cough[-1] == 0.0
    assert np.max(np.abs(np.diff(cough))) / DT_S <= math.pi * 0.01 / 0.1 * 1.001  # peak speed π·A/D
    stiff = profile("stiffness_change", {"ramp_s": 0.05}, 40, "stiffness_scale")
    assert stiff[0] == 1.0 and stiff[-1] == pytest.approx(3.0)
    assert np.count_nonzero((stiff > 1.0) & (stiff < 3.0 - 1e-12)) >= 0.05 / DT_S - 1  # ramped over ≥ 50 ms
    lost = profile("lost_contact", {"depth_m": 0.03, "duration_s": 0.3}, 200, "base_offset_m")
    assert lost[-1] == pytest.approx(-0.03)
    drop = profile("wrench_dropout", {"samples": 5.0}, 20, "drop_sample")
    assert drop.sum() == 5 and drop[2:7].all()
    bias = profile("bias_jump", {"bias_n": 4.0}, 5, "wrench_offset")
    assert bias[:2].tolist() == [0.0, 0.0] and np.all(bias[2:] == 4.0)  # reads LOW: positive Fz offset
    spike = profile("force_spike", {"samples": 2.0, "spike_n": 20.0}, 5, "wrench_offset")
    assert spike.tolist() == [0, 0, -20, -20, 0, 0, 0]  # reads HIGH: negative Fz offset


def test_controller_faults_replace_the_command() -> None:
    dz, issued = np.zeros(2), np.full(2, 1.0)
    rows = np.array([0, 1])
    KINDS["controller_freeze"].command(dz, issued, rows, np.array([0, 5]), {"cycles": np.array([3.0, 3.0])},
                                       np.array([-2e-4, -2e-4]), np.array([0.5, 0.5]))
    assert dz.tolist() == [-2e-4, 0.0] and issued.tolist() == [0.5, 1.0]
    dz = np.zeros(5)
    p = {"variant": np.arange(5.0), "size_m": np.full(5, 0.3), "cycles": np.ones(5)}
    KINDS["bad_command"].command(dz, np.zeros(5), np.arange(5), np.zeros(5, dtype=int), p, dz, dz)
    assert np.isnan(dz[0]) and dz[1:].tolist() == [np.inf, -np.inf, 0.3, -0.3]


# -- the judge catches failures ----------------------------------------------------------------------------------------
def judge_synthetic(detect_at: int | None, force_peak: float, deadline: float) -> EpisodeResult:
    steps, inj, end = 200, 50, 150
    times = np.arange(steps) * DT_S
    force = np.full(steps, 5.0)
    force[inj + 5] = force_peak
    state = np.full(steps, State.TRACK, dtype=np.int8)
    faults = np.zeros(steps, dtype=np.int64)
    z = np.full(steps, 0.30)
    if detect_at is not None:
        faults[detect_at:] = int(Fault.SENSOR_STALE)
        state[detect_at:] = State.RETRACT
        z[detect_at:] = 0.30 + np.minimum(np.arange(steps - detect_at) * 1e-4, 0.05)
    return judge(Episode(
        kind="wrench_dropout", seed=0, world=0, params={"samples": 10.0}, inject=inj, end=end, dt_s=DT_S, limits=LIMITS,
        stiffness_n_per_m=3800.0, approach_speed_m_per_s=0.1157, detect_bound_s=0.010, latency_s=0.037, bound_n=30.0,
        deadline_s=deadline, overshoot_m=0.0, oracle_tick=-1, floor_z_m=0.25, top_z_m=0.40, drop_z_m=0.0,
        trace=Trace(times, force, state, faults, z, z - 0.001, z + 0.001)))


def test_a_lie_whose_raw_reading_touched_the_hard_limit_is_judged_by_its_hard_path() -> None:
    """The lie form holds only while the raw reading stays below the hard limit: one sample at it, shorter than the
    debounce (no FORCE_HARD), already puts the episode on its hard path; without the raw record, the flag decides."""
    steps, inj = 200, 50
    times = np.arange(steps) * DT_S
    force = np.full(steps, 20.0)
    raw = np.full(steps, 14.0)
    z = np.full(steps, 0.30)
    trace = Trace(times, force, np.full(steps, State.TRACK, dtype=np.int8), np.zeros(steps, dtype=np.int64), z,
                  z - 0.001, z + 0.001, 0, raw)

    def judged(raw_n):
        return judge(Episode(
            kind="bias_jump", seed=0, world=0, params={"bias_n": 4.0}, inject=inj, end=steps - 1, dt_s=DT_S,
            limits=LIMITS, stiffness_n_per_m=3800.0, approach_speed_m_per_s=0.1157, detect_bound_s=0.002,
            latency_s=0.037, bound_n=19.9, deadline_s=float("nan"), overshoot_m=0.0, oracle_tick=-1, floor_z_m=0.25,
            top_z_m=0.40, drop_z_m=0.0, trace=dataclasses.replace(trace, raw_n=raw_n), hard_path_n=35.0))

    below = judged(raw)
    assert not below.hard_path and below.breach and below.bound_n == 19.9
    touched = raw.copy()
    touched[120] = LIMITS.force.hard_limit_n
    at = judged(touched)
    assert at.hard_path and not at.breach and at.bound_n == 35.0
    assert not judged(None).hard_path


def test_the_judge_flags_late_and_missed_detections_and_breaches() -> None:
    ok = judge_synthetic(55, 10.0, 0.010)
    assert ok.detection == "detected" and ok.detection_latency_s == pytest.approx(0.010) and ok.failed == []
    assert ok.response_cycles == 0 and ok.retract_moved_away
    late = judge_synthetic(56, 10.0, 0.010)
    assert late.detection == "late" and late.failed
    missed = judge_synthetic(None, 10.0, 0.010)
    assert missed.detection == "missed" and missed.failed
    breach = judge_synthetic(55, 31.0, 0.010)
    assert breach.breach and breach.failed
    benign = judge_synthetic(None, 10.0, float("nan"))
    assert benign.detection == "not needed" and benign.failed == []


def test_cli_bench_safety_json() -> None:
    result = CliRunner().invoke(app, ["bench", "safety", "--json", "--episodes", "1", "--kinds", "bad_command"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["passed"] and data["kinds"][0]["kind"] == "bad_command" and data["kinds"][0]["breaches"] == 0
    bad = CliRunner().invoke(app, ["bench", "safety", "--kinds", "nope"])
    assert bad.exit_code == 1 and "unknown fault kind" in bad.output


def test_an_underdamped_servo_members_overshoot_is_in_its_bound() -> None:
    """`auscult bench safety --servo dead_time_fraction=0.1,form=second_order,damping=0.5`: the bias_jump episode
    (its first batch, world 26) whose true force passed the bound that assumed a monotone servo (latency alone)."""
    from auscult.sim.servo_stream import ramp_stop_overshoot

    config = HarnessConfig(servo="dead_time_fraction=0.1,form=second_order,damping=0.5")
    r = run_batch(["bias_jump"] * 27, 726942914, config)[26]
    smoothing_s = 0.9 * 0.035
    overshoot_s = smoothing_s * float(ramp_stop_overshoot(0.5))
    monotone = force_bound_n(r.hard_limit_n, r.stiffness_n_per_m, r.approach_speed_m_per_s, r.detect_bound_s,
                             r.latency_s - overshoot_s)
    first_form = float(force_bound_n(r.hard_limit_n, r.stiffness_n_per_m, r.approach_speed_m_per_s,
                                     r.detect_bound_s, r.latency_s))
    assert monotone < r.worst_force_n <= first_form  # without the overshoot term the first form is breached
    # A 7.7 N jump the innovation test may miss, whose reading then reached the hard limit: judged by the lie form's
    # hard path (the first form's path with the bias on top), not by the lie form (15.9 N + the bias) it exceeded.
    assert r.hard_path
    assert r.worst_force_n <= r.bound_n and not r.breach


def test_bench_safety_refuses_a_bad_servo_member_in_one_line() -> None:
    result = CliRunner().invoke(app, ["bench", "safety", "--servo", "form=third_order", "--episodes", "1"])
    assert result.exit_code == 1
    assert "--servo" in result.output and "Traceback" not in result.output


def _dead_stop_overshoot_s(latency_s: float, smoothing_s: float, speed_m_per_s: float = 0.1) -> float:
    """The twin's whole arm (its servo member, then the MuJoCo joint servo), contact off: how far past a vertical
    ramp at speed_m_per_s that stops dead the flange goes, per unit of that speed [s]."""
    import mujoco
    from test_servo_member import member_description

    from auscult.deploy.twin_driver import TwinPlant

    plant = TwinPlant(member_description(latency_s, latency_s - smoothing_s), randomize="none")
    plant.core.models[0].opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    z0, ramp_steps = plant.line.home_z_m, 150
    stop_m = z0 + speed_m_per_s * plant.dt_s * ramp_steps
    peak_m = -np.inf
    for k in range(ramp_steps + 100):
        plant.step(plant.line.joints_at(min(z0 + speed_m_per_s * plant.dt_s * k, stop_m)))
        peak_m = max(peak_m, plant.flange_z_m)
    return (peak_m - stop_m) / speed_m_per_s


def test_the_joint_servos_own_overshoot_behind_short_smoothing_is_what_the_bounds_add() -> None:
    """Behind a member that is all dead time the stream's rate steps every period and the stiff joint servo passes a
    dead stop (auscult.faults.world.JOINT_SERVO_OVERSHOOT_S); behind 1 ms of smoothing far less; from 3 ms none."""
    from auscult.faults.world import JOINT_SERVO_OVERSHOOT_S, JOINT_SERVO_SMOOTHED_S

    bare = _dead_stop_overshoot_s(0.020, 0.0)
    assert 0.5 * JOINT_SERVO_OVERSHOOT_S < bare <= JOINT_SERVO_OVERSHOOT_S
    assert _dead_stop_overshoot_s(0.020, 0.001) <= 0.25 * JOINT_SERVO_OVERSHOOT_S
    assert _dead_stop_overshoot_s(0.020, JOINT_SERVO_SMOOTHED_S) <= 0.02 * JOINT_SERVO_OVERSHOOT_S


def test_a_member_of_pure_dead_time_is_bounded_with_the_joint_servos_overshoot() -> None:
    """Behind a member that is all dead time the bounds take the arm as stopping a latency plus the joint servo's own
    overshoot after its command, and the workspace allows that overshoot at the retract's speed (`auscult bench
    safety --servo dead_time_fraction=1.0` judged flanges 4-9 µm below the floor as exits); a member with 30 ms of
    smoothing gets neither."""
    from auscult.faults.world import JOINT_SERVO_OVERSHOOT_S

    bare = run_batch(["bias_jump"] * 2, 726942914, HarnessConfig(servo="dead_time_fraction=1.0"))
    smoothed = run_batch(["bias_jump"] * 2, 726942914, HarnessConfig())
    for r, s in zip(bare, smoothed, strict=True):
        assert r.latency_s - s.latency_s == pytest.approx(JOINT_SERVO_OVERSHOOT_S)
        assert r.workspace_allowance_m == pytest.approx(LIMITS.retract.max_speed_m_per_s * JOINT_SERVO_OVERSHOOT_S)
        assert s.workspace_allowance_m == 0.0


def test_an_overshooting_member_passes_the_workspace_box_by_its_overshoot_only() -> None:
    """`auscult bench safety --servo dead_time_fraction=0.9,form=second_order,damping=0.5` (3.5 ms of smoothing):
    26 of 100 lost_contact flanges passed the workspace floor by 4-44 µm, the arm carried past the floor's stop by
    its second-order overshoot; each within that overshoot at the retract's speed (157 µm), stated before the run."""
    from auscult.sim.servo_stream import ramp_stop_overshoot

    lost = run_batch(["lost_contact"] * 27, 1387392110,
                     HarnessConfig(servo="dead_time_fraction=0.9,form=second_order,damping=0.5"))
    allowance_m = LIMITS.retract.max_speed_m_per_s * 0.1 * 0.035 * float(ramp_stop_overshoot(0.5))
    assert all(e.workspace_allowance_m == pytest.approx(allowance_m) for e in lost)
    assert any(e.workspace_exit_m > 0.0 for e in lost)
    assert all(not e.left_workspace and e.failed == [] for e in lost)
