"""Runs every controller on every scenario and seed through the one AuscultationCore pipeline, batched.

Worlds are jobs (scenario, controller, seed). Scenarios with the same mount share one core (its worlds stepped
together by mujoco.rollout on all cores: one large batch costs far less per world-step than several small ones, so
shorter episodes simply stop being recorded while the longest runs on), each world pinned to its own scenario and
seeded with its episode seed (`episode_seed`: salted per scenario where the grid draws per scenario), so every
controller meets the same patient, breathing phase and sensor noise. Each controller
object drives the rows of its worlds with the actor observation only, plus the robot facts of `ControllerContext`.
The pipeline is the one training and deploy use: sensor model → Kalman filter → observation → controller →
supervisor → Ruckig smoother → IK → delayed servo → MuJoCo.

Crash isolation: a batch that raises is rerun scenario by scenario, so an error loses only the scenario that caused
it; that scenario's result carries the error text instead of metrics.

Both cores: the per-step Python of the pipeline (observation, controllers, supervisor, smoother) runs on one thread
whatever the batch size, so a second core helps one process only with the physics. With `workers` > 1 every batch
is dealt round-robin into one piece per worker, and each worker, a forked process with one physics thread, runs its
pieces (`auscult bench eval` measures both ways: 0.91× the wall of one worker with two physics threads on 2 cores).
Worlds do not interact, so the pieces give the same numbers as one batch.
"""

from __future__ import annotations

import itertools
import multiprocessing
import queue
import signal
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from auscult.controllers.base import Controller
from auscult.controllers.context import ControllerContext, series_stiffness_n_per_m
from auscult.sim.core import AuscultationCore
from auscult.env_config import EnvConfig
from auscult.evaluation.metrics import EpisodeTrace, episode_metrics, offset_ceiling_pct
from auscult.evaluation.scenarios import Scenario
from auscult.observations import LATENCY_TERM
from auscult.randomization import RandomizationConfig
from auscult.robots import load_robot
from auscult.safety.fault import describe as describe_faults

ControllerFactory = Callable[[ControllerContext], Controller]
"""Builds one controller for the worlds described by a context."""

EVAL_STREAM = 0xE7A1
"""Second word of every evaluation world's seed, [seed, EVAL_STREAM]: apart from training's (seed, world index)."""
TRACE_DECIMATION = 5
"""Kept traces are stored every 5 control steps (100 Hz)."""
NOMINAL = RandomizationConfig.specs()
STEPS_BETWEEN_UPDATES = 50


@dataclass
class ScenarioResult:
    """One scenario's outcome: per controller, one record per seed (metrics, seed, faults), or the error."""

    scenario: Scenario
    episodes: dict[str, list[dict]] = field(default_factory=dict)
    traces: dict[str, dict] = field(default_factory=dict)
    error: str | None = None


def episode_seed(scenario: Scenario, seed: int) -> list[int]:
    """The world seed of one episode: [seed, EVAL_STREAM], plus the scenario's salt where it has one."""
    return [seed, EVAL_STREAM] + ([] if scenario.draw_salt is None else [scenario.draw_salt])


@dataclass(frozen=True)
class _Job:
    scenario: int
    controller: str
    seed: int


