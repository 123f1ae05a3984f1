"""`auscult bench sim`: how close the batched env gets to the raw physics ceiling of this machine.

All figures come from one run, side by side, on the same scene in contact:
- raw single-world rate: one world stepped by mujoco.rollout on the calling thread (no Python per step);
- raw ceiling: many worlds, long horizon, mujoco.rollout on all cores — physics with no env logic at all;
- the batched env (full pipeline, 2 ms control steps) for several N, its physics steps/s and the ratio to the ceiling.
Machines are noisy: read the ratios, not the absolute numbers.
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
    start = time.perf_counter()
    runner.rollout(models, datas, state, control, **kwargs)
    return num_worlds * nstep / (time.perf_counter() - start)


def run_sim_benchmark(env_counts: tuple[int, ...] = (16, 64, 256, 1024), seconds_per_n: float = 2.0,
                      randomize: str = "wide") -> SimBenchmark:
    """Measure raw and batched physics throughput; see the module docstring."""
    robot = load_robot("ur5e")
    randomization = load_randomization(randomize)
    config = EnvConfig()
    threads = len(_available_cores())
    probe = AuscultationCore(robot, randomization, config, num_worlds=8, seed=0, num_threads=1)
    for _ in range(500):  # a gentle force loop brings every world into steady contact: raw runs pay for it too
        probe.step(np.clip(2e-5 * (probe.filtered_force_n - probe.params["desired_force_n"]), -2e-4, 2e-4))
    raw_single = _raw_rate(probe, 1, 20000, 0)
    raw_ceiling = _raw_rate(probe, 64 * threads, 500, threads)
    figures = []
    rng = np.random.default_rng(0)
    for n in env_counts:
        core = AuscultationCore(robot, randomization, config, num_worlds=n, seed=1)
        for _ in range(5):
            core.step(np.zeros(n))
        steps = 0
        start = time.perf_counter()
        while (elapsed := time.perf_counter() - start) < seconds_per_n:
            result = core.step(rng.normal(0.0, 0.3, n) * config.action_bound_m)
            done = result.terminated | result.truncated
            if done.any():
                core.reset(done)
            steps += 1
        control_rate = steps / elapsed
        physics_rate = control_rate * n * core.substeps
        figures.append(BatchFigure(n, control_rate, physics_rate, physics_rate / raw_ceiling))
    return SimBenchmark(threads, probe.substeps, raw_single, raw_ceiling, figures)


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
    return "\n".join(lines)
