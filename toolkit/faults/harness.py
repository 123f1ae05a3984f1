"""Running fault episodes: batches of worlds, each its own kind and seed, under the controller under test.

An episode (docs/safety.md §10): a fresh world starts tracking at the contact-detect force under the controller (the
stand-in force loop `IntegralForceController` by default; any `auscult.controllers.base.Controller` sized for the
batch can be plugged in); after the settling time and at least one full (mean) breath the fault is injected at a random
instant with profile parameters drawn from the episode's seed; the world keeps running (no reset) through the
supervisor's response until the kind's window ends. Every episode's profile, injection and bound are drawn and stated
before anything runs; `judging` then reads the record. The bench (`run_safety_benchmark`, `auscult bench safety`) runs
one kind per batch.
"""

from __future__ import annotations

import math
import time
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field, fields

import numpy as np

from auscult.controllers.base import Controller, ObservationView
from auscult.controllers.context import ForceReading, bounded_dz
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.faults.judging import Episode, EpisodeResult, Trace, judge, oracle_ticks
from auscult.faults.kinds import KINDS, FaultKind, StatedBound
from auscult.faults.report import SafetyBenchmark, summarize
from auscult.faults.world import WorldContext
from auscult.randomization import RandomizationConfig, load_randomization
from auscult.randomization.params import SERVO_MEMBER_FIELDS
from auscult.robots import load_robot
from auscult.safety.state import State
from auscult.sim.core import AuscultationCore, available_cores
from auscult.sim.wrench import normal_force_n


@dataclass(frozen=True)
class IntegralForceController:
    """The stand-in force loop: integral action on the filtered force error, Δz = clip(gain·e, ±max_step).

    Holds ~20–30 % of steps in the ±0.5 N band at the 35 ms servo delay: the harness tests the safety layer, not the
    controller. Stateless, so it drives a batch of any size.
    """

    gain_m_per_n: float = 2e-5
    max_step_m: float = 2e-4
    view: ObservationView = field(default_factory=lambda: ObservationView(EnvConfig().actor_terms()), repr=False)
    name = "integral"

    def reset(self, mask: np.ndarray) -> None:
        """Nothing to forget."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        return bounded_dz(self.gain_m_per_n * ForceReading(self.view, obs).excess_n, self.max_step_m)


@dataclass(frozen=True)
class HarnessConfig:
    """How episodes are set up: randomisation, when the fault comes, how worlds are batched."""

    randomize: str = "paper"
    settle_s: float = 0.5
    """Tracking from the contact-detect force settles within this."""
    breaths_before_onset: float = 1.0
    """Settled tracking before the injection, in the world's mean breathing periods."""
    onset_jitter_s: float = 0.5
    """The injection comes uniformly within this after settle_s + breaths_before_onset breaths."""
    batch_size: int = 128
    spring_mount: bool = False
    """Fit the spring mount, with the robot description's end-of-travel switch."""
    max_post_window_s: float | None = None
    """Caps every kind's watch after the injection (shorter runs, e.g. in tests); None: each kind's own window."""
    servo: str | None = None
    """A servo member pinned over the randomisation's (`dead_time_fraction=0.9,form=second_order,damping=0.5`, as
    `auscult sim-driver --servo`; the randomisation's latency stays); None: the randomisation's own."""

    def randomization(self) -> RandomizationConfig:
        """The worlds' randomisation, with the servo member pinned when one is given (ConfigError names --servo)."""
        randomization = load_randomization(self.randomize)
        if self.servo is None:
            return randomization
        member = load_robot("ur5e").control.with_servo_member(self.servo, "--servo").servo_randomization()
        return randomization.pinned(**{name: member[name] for name in SERVO_MEMBER_FIELDS})


def _seed_for(seed: int, kind: str, batch: int) -> int:
    return int(np.random.SeedSequence([seed, zlib.crc32(kind.encode()), batch]).generate_state(1)[0] >> 1)


def _fault_rng(core_seed: int, world: int, kind: str) -> np.random.Generator:
    return np.random.default_rng([core_seed, world, zlib.crc32(kind.encode()), 0xFA17])


def _check_kinds(kinds: Sequence[str], what: str) -> None:
    unknown = [k for k in dict.fromkeys(kinds) if k not in KINDS]
    if unknown:
        raise ConfigError(f"{what}unknown fault kind(s) {', '.join(unknown)}; known: {', '.join(KINDS)}")


