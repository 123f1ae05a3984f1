"""Entry point of the `auscult` command: thin wrappers that parse, validate, call the library and print.

Every user-fixable problem arrives as a ConfigError and leaves as one line per problem on stderr with exit code 1,
never a traceback.
"""

from __future__ import annotations

import json
import math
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


def _require(option: str, value: float | None, at_least: float | None = None, above: float | None = None) -> None:
    """A numeric option (skipped when None) must be finite and within its bound; typer's own range checks let NaN
    through (every comparison with it is False)."""
    if value is None:
        return
    bound = (f" ≥ {at_least:g}" if at_least is not None else "") + (f" > {above:g}" if above is not None else "")
    if not (math.isfinite(value) and (at_least is None or value >= at_least) and (above is None or value > above)):
        raise ConfigError(f"{option}: expected a finite number{bound}, got {value}")


def _baselines_out(path: Path) -> None:
    """Where `tune-baselines` may write: a new file in an existing folder, or a baselines file it replaces (a retune);
    never anything else (a safety-limit file, a folder)."""
    from auscult.config_files import check_file

    if not path.parent.is_dir():
        raise ConfigError(f"--out {path}: folder {path.parent} does not exist")
    if path.exists() and (path.is_dir() or check_file(path, "baselines")[0]):
        raise ConfigError(f"--out {path}: exists and is not a baselines file; choose another path (nothing is "
                          "overwritten)")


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
    files: Annotated[list[Path], typer.Argument(help="YAML files: randomisation presets, env configs, "
                                                        "safety-limit files, training configs, evaluation grids, "
                                                        "baseline parameter files or robot descriptions.")],
    kind: Annotated[str, typer.Option(help="auto | randomization | env | safety | train | baselines | grid | robot")
                    ] = "auto",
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
    cfg = EnvConfig()
    rnd = resolve_randomization(randomize)
    typer.echo(f"action: Δz per {cfg.control_dt_s * 1000:.0f} ms step, |Δz| ≤ {cfg.action_bound_m * 1000:.2f} mm")
    index = 0
    for term in cfg.actor_terms():
        span = f"{index}" if term.size == 1 else f"{index}-{index + term.size - 1}"
        typer.echo(f"  obs[{span:>7}] {term.name:<24} [{term.unit}] {term.description}")
        index += term.size
    typer.echo(f"randomised in '{randomize}': {', '.join(rnd.randomized_fields()) or 'nothing'}")


@bench_app.command("sim")
@user_errors
def bench_sim(
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
    envs: Annotated[str, typer.Option(help="Comma-separated env counts.")] = "16,64,256,1024",
    seconds: Annotated[float, typer.Option(help="Seconds of env windows per env count.")] = 6.0,
    vs_pool: Annotated[bool, typer.Option("--vs-pool", help="Also time the env on mujoco's own thread pool, "
                                          "alternately, and print the speed-up.")] = False,
) -> None:
    """Raw MuJoCo step rate, batched env throughput for several N, and the ratio to the raw ceiling."""
    from auscult.sim.bench_sim import format_sim_benchmark, run_sim_benchmark

    try:
        counts = tuple(int(v) for v in envs.split(","))
    except ValueError:
        raise ConfigError(f"--envs: expected comma-separated integers, got {envs!r}") from None
    if min(counts) < 1:
        raise ConfigError(f"--envs: every env count must be at least 1, got {envs!r}")
    _require("--seconds", seconds, above=0.0)
    bench = run_sim_benchmark(counts, seconds, vs_pool=vs_pool)
    typer.echo(json.dumps(bench.as_dict(), indent=2) if json_out else format_sim_benchmark(bench))