def run_scenarios(scenarios: Sequence[Scenario], seeds: Sequence[int], controllers: Mapping[str, ControllerFactory],
                  env_config: EnvConfig, traces: Collection[str] = (), progress=None, robot: str = "ur5e",
                  max_batch_worlds: int = 512, workers: int = 1) -> list[ScenarioResult]:
    """Every controller × scenario × seed; results in scenario order. `progress` is a tqdm-like bar (or None)
    advanced by one per scenario. `workers`: processes (1 runs in this one; `auscult eval` uses one per core)."""
    results = [ScenarioResult(s) for s in scenarios]
    groups: dict[bool, list[int]] = {}
    for i in sorted(range(len(scenarios)), key=lambda i: _steps(scenarios[i], env_config)):
        groups.setdefault(scenarios[i].spring_mount, []).append(i)
    per_scenario = len(controllers) * len(seeds)
    chunk = max(1, max_batch_worlds // max(per_scenario, 1))
    batches = [indices[start:start + chunk] for indices in groups.values() for start in range(0, len(indices), chunk)]
    workers = min(workers, len(scenarios))
    run = (scenarios, seeds, controllers, env_config, traces)
    if workers <= 1:
        for indices in batches:
            _run_isolated(indices, *run, progress, robot, results, None)
        return results
    pieces = [[batch[w::workers] for batch in batches if batch[w::workers]] for w in range(workers)]
    _run_in_workers(pieces, run, progress, robot, results)
    return results


def _run_in_workers(pieces: list[list[list[int]]], run: tuple, progress, robot: str,
                    results: list[ScenarioResult]) -> None:
    """Run each worker's batches in a forked process with one physics thread; gather results and progress here.

    Fork, not spawn: the controller factories are closures (a policy bundle, tuned gains) that need not pickle. A
    worker that dies without reporting loses only its own scenarios, which carry the exit code as their error.
    """
    context = multiprocessing.get_context("fork")
    inbox = context.Queue()
    procs = [context.Process(target=_worker, args=(w, batches, run, robot, inbox), daemon=True)
             for w, batches in enumerate(pieces)]
    for proc in procs:
        proc.start()
    pending = set(range(len(procs)))
    shown = [0.0] * len(procs)  # each worker's progress so far, in scenarios
    while pending:
        try:
            kind, worker, payload = inbox.get(timeout=1.0)
        except queue.Empty:
            for w in [w for w in pending if not procs[w].is_alive() and inbox.empty()]:
                pending.discard(w)
                lost = list(itertools.chain.from_iterable(pieces[w]))
                for index in lost:
                    results[index].error = f"evaluation worker died (exit code {procs[w].exitcode})"
                _advance(progress, len(lost) - shown[w])
            continue
        if kind == "progress":
            shown[worker] += payload
            _advance(progress, payload)
        elif kind == "done":
            pending.discard(worker)
            for index, result in payload.items():
                results[index] = result
    for proc in procs:
        proc.join()


def _advance(progress, k: float) -> None:
    """Move the bar by k scenarios, never past its total (float shares of a batch's steps overshoot by ~1e-12)."""
    if progress is not None:
        total = getattr(progress, "total", None)
        progress.update(k if total is None or k < 0 else min(k, total - progress.n))


class _ProgressToParent:
    """A worker's stand-in for the bar: forwards each update to the parent process."""

    def __init__(self, worker: int, outbox):
        self.worker, self.outbox = worker, outbox

    def update(self, k: float) -> None:
        self.outbox.put(("progress", self.worker, k))


def _worker(worker: int, batches: list[list[int]], run: tuple, robot: str, outbox) -> None:
    # Ctrl-C is the parent's to handle: it exits, and daemonic workers are terminated with it, without tracebacks.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    scenarios = run[0]
    results = [ScenarioResult(s) for s in scenarios]
    progress = _ProgressToParent(worker, outbox)
    for indices in batches:
        _run_isolated(indices, *run, progress, robot, results, 1)
    outbox.put(("done", worker, {i: results[i] for i in itertools.chain.from_iterable(batches)}))


def _run_isolated(indices, scenarios, seeds, controllers, env_config, traces, progress, robot, results,
                  threads) -> None:
    done = [0.0]
    try:
        _run_batch(indices, scenarios, seeds, controllers, env_config, traces, progress, robot, results, done,
                   threads)
    except Exception as exc:  # noqa: BLE001 — the isolation boundary: record and go on with the other scenarios
        if progress is not None:
            progress.update(-done[0])
        if len(indices) == 1:
            results[indices[0]].episodes.clear()
            results[indices[0]].traces.clear()
            results[indices[0]].error = f"{type(exc).__name__}: {exc}".splitlines()[0]
            if progress is not None:
                progress.update(1)
            return
        for i in indices:
            results[i].episodes.clear()
            results[i].traces.clear()
            _run_isolated([i], scenarios, seeds, controllers, env_config, traces, progress, robot, results, threads)


def _steps(scenario: Scenario, env_config: EnvConfig) -> int:
    return round(scenario.duration_s / env_config.control_dt_s)


def told_latency_s(scenario: Scenario, nominal_latency_s: float) -> float:
    """The command latency the controllers are told: the scenario's own when calibrated, else the robot
    description's nominal one (an arm nobody measured)."""
    return scenario.latency_s if scenario.calibrated else nominal_latency_s


def controller_context(rows_scenarios: Sequence[Scenario], env_config: EnvConfig,
                       nominal_latency_s: float) -> ControllerContext:
    skin = NOMINAL["stiffness_n_per_m"].nominal
    mount = NOMINAL["mount_stiffness_n_per_m"].nominal
    return ControllerContext(
        control_dt_s=env_config.control_dt_s, action_bound_m=env_config.action_bound_m,
        terms=env_config.actor_terms(),
        nominal_stiffness_n_per_m=np.array([series_stiffness_n_per_m(skin, mount if s.spring_mount else None)
                                            for s in rows_scenarios]),
        latency_s=np.array([told_latency_s(s, nominal_latency_s) for s in rows_scenarios]))


def _run_batch(indices, scenarios, seeds, controllers, env_config, traces, progress, robot, results, done,
               threads) -> None:
    jobs = [_Job(i, c, s) for i, c, s in itertools.product(indices, controllers, seeds)]
    n = len(jobs)
    first = scenarios[indices[0]]
    slowest_s = max(scenarios[i].randomization.command_latency_s.max
                    + scenarios[i].randomization.command_latency_jitter_s.max for i in indices)
    cfg = env_config.model_copy(update={"spring_mount": first.spring_mount,
                                        "episode_length_s": max(scenarios[i].duration_s for i in indices) + 1.0,
                                        "max_latency_s": max(env_config.max_latency_s, slowest_s + 0.01)})
    description = load_robot(robot)
    nominal_latency_s = description.control.command_latency_s
    core = AuscultationCore(description, [scenarios[j.scenario].randomization for j in jobs], cfg,
                            num_worlds=n, num_threads=threads)
    everyone = np.ones(n, dtype=bool)
    core.reset(everyone, world_seeds=[episode_seed(scenarios[j.scenario], j.seed) for j in jobs])
    drivers = []
    for key in controllers:
        rows = np.array([r for r, j in enumerate(jobs) if j.controller == key])
        ctrl = controllers[key](controller_context([scenarios[jobs[r].scenario] for r in rows], cfg,
                                                   nominal_latency_s))
        ctrl.reset(np.ones(rows.size, dtype=bool))
        drivers.append((rows, ctrl))

    # The policy's latency input says what it is told, as the feed-forward's horizon does (controller_context).
    latency_column = _latency_column(cfg)
    uncalibrated = np.array([not scenarios[j.scenario].calibrated for j in jobs])
    dt = cfg.control_dt_s
    lengths = np.array([_steps(scenarios[j.scenario], cfg) for j in jobs])
    steps = int(lengths.max())
    step_at = np.full(n, -1)
    step_scale = np.ones(n)
    for r, j in enumerate(jobs):
        event = scenarios[j.scenario].stiffness_step
        if event is not None:
            step_at[r] = round(event.at_cycles * scenarios[j.scenario].period_s / dt)
            step_scale[r] = event.scale
    force, deformation = np.zeros((n, steps)), np.zeros((n, steps))
    in_cycle, zeroed = np.zeros((n, steps), dtype=bool), np.zeros((n, steps), dtype=bool)
    rezeros = np.zeros(n, dtype=np.int64)
    ended = np.full(n, -1)
    faults = np.zeros(n, dtype=np.int64)
    physics_error = np.zeros(n, dtype=bool)
    interventions = np.zeros(n, dtype=np.int64)
    dz = np.zeros(n)
    share = len(indices) / steps  # progress in scenarios per step
    for k in range(steps):
        hit = step_at == k
        if hit.any():
            core.hooks.stiffness_scale[hit] = step_scale[hit]
        obs = core.actor_observation()
        if latency_column is not None:
            obs[uncalibrated, latency_column] = nominal_latency_s
        for rows, ctrl in drivers:
            dz[rows] = ctrl.act(obs[rows])
        result = core.step(dz)
        info = result.info
        force[:, k] = info["contact_force_n"]
        deformation[:, k] = info["deformation_m"]
        in_cycle[:, k] = info["in_cycle"]
        zeroed[:, k] = core.supervisor_output.rezeros > rezeros
        rezeros = core.supervisor_output.rezeros
        if info["handed_over"].any():  # a re-zero cycle's hand-over: the controller starts afresh
            for rows, ctrl in drivers:
                ctrl.reset(info["handed_over"][rows])
        new = result.terminated & (ended < 0) & (k < lengths)
        if new.any():
            ended[new] = k
            faults[new] = info["faults"][new]
            physics_error[new] = info["physics_error"][new]
        last = lengths == k + 1
        if last.any():
            interventions[last] = core.supervisor_output.interventions[last]
        if progress is not None and (k + 1) % STEPS_BETWEEN_UPDATES == 0:
            progress.update(share * STEPS_BETWEEN_UPDATES)
            done[0] += share * STEPS_BETWEEN_UPDATES
    if progress is not None:
        remaining = len(indices) - done[0]
        total = getattr(progress, "total", None)
        if total is not None:  # float sums of the per-step shares overshoot by ~1e-12: tqdm warns and shows -00:00
            remaining = min(remaining, total - progress.n)
        progress.update(remaining)
        done[0] = len(indices)

    for r, j in enumerate(jobs):
        scenario = scenarios[j.scenario]
        length = lengths[r]
        trace = EpisodeTrace(force_n=force[r, :length], desired_n=float(core.params["desired_force_n"][r]),
                             deformation_m=deformation[r, :length], dt_s=dt, period_s=scenario.period_s,
                             ended_step=None if ended[r] < 0 else int(ended[r]), interventions=int(interventions[r]),
                             in_cycle=in_cycle[r, :length] if in_cycle[r, :length].any() else None,
                             zeroed=zeroed[r, :length] if zeroed[r, :length].any() else None)
        record = {"seed": j.seed, **episode_metrics(trace),
                  "offset_ceiling_pct": offset_ceiling_pct(trace, float(core.params["ft_bias_n"][r]),
                                                           float(core.params["ft_drift_n_per_s"][r])),
                  "faults": describe_faults(int(faults[r])), "physics_error": bool(physics_error[r]),
                  "desired_force_n": trace.desired_n,
                  "drawn": {name: float(core.params[name][r]) for name in scenario.randomization.randomized_fields()}}
        results[j.scenario].episodes.setdefault(j.controller, []).append(record)
        if scenario.name in traces and j.seed == seeds[0]:
            results[j.scenario].traces[j.controller] = {
                "seed": j.seed, "dt_s": dt * TRACE_DECIMATION, "desired_force_n": trace.desired_n,
                "force_n": _rounded(force[r, :length:TRACE_DECIMATION], 4),
                "deformation_m": _rounded(deformation[r, :length:TRACE_DECIMATION], 7),
                "ended_at_s": record["ended_at_s"]}


def _latency_column(cfg: EnvConfig) -> int | None:
    """The actor observation's column of the command-latency input, or None when it has none."""
    offset = 0
    for term in cfg.actor_terms():
        if term.name == LATENCY_TERM.name:
            return offset
        offset += term.size
    return None


def _rounded(values: np.ndarray, digits: int) -> list[float]:
    return [round(float(v), digits) for v in values]
