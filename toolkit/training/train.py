"""Train and resume PPO runs with rsl-rl's OnPolicyRunner on AuscultationVecEnv.

A run directory is everything needed to reproduce, continue and ship a run:
`config.yaml` (the resolved TrainConfig, env config included), `randomization.yaml` (every value trained on),
`run.json` (seed, package and code version, one entry per session with its command line and times), TensorBoard
event files, `model_<iteration>.pt` checkpoints (rsl-rl's format) and `bundle/` (policy.onnx + manifest.json).
Nothing in an existing run is overwritten: a fresh run needs an empty directory, and a resumed run continues at the
iteration after its latest checkpoint.

Multi-GPU: launched by `torchrun --nproc_per_node=K`, every process steps its own `num_envs` worlds and rsl-rl
averages the gradients over NCCL (it reads WORLD_SIZE, RANK and LOCAL_RANK and requires device cuda:LOCAL_RANK);
only rank 0 writes files.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shlex
import subprocess
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import torch
import yaml
from rsl_rl.runners import OnPolicyRunner
from tqdm import tqdm

import auscult
from auscult.config_io import load_yaml_model, read_json, write_atomic
from auscult.controllers.bundle import TrainingRecord
from auscult.env_config import EnvConfig
from auscult.envs.vec_env import AuscultationVecEnv
from auscult.errors import ConfigError
from auscult.randomization import RandomizationConfig
from auscult.training.anchor import anchor_mean_head
from auscult.training.averaging import UNREADABLE_CHECKPOINT, average_actor, window
from auscult.training.config import TrainConfig, runner_config
from auscult.training.export import export_bundle
from auscult.training.progress import GracefulStop, StopTraining, TrainingMonitor
from auscult.training.warm_start import added_terms, warm_start

CONFIG_FILE = "config.yaml"
RANDOMIZATION_FILE = "randomization.yaml"
CURRICULUM_FILE = "curriculum.yaml"
RUN_FILE = "run.json"
BUNDLE_DIR = "bundle"
CHECKPOINT_PATTERN = re.compile(r"model_(\d+)\.pt")
SEED_STRIDE_PER_RANK = 1_000_000
"""Offset between torchrun ranks' seeds, so each process samples different worlds."""


@dataclass(frozen=True)
class Distributed:
    """The process layout torchrun exports; the defaults are a plain single-process run."""

    world_size: int = 1
    rank: int = 0
    local_rank: int = 0

    @classmethod
    def from_env(cls) -> Distributed:
        return cls(int(os.getenv("WORLD_SIZE", "1")), int(os.getenv("RANK", "0")), int(os.getenv("LOCAL_RANK", "0")))

    @property
    def is_main(self) -> bool:
        return self.rank == 0


@dataclass(frozen=True)
class TrainResult:
    """What a training session left behind (paths are None on torchrun ranks other than 0)."""

    run_dir: Path
    checkpoint: Path | None
    bundle_dir: Path | None
    iterations: int
    """PPO iterations the run has completed in total."""
    interrupted: bool
    metrics: dict[str, float]
    averaged_iterations: list[int] | None = None
    """The checkpoints whose mean the bundle's actor is (`average_checkpoints`); None: the last alone."""


