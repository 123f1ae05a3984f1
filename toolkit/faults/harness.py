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
        latency_s=ctx.latency_s[i], bound_n=stated.bound_n[i],
        deadline_s=float(stated.deadline_s[i]), oracle_tick=int(oracle[i]), floor_z_m=floor_z[i], top_z_m=top_z[i],
        drop_z_m=drop_z[i], trace=Trace(times, force[:, i], state[:, i], faults[:, i], z_set[:, i], flange_lo[:, i],
                                        flange_hi[:, i], int(core.supervisor_output.rezeros[i])))) for i in range(n)]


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