@bench_app.command("safety")
@user_errors
def bench_safety(
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
    episodes: Annotated[int, typer.Option(help="Episodes per fault kind.")] = 100,
    kinds: Annotated[str | None, typer.Option(help="Comma-separated fault kinds (default: all).")] = None,
    seed: Annotated[int, typer.Option(help="Seed of the episodes.")] = 0,
    randomize: Annotated[str, typer.Option(help="Randomisation preset or YAML file.")] = "paper",
    spring_mount: Annotated[bool, typer.Option("--spring-mount", help="Fit the spring mount with its end-of-travel "
                                               "switch.")] = False,
) -> None:
    """Fault injection against the safety layer: per kind, breaches of the per-episode force bound (stated before
    each run), worst force, detection latency, response start and workspace exits. Exit 1 if any episode fails."""
    from auscult.faults.harness import HarnessConfig, run_safety_benchmark
    from auscult.faults.kinds import KINDS
    from auscult.faults.report import format_safety_benchmark

    names = [k.strip() for k in kinds.split(",") if k.strip()] if kinds is not None else list(KINDS)
    if not names:
        raise ConfigError(f"--kinds: no fault kind named in {kinds!r}; known: {', '.join(KINDS)}")
    _require("--episodes", episodes, at_least=1)
    _require("--seed", seed, at_least=0)
    bench, _ = run_safety_benchmark(episodes, names, seed, HarnessConfig(randomize=randomize,
                                                                         spring_mount=spring_mount))
    typer.echo(json.dumps(bench.as_dict(), indent=2) if json_out else format_safety_benchmark(bench))
    if not bench.passed:
        typer.echo("error: fault injection failed: see the failures listed", err=True)
        raise typer.Exit(1)


@bench_app.command("train")
@user_errors
def bench_train(
    criterion: Annotated[str, typer.Argument(help="paper (trained `ideal`, ≥ 95 % on the paper set) | robot "
                                                  "(the shipped recipe, ≥ 90 % at 35 ms with sensor noise)")] = "robot",
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of lines.")] = False,
    config: Annotated[Path | None, typer.Option(help="Training config YAML (default: the shipped one).")] = None,
    run_dir: Annotated[Path | None, typer.Option(help="Run directory (default: runs/<timestamp>-bench-<criterion>).")] = None,
    chunk: Annotated[int, typer.Option(help="Iterations between scorings.")] = 100,
    max_iterations: Annotated[int, typer.Option(help="Give up after this many iterations.")] = 3000,
    budget_min: Annotated[float, typer.Option(help="Give up after this many minutes.")] = 30.0,
) -> None:
    """Wall time and environment steps from `auscult train` start to a quality criterion. Exit 1 if not reached."""
    from datetime import datetime

    from auscult.training.bench_train import bench_train as run
    from auscult.training.config import load_train_config
    from auscult.training.criterion import CRITERIA

    if criterion not in CRITERIA:
        raise ConfigError(f"criterion {criterion!r}: expected one of {', '.join(CRITERIA)}")
    _require("--chunk", chunk, at_least=1)
    _require("--max-iterations", max_iterations, at_least=1)
    _require("--budget-min", budget_min, above=0.0)
    run_dir = run_dir or Path("runs") / f"{datetime.now():%Y%m%d-%H%M%S}-bench-{criterion}"
    result = run(criterion, load_train_config(config), run_dir, chunk_iterations=chunk,
                 max_iterations=max_iterations, budget_s=60.0 * budget_min,
                 report=(lambda line: None) if json_out else typer.echo)
    if json_out:
        typer.echo(json.dumps(result.to_json(), indent=2))
    else:
        last = result.checkpoints[-1]
        verdict = "reached" if result.reached else "NOT reached"
        typer.echo(f"{result.description}: {verdict} at iteration {last.iteration}, {last.env_steps} env steps, "
                   f"{last.train_s / 60:.1f} min training ({last.wall_s / 60:.1f} min wall with scoring); "
                   f"run: {result.run_dir}")
    if not result.reached:
        raise typer.Exit(1)


@app.command("export")
@user_errors
def export(
    run_dir: Annotated[Path, typer.Argument(help="A training run directory.")],
    out: Annotated[Path, typer.Option(help="Bundle directory to write (must not hold a bundle already).")],
    iteration: Annotated[int | None, typer.Option(help="Checkpoint iteration (default: the latest).")] = None,
    score: Annotated[bool, typer.Option(help="Score it on the paper scenarios at 35 ms and record the figures in "
                                             "the manifest.")] = True,
) -> None:
    """Export a chosen checkpoint as a policy bundle (e.g. the best one by evaluation, not the last)."""
    from auscult.config_io import write_atomic
    from auscult.controllers.bundle import MANIFEST_FILE, load_bundle
    from auscult.training.criterion import CRITERIA, paper_grid_metrics
    from auscult.training.train import export_checkpoint

    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        what = "already holds a bundle" if (out / MANIFEST_FILE).exists() else "exists and is not an empty folder"
        raise ConfigError(f"--out {out}: {what}; choose another --out (nothing is overwritten)")
    bundle_dir = export_checkpoint(run_dir, iteration, out, command=shlex.join(sys.argv))
    if score:
        bundle = load_bundle(bundle_dir)
        metrics = paper_grid_metrics(bundle, CRITERIA["robot"].regime)
        manifest = bundle.manifest.model_copy(update={"training": bundle.manifest.training.model_copy(
            update={"metrics": metrics})})
        write_atomic(bundle_dir / MANIFEST_FILE, manifest.model_dump_json(indent=2) + "\n")
        typer.echo(", ".join(f"{k} {v:.3f}" for k, v in metrics.items()))
    typer.echo(f"bundle {bundle_dir}")


