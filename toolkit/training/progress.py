"""Hooks into rsl-rl's training loop: a live progress bar, end-of-iteration metrics and a clean Ctrl-C.

OnPolicyRunner calls `logger.process_env_step` every step and `logger.log` after every iteration, right before it
checkpoints; `TrainingMonitor` wraps that logger (TensorBoard output unchanged), so the runner itself needs no
subclass. Stopping is only ever done at the end of an iteration, so every checkpoint holds a finished PPO update.
"""

from __future__ import annotations

import signal
import statistics
import sys
import threading
from typing import Any, Self

import numpy as np
import torch
from tqdm import tqdm


class StopTraining(Exception):
    """Raised from the end-of-iteration hook when a stop was requested; the iteration `it` is complete."""

    def __init__(self, it: int):
        super().__init__(f"stopped after iteration {it}")
        self.it = it


class GracefulStop:
    """While active, the first Ctrl-C (SIGINT) asks training to stop after the current iteration; a second one
    restores the previous handler's behaviour (KeyboardInterrupt: abort at once, nothing more saved)."""

    def __init__(self) -> None:
        self.requested = False
        self._previous: Any = None
        self._installed = False

    def __enter__(self) -> Self:
        if threading.current_thread() is threading.main_thread():  # signal handlers live in the main thread only
            # None means a handler not set from Python; Python's own default is the closest stand-in
            self._previous = signal.signal(signal.SIGINT, self._handle) or signal.default_int_handler
            self._installed = True
        return self

    def __exit__(self, *exc: object) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)

    def _handle(self, signum: int, frame: Any) -> None:
        self.requested = True
        signal.signal(signal.SIGINT, self._previous)
        tqdm.write("Ctrl-C: stopping after this iteration to checkpoint and export (Ctrl-C again aborts without "
                   "saving)", file=sys.stderr)


TIME_PARTS = ("env_step", "inference", "update")
"""The parts of an iteration's wall time `TrainingMonitor` reports, as `mean_<part>_s` metrics."""


class TrainingMonitor:
    """Stands in for the runner's `Logger`: forwards everything, keeps a tqdm bar and the last iteration's metrics,
    and raises StopTraining at an iteration end when asked to."""

    def __init__(self, logger: Any, bar: tqdm, stop: GracefulStop, steps_per_iteration: int,
                 world_size: int, device: str):
        """`steps_per_iteration`: env steps one process collects per iteration (num_envs × num_steps_per_env)."""
        self._logger = logger
        self._bar = bar
        self._stop = stop
        self._steps_per_iteration = steps_per_iteration * world_size
        self._world_size = world_size
        self._device = device
        self.metrics: dict[str, float] = {}
        self._iteration_s = np.zeros(len(TIME_PARTS))
        self._iterations = 0
        self._reset_sums()

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):  # our own attributes, before __init__ has set them
            raise AttributeError(name)
        return getattr(self._logger, name)

    def process_env_step(self, rewards: torch.Tensor, dones: torch.Tensor, extras: dict,
                         intrinsic_rewards: torch.Tensor | None = None) -> None:
        self._logger.process_env_step(rewards, dones, extras, intrinsic_rewards)
        self._reward_sum = self._reward_sum + rewards.mean()  # not in place: the rollout is in inference mode
        log = extras.get("log", {})
        self._error_sum += float(log.get("force/abs_error_n", float("nan")))
        self._band_sum += float(log.get("force/within_band", float("nan")))
        self._env_s += float(log.get("time/env_step_s", 0.0))
        self._steps += 1

    def log(self, it: int, collect_time: float, learn_time: float, **kwargs: Any) -> None:
        self._logger.log(it=it, collect_time=collect_time, learn_time=learn_time, **kwargs)
        n = max(self._steps, 1)
        self.metrics = {
            "iteration": float(it),
            "steps_per_s": self._steps_per_iteration / max(collect_time + learn_time, 1e-9),
            "mean_step_reward": float(self._reward_sum) / n,
            "force_abs_error_n": self._error_sum / n,
            "force_within_band": self._band_sum / n,
        }
        # Where an iteration's wall time goes: the env's steps, the rest of the collection (the policy's inference
        # and the rollout storage), and the PPO update.
        self._iteration_s += (self._env_s, max(collect_time - self._env_s, 0.0), learn_time)
        self._iterations += 1
        self.metrics.update({f"mean_{part}_s": total / self._iterations
                             for part, total in zip(TIME_PARTS, self._iteration_s)})
        if self._logger.rewbuffer:
            self.metrics["mean_episode_reward"] = statistics.mean(self._logger.rewbuffer)
        if self._logger.writer is not None:  # episodes are thousands of steps: the episode reward lags
            self._logger.writer.add_scalar("Train/mean_step_reward", self.metrics["mean_step_reward"], it)
        self._reset_sums()
        self._bar.update(1)
        self._bar.set_postfix_str(self.summary(), refresh=True)
        if self._stop_requested():
            raise StopTraining(it)

    def summary(self) -> str:
        """One line of the last iteration's metrics."""
        m = self.metrics
        episode = f", {m['mean_episode_reward']:.0f}/episode" if "mean_episode_reward" in m else ""
        return (f"{m['steps_per_s']:.0f} steps/s | reward {m['mean_step_reward']:.3f}/step{episode} | "
                f"|e| {m['force_abs_error_n']:.2f} N | in ±band {100 * m['force_within_band']:.0f}%")

    def _stop_requested(self) -> bool:
        if self._world_size == 1:
            return self._stop.requested
        # torchrun: every rank must stop at the same iteration or the others hang in the next all-reduce
        flag = torch.tensor([float(self._stop.requested)], device=self._device)
        torch.distributed.all_reduce(flag, op=torch.distributed.ReduceOp.MAX)
        return bool(flag.item())

    def _reset_sums(self) -> None:
        self._reward_sum = torch.zeros((), device=self._device)
        self._error_sum = self._band_sum = self._env_s = 0.0
        self._steps = 0


def format_time_split(metrics: dict[str, float]) -> str:
    """The mean iteration's wall time by part (`TIME_PARTS`), or "" for metrics without them."""
    parts = [(name, metrics.get(f"mean_{name}_s")) for name in TIME_PARTS]
    if any(v is None for _, v in parts):
        return ""
    total = sum(v for _, v in parts) or 1e-12
    labels = {"env_step": "env stepping", "inference": "policy inference and rollout storage", "update": "PPO update"}
    return "mean iteration: " + ", ".join(f"{labels[name]} {v:.3f} s ({100 * v / total:.0f} %)" for name, v in parts)
