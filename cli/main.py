"""Entry point of the `auscult` command: thin wrappers that parse, validate, call the library and print.

Every user-fixable problem arrives as a ConfigError and leaves as one line per problem on stderr with exit code 1,
never a traceback.
"""

from __future__ import annotations

import json
import shlex
import sys
from collections.abc import Callable
from functools import wraps
from pathlib import Path
from typing import Annotated

import typer

from auscult.errors import ConfigError

app = typer.Typer(help="auscult: constant-force robotic auscultation on a breathing chest (UR5e, MuJoCo, "
                       "rsl-rl, ROS 2).", no_args_is_help=True, pretty_exceptions_enable=False)
bench_app = typer.Typer(help="Benchmarks that print measured figures.", no_args_is_help=True)
app.add_typer(bench_app, name="bench")


def _fail(problems: list[str]) -> None:
    for line in problems:
        typer.echo(f"error: {line}", err=True)
    raise typer.Exit(1)


def user_errors(fn: Callable) -> Callable:
    """Turn ConfigError into one line per problem and exit 1."""

    @wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except ConfigError as exc:
            _fail(exc.problems)

    return wrapper


@app.callback()
def main() -> None:
    """Sim-to-real toolkit for robotic auscultation with a UR5e."""


@app.command("check-config")
@user_errors
def check_config(
    files: Annotated[list[Path], typer.Argument(help="YAML files: randomisation presets, env configs or safety-limit files.")],
    kind: Annotated[str, typer.Option(help="auto | randomization | env | safety")] = "auto",
) -> None:
    """Validate configuration files without running anything; report every problem at once."""
    from auscult.config_files import check_file

    problems: list[str] = []
    for path in files:
        found, detected = check_file(path, kind)
        problems += found
        if not found:
            typer.echo(f"{path}: ok ({detected})")
    if problems:
        _fail(problems)


@app.command("env-info")
@user_errors
def env_info(
    randomize: Annotated[str, typer.Option(help="Preset name or YAML file.")] = "none",
) -> None:
    """Print the environment's observation layout, action bound and randomised parameters."""
    from auscult.env_config import EnvConfig
    from auscult.envs.overrides import resolve_randomization
    from auscult.observations import actor_terms

    cfg = EnvConfig()
    rnd = resolve_randomization(randomize)
    typer.echo(f"action: Δz per {cfg.control_dt_s * 1000:.0f} ms step, |Δz| ≤ {cfg.action_bound_m * 1000:.2f} mm")
    index = 0
    for term in actor_terms(cfg.history_len, cfg.history_stride, cfg.control_dt_s):
        span = f"{index}" if term.size == 1 else f"{index}-{index + term.size - 1}"
        typer.echo(f"  obs[{span:>7}] {term.name:<24} [{term.unit}] {term.description}")
        index += term.size
    typer.echo(f"randomised in '{randomize}': {', '.join(rnd.randomized_fields()) or 'nothing'}")


@bench_app.command("sim")
@user_errors
def bench_sim(
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
    envs: Annotated[str, typer.Option(help="Comma-separated env counts.")] = "16,64,256,1024",
    seconds: Annotated[float, typer.Option(help="Seconds measured per env count.")] = 2.0,
) -> None:
    """Raw MuJoCo step rate, batched env throughput for several N, and the ratio to the raw ceiling."""
    from auscult.bench_sim import format_sim_benchmark, run_sim_benchmark

    try:
        counts = tuple(int(v) for v in envs.split(","))
    except ValueError:
        raise ConfigError(f"--envs: expected comma-separated integers, got {envs!r}") from None
    bench = run_sim_benchmark(counts, seconds)
    typer.echo(json.dumps(bench.as_dict(), indent=2) if json_out else format_sim_benchmark(bench))


