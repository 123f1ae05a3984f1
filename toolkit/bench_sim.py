"""`auscult bench sim`: how close the batched env gets to the raw physics ceiling of this machine.

All figures come from one run, side by side, on the same scene in contact:
- raw single-world rate: one world stepped by mujoco.rollout on the calling thread (no Python per step);
- raw ceiling: many worlds, long horizon, mujoco.rollout on all cores — physics with no env logic at all;
- the batched env (full pipeline, 2 ms control steps) for several N, its physics steps/s and the ratio to the ceiling.
Machines are noisy: every figure is the best of `REPEATS` timed windows, taken the same way for the raw runs and the
env, and the ratios are what to read, not the absolute numbers.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import mujoco
import numpy as np
from mujoco import rollout

from auscult.core import CONTROL_SPEC, STATE_SPEC, AuscultationCore, _available_cores
from auscult.env_config import EnvConfig
from auscult.randomization import load_randomization
from auscult.robots import load_robot

REPEATS = 3


@dataclass
class BatchFigure:
    num_envs: int
    control_steps_per_s: float
    physics_steps_per_s: float
    ratio_to_ceiling: float


@dataclass
class SimBenchmark:
    threads: int
    substeps_per_control_step: int
    raw_single_world_steps_per_s: float
    raw_ceiling_steps_per_s: float
    batched: list[BatchFigure]

    def as_dict(self) -> dict:
        return asdict(self)


def _raw_rate(core: AuscultationCore, num_worlds: int, nstep: int, nthread: int) -> float:
    """Physics steps/s of open-loop rollouts from in-contact states, the servo holding its current targets."""
    idx = np.arange(num_worlds) % core.num_worlds
    models = [core.models[i] for i in idx]
    state = core._state[idx].copy()
    control = np.repeat(core._control[idx, -1:], nstep, axis=1)
    control[:, :, core.layout.vel_actuator_ids] = 0.0  # hold still: a constant rate would drive into the skin
    datas = [mujoco.MjData(core.nominal_model) for _ in range(max(nthread, 1))]
    runner = rollout.Rollout(nthread=nthread if nthread > 1 else 0)
    out_state = np.zeros((num_worlds, nstep, state.shape[1]))
    out_sensor = np.zeros((num_worlds, nstep, core.nominal_model.nsensordata))
    kwargs = dict(control_spec=CONTROL_SPEC, skip_checks=True, nstep=nstep, state=out_state, sensordata=out_sensor)
    runner.rollout(models, datas, state, control, **kwargs)  # warm-up
    best = np.inf
    for _ in range(REPEATS):
        start = time.perf_counter()
        runner.rollout(models, datas, state, control, **kwargs)
        best = min(best, time.perf_counter() - start)
    return num_worlds * nstep / best


def probe_error(core: AuscultationCore) -> np.ndarray:
    """Filtered force error (N,) a simple integral force loop acts on."""
    return core.filtered_force_n - core.params["desired_force_n"]


def _env_window(core: AuscultationCore, seconds: float, rng: np.random.Generator) -> float:
    """Control steps/s of the full env over `seconds`, driven like training: a force loop plus exploration noise."""
    bound = core.config.action_bound_m
    steps = 0
    start = time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        action = np.clip(2e-5 * probe_error(core) + rng.normal(0.0, 0.2, core.num_worlds) * bound, -bound, bound)
        result = core.step(action)
        done = result.terminated | result.truncated
        if done.any():
            core.reset(done)
        steps += 1
    return steps / elapsed


def run_sim_benchmark(env_counts: tuple[int, ...] = (16, 64, 256, 1024), seconds_per_n: float = 2.0,
                      randomize: str = "wide") -> SimBenchmark:
    """Measure raw and batched physics throughput; see the module docstring.

    For each N the ceiling is measured on the same N worlds, from their current in-contact states, alternating
    with the env windows (REPEATS rounds), and the ratio is the median of the per-round ratios, so a slow patch of
    a noisy machine hits both sides of a ratio alike.
    """
    robot = load_robot("ur5e")
    randomization = load_randomization(randomize)
    config = EnvConfig()
    threads = len(_available_cores())
    single = AuscultationCore(robot, randomization, config, num_worlds=1, seed=0, num_threads=1)
    for _ in range(500):  # bring the world into steady contact so the raw run pays for contact too
        single.step(np.clip(2e-5 * probe_error(single), -config.action_bound_m, config.action_bound_m))
    raw_single = max(_raw_rate(single, 1, 20000, 0) for _ in range(REPEATS))
    figures, ceilings = [], []
    rng = np.random.default_rng(0)
    for n in env_counts:
        core = AuscultationCore(robot, randomization, config, num_worlds=n, seed=1)
        _env_window(core, 0.5, rng)  # into contact, past start-up transients
        nstep = max(40, 40_000 // n)
        ratios, rates, ceiling_rates = [], [], []
        for _ in range(REPEATS):
            ceiling = _raw_rate(core, n, nstep, threads)
            control_rate = _env_window(core, seconds_per_n / REPEATS, rng)
            physics_rate = control_rate * n * core.substeps
            ratios.append(physics_rate / ceiling)
            rates.append(control_rate)
            ceiling_rates.append(ceiling)
        control_rate = float(np.median(rates))
        figures.append(BatchFigure(n, control_rate, control_rate * n * core.substeps, float(np.median(ratios))))
        ceilings.append(float(np.median(ceiling_rates)))
    return SimBenchmark(threads, single.substeps, raw_single, max(ceilings), figures)


def format_sim_benchmark(bench: SimBenchmark) -> str:
    lines = [
        f"threads: {bench.threads}   physics substeps per 2 ms control step: {bench.substeps_per_control_step}",
        f"raw mj_step, one world, one thread : {bench.raw_single_world_steps_per_s:12,.0f} physics steps/s",
        f"raw ceiling, all cores (rollout)   : {bench.raw_ceiling_steps_per_s:12,.0f} physics steps/s "
        f"({bench.raw_ceiling_steps_per_s / bench.raw_single_world_steps_per_s:.2f}x one world)",
        "",
        f"{'envs':>6} {'control steps/s':>16} {'env steps/s':>12} {'physics steps/s':>16} {'of ceiling':>11}",
    ]
    for f in bench.batched:
        lines.append(f"{f.num_envs:>6} {f.control_steps_per_s:>16,.1f} {f.control_steps_per_s * f.num_envs:>12,.0f} "
                     f"{f.physics_steps_per_s:>16,.0f} {f.ratio_to_ceiling:>10.0%}")
    lines.append("ceiling: the same worlds rolled out long-horizon with no env logic; 'of ceiling' is the median of "
                 "per-round ratios, measured alternately")
    return "\n".join(lines)
