"""`auscult eval`: load the policy, the baselines and a grid, run them, write results.json and the report.

results.json holds everything the report needs (`auscult report` re-renders from it alone): versions, the command,
the policy's manifest record, the baselines' parameters and tuning records, the env settings, every scenario with
what it used (base preset, pinned values, randomised terms, latency, noise, mount), per controller the summary of
every metric over seeds (mean, 95 % CI, values) and every episode's record (seed, metrics, faults, drawn values),
the kept traces, the achievable-band sweeps and the wall time.
"""

from __future__ import annotations

import json
import platform
import subprocess
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING

from auscult.config_io import load_yaml_model
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.evaluation import achievable_band
from auscult.evaluation.baselines import (BASELINES_FILE, POLICY_NAME, baseline_factory, load_baselines, policy_factory,
                                         resolve_baselines)
from auscult.evaluation.metrics import BAND_N, METRICS, summarize
from auscult.sim.core import available_cores
from auscult.evaluation.runner import EVAL_STREAM, ScenarioResult, controller_context, episode_seed, run_scenarios
from auscult.evaluation.report import offset_ceiling_line, paired_difference, write_report
from auscult.evaluation.results import RESULTS_SCHEMA, grid_means
from auscult.evaluation.scenarios import load_grid
from auscult.safety.limits import require_action_bound, resolve_safety_limits

if TYPE_CHECKING:
    from auscult.controllers.bundle import BundleManifest


@dataclass(frozen=True)
class EvalRequest:
    policy_dir: Path | None
    grid: str
    out_dir: Path
    baselines_file: Path | None = None
    controllers: tuple[str, ...] | None = None
    band: bool = True
    command: str = "auscult eval"
    env_file: Path | None = None
    """EnvConfig fields to change (YAML, as a training config's `env:`), e.g. the servo model for a sensitivity study."""
    workers: int | None = None
    """Evaluation processes (default: one per available core, `auscult.evaluation.runner`)."""
    clip_seconds: float | None = None
    """Render this many seconds of the policy in the grid's first traced scenario (its first seed) to clip.mp4 and
    embed it in report.html; None (default) renders nothing."""


def _env_config(env_file: Path | None, manifest: BundleManifest) -> EnvConfig:
    """The env every controller runs in: defaults, the --env file's changes, and the policy's own history and rate,
    which its observation layout and training fix (a file that sets them otherwise is refused)."""
    fixed = manifest.fixed_env()
    if env_file is None:
        return EnvConfig(**fixed)
    return load_yaml_model(env_file, EnvConfig).fixed_by_policy(fixed, str(env_file))