@bench_app.command("safety")
@user_errors
def bench_safety(
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
    episodes: Annotated[int, typer.Option(help="Episodes per fault kind.")] = 100,
    kinds: Annotated[str | None, typer.Option(help="Comma-separated fault kinds (default: all).")] = None,
    seed: Annotated[int, typer.Option(help="Seed of the episodes.")] = 0,
    randomize: Annotated[str, typer.Option(help="Randomisation preset or YAML file.")] = "paper",
) -> None:
    """Fault injection against the safety layer: per kind, breaches of the per-episode force bound (stated before
    each run), worst force, detection latency, response start and workspace exits. Exit 1 if any episode fails."""
    from auscult.fault_injection import KINDS, HarnessConfig, format_safety_benchmark, run_safety_benchmark

    names = [k.strip() for k in kinds.split(",") if k.strip()] if kinds else list(KINDS)
    bench, _ = run_safety_benchmark(episodes, names, seed, HarnessConfig(randomize=randomize))
    typer.echo(json.dumps(bench.as_dict(), indent=2) if json_out else format_safety_benchmark(bench))
    if not bench.passed:
        typer.echo("error: fault injection failed: see the failures listed", err=True)
        raise typer.Exit(1)


@app.command("train")
@user_errors
def train(
    randomize: Annotated[str | None, typer.Option(
        help="Randomisation: none | paper | narrow | wide | ideal | a YAML file (default: the config's).")] = None,
    config: Annotated[Path | None, typer.Option(
        help="Training config YAML (default: the shipped default.yaml).")] = None,
    num_envs: Annotated[int | None, typer.Option(help="Parallel worlds (default: the config's).")] = None,
    iterations: Annotated[int | None, typer.Option(
        help="PPO iterations (default: the config's max_iterations; with --resume: up to it).")] = None,
    seed: Annotated[int | None, typer.Option(help="Seed (default: the config's).")] = None,
    run_dir: Annotated[Path | None, typer.Option(
        help="New run directory (default: runs/<timestamp>-<randomize>).")] = None,
    resume: Annotated[Path | None, typer.Option(help="Continue this run from its latest checkpoint.")] = None,
    device: Annotated[str | None, typer.Option(help="cpu | cuda | cuda:N (default: the config's).")] = None,
) -> None:
    """Train a PPO policy (rsl-rl) into a run directory: checkpoints, TensorBoard logs and a policy bundle.

    Ctrl-C stops after the current iteration and still checkpoints and exports. Multi-GPU: torchrun
    --nproc_per_node=K -m auscult.cli.main train --device cuda ...
    """
    from auscult.training import train as training

    command = shlex.join(sys.argv)
    try:
        if resume is not None:
            clash = [flag for flag, value in (("--config", config), ("--randomize", randomize), ("--seed", seed),
                                              ("--run-dir", run_dir)) if value is not None]
            if clash:
                raise ConfigError(f"{', '.join(clash)}: cannot be combined with --resume, which continues {resume} "
                                  "with its own config.yaml and randomization.yaml")
            result = training.resume(resume, iterations=iterations, num_envs=num_envs, device=device, command=command)
        else:
            from auscult.training.config import load_train_config

            cfg = load_train_config(config).with_overrides(randomize=randomize, num_envs=num_envs,
                                                          max_iterations=iterations, seed=seed, device=device)
            result = training.train(cfg, run_dir or training.default_run_dir(cfg.randomize), command=command)
    except KeyboardInterrupt:
        typer.echo("error: interrupted twice: stopped without saving this session's last iteration; earlier "
                   "checkpoints are intact", err=True)
        raise typer.Exit(130) from None
    if result.bundle_dir is None:
        return  # a torchrun rank other than 0
    m = result.metrics
    state = "stopped early" if result.interrupted else "done"
    typer.echo(f"{state}: {result.iterations} iterations in {result.run_dir}; checkpoint {result.checkpoint.name}, "
               f"bundle {result.bundle_dir}")
    if m:
        typer.echo(f"last iteration: reward {m['mean_step_reward']:.3f}/step, |force error| "
                   f"{m['force_abs_error_n']:.2f} N, {100 * m['force_within_band']:.0f}% of steps within the band")


if __name__ == "__main__":  # `python -m auscult.cli.main`, which torchrun needs for multi-GPU training
    app()