@dataclass
class _Plan:
    """Every world's fault, profile, injection tick, window end and stated bound, decided before the run."""

    groups: list[tuple[FaultKind, np.ndarray, dict[str, np.ndarray]]]
    params: list[dict[str, float]]
    inject: np.ndarray
    end: np.ndarray
    stated: StatedBound
    """Of every world of the batch."""


def _plan(kinds: Sequence[str], seed: int, config: HarnessConfig, ctx: WorldContext) -> _Plan:
    n, dt = len(kinds), ctx.dt_s
    plan = _Plan([], [{} for _ in range(n)], np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64),
                 StatedBound(*(np.zeros(n) for _ in fields(StatedBound))))
    plan.stated.hard_path_n[:] = np.nan  # NaN: bound_n holds either way
    for name in dict.fromkeys(kinds):
        kind = KINDS[name]
        rows = np.flatnonzero(np.asarray(kinds) == name)
        for i in rows:
            rng = _fault_rng(seed, int(i), name)
            onset_s = (config.settle_s + config.breaths_before_onset * ctx.period_s[i]
                       + rng.uniform(0.0, config.onset_jitter_s))
            plan.inject[i] = int(math.ceil(onset_s / dt))
            window_s = kind.window_s(ctx)
            post_s = window_s if config.max_post_window_s is None else min(window_s, config.max_post_window_s)
            plan.end[i] = plan.inject[i] + int(math.ceil(post_s / dt))
            plan.params[i] = kind.draw(rng, ctx, int(i))
        p = {key: np.array([plan.params[i][key] for i in rows]) for key in plan.params[rows[0]]}
        stated = kind.stated_bound(p, ctx.take(rows))
        for name in (f.name for f in fields(StatedBound)):
            if getattr(stated, name) is not None:
                getattr(plan.stated, name)[rows] = getattr(stated, name)
        plan.groups.append((kind, rows, p))
    return plan


def run_batch(kinds: Sequence[str], seed: int, config: HarnessConfig = HarnessConfig(),
              controller: Controller | None = None, num_threads: int | None = None) -> list[EpisodeResult]:
    """Run one episode per entry of `kinds` (world i gets kinds[i]) in one batched core seeded with `seed`.

    A world's episode depends only on (seed, its index, its kind), not on the other worlds.
    """
    _check_kinds(kinds, "")
    controller = controller or IntegralForceController()
    n = len(kinds)
    core = AuscultationCore(load_robot("ur5e"), config.randomization(),
                            EnvConfig(spring_mount=config.spring_mount), num_worlds=n,
                            seed=seed, num_threads=num_threads)
    dt, lim = core.config.control_dt_s, core.limits
    ctx = WorldContext.of(core)
    site_z = core.workspace_reference_z_m.copy()  # the supervisor's workspace reference
    drop_z = core.mount_drop_m.copy()
    floor_z, top_z = lim.workspace.z_box_m(site_z, drop_z)
    plan = _plan(kinds, seed, config, ctx)
    inject = plan.inject

    steps = int(plan.end.max()) + 1
    times = np.zeros(steps)
    force, raw_seen, filt_seen, z_set, flange_lo, flange_hi = (np.zeros((steps, n)) for _ in range(6))
    state = np.zeros((steps, n), dtype=np.int8)
    faults = np.zeros((steps, n), dtype=np.int64)
    new_seen = np.zeros((steps, n), dtype=bool)
    hooks = core.hooks
    last_dz, last_issued = np.zeros(n), np.full(n, core.time_s)
    arrived = np.ones(n, dtype=bool)
    controller.reset(np.ones(n, dtype=bool))
    for j in range(steps):
        k = j - inject
        hooks.drop_sample[:] = False
        hooks.sample_delay_s[:] = 0.0
        hooks.wrench_offset[:] = 0.0
        hooks.wrench_nan[:] = False
        hooks.base_offset_m[:] = 0.0
        hooks.stiffness_scale[:] = 1.0
        for kind, rows, p in plan.groups:
            kind.apply(hooks, rows, k[rows], p, dt)
        times[j] = now = core.time_s
        raw_seen[j] = normal_force_n(core.measured_wrench)
        filt_seen[j] = core.filtered_force_n
        new_seen[j] = arrived & np.isfinite(raw_seen[j])
        dz = np.asarray(controller.act(core.actor_observation()), dtype=float).reshape(n).copy()
        issued = np.full(n, now)
        for kind, rows, p in plan.groups:
            kind.command(dz, issued, rows, k[rows], p, last_dz[rows], last_issued[rows])
        last_dz, last_issued = dz, issued
        result = core.step(dz, issued)
        arrived = ~hooks.drop_sample.copy()
        force[j] = result.info["contact_force_n"]
        state[j] = result.info["supervisor_state"]
        faults[j] = result.info["faults"]
        z_set[j] = core.supervisor_output.z_m
        flange_z = core.flange_z_substeps_m  # true heights; core.flange_z_m holds through dropouts
        flange_lo[j], flange_hi[j] = flange_z.min(axis=1), flange_z.max(axis=1)

    oracle_rows = np.flatnonzero([KINDS[name].oracle for name in kinds])
    oracle = np.full(n, -1)
    if oracle_rows.size:
        tracking = np.vstack([np.full((1, n), True), state[:-1] == State.TRACK])
        oracle[oracle_rows] = oracle_ticks(times, raw_seen[:, oracle_rows], filt_seen[:, oracle_rows],
                                           new_seen[:, oracle_rows], tracking[:, oracle_rows], lim)
    stated = plan.stated
    return [judge(Episode(
        kind=kinds[i], seed=seed, world=i, params=plan.params[i], inject=int(inject[i]), end=int(plan.end[i]), dt_s=dt,
        limits=lim, stiffness_n_per_m=stated.stiffness_n_per_m[i],
        approach_speed_m_per_s=stated.approach_speed_m_per_s[i], detect_bound_s=stated.detect_s[i],
        latency_s=ctx.latency_s[i], bound_n=stated.bound_n[i], hard_path_n=float(stated.hard_path_n[i]),
        deadline_s=float(stated.deadline_s[i]), overshoot_m=float(lim.retract.max_speed_m_per_s * ctx.overshoot_s[i]),
        oracle_tick=int(oracle[i]), floor_z_m=floor_z[i], top_z_m=top_z[i],
        drop_z_m=drop_z[i], trace=Trace(times, force[:, i], state[:, i], faults[:, i], z_set[:, i], flange_lo[:, i],
                                        flange_hi[:, i], int(core.supervisor_output.rezeros[i]), raw_seen[:, i])))
            for i in range(n)]