@app.command("train")
@user_errors
def train(
    randomize: Annotated[str | None, typer.Option(
        help="Randomisation: none | paper | paper_forces | paper_robot | narrow | wide | ideal | a YAML file "
             "(default: the config's).")] = None,
    config: Annotated[Path | None, typer.Option(
        help="Training config YAML (default: the shipped default.yaml).")] = None,
    num_envs: Annotated[int | None, typer.Option(help="Parallel worlds (default: the config's).")] = None,
    iterations: Annotated[int | None, typer.Option(
        help="PPO iterations (default: the config's max_iterations; with --resume: up to it).")] = None,
    seed: Annotated[int | None, typer.Option(help="Seed (default: the config's).")] = None,
    run_dir: Annotated[Path | None, typer.Option(
        help="New run directory (default: runs/<timestamp>-<randomize>).")] = None,
    resume: Annotated[Path | None, typer.Option(help="Continue this run from its latest checkpoint.")] = None,
    init_from: Annotated[Path | None, typer.Option(
        help="Start a new run's networks from this run's latest checkpoint (or a model_N.pt); observation terms "
             "it lacks are added with zero weights.")] = None,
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
                                              ("--run-dir", run_dir), ("--init-from", init_from))
                     if value is not None]
            if clash:
                raise ConfigError(f"{', '.join(clash)}: cannot be combined with --resume, which continues {resume} "
                                  "with its own config.yaml and randomization.yaml")
            result = training.resume(resume, iterations=iterations, num_envs=num_envs, device=device, command=command)
        else:
            from auscult.randomization import load_randomization
            from auscult.training.config import load_train_config

            cfg = load_train_config(config)
            if randomize is not None and randomize != cfg.randomize and cfg.curriculum:
                load_randomization(randomize)  # a bad name fails before the note
                typer.echo(f"note: --randomize {randomize} replaces the config's {cfg.randomize}: its curriculum "
                           f"({', '.join(s.randomize for s in cfg.curriculum)}) is skipped", err=True)
                if config is None and randomize == "wide":
                    typer.echo("note: from scratch, `wide` trains far worse than the shipped policy's recipe, which "
                               "warm-starts from a default run: `auscult train --run-dir runs/robot`, then `auscult "
                               "train --randomize wide --config toolkit/training/configs/wide_finetune.yaml "
                               "--init-from runs/robot` (README, Set-up)", err=True)
            if randomize is not None:
                cfg = cfg.retargeted(randomize)
            cfg = cfg.with_overrides(num_envs=num_envs, max_iterations=iterations, seed=seed, device=device)
            result = training.train(cfg, run_dir or training.default_run_dir(cfg.randomize), command=command,
                                    init_from=init_from)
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