@dataclass(frozen=True)
class WarmSource:
    """The checkpoint a new run starts its networks from (`--init-from`), with what it needs to widen them."""

    checkpoint: Path
    env: EnvConfig
    """The source run's env config: its observation layout."""
    networks: dict[str, tuple[int, ...]]
    """The source run's hidden layer widths, by network ("actor", "critic"): a warm start keeps them."""
    description: str
    """The checkpoint and the source run's first command, recorded in run.json and every bundle of the run."""

    @classmethod
    def find(cls, source: str | Path) -> WarmSource:
        """A run directory (its latest checkpoint) or one of its model_<iteration>.pt files."""
        source = Path(source)
        run_dir = source.parent if source.is_file() else source
        if source.is_file():
            if not CHECKPOINT_PATTERN.fullmatch(source.name):
                raise ConfigError(f"{source}: --init-from takes a run directory or a model_<iteration>.pt file")
            checkpoint = source
        elif source.is_dir():
            checkpoint = latest_checkpoint(source)[0]
        else:
            raise ConfigError(f"{source}: --init-from: no such run directory or checkpoint")
        source_cfg = load_yaml_model(run_dir / CONFIG_FILE, TrainConfig)
        first = _read_run(run_dir / RUN_FILE)["sessions"][0]["command"]
        return cls(checkpoint, source_cfg.env, _hidden_dims(source_cfg),
                   f"{checkpoint} (that run's first command: {first})")

    def require_networks(self, cfg: TrainConfig) -> None:
        """Refuse a config whose networks differ from the source run's: the checkpoint's weights would not fit."""
        mine = _hidden_dims(cfg)
        if mine != self.networks:
            def described(networks: dict[str, tuple[int, ...]]) -> str:
                return ", ".join(f"{name} {list(dims)}" for name, dims in networks.items())
            raise ConfigError(f"{self.checkpoint}: --init-from keeps the networks' hidden layers "
                              f"({described(self.networks)} in the source run); this config has {described(mine)}")


def _hidden_dims(cfg: TrainConfig) -> dict[str, tuple[int, ...]]:
    return {"actor": tuple(cfg.actor.hidden_dims), "critic": tuple(cfg.critic.hidden_dims)}


def train(cfg: TrainConfig, run_dir: str | Path, *, command: str | None = None, show_progress: bool = True,
          init_from: str | Path | None = None) -> TrainResult:
    """Start a new run of `cfg.max_iterations` iterations in `run_dir`, which must not exist or be empty; with
    `init_from`, its networks start from that run's checkpoint (`auscult.training.warm_start`)."""
    run_dir = Path(run_dir)
    stages = _stages(cfg, cfg.randomization(), [s.randomization() for s in cfg.curriculum])
    warm = WarmSource.find(init_from) if init_from is not None else None
    if warm is not None:  # incompatible networks or observation fail before the run directory is made
        warm.require_networks(cfg)
        added_terms(warm.env, cfg.env)
    dist = Distributed.from_env()
    device = resolve_device(cfg.device, dist)
    if dist.is_main:
        if run_dir.exists() and (not run_dir.is_dir() or any(run_dir.iterdir())):
            if run_dir.is_dir() and not _checkpoint_iterations(run_dir):
                raise ConfigError(f"{run_dir}: already exists and holds no checkpoint (a start that failed before "
                                  "its first one?), so there is nothing to --resume; look at it, remove it, or "
                                  "choose another --run-dir")
            raise ConfigError(f"{run_dir}: already exists and is not an empty directory; choose another --run-dir, "
                              f"or continue that run with --resume {run_dir}")
        run_dir.mkdir(parents=True, exist_ok=True)
        write_atomic(run_dir / CONFIG_FILE, _yaml(cfg.model_dump(mode="json")))
        write_atomic(run_dir / RANDOMIZATION_FILE, _yaml(stages[-1].randomization.model_dump(mode="json")))
        if cfg.curriculum:
            write_atomic(run_dir / CURRICULUM_FILE, _yaml({"stages": [
                {"randomize": st.name, "end_iteration": st.end, "values": st.randomization.model_dump(mode="json")}
                for st in stages[:-1]]}))
    return _session(cfg, stages, run_dir, dist, device, cfg.max_iterations, None, command, show_progress, warm)