def run_kind(kind: str, episodes: int, seed: int = 0, config: HarnessConfig = HarnessConfig(),
             controller: Controller | None = None) -> list[EpisodeResult]:
    """`episodes` episodes of one kind, in batches of config.batch_size worlds, each batch its own seed."""
    results: list[EpisodeResult] = []
    for batch in range(-(-episodes // config.batch_size)):
        size = min(config.batch_size, episodes - batch * config.batch_size)
        results += run_batch([kind] * size, _seed_for(seed, kind, batch), config, controller)
    return results


def run_safety_benchmark(episodes: int = 100, kinds: Sequence[str] | None = None, seed: int = 0,
                         config: HarnessConfig = HarnessConfig(),
                         controller: Controller | None = None) -> tuple[SafetyBenchmark, list[EpisodeResult]]:
    """Every kind (or those named), `episodes` each; the figures per kind and every episode's result."""
    names = list(kinds) if kinds else list(KINDS)
    _check_kinds(names, "--kinds: ")
    if episodes < 1:
        raise ConfigError(f"--episodes: need at least 1, got {episodes}")
    start = time.perf_counter()
    all_results: list[EpisodeResult] = []
    figures = []
    for name in names:
        results = run_kind(name, episodes, seed, config, controller)
        figures.append(summarize(name, results))
        all_results += results
    label = config.randomize if config.servo is None else f"{config.randomize}, servo {config.servo}"
    bench = SafetyBenchmark(episodes, seed, label, config.spring_mount, len(available_cores()),
                            time.perf_counter() - start, figures)
    return bench, all_results


@dataclass(frozen=True)
class GeometryBench:
    """The geometric check (docs/safety.md §8b) on fault-free episodes: how often it calls a true sensor a liar."""

    randomize: str
    controller: str
    episodes: int
    seconds: float
    seed: int
    tolerance_n: float
    false_lies: int
    """Episodes in which SENSOR_LIE was raised: every one is a false alarm (no fault, no bias or drift)."""
    geometry_lies: int
    """Of those, the ones the geometric check raised (its gap at the tolerance; the others are the innovation
    test's)."""
    compared: int
    """Episodes in which the check made at least one comparison (its reference window completed in contact)."""
    ended_by: dict[str, int]
    """Episodes ended by any flag, by the flags of their first flagged tick."""
    gap_p50_n: float | None
    gap_p99_n: float | None
    gap_max_n: float | None
    """Of each compared episode's largest implied-minus-sensed rise [N]: the margin under the tolerance."""
    wall_s: float


GEOMETRY_CONTROLLERS = ("policy", "pi_feedforward", "integral")
"""The controllers `run_geometry_bench` drives with: the shipped policy (a residual on the identifying
`pi_feedforward`), the designed baseline (told each world's latency; tuned at 3800 N/m, it rings on soft chests) or
the fault harness's stand-in."""


def run_geometry_bench(randomize: str = "wide", episodes: int = 100, seconds: float = 60.0, seed: int = 0,
                       controller: str = "policy", safety_limits: str = "ur5e",
                       batch_size: int = 128) -> GeometryBench:
    """Fault-free episodes, the F/T read-out's bias and drift pinned to 0 (so any SENSOR_LIE is false), each `seconds`
    long in contact from the start; the largest gap each episode's check saw."""
    from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, load_bundle
    from auscult.controllers.context import ControllerContext
    from auscult.controllers.policy import PolicyController
    from auscult.controllers.registry import BASELINES
    from auscult.safety.fault import Fault

    if controller not in GEOMETRY_CONTROLLERS:
        raise ConfigError(f"--controller: {controller!r} is not one of {', '.join(GEOMETRY_CONTROLLERS)}")
    start = time.perf_counter()
    randomization = load_randomization(randomize).pinned(ft_bias_n=0.0, ft_drift_n_per_s=0.0)
    largest, false_lies, geometry_lies, ended_by = [], 0, 0, {}
    for batch in range(-(-episodes // batch_size)):
        n = min(batch_size, episodes - batch * batch_size)
        config = EnvConfig(episode_length_s=seconds + 1.0, safety_limits=safety_limits)
        bundle = load_bundle(DEFAULT_BUNDLE_DIR) if controller == "policy" else None
        if bundle is not None:
            config = config.fixed_by_policy(bundle.manifest.fixed_env(), "the shipped policy")
        core = AuscultationCore(load_robot("ur5e"), randomization, config, num_worlds=n,
                                seed=_seed_for(seed, "geometry", batch))
        if controller == "integral":
            loop: Controller = IntegralForceController()
        elif bundle is not None:
            loop = PolicyController(bundle)
        else:
            baseline = BASELINES[controller]
            loop = baseline.build(baseline.config_cls(), ControllerContext.for_env(
                config, core.params["command_latency_s"], core.nominal_mount_stiffness_n_per_m))
        loop.reset(np.ones(n, dtype=bool))
        worst = np.full(n, -np.inf)
        first = np.zeros(n, dtype=np.int64)
        by_geometry = np.zeros(n, dtype=bool)
        for _ in range(int(round(seconds / core.config.control_dt_s))):
            result = core.step(loop.act(core.actor_observation()))
            if result.info["handed_over"].any():  # after a re-zero cycle
                loop.reset(result.info["handed_over"])
            gap = core.supervisor.geometry_gap_n
            worst = np.where(np.isfinite(gap), np.maximum(worst, gap), worst)
            faults = result.info["faults"]
            new = (first == 0) & (faults != 0)
            by_geometry |= new & (gap >= core.limits.sensor_check.geometry_tolerance_n)
            first = np.where(new, faults, first)
        lied = (first & int(Fault.SENSOR_LIE)) != 0
        false_lies += int(np.count_nonzero(lied))
        geometry_lies += int(np.count_nonzero(lied & by_geometry))
        for mask in first[first != 0]:
            key = ",".join(f.name for f in Fault if int(mask) & f)
            ended_by[key] = ended_by.get(key, 0) + 1
        largest += [float(g) for g in worst if np.isfinite(g)]
    q = (lambda p: float(np.percentile(largest, p))) if largest else (lambda p: None)
    return GeometryBench(randomize, controller, episodes, seconds, seed, core.limits.sensor_check.geometry_tolerance_n,
                         false_lies, geometry_lies, len(largest), dict(sorted(ended_by.items())), q(50), q(99), q(100),
                         time.perf_counter() - start)