@app.command("deploy")
@user_errors
def deploy(
    robot: Annotated[str, typer.Option(help="Robot name or description YAML.")] = "ur5e",
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Close the loop against the MuJoCo twin on an isolated "
                                          "ROS domain; never addresses a real robot.")] = False,
    policy: Annotated[Path | None, typer.Option(help="Policy bundle directory (default: the shipped policy).")] = None,
    controller: Annotated[str, typer.Option(help="policy | pi | pi_feedforward.")] = "policy",
    safety: Annotated[Path | None, typer.Option(help="Safety-limit file (default: the robot's shipped one; "
                                                "required for a live run).")] = None,
    duration: Annotated[float, typer.Option(help="Seconds of motion before the runtime stops.")] = 20.0,
    record: Annotated[Path | None, typer.Option(help="Write an MCAP log of the run here.")] = None,
    summary_json: Annotated[Path | None, typer.Option(help="Write the summary as JSON here.")] = None,
    shadow: Annotated[bool, typer.Option("--shadow", help="Live robot, read only: publish the would-be commands on "
                                         "<command topic>/shadow.")] = False,
    confirm_motion: Annotated[bool, typer.Option("--confirm-motion", help="Required to command a real robot.")] = False,
    rate_hz: Annotated[float | None, typer.Option(help="Control rate for a classical controller (a policy runs at "
                                                  "its manifest's rate).")] = None,
    domain_id: Annotated[int | None, typer.Option(help="Dry run: use the twin already serving this ROS domain.")] = None,
    connect_timeout: Annotated[float, typer.Option(help="Seconds to wait for the driver.")] = 10.0,
    watchdog_timeout: Annotated[float, typer.Option(
        help="Heartbeat silence that makes the watchdog retract \\[s].")] = 0.03,
    auto_rearm: Annotated[bool, typer.Option("--auto-rearm", help="Dry run: re-arm by itself after a fault's "
                                             "response (otherwise call the /auscult/rearm service).")] = False,
    twin_fault: Annotated[list[str] | None, typer.Option(help="Dry run: a fault for the twin, "
                                                         "KIND@\\[c]START[:DURATION][=VALUE]; repeatable.")] = None,
    twin_randomize: Annotated[str, typer.Option(help="Dry run: the twin's patient (randomisation preset).")] = "paper",
    twin_seed: Annotated[int, typer.Option(help="Dry run: the twin's seed.")] = 0,
    twin_servo: Annotated[str | None, typer.Option(help="Dry run: the twin's servo member (as sim-driver --servo); "
                                                   "default: the robot description's.")] = None,
    twin_start_z: Annotated[float | None, typer.Option(help="Dry run: the twin's start flange height \\[m] "
                                                       "(default: the home pose).")] = None,
    twin_report: Annotated[Path | None, typer.Option(help="Dry run: where the twin writes its report.")] = None,
    log_dir: Annotated[Path | None, typer.Option(help="Keep the twin's and the watchdog's logs here (default: a new "
                                                 "temporary folder, named in the summary).")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No live status line.")] = False,
) -> None:
    """Run the safety-supervised force loop over ROS 2: against the MuJoCo twin with --dry-run, else the UR driver."""
    from auscult.deploy.dry_run import DeployRequest, run_deploy
    from auscult.deploy.summary import format_summary

    _require("--rate-hz", rate_hz, above=0.0)
    _require("--connect-timeout", connect_timeout, above=0.0)
    _require("--watchdog-timeout", watchdog_timeout, above=0.0)
    _require("--twin-start-z", twin_start_z)
    _require("--twin-seed", twin_seed, at_least=0)
    summary = run_deploy(DeployRequest(
        robot=robot, dry_run=dry_run, shadow=shadow, confirm_motion=confirm_motion, policy=policy,
        controller=controller, safety=safety, duration_s=duration, rate_hz=rate_hz, record=record,
        summary_json=summary_json, domain_id=domain_id, connect_timeout_s=connect_timeout,
        watchdog_timeout_s=watchdog_timeout, auto_rearm=auto_rearm, twin_faults=list(twin_fault or []),
        twin_randomize=twin_randomize, twin_seed=twin_seed, twin_start_z_m=twin_start_z, twin_report=twin_report,
        twin_servo=twin_servo, log_dir=log_dir, status=not quiet))
    typer.echo(format_summary(summary))


SERVO_MEMBER_HELP = ("The servo member the twin runs instead of the robot description's control.servo_model, e.g. "
                     "dead_time_fraction=0.9,form=second_order,damping=0.6 (keys: dead_time_fraction, dead_time_s, "
                     "form, damping).")


