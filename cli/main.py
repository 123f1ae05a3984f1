"""Entry point of the `auscult` command: thin wrappers that parse, validate, call the library and print.

Every user-fixable problem arrives as a ConfigError and leaves as one line per problem on stderr with exit code 1,
never a traceback.
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Annotated

import typer

from auscult.cli.app import app, baselines_out, fail, require, user_errors
from auscult.errors import ConfigError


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
        fail(problems)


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


@app.command("export")
@user_errors
def export(
    run_dir: Annotated[Path, typer.Argument(help="A training run directory.")],
    out: Annotated[Path, typer.Option(help="Bundle directory to write (must not hold a bundle already).")],
    iteration: Annotated[int | None, typer.Option(help="Checkpoint iteration (default: the latest); a run that "
                                                       "averages exports the mean up to it (--average).")] = None,
    score: Annotated[bool, typer.Option(help="Score it on the paper scenarios at 35 ms and record the figures in "
                                             "the manifest.")] = True,
    average: Annotated[int | None, typer.Option(help="Average the actor's weights over this many checkpoints "
                                                     "up to it, save_interval apart (default: the run's "
                                                     "average_checkpoints; 1: that checkpoint alone).")] = None,
) -> None:
    """Export a chosen checkpoint as a policy bundle (e.g. the best one by evaluation, not the last), or the mean of
    the checkpoints up to it when the run averages."""
    from auscult.config_io import write_atomic
    from auscult.controllers.bundle import MANIFEST_FILE, load_bundle
    from auscult.training.criterion import CRITERIA, paper_grid_metrics
    from auscult.training.train import export_checkpoint

    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        what = "already holds a bundle" if (out / MANIFEST_FILE).exists() else "exists and is not an empty folder"
        raise ConfigError(f"--out {out}: {what}; choose another --out (nothing is overwritten)")
    bundle_dir = export_checkpoint(run_dir, iteration, out, command=shlex.join(sys.argv), average=average)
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
        help="PPO iterations (default: the config's max_iterations; with --resume: this many more, by default up "
             "to max_iterations).")] = None,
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
    from auscult.training.progress import format_time_split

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
                    typer.echo("note: from scratch, `wide` trains far worse than the recipe that warm-starts it from a "
                               "default run: `auscult train --run-dir runs/robot`, then `auscult train --randomize wide "
                               "--config toolkit/training/configs/wide_finetune.yaml --init-from runs/robot` (the policy "
                               "shipped before; the shipped one: README, Set-up)", err=True)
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
    if result.averaged_iterations:
        typer.echo(f"bundle's actor: the mean of checkpoints {', '.join(map(str, result.averaged_iterations))}")
    if m:
        typer.echo(f"last iteration: reward {m['mean_step_reward']:.3f}/step, |force error| "
                   f"{m['force_abs_error_n']:.2f} N, {100 * m['force_within_band']:.0f}% of steps within the band")
        if split := format_time_split(m):
            typer.echo(split)


@app.command("eval")
@user_errors
def evaluate(
    policy: Annotated[Path | None, typer.Option(help="Policy bundle directory (default: the shipped policy).")] = None,
    grid: Annotated[str, typer.Option(help="paper | wide | sensitivity | servo | a grid YAML file.")] = "paper",
    out: Annotated[Path | None, typer.Option(help="Output directory (default: eval/<time>-<grid>).")] = None,
    baselines: Annotated[Path | None, typer.Option(help="Baseline parameter file, or a shipped one by name "
                                                 "(identifying, wide; default: the one the grid names, tuned on its "
                                                 "distribution, else the shipped paper-tuned one).")] = None,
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

    require("--video", video, above=0.0)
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
        fail([f"{len(failed)} of {len(doc['scenarios'])} scenarios failed ({failed[0]['name']}: "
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

    require("--seconds", seconds, above=0.0)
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

    baselines_out(out)  # checked before tuning, so the tuning's minutes are never lost to a bad path
    require("--seed", seed, at_least=0)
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


# The other modules' commands register last, so `auscult --help` lists the workflow's own commands first.
from auscult.cli import bench as _bench_commands  # noqa: E402,F401  (`auscult bench …`)
from auscult.cli import deploy as _deploy_commands  # noqa: E402,F401  (deploy, sim-driver, watchdog)
from auscult.cli import calibrate as _calibrate_commands  # noqa: E402,F401  (auscult calibrate)
from auscult.cli import replay as _replay_commands  # noqa: E402,F401  (auscult replay)


if __name__ == "__main__":  # `python -m auscult.cli.main`, which torchrun needs for multi-GPU training
    app()