def scenario_bar(total: int, desc: str, enabled: bool = True):
    """A progress bar over scenarios. `run_scenarios` advances it by each scenario's share of its batch's steps, so
    it shows whole scenarios done, not the fraction."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, disable=not enabled, mininterval=1.0,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total_fmt} scenarios [{elapsed}<{remaining}]")


def _factories(bundle, policy_dir: Path, baselines: dict, controllers: tuple[str, ...] | None) -> dict:
    """The policy and every baseline by name, or the requested subset (an unknown name is a one-line error)."""
    factories = {POLICY_NAME: policy_factory(bundle, str(policy_dir))}
    factories.update({name: baseline_factory(name, cfg) for name, (cfg, _) in baselines.items()})
    if controllers is None:
        return factories
    unknown = [c for c in controllers if c not in factories]
    if unknown or not controllers:
        raise ConfigError(f"--controllers: unknown controller(s) {', '.join(unknown) or '(none given)'}; "
                          f"choose from {', '.join(factories)}")
    return {name: factories[name] for name in controllers}


def run_evaluation(request: EvalRequest, progress: bool = False) -> dict:
    """Run the request; write results.json, report.md and report.html into request.out_dir; return the results."""
    from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, load_bundle

    start = time.monotonic()
    policy_dir = Path(request.policy_dir) if request.policy_dir is not None else DEFAULT_BUNDLE_DIR
    bundle = load_bundle(policy_dir)
    grid = load_grid(request.grid)
    # --baselines, else the file tuned for the grid's distribution; the band's sweeps are the paper's patient, so
    # they take --baselines or the paper-tuned file whatever the grid.
    given = resolve_baselines(request.baselines_file) if request.baselines_file is not None else None
    baselines_file = Path(given or grid.baselines or BASELINES_FILE).resolve()
    band_baselines_file = Path(given or BASELINES_FILE).resolve()
    baselines = load_baselines(baselines_file)
    env_config = _env_config(request.env_file, bundle.manifest)
    factories = _factories(bundle, policy_dir, baselines, request.controllers)
    band_baselines = baselines if band_baselines_file == baselines_file else load_baselines(band_baselines_file)
    band_factories = (factories if band_baselines is baselines else
                      _factories(bundle, policy_dir, band_baselines, request.controllers))
    # A policy that cannot drive this env fails here, in one line, before any simulation.
    limits = resolve_safety_limits(env_config.safety_limits)
    require_action_bound(env_config.action_bound_m, limits, f"{request.env_file or 'the env'}: action_bound_m")
    if POLICY_NAME in factories:
        bundle.require_observation_layout(str(policy_dir))
        require_action_bound(bundle.manifest.action.bound_m, limits, f"policy {policy_dir}")
    for build in factories.values():
        build(controller_context(grid.scenarios[:1], env_config, grid.scenarios[0].latency_s))

    clip = _clip_setup(request, grid, policy_dir, env_config) if request.clip_seconds is not None else None

    band_scenarios = achievable_band.band_scenarios() if request.band else []
    if POLICY_NAME in factories:
        for scenario in [*grid.scenarios, *band_scenarios]:
            desired = scenario.randomization.desired_force_n
            bundle.require_trained_desired_force(desired.min, desired.max,
                                                 f"grid {grid.name}, scenario '{scenario.name}',")
    total = len(grid.scenarios) + len(band_scenarios)
    workers = request.workers if request.workers is not None else len(available_cores())
    with scenario_bar(total, f"eval {grid.name}", enabled=progress) as bar:
        results = run_scenarios(grid.scenarios, grid.seeds, factories, env_config, traces=grid.traces, progress=bar,
                                workers=workers)
        band = (run_scenarios(band_scenarios, achievable_band.BAND_SEEDS, band_factories, env_config, progress=bar,
                              workers=workers) if request.band else None)
    doc = {
        "schema": RESULTS_SCHEMA,
        "created": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "command": request.command,
        "evidence": "simulation only (MuJoCo model of a UR5e and a spring-damper chest); not evidence of safety or "
                    "performance on a person",
        "versions": _versions(),
        "policy": {"dir": str(policy_dir), "shipped_default": policy_dir.resolve() == DEFAULT_BUNDLE_DIR.resolve(),
                   "trained_on": bundle.manifest.randomization.preset,
                   "training": bundle.manifest.training.model_dump(mode="json"),
                   "history_s": bundle.manifest.history.span_s},
        "baselines": {"file": str(baselines_file),
                      **{name: {"params": cfg.model_dump(), "tuning": rec.model_dump(mode="json") if rec else None}
                         for name, (cfg, rec) in baselines.items() if name in factories}},
        "controllers": list(factories),
        "env": env_config.model_dump(mode="json"),
        "band_n": BAND_N,
        "seed_stream": (f"each episode seeded with [seed, {EVAL_STREAM}, the scenario's draw_salt]: one draw per seed "
                        "and scenario" if any(s.draw_salt is not None for s in grid.scenarios) else
                        f"each episode seeded with [seed, {EVAL_STREAM}]: one draw per seed, shared by every scenario")
                       + ", the same for every controller",
        "grid": {"name": grid.name, "source": grid.source, "description": grid.description,
                 "seeds": list(grid.seeds), "traces": list(grid.traces)},
        "scenarios": [_scenario_record(r, factories) for r in results],
        "traces": [{"scenario": r.scenario.name, "controller": c, **t} for r in results for c, t in r.traces.items()],
        "achievable_band": None if band is None else {
            "seeds": list(achievable_band.BAND_SEEDS), "noise_levels_n": list(achievable_band.NOISE_LEVELS_N),
            "ur5e_noise_n": list(achievable_band.UR5E_NOISE_N), "latencies_s": list(achievable_band.LATENCIES_S),
            "nominal_latency_s": achievable_band.NOMINAL_LATENCY_S,
            "nominal_noise_n": achievable_band.NOMINAL_NOISE_N, "points": achievable_band.band_points(),
            "baselines_file": str(band_baselines_file),
            "baselines_params": {name: cfg.model_dump() for name, (cfg, _) in band_baselines.items()
                                 if name in band_factories},
            "scenarios": [_scenario_record(r, factories) for r in band]},
    }
    out = Path(request.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if clip is not None:
        doc["clip"] = _write_clip(clip, request.clip_seconds, out, progress)
    doc["wall_s"] = round(time.monotonic() - start, 1)
    (out / "results.json").write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    doc["written"] = [str(out / "results.json"), *map(str, write_report(doc, out))]
    return doc


CLIP_FILE = "clip.mp4"


def _clip_setup(request: EvalRequest, grid, policy_dir: Path, env_config: EnvConfig):
    """The clip's rollout, built (and its inputs refused in one line) before any evaluation runs."""
    from auscult.evaluation.play import PlaySettings, setup, video_writer

    video_writer()
    if not grid.traces:
        raise ConfigError(f"--video: grid {grid.name} traces no scenario to film")
    if request.controllers is not None and POLICY_NAME not in request.controllers:
        raise ConfigError(f"--video films the policy; add {POLICY_NAME} to --controllers")
    scenario = next(s for s in grid.scenarios if s.name == grid.traces[0])
    settings = PlaySettings.parse(policy_dir=policy_dir, seconds=request.clip_seconds,
                                  baselines_file=request.baselines_file)
    return setup(settings, scenario, env_config, episode_seed(scenario, grid.seeds[0]))


