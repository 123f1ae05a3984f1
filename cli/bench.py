"""`auscult bench …`: benchmarks that print measured figures (a table, or JSON with --json)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from auscult.cli.app import bench_app, require, user_errors
from auscult.errors import ConfigError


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
    require("--seconds", seconds, above=0.0)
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
    servo: Annotated[str | None, typer.Option(help="A servo member over the randomisation's, as sim-driver --servo, "
                                              "e.g. dead_time_fraction=0.1,form=second_order,damping=0.5 (the "
                                              "randomisation's latency stays).")] = None,
) -> None:
    """Fault injection against the safety layer: per kind, breaches of the per-episode force bound (stated before
    each run), worst force, detection latency, response start and workspace exits. Exit 1 if any episode fails."""
    from auscult.faults.harness import HarnessConfig, run_safety_benchmark
    from auscult.faults.kinds import KINDS
    from auscult.faults.report import format_safety_benchmark

    names = [k.strip() for k in kinds.split(",") if k.strip()] if kinds is not None else list(KINDS)
    if not names:
        raise ConfigError(f"--kinds: no fault kind named in {kinds!r}; known: {', '.join(KINDS)}")
    require("--episodes", episodes, at_least=1)
    require("--seed", seed, at_least=0)
    config = HarnessConfig(randomize=randomize, spring_mount=spring_mount, servo=servo)
    config.randomization()  # a bad member or file is refused before any episode runs
    bench, _ = run_safety_benchmark(episodes, names, seed, config)
    typer.echo(json.dumps(bench.as_dict(), indent=2) if json_out else format_safety_benchmark(bench))
    if not bench.passed:
        typer.echo("error: fault injection failed: see the failures listed", err=True)
        raise typer.Exit(1)


@bench_app.command("geometry")
@user_errors
def bench_geometry(
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of text.")] = False,
    episodes: Annotated[int, typer.Option(help="Fault-free episodes.")] = 100,
    seconds: Annotated[float, typer.Option(help="Length of each episode, in contact from the start \\[s].")] = 60.0,
    seed: Annotated[int, typer.Option(help="Seed of the episodes.")] = 0,
    randomize: Annotated[str, typer.Option(help="Randomisation preset or YAML file (its F/T bias and drift are "
                                           "pinned to 0).")] = "wide",
    controller: Annotated[str, typer.Option(help="policy (the shipped one, trained on wide), pi_feedforward (told "
                                            "each world's latency) or integral (the fault harness's stand-in).")]
    = "policy",
    safety: Annotated[str, typer.Option(help="Safety-limit name or file (e.g. one with another "
                                        "sensor_check.geometry_tolerance_n).")] = "ur5e",
) -> None:
    """The geometric lying-sensor check on fault-free episodes (docs/safety.md §8b): its false SENSOR_LIE rate and
    the largest gap each episode's check saw, against its tolerance."""
    import dataclasses

    from auscult.faults.harness import run_geometry_bench

    require("--episodes", episodes, at_least=1)
    require("--seconds", seconds, above=0.0)
    require("--seed", seed, at_least=0)
    bench = run_geometry_bench(randomize, episodes, seconds, seed, controller, safety)
    if json_out:
        typer.echo(json.dumps(dataclasses.asdict(bench), indent=2))
        return

    def n(value: float | None) -> str:
        return "-" if value is None else f"{value:.2f} N"

    typer.echo(f"geometric check on {bench.episodes} fault-free '{bench.randomize}' episodes of {bench.seconds:g} s "
               f"under {bench.controller} (seed {bench.seed}, {bench.wall_s:.0f} s): {bench.false_lies} false SENSOR_LIE "
               f"({100 * bench.false_lies / bench.episodes:.1f} %), {bench.geometry_lies} of them the geometric "
               f"check's; {bench.compared} compared; the largest gap per "
               f"episode p50 {n(bench.gap_p50_n)}, p99 {n(bench.gap_p99_n)}, max {n(bench.gap_max_n)} against the "
               f"tolerance {bench.tolerance_n:g} N; first flags: "
               + (", ".join(f"{k} {v}" for k, v in bench.ended_by.items()) or "none"))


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
    require("--chunk", chunk, at_least=1)
    require("--max-iterations", max_iterations, at_least=1)
    require("--budget-min", budget_min, above=0.0)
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

    require("--seconds", seconds, above=0.0)
    require("--host-seconds", host_seconds, at_least=1.0)
    result = run_loop_benchmark(controller, seconds, host_seconds)
    typer.echo(json.dumps(result, indent=2) if json_out else format_loop_benchmark(result))
    if result.get("dds_refused"):  # the figures above stand; the run over DDS did not happen
        raise typer.Exit(1)


@bench_app.command("soak")
@user_errors
def bench_soak(
    minutes: Annotated[float, typer.Option(help="Length of the dry run.")] = 10.0,
    seed: Annotated[int, typer.Option(help="Seed of the fault schedule and the twin's patient.")] = 0,
    out: Annotated[Path | None, typer.Option(help="Folder for the MCAP, the summaries and soak.json (default: a new "
                                             "temporary folder).")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
    drift: Annotated[float, typer.Option(help="The twin's F/T reading also drifts low at this rate for the whole run "
                                         "\\[N/s] (0: none); its true force is held to the drift bound.")] = 0.0,
) -> None:
    """A dry run held for minutes with faults at random intervals answered by a scripted operator: time in TRACK,
    % in band, each fault's detection and response, loop rate and compute per minute, memory growth, the MCAP."""
    import tempfile
    from dataclasses import asdict

    from tqdm import tqdm

    from auscult.deploy.soak import format_soak, run_soak

    require("--minutes", minutes, above=0.0)
    require("--seed", seed, at_least=0)
    require("--drift", drift, at_least=0.0)
    folder = out or Path(tempfile.mkdtemp(prefix="auscult-soak-"))
    bar = tqdm(total=round(60 * minutes), unit="s", desc="soak", leave=False)

    def progress(t_s: float, _total_s: float, rss_mb: float) -> None:
        bar.n = min(round(t_s), bar.total)
        bar.set_postfix_str(f"{rss_mb:.0f} MB")
        bar.refresh()

    try:
        report = run_soak(minutes, seed, folder, progress, drift)
    finally:
        bar.close()
    typer.echo(json.dumps(asdict(report) | {"passed": report.passed}, indent=2) if json_out
               else f"{format_soak(report)}\nfiles: {folder}")
    if not report.passed:
        raise typer.Exit(1)