@app.command("sim-driver")
@user_errors
def sim_driver(
    robot: Annotated[str, typer.Option(help="Robot name or description YAML.")] = "ur5e",
    randomize: Annotated[str, typer.Option(help="The patient: randomisation preset or YAML file.")] = "paper",
    seed: Annotated[int, typer.Option(help="Seed of the patient and the sensor noise.")] = 0,
    fault: Annotated[list[str] | None, typer.Option(help="KIND@\\[c]START[:DURATION][=VALUE], KIND one of "
                                                    "wrench_dropout, stale_wrench, force_spike, program_stop, "
                                                    "speed_scaling, lost_contact, runtime_kill, bias_drift; repeatable "
                                                    "(see auscult.deploy.twin_driver).")] = None,
    duration: Annotated[float | None, typer.Option(help="Stop after this many simulated seconds.")] = None,
    start_z: Annotated[float | None, typer.Option(help="Start flange height \\[m] (default: the home pose).")] = None,
    ft_bias: Annotated[float, typer.Option(help="Unzeroed F/T bias on the normal force \\[N].")] = 1.5,
    runtime_pid: Annotated[int | None, typer.Option(help="Process the runtime_kill fault kills.")] = None,
    parent_pid: Annotated[int | None, typer.Option(help="Exit 3 s after this process ends.")] = None,
    report: Annotated[Path | None, typer.Option(help="Write the twin's JSON report here at exit.")] = None,
    servo: Annotated[str | None, typer.Option(help=SERVO_MEMBER_HELP)] = None,
) -> None:
    """Serve the UR driver's ROS 2 topics and services from the MuJoCo patient scene (the dry run's twin)."""
    from auscult.deploy.twin_driver import run_sim_driver
    from auscult.robots import load_robot

    _require("--seed", seed, at_least=0)
    _require("--duration", duration, above=0.0)
    _require("--start-z", start_z)
    _require("--ft-bias", ft_bias)
    desc = load_robot(robot)
    if servo is not None:
        desc = desc.model_copy(update={"control": desc.control.with_servo_member(servo, "--servo")})
    run_sim_driver(desc, randomize, seed, list(fault or []), runtime_pid, parent_pid, duration, report,
                   start_z, ft_bias)


@app.command("watchdog", hidden=True)
@user_errors
def watchdog(
    robot: Annotated[str, typer.Option(help="Robot name or description YAML.")] = "ur5e",
    safety: Annotated[Path | None, typer.Option(help="Safety-limit file (default: the robot's shipped one).")] = None,
    rate_hz: Annotated[float, typer.Option(help="Rate of the retract stream.")] = 500.0,
    timeout: Annotated[float, typer.Option(help="Heartbeat silence that triggers the retract \\[s].")] = 0.03,
    result: Annotated[Path | None, typer.Option(help="Write the outcome as JSON here.")] = None,
) -> None:
    """The deploy runtime's watchdog process (started by `auscult deploy`)."""
    from dataclasses import asdict

    from auscult.deploy.watchdog import run_watchdog
    from auscult.robots import load_robot
    from auscult.safety.limits import load_safety_limits, shipped_limits_path

    _require("--rate-hz", rate_hz, above=0.0)
    _require("--timeout", timeout, above=0.0)
    desc = load_robot(robot)
    outcome = run_watchdog(desc, load_safety_limits(safety or shipped_limits_path(desc.name)), rate_hz, timeout)
    if result is not None:
        result.write_text(json.dumps(asdict(outcome)) + "\n", encoding="utf-8")
    typer.echo(outcome.reason)


@bench_app.command("eval")
@user_errors
def bench_eval(
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of text.")] = False,
    grid: Annotated[str, typer.Option(help="paper | wide | sensitivity | servo | a grid YAML file.")] = "paper",
    repeats: Annotated[int, typer.Option(min=1, help="Runs of each worker count, alternated.")] = 2,
) -> None:
    """An evaluation grid with one worker process and with one per core, side by side: wall times, their ratio, and
    whether the results are identical. Exit 1 if they are not."""
    from auscult.evaluation.bench_eval import format_eval_benchmark, run_eval_benchmark

    result = run_eval_benchmark(grid, repeats)
    typer.echo(json.dumps(result, indent=2) if json_out else format_eval_benchmark(result))
    if not result["identical_results"]:
        raise typer.Exit(1)


@bench_app.command("loop")
@user_errors
def bench_loop(
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of text.")] = False,
    controller: Annotated[str, typer.Option(help="policy | pi | pi_feedforward.")] = "policy",
    seconds: Annotated[float, typer.Option(help="Seconds of the dry run over DDS.")] = 6.0,
    host_seconds: Annotated[float, typer.Option(min=1.0, help="Seconds of the bare host wake-up "
                                                "measurement.")] = 20.0,
) -> None:
    """How late this host wakes a loop, per-cycle compute of the deploy pipeline vs the 2 ms budget, and the loop
    rate and jitter over DDS."""
    from auscult.deploy.bench_loop import format_loop_benchmark, run_loop_benchmark

    _require("--seconds", seconds, above=0.0)
    _require("--host-seconds", host_seconds, at_least=1.0)
    result = run_loop_benchmark(controller, seconds, host_seconds)
    typer.echo(json.dumps(result, indent=2) if json_out else format_loop_benchmark(result))