def resume(run_dir: str | Path, *, iterations: int | None = None, num_envs: int | None = None,
           device: str | None = None, command: str | None = None, show_progress: bool = True) -> TrainResult:
    """Continue `run_dir` from its latest checkpoint with its own config and randomisation: up to its
    max_iterations, or `iterations` more. New checkpoints get higher iteration numbers; none is overwritten."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ConfigError(f"{run_dir}: --resume needs an existing run directory")
    checkpoint, last = latest_checkpoint(run_dir)
    cfg = load_yaml_model(run_dir / CONFIG_FILE, TrainConfig).with_overrides(num_envs=num_envs, device=device)
    randomization = load_yaml_model(run_dir / RANDOMIZATION_FILE, RandomizationConfig)
    stages = _stages(cfg, randomization, _read_curriculum(run_dir, cfg))
    if iterations is not None and iterations < 1:
        raise ConfigError(f"--iterations: expected at least 1, got {iterations}")
    todo = iterations if iterations is not None else cfg.max_iterations - (last + 1)
    if todo < 1:
        raise ConfigError(f"{run_dir}: already trained {last + 1} of max_iterations {cfg.max_iterations}; pass "
                          f"--iterations N to train N more")
    dist = Distributed.from_env()
    device = resolve_device(cfg.device, dist)
    return _session(cfg, stages, run_dir, dist, device, todo, checkpoint, command, show_progress)


def export_checkpoint(run_dir: str | Path, iteration: int | None, out_dir: str | Path, *, command: str,
                      metrics: dict[str, float] | None = None, average: int | None = None) -> Path:
    """Export `model_<iteration>.pt` (default: the latest) of a run as a bundle in `out_dir`, recording the run's
    first command, the checkpoint and `command`; the randomisation recorded is the one that iteration trained on.
    Its actor is the mean of the `average` checkpoints `auscult.training.averaging.window` picks up to it (default:
    the run's `average_checkpoints`), as the run's own bundle is."""
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    if not run_dir.is_dir():
        raise ConfigError(f"{run_dir}: not a run directory")
    if iteration is None:
        checkpoint, iteration = latest_checkpoint(run_dir)
    else:
        checkpoint = run_dir / f"model_{iteration}.pt"
        if not checkpoint.is_file():
            raise ConfigError(f"{checkpoint}: no such checkpoint")
    cfg = load_yaml_model(run_dir / CONFIG_FILE, TrainConfig)
    if average is not None and average < 1:
        raise ConfigError(f"--average: expected at least 1 checkpoint, got {average}")
    target = load_yaml_model(run_dir / RANDOMIZATION_FILE, RandomizationConfig)
    stage = next(st for st in _stages(cfg, target, _read_curriculum(run_dir, cfg)) if iteration < st.end)
    run = _read_run(run_dir / RUN_FILE)
    with _quiet():
        env = AuscultationVecEnv(1, stage.randomization, cfg.env, seed=0, device="cpu", num_threads=1)
        runner = OnPolicyRunner(env, runner_config(cfg), log_dir=None, device="cpu")
    _load(runner, checkpoint, "cpu")
    averaged = _average(runner, run_dir, iteration, cfg.average_checkpoints if average is None else average,
                        cfg.save_interval)
    # The code that trained the checkpoint: the last session that started at or before it (not today's tree).
    trained_by = [s for s in run["sessions"] if s["start_iteration"] <= iteration][-1]
    record = TrainingRecord(command=run["sessions"][0]["command"], seed=cfg.seed, iterations=iteration + 1,
                            code_version=trained_by["code_version"], metrics=metrics or {},
                            exported_from=f"{checkpoint.name} of {run_dir} by: {command}",
                            warm_started_from=run["sessions"][0].get("init_from"), averaged_iterations=averaged)
    return export_bundle(runner.alg.get_policy(), out_dir, cfg.env, stage.randomization, stage.name, record)


def _checkpoint_iterations(run_dir: Path) -> list[int]:
    return [int(m.group(1)) for p in run_dir.iterdir() if (m := CHECKPOINT_PATTERN.fullmatch(p.name))]


def latest_checkpoint(run_dir: Path) -> tuple[Path, int]:
    """The newest `model_<iteration>.pt` in `run_dir` and its iteration; ConfigError when there is none."""
    found = _checkpoint_iterations(run_dir)
    if not found:
        raise ConfigError(f"{run_dir}: no checkpoints (model_<iteration>.pt) in this folder; is it a run directory?")
    last = max(found)
    return run_dir / f"model_{last}.pt", last


def _average(runner: OnPolicyRunner, run_dir: Path, last: int, count: int, save_interval: int) -> list[int] | None:
    """Make the runner's actor the mean of the checkpoints `window` picks up to `last`; the iterations averaged, or
    None when that is `last` alone, so that a manifest never calls one checkpoint an average."""
    iterations = window(_checkpoint_iterations(run_dir), last, count, save_interval)
    if len(iterations) == 1:
        return None
    average_actor(runner.alg.get_policy(), [run_dir / f"model_{it}.pt" for it in iterations])
    return iterations


def resolve_device(requested: str, dist: Distributed) -> str:
    """The torch device for this process; under torchrun it must be CUDA and becomes cuda:LOCAL_RANK."""
    if requested.startswith("cuda") and not torch.cuda.is_available():
        raise ConfigError(f"--device {requested}: CUDA is not available here (torch {torch.__version__}); use "
                          f"--device cpu")
    if dist.world_size == 1:
        return requested
    if not requested.startswith("cuda"):
        raise ConfigError(f"WORLD_SIZE={dist.world_size}: multi-process training (torchrun) needs --device cuda")
    return f"cuda:{dist.local_rank}"


def default_run_dir(randomize: str, now: datetime | None = None) -> Path:
    """runs/<timestamp>-<preset or file stem>."""
    stamp = (now or datetime.now()).strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"{stamp}-{Path(randomize).stem}"


def code_version() -> str:
    """`git describe` of the checkout auscult runs from, or 'unknown' for an installed wheel."""
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], check=False,
                             cwd=Path(auscult.__file__).parent, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 else "unknown"


@dataclass(frozen=True)
class Stage:
    """A span of iterations [.., end) trained on one randomisation; the last stage is the run's `randomize`."""

    name: str
    randomization: RandomizationConfig
    end: int


def _stages(cfg: TrainConfig, target: RandomizationConfig, curriculum: list[RandomizationConfig]) -> list[Stage]:
    stages, end = [], 0
    for stage, values in zip(cfg.curriculum, curriculum, strict=True):
        end += stage.iterations
        stages.append(Stage(stage.label, values, end))
    return [*stages, Stage(cfg.label, target, max(end, cfg.max_iterations) + 10**9)]


def _read_curriculum(run_dir: Path, cfg: TrainConfig) -> list[RandomizationConfig]:
    """The curriculum values a run was started with (not today's presets, which may have changed)."""
    if not cfg.curriculum:
        return []
    path = run_dir / CURRICULUM_FILE
    try:
        stages = yaml.safe_load(path.read_text(encoding="utf-8"))["stages"]
        values = [RandomizationConfig.model_validate(stage["values"]) for stage in stages]
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{path}: cannot read the run's curriculum ({str(exc).splitlines()[0]})") from None
    if len(values) != len(cfg.curriculum):
        raise ConfigError(f"{path}: {len(values)} stages, but config.yaml lists {len(cfg.curriculum)}")
    return values


def _session(cfg: TrainConfig, stages: list[Stage], run_dir: Path, dist: Distributed, device: str,
             iterations: int, checkpoint: Path | None, command: str | None, show_progress: bool,
             warm: WarmSource | None = None) -> TrainResult:
    start_it = 0 if checkpoint is None else int(CHECKPOINT_PATTERN.fullmatch(checkpoint.name).group(1)) + 1
    # A resumed session must not replay the worlds of the first one; each rank samples its own.
    seed = cfg.seed + start_it + SEED_STRIDE_PER_RANK * dist.rank
    command = command if command is not None else shlex.join(sys.argv)
    record = {"command": command, "code_version": code_version(), "start_time": _now(), "start_iteration": start_it,
              "iterations_requested": iterations, "env_seed": seed, "num_envs": cfg.num_envs, "device": device,
              "world_size": dist.world_size}
    torch.manual_seed(seed)
    segments = _segments(stages, start_it, start_it + iterations)
    with _torch_threads(cfg.torch_threads), GracefulStop() as stop:
        env = AuscultationVecEnv(cfg.num_envs, segments[0][0].randomization, cfg.env, seed=seed, device="cpu")
        with _quiet():  # rsl-rl prints both networks in full
            runner = OnPolicyRunner(env, runner_config(cfg), log_dir=str(run_dir) if dist.is_main else None,
                                    device=device)
        anchor_mean_head(runner.alg.actor, runner.alg.optimizer, cfg.actor.output_decay)
        if checkpoint is not None:
            _load(runner, checkpoint, device)
            runner.current_learning_iteration = start_it  # rsl-rl would redo (and overwrite) the loaded iteration
        if warm is not None:
            added = warm_start(runner, warm.checkpoint, warm.env, cfg.env, env.get_observations())
            record["init_from"] = warm.description
            record["init_added_terms"] = added
        if dist.is_main:
            _append_session(run_dir, cfg.seed, record)
        bar = tqdm(total=start_it + iterations, initial=start_it, unit="it", dynamic_ncols=True,
                   disable=not (show_progress and dist.is_main))
        monitor = TrainingMonitor(runner.logger, bar, stop, cfg.num_envs * cfg.num_steps_per_env, dist.world_size,
                                  device)
        interrupted = _learn(runner, monitor, bar, segments, lambda stage, first_it: AuscultationVecEnv(
            cfg.num_envs, stage.randomization, cfg.env, seed=seed + first_it - start_it, device="cpu"),
            cfg.actor_frozen_iterations)
    last_it = runner.current_learning_iteration
    stage = next(st for st in stages if last_it < st.end)
    if not dist.is_main:
        return TrainResult(run_dir, None, None, last_it + 1, interrupted, monitor.metrics)
    try:
        averaged = _average(runner, run_dir, last_it, cfg.average_checkpoints, cfg.save_interval)
    except ConfigError as exc:  # the session's training stands: its bundle is its last checkpoint, said so
        print(f"warning: {exc.problems[0]}; the bundle is the last checkpoint alone", file=sys.stderr)
        averaged = None
    training = TrainingRecord(command=command, seed=cfg.seed, iterations=last_it + 1,
                              code_version=record["code_version"], metrics=monitor.metrics,
                              warm_started_from=_read_run(run_dir / RUN_FILE)["sessions"][0].get("init_from"),
                              averaged_iterations=averaged)
    bundle_dir = export_bundle(runner.alg.get_policy(), run_dir / BUNDLE_DIR, cfg.env, stage.randomization,
                               stage.name, training)
    _update_last_session(run_dir, {"end_time": _now(), "last_iteration": last_it, "interrupted": interrupted,
                                   "metrics": monitor.metrics})
    return TrainResult(run_dir, run_dir / f"model_{last_it}.pt", bundle_dir, last_it + 1, interrupted,
                       monitor.metrics, averaged)


def _segments(stages: list[Stage], first: int, end: int) -> list[tuple[Stage, int, int]]:
    """(stage, first iteration, end) for every stage the iterations [first, end) touch, in order."""
    out, begin = [], 0
    for stage in stages:
        lo, hi = max(first, begin), min(end, stage.end)
        if lo < hi:
            out.append((stage, lo, hi))
        begin = stage.end
    return out


def _learn(runner: OnPolicyRunner, monitor: TrainingMonitor, bar: tqdm, segments: list[tuple[Stage, int, int]],
           make_env: Callable[[Stage, int], AuscultationVecEnv], actor_frozen_iterations: int = 0) -> bool:
    """Run rsl-rl's loop with `monitor` as its logger, one call per curriculum segment (a fresh env each, the
    runner carried over), the actor frozen before iteration `actor_frozen_iterations`; True when a Ctrl-C ended it
    (after checkpointing)."""
    runner.logger = monitor
    try:
        for index, (stage, first, end) in enumerate(segments):
            if index:
                runner.env = make_env(stage, first)
            bar.set_description_str(_short(stage.name))
            for lo, hi, frozen in _frozen_split(first, end, actor_frozen_iterations):
                runner.current_learning_iteration = lo  # learn() restarts at the last finished iteration
                with _quiet(), _actor_frozen(runner, frozen):  # the bar replaces rsl-rl's 30 lines per iteration
                    runner.learn(hi - lo, init_at_random_ep_len=lo == first)
        return False
    except StopTraining as stopped:
        if monitor.writer is not None:  # the process that writes the run directory
            runner.save(os.path.join(monitor.log_dir, f"model_{stopped.it}.pt"))
        return True
    finally:
        bar.close()
        if monitor.writer is not None:
            monitor.writer.close()  # rsl-rl leaves the TensorBoard writer open


def _frozen_split(first: int, end: int, frozen_until: int) -> list[tuple[int, int, bool]]:
    """[first, end) cut at `frozen_until` into (lo, hi, actor frozen) parts."""
    cut = min(max(frozen_until, first), end)
    return [(lo, hi, lo < frozen_until) for lo, hi in ((first, cut), (cut, end)) if lo < hi]


@contextlib.contextmanager
def _actor_frozen(runner: OnPolicyRunner, frozen: bool) -> Iterator[None]:
    """While `frozen`, PPO updates only the critic: the actor's parameters (its noise std included) get no gradient,
    so Adam leaves them and the adaptive schedule, seeing no KL, leaves the learning rate."""
    params = list(runner.alg.actor.parameters()) if frozen else []
    for p in params:
        p.requires_grad_(False)
    try:
        yield
    finally:
        for p in params:
            p.requires_grad_(True)


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Discard stdout (rsl-rl's prints); warnings and the bar go to stderr."""
    with open(os.devnull, "w", encoding="utf-8") as sink, contextlib.redirect_stdout(sink):
        yield


@contextlib.contextmanager
def _torch_threads(n: int) -> Iterator[None]:
    previous = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(previous)


def _load(runner: OnPolicyRunner, checkpoint: Path, device: str) -> None:
    try:
        runner.load(str(checkpoint), map_location=device)
    except UNREADABLE_CHECKPOINT as exc:
        raise ConfigError(f"{checkpoint}: cannot resume from this checkpoint ({str(exc).splitlines()[0]})") from None


def _append_session(run_dir: Path, seed: int, session: dict[str, Any]) -> None:
    path = run_dir / RUN_FILE
    run = _read_run(path) if path.exists() else {"seed": seed, "package_version": auscult.__version__, "sessions": []}
    run["sessions"].append(session)
    write_atomic(path, json.dumps(run, indent=2) + "\n")


def _update_last_session(run_dir: Path, values: dict[str, Any]) -> None:
    path = run_dir / RUN_FILE
    run = _read_run(path)
    run["sessions"][-1].update(values)
    write_atomic(path, json.dumps(run, indent=2) + "\n")


def _read_run(path: Path) -> dict[str, Any]:
    run = read_json(path)
    if not isinstance(run, dict) or not isinstance(run.get("sessions"), list):
        raise ConfigError(f"{path}: not an auscult run record (expected an object with a 'sessions' list)")
    return run


def _yaml(data: dict[str, Any]) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


BAR_LABEL_CHARS = 40


def _short(label: str) -> str:
    """A stage's label cut for the progress bar (a stage with many ranges named them all and hid the figures)."""
    return label if len(label) <= BAR_LABEL_CHARS else label[:BAR_LABEL_CHARS - 1] + "…"