def _write_clip(clip, seconds: float, out: Path, progress: bool) -> dict:
    from auscult.evaluation.play import write_video

    rec = write_video(clip, seconds, out / CLIP_FILE, progress)
    return {"file": CLIP_FILE, "scenario": clip.scenario.name, "seed": clip.world_seed[0], "controller": POLICY_NAME,
            "seconds": round(len(rec.force_n) * rec.dt_s, 3), "frames": rec.frames, "ended_at_s": rec.ended_at_s}


def _scenario_record(result: ScenarioResult, factories) -> dict:
    return {**result.scenario.describe(), "error": result.error,
            "controllers": {c: {"summary": {m: summarize([e[m] for e in result.episodes[c]]) for m in METRICS},
                                "episodes": result.episodes[c]}
                            for c in factories if c in result.episodes}}


def format_summary(doc: dict) -> str:
    """A few lines for the terminal: per controller the grid means, then the files written."""
    lines = [(f"{doc['grid']['name']}: {len(doc['scenarios'])} scenarios × {len(doc['grid']['seeds'])} seeds in "
              f"{doc['wall_s']:.0f} s (simulation evidence only)")]
    means = grid_means(doc["scenarios"], doc["controllers"])
    for name, m in means.items():
        lines.append(f"  {name:<15} {m['within_band_pct']:5.1f} % within ±{doc['band_n']} N   RMSE "
                     f"{m['rmse_n']:.2f} N   ended by supervisor {m['ended']}/{m['episodes']}")
    baselines = [c for c in doc["controllers"] if c != "ppo"]
    if "ppo" in doc["controllers"] and baselines:
        best = max(baselines, key=lambda c: means[c]["within_band_pct"])
        paired = paired_difference(doc, "ppo", best)
        if paired is not None and paired["ci95"] is not None:
            lines.append(f"  policy − {best} (the best baseline here), paired by episode: {paired['mean']:+.1f} ± "
                         f"{paired['ci95']:.1f} points within band (95 %, {paired['n']} episodes)")
    ceiling = offset_ceiling_line(doc)
    if ceiling:
        lines.append(f"  ({ceiling})")
    untuned = [c for c in baselines if doc["baselines"].get(c, {}).get("tuning", True) is None]
    if untuned:
        lines.append(f"  note: {', '.join(untuned)} ran on designed defaults, untuned ({doc['baselines']['file']} "
                     "has no tuning for them): the comparison is not at equal tuning budgets")
    failed = [s["name"] for s in doc["scenarios"] if s["error"]]
    if failed:
        lines.append(f"  failed scenarios (see results.json): {', '.join(failed)}")
    lines.append("wrote " + ", ".join(doc.get("written", [])))
    return "\n".join(lines)


def _versions() -> dict:
    out = {"python": platform.python_version()}
    for pkg in ("auscult", "numpy", "mujoco", "onnxruntime", "matplotlib"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = None
    try:
        here = Path(__file__).resolve().parent
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5,
                                check=False)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=here, capture_output=True, text=True, timeout=5,
                                check=False)
        out["git_commit"] = commit.stdout.strip() or None
        out["git_dirty"] = bool(dirty.stdout.strip()) if commit.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        out["git_commit"] = out["git_dirty"] = None
    return out