@app.command("eval")
@user_errors
def evaluate(
    policy: Annotated[Path | None, typer.Option(help="Policy bundle directory (default: the shipped policy).")] = None,
    grid: Annotated[str, typer.Option(help="paper | wide | sensitivity | servo | a grid YAML file.")] = "paper",
    out: Annotated[Path | None, typer.Option(help="Output directory (default: eval/<time>-<grid>).")] = None,
    baselines: Annotated[Path | None, typer.Option(help="Baseline parameter file (default: the one the grid names, "
                                                 "tuned on its distribution, else the shipped paper-tuned one)."
                                                 )] = None,
    controllers: Annotated[str | None, typer.Option(help="Comma-separated subset of ppo, pi_feedforward, pi, avic, "
                                                   "explicit_force (default: all).")] = None,
    no_band: Annotated[bool, typer.Option("--no-band", help="Skip the achievable-band sweeps (noise, latency, "
                                          "spring mount).")] = False,
    env: Annotated[Path | None, typer.Option(help="YAML of env settings to change, as a training config's `env:` "
                                             "(e.g. pipeline: {filter_measurement_noise_n: 1.0}).")] = None,
    video: Annotated[float | None, typer.Option("--video", help="Also film this many seconds of the policy in the "
                                               "grid's first traced scenario (clip.mp4, shown in report.html; "
                                               "needs the video extra).")] = None,
) -> None:
    """Run every controller on every scenario of a grid; write results.json, report.md and report.html."""
    from datetime import datetime

    from auscult.evaluation.evaluate import EvalRequest, format_summary, run_evaluation

    _require("--video", video, above=0.0)
    out = out or Path("eval") / f"{datetime.now():%Y%m%d-%H%M%S}-{Path(grid).stem}"
    if out.exists() and (not out.is_dir() or (out / "results.json").exists()):
        raise ConfigError(f"--out {out}: {'holds results already' if out.is_dir() else 'is a file'}; choose another "
                          "--out (nothing is overwritten; `auscult report` re-renders a results file)")
    request = EvalRequest(policy_dir=policy, grid=grid, out_dir=out, baselines_file=baselines,
                          controllers=tuple(c.strip() for c in controllers.split(",")) if controllers else None,
                          band=not no_band, command=shlex.join(["auscult", *sys.argv[1:]]), env_file=env,
                          clip_seconds=video)
    doc = run_evaluation(request, progress=True)
    typer.echo(format_summary(doc))
    failed = [s for s in doc["scenarios"] if s["error"]]
    if failed:  # the results and report are written; the exit status says they are incomplete
        _fail([f"{len(failed)} of {len(doc['scenarios'])} scenarios failed ({failed[0]['name']}: "
               f"{failed[0]['error']}); see the report's Failed scenarios"])


@app.command("play")
@user_errors
def play(
    policy: Annotated[Path | None, typer.Option(help="Policy bundle directory (default: the shipped policy); it fixes "
                                                "the observation layout for every controller.")] = None,
    controller: Annotated[str, typer.Option(help="ppo (the policy) or a baseline: pi_feedforward, pi, avic, "
                                                 "explicit_force (paper-tuned parameters).")] = "ppo",
    randomize: Annotated[str, typer.Option(help="Randomisation preset or YAML file the patient is drawn from.")
                         ] = "paper",
    video: Annotated[Path | None, typer.Option(help="Write an MP4 (25 fps, the force and band drawn under the "
                                               "picture) instead of opening the viewer.")] = None,
    seconds: Annotated[float, typer.Option(help="Rollout length \\[s].")] = 8.0,
    seed: Annotated[int, typer.Option(help="The episode's world seed.")] = 0,
) -> None:
    """Run one episode and show it: rendered offscreen to --video, else live in MuJoCo's viewer (needs a display)."""
    from auscult.evaluation.play import PlaySettings, play as run_play

    _require("--seconds", seconds, above=0.0)
    settings = PlaySettings.parse(policy_dir=policy, controller=controller, randomize=randomize, video=video,
                                  seconds=seconds, seed=seed)
    result = run_play(settings, progress=True)
    ended = "" if result.ended_at_s is None else f"; the supervisor ended the episode at {result.ended_at_s:.2f} s"
    where = f"wrote {video} ({result.frames} frames)" if video is not None else f"showed {result.frames} frames"
    typer.echo(f"{where}: {len(result.force_n) * result.dt_s:.2f} s of {settings.controller} in "
               f"{result.wall_s:.1f} s{ended}")


