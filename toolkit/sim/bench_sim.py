"""`auscult bench sim`: how close the batched env gets to the raw physics ceiling of this machine.

All figures come from one run, side by side, on the same scene in contact:
- raw single-world rate: one world's recorded env controls replayed by mujoco.rollout on the calling thread;
- raw ceiling: N worlds' recorded env controls replayed in one long mujoco.rollout on all cores — the same
  physics (motion, contacts, solver work) with no env logic and no per-control-step calls;
- the batched env (full pipeline, 2 ms control steps) for several N, its physics steps/s and the ratio to the ceiling;
- with `vs_pool`, the same env on mujoco.rollout's own thread pool (`auscult.sim.world_stepper.PoolStepper`, what the env
  used before) in windows alternating with the env's, and the speed-up of the env's stepper over it.
Machines are noisy: a raw rate is the best of `REPEATS` replays, the env's ratio the median over `ROUNDS` rounds that
alternate a ceiling and an env window, and the ratios are what to read, not the absolute numbers.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import mujoco
import numpy as np
from mujoco import rollout

from auscult.sim.core import CONTROL_SPEC, AuscultationCore, available_cores
from auscult.env_config import EnvConfig
from auscult.randomization import load_randomization
from auscult.robots import load_robot
from auscult.sim.world_stepper import PoolStepper

REPEATS = 3
ROUNDS = 9
"""Alternations of ceiling and env window per env count. With 3, six runs of one version at 64 worlds read 42–62 % on
this VM; with 9 (and 6 s of env windows) three runs of one version agree within 2–3 points."""


@dataclass
class BatchFigure:
    num_envs: int
    control_steps_per_s: float
    physics_steps_per_s: float
    ratio_to_ceiling: float
    speedup_vs_pool: float | None = None
    """Median over rounds of the env's control steps/s over the pool baseline's in the next window (vs_pool only)."""


@dataclass
class SimBenchmark:
    threads: int
    substeps_per_control_step: int
    raw_single_world_steps_per_s: float
    raw_ceiling_steps_per_s: float
    batched: list[BatchFigure]

    def as_dict(self) -> dict:
        return asdict(self)


def _runner_for(nthread: int) -> rollout.Rollout:
    return rollout.Rollout(nthread=nthread if nthread > 1 else 0)


def _replay_rate(core: AuscultationCore, initial_state: np.ndarray, warmstart: np.ndarray, controls: np.ndarray,
                 nthread: int) -> float:
    """Physics steps/s of replaying recorded per-substep controls open-loop in one long rollout: the same motion,
    contacts and solver work as the env's, with no env logic and no per-control-step calls."""
    n, nstep = controls.shape[:2]
    datas = [mujoco.MjData(core.nominal_model) for _ in range(max(nthread, 1))]
    out_state = np.zeros((n, nstep, initial_state.shape[1]))
    out_sensor = np.zeros((n, nstep, core.nominal_model.nsensordata))
    runner = _runner_for(nthread)
    best = np.inf
    for _ in range(REPEATS):
        start = time.perf_counter()
        runner.rollout(core.models, datas, initial_state, controls, control_spec=CONTROL_SPEC, skip_checks=True,
                       nstep=nstep, state=out_state, sensordata=out_sensor, initial_warmstart=warmstart,
                       chunk_size=max(1, -(-n // max(nthread, 1))))
        best = min(best, time.perf_counter() - start)
    return n * nstep / best


def probe_error(core: AuscultationCore) -> np.ndarray:
    """Filtered force error (N,) a simple integral force loop acts on."""
    return core.filtered_force_n - core.params["desired_force_n"]


def _drive(core: AuscultationCore, rng: np.random.Generator) -> None:
    """One control step driven like training: a gentle integral force loop plus exploration noise."""
    bound = core.config.action_bound_m
    action = np.clip(2e-5 * probe_error(core) + rng.normal(0.0, 0.2, core.num_worlds) * bound, -bound, bound)
    result = core.step(action)
    done = result.terminated | result.truncated
    if done.any():
        core.reset(done)


def _env_window(core: AuscultationCore, seconds: float, rng: np.random.Generator) -> float:
    """Control steps/s of the full env (pipeline, physics, resets) over `seconds`."""
    steps = 0
    start = time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        _drive(core, rng)
        steps += 1
    return steps / elapsed


def _record(core: AuscultationCore, steps: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run `steps` env steps from the current state (no resets, so the replay is one trajectory per world) and
    return the start state, its warm start and every substep's control."""
    initial_state, warmstart = core._state.copy(), core._warmstart.copy()
    controls = np.empty((core.num_worlds, steps * core.substeps, core._control.shape[2]))
    bound = core.config.action_bound_m
    for k in range(steps):
        core.step(np.clip(2e-5 * probe_error(core) + rng.normal(0.0, 0.2, core.num_worlds) * bound, -bound, bound))
        controls[:, k * core.substeps:(k + 1) * core.substeps] = core._control
    return initial_state, warmstart, controls


def run_sim_benchmark(env_counts: tuple[int, ...] = (16, 64, 256, 1024), seconds_per_n: float = 6.0,
                      randomize: str = "wide", vs_pool: bool = False) -> SimBenchmark:
    """Measure raw and batched physics throughput; see the module docstring.

    The ceiling for N worlds replays, in one long open-loop rollout on all cores, the very controls the env produced
    for those worlds, so it does the same physics with none of the env's work. Ceiling and env windows alternate
    (ROUNDS rounds) and the ratio is the median of the per-round ratios, so a slow patch of a noisy machine hits
    both sides of a ratio alike.
    """
    robot = load_robot("ur5e")
    randomization = load_randomization(randomize)
    config = EnvConfig()
    threads = len(available_cores())
    rng = np.random.default_rng(0)
    single = AuscultationCore(robot, randomization, config, num_worlds=1, seed=0, num_threads=1)
    _env_window(single, 1.0, rng)  # into steady contact
    raw_single = _replay_rate(single, *_record(single, 2000, rng), nthread=0)
    figures, ceilings = [], []
    for n in env_counts:
        core = AuscultationCore(robot, randomization, config, num_worlds=n, seed=1)
        _env_window(core, 0.5, rng)  # into contact, past start-up transients
        pool = pool_rng = None
        if vs_pool:
            pool = AuscultationCore(robot, randomization, config, num_worlds=n, seed=1, stepper=PoolStepper)
            pool_rng = np.random.default_rng(0)
            _env_window(pool, 0.5, pool_rng)
        record_steps = max(25, 25_600 // n)
        ratios, rates, ceiling_rates, speedups = [], [], [], []
        for _ in range(ROUNDS):
            ceiling = _replay_rate(core, *_record(core, record_steps, rng), nthread=threads)
            control_rate = _env_window(core, seconds_per_n / ROUNDS, rng)
            ratios.append(control_rate * n * core.substeps / ceiling)
            rates.append(control_rate)
            ceiling_rates.append(ceiling)
            if pool is not None:
                speedups.append(control_rate / _env_window(pool, seconds_per_n / ROUNDS, pool_rng))
        control_rate = float(np.median(rates))
        figures.append(BatchFigure(n, control_rate, control_rate * n * core.substeps, float(np.median(ratios)),
                                   float(np.median(speedups)) if speedups else None))
        ceilings.append(float(np.median(ceiling_rates)))
    return SimBenchmark(threads, single.substeps, raw_single, max(ceilings), figures)


def format_sim_benchmark(bench: SimBenchmark) -> str:
    compared = any(f.speedup_vs_pool is not None for f in bench.batched)
    lines = [
        f"threads: {bench.threads}   physics substeps per 2 ms control step: {bench.substeps_per_control_step}",
        f"raw mj_step, one world, one thread : {bench.raw_single_world_steps_per_s:12,.0f} physics steps/s",
        f"raw ceiling, all cores (rollout)   : {bench.raw_ceiling_steps_per_s:12,.0f} physics steps/s "
        f"({bench.raw_ceiling_steps_per_s / bench.raw_single_world_steps_per_s:.2f}x one world)",
        "",
        f"{'envs':>6} {'control steps/s':>16} {'env steps/s':>12} {'physics steps/s':>16} {'of ceiling':>11}"
        + (f" {'vs pool':>8}" if compared else ""),
    ]
    for f in bench.batched:
        lines.append(f"{f.num_envs:>6} {f.control_steps_per_s:>16,.1f} {f.control_steps_per_s * f.num_envs:>12,.0f} "
                     f"{f.physics_steps_per_s:>16,.0f} {f.ratio_to_ceiling:>10.0%}"
                     + (f" {f.speedup_vs_pool:>7.2f}x" if f.speedup_vs_pool is not None else ""))
    lines.append("ceiling: the env's own per-substep controls replayed open-loop in one long rollout (same physics, "
                 "no env logic); 'of ceiling': median of per-round ratios, measured alternately"
                 + ("; 'vs pool': the env's control rate over the same env on mujoco's thread pool, alternate windows"
                    if compared else ""))
    return "\n".join(lines)