@app.command("report")
@user_errors
def report(
    results: Annotated[Path, typer.Argument(help="A results.json written by `auscult eval`.")],
    out: Annotated[Path | None, typer.Option(help="Output directory (default: the results file's).")] = None,
) -> None:
    """Re-render report.md and report.html from a results file without re-running anything."""
    from auscult.evaluation.report import write_report
    from auscult.evaluation.results import load_results

    if out is not None and out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out}: is a file, not a folder")
    try:
        paths = write_report(load_results(results), out or results.parent)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:  # right schema, damaged content
        raise ConfigError(f"{results}: not a complete results file of auscult eval ({type(exc).__name__}: {exc}); "
                          "nothing was written") from None
    typer.echo(f"wrote {', '.join(str(p) for p in paths)}")


@app.command("tune-baselines")
@user_errors
def tune_baselines(
    out: Annotated[Path, typer.Option(help="Baseline parameter file to write (the shipped ones are "
                                      "toolkit/evaluation/configs/baselines.yaml, tuned on the paper scenarios, and "
                                      "baselines_wide.yaml, tuned with --randomize wide).")] = Path("baselines.yaml"),
    budget: Annotated[int, typer.Option(help="Parameter sets evaluated per baseline (the same for each).")] = 16,
    seed: Annotated[int, typer.Option(help="Seed of the candidate sampling.")] = 0,
    only: Annotated[str | None, typer.Option(help="Comma-separated baselines to tune (default: all).")] = None,
    randomize: Annotated[str | None, typer.Option(
        help="Tune on random draws of this randomisation (a preset or YAML file: the one the policy compared with "
             "was trained on) instead of the paper scenarios.")] = None,
    episodes: Annotated[int | None, typer.Option(help="Draws of --randomize, each its own episode (default 24).")
                        ] = None,
) -> None:
    """Tune the classical baselines with equal budgets on the paper scenarios (35 ms latency, 0.3 N F/T noise), or
    on random draws of a randomisation, and write the chosen values with how they were obtained."""
    from auscult.controllers.registry import BASELINES
    from auscult.evaluation.evaluate import scenario_bar
    from auscult.evaluation.tuning import random_draw_scenarios, tuning_scenarios, write_baselines_file
    from auscult.evaluation.tuning import tune_baselines as tune

    _baselines_out(out)  # checked before tuning, so the tuning's minutes are never lost to a bad path
    _require("--seed", seed, at_least=0)
    names = tuple(n.strip() for n in only.split(",")) if only else tuple(BASELINES)
    unknown = [n for n in names if n not in BASELINES]
    if unknown:
        raise ConfigError(f"--only: unknown baseline(s) {', '.join(unknown)}; known: {', '.join(BASELINES)}")
    if budget < 2:
        raise ConfigError(f"--budget: need at least 2 parameter sets (two rounds), got {budget}")
    if episodes is not None and not randomize:
        raise ConfigError("--episodes: counts the draws of --randomize, which was not given")
    episodes = 24 if episodes is None else episodes
    if episodes < 1:
        raise ConfigError(f"--episodes: need at least 1 draw, got {episodes}")
    scenarios = random_draw_scenarios(randomize, episodes) if randomize else tuning_scenarios()
    description = (f"{episodes} random draws of `{randomize}` (each episode its own draw of every randomised term; "
                   "its period and command latency pinned, so its breaths are its own and the baselines are told "
                   "its latency), rigid tool" if randomize else None)
    with scenario_bar(2 * (len(scenarios) + 1), "tuning") as bar:  # + still
        results = tune(budget=budget, seed=seed, names=names, progress=bar, scenarios=scenarios,
                       command=shlex.join(["auscult", *sys.argv[1:]]), scenarios_description=description)
    write_baselines_file(out, results)
    for r in results:
        d, c = r.record.designed, r.record.chosen
        typer.echo(f"{r.name}: designed {d.within_band_pct:.1f} % in band (RMSE {d.rmse_n:.2f} N) → chosen "
                   f"{c.within_band_pct:.1f} % (RMSE {c.rmse_n:.2f} N)")
    typer.echo(f"wrote {out}")


if __name__ == "__main__":  # `python -m auscult.cli.main`, which torchrun needs for multi-GPU training
    app()
