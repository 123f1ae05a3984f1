"""Fair tuning of the classical baselines: the same budget, scenarios, seeds and objective for each.

Budget: `budget` evaluated parameter sets per baseline, in two equal rounds. Round 1 is the designed defaults plus a
Latin-hypercube sample of the baseline's search space (`BaselineConfig.search_space`, log-uniform where the range is
log); round 2 perturbs round 1's best in the unit cube (Gaussian, σ = 0.1 of each range). Every set runs every
scenario of the `paper` grid (stiffness 1500/3800/5000 N/m × period 3/4/5 s, ±1 cm, 5 N) at the UR5e's 35 ms latency
with the paper preset's 0.3 N sensor noise, or `random_draw_scenarios` of a randomisation (the distribution a policy
was trained on: each episode its own draw), on tuning seeds disjoint from the evaluation grids' held-out seeds, all
baselines' candidates batched in the same core. Objective: the mean % of settled steps within ±0.5 N over the
scenarios (steps after an early end count as out of band), ties broken by the lower mean RMSE, among the sets that
also hold the paper's patient at rest (RMSE ≤ STILL_SURFACE_MAX_RMSE_N): a gain set that chatters on a still chest is
at its stability limit, however it scores on a breathing one. The PPO policy is not tuned here: it is trained (its
own budget is its training run).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import yaml

from auscult.controllers.config import BaselineConfig
from auscult.controllers.registry import BASELINES
from auscult.env_config import EnvConfig
from auscult.evaluation.baselines import BaselinesFile, Candidate, Score, TuningRecord, baseline_factory
from auscult.evaluation.runner import ScenarioResult, run_scenarios
from auscult.evaluation.scenarios import Scenario, ScenarioEntry, load_grid, resolve_scenario, scenario_salt
from auscult.randomization import load_randomization

TUNING_SEEDS = (0,)
"""Tuning episodes: disjoint from the evaluation grids' held-out seeds (1000.., 2000.., 3000..)."""
TUNING_CYCLES = 2
"""Breaths per tuning episode: one to settle, one scored."""
PERTURBATION_SIGMA = 0.1
DRAW_STREAM = 0x7D4A
"""First word of the seed of `random_draw_scenarios`' pinned period and latency."""
NO_FORCE_RMSE_N = 5.0
"""RMSE charged to an episode with nothing scored (ended before its settled window)."""
STILL_SURFACE_MAX_RMSE_N = 0.6
"""A candidate must hold 5 N on the paper's patient at rest (0.3 N sensor noise, 35 ms) within this RMSE to be
chosen (without the check a retune picked a PI that held 1.13 N there, chattering at its stability limit)."""


PAPER_TUNING_SCENARIOS = "paper grid: {n} scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise"


@dataclass(frozen=True)
class TuneResult:
    name: str
    chosen: BaselineConfig
    record: TuningRecord


def tuning_scenarios(cycles: int = TUNING_CYCLES) -> list[Scenario]:
    """The paper grid's scenarios with the tuning episode length."""
    return [dataclasses.replace(s, cycles=cycles) for s in load_grid("paper").scenarios]


def random_draw_scenarios(randomize: str, episodes: int, cycles: int = TUNING_CYCLES) -> list[Scenario]:
    """`episodes` draws of a randomisation (a preset or YAML file), each its own patient, sensor and servo: the
    distribution a policy trained `--randomize` on meets, for tuning the baselines on the same one.

    Each draw pins its breathing period and command latency, drawn here, as a grid's scenario does: its episode is
    `cycles` of its own breaths with the first unscored, and the baselines are told its latency. Every other term
    is drawn per episode (`draws: per_scenario`). The draws depend on the index alone, not on how `randomize` is
    spelled.
    """
    base = load_randomization(randomize)
    out = []
    for i in range(episodes):
        drawn = base.sample(np.random.default_rng([DRAW_STREAM, i]), 1)
        values = {name: float(drawn[name][0]) for name in ("period_s", "command_latency_s")}
        scenario = resolve_scenario(ScenarioEntry(name=f"draw {i}", values=values), base, randomize, cycles)
        out.append(dataclasses.replace(scenario, draw_salt=scenario_salt(f"draw {i}")))
    return out


def still_scenario() -> Scenario:
    """The paper scenario with the chest at rest; one 1 s 'breath' to settle, one scored."""
    entry = ScenarioEntry(name="still chest (stability check)", values={"amplitude": 0.0, "period": 1.0})
    return resolve_scenario(entry, load_randomization("paper"), "paper", cycles=2)


def candidate_configs(name: str, units: np.ndarray) -> list[BaselineConfig]:
    """Configs from points of the unit cube (one row per candidate) over the baseline's search space."""
    cls = BASELINES[name].config_cls
    space = cls.search_space()
    out = []
    for row in units:
        values = {}
        for (field, r), u in zip(space.items(), row):
            value = r.from_unit(float(u))
            values[field] = round(value) if cls.model_fields[field].annotation is int else value
        out.append(cls(**values))
    return out


def latin_hypercube(rng: np.random.Generator, n: int, dims: int) -> np.ndarray:
    """n points in [0, 1)^dims, one per stratum in every dimension."""
    strata = np.column_stack([rng.permutation(n) for _ in range(dims)])
    return (strata + rng.random((n, dims))) / n


def tune_baselines(budget: int = 16, seed: int = 0, env_config: EnvConfig | None = None, progress=None,
                   names: tuple[str, ...] = tuple(BASELINES), command: str = "auscult tune-baselines",
                   scenarios: list[Scenario] | None = None, seeds: tuple[int, ...] = TUNING_SEEDS,
                   log: Callable[[str], None] = lambda line: None, scenarios_description: str | None = None
                   ) -> list[TuneResult]:
    """Tune each named baseline with `budget` parameter sets (see the module docstring). `scenarios` replace the
    paper grid's (say what they are in `scenarios_description`, which the record keeps)."""
    if budget < 2:
        raise ValueError(f"budget must be at least 2 (two rounds), got {budget}")
    env_config = env_config or EnvConfig()
    scenarios = scenarios if scenarios is not None else tuning_scenarios()
    rng = np.random.default_rng(seed)
    start = time.monotonic()
    first = budget // 2
    history: dict[str, list[tuple[BaselineConfig, Score]]] = {name: [] for name in names}
    units: dict[str, np.ndarray] = {}
    for round_index, size in enumerate((first, budget - first)):
        candidates: dict[str, list[BaselineConfig]] = {}
        for name in names:
            dims = len(BASELINES[name].config_cls.search_space())
            if round_index == 0:
                units[name] = latin_hypercube(rng, size - 1, dims)
                candidates[name] = [BASELINES[name].config_cls()] + candidate_configs(name, units[name])
            else:
                best = max(history[name], key=lambda item: _rank(item[1]))[0]
                centre = _to_unit(best)
                cloud = np.clip(centre + PERTURBATION_SIGMA * rng.standard_normal((size, dims)), 0.0, 1.0)
                candidates[name] = candidate_configs(name, cloud)
        factories = {f"{name}#{i}": baseline_factory(name, cfg) for name in names
                     for i, cfg in enumerate(candidates[name])}
        *results, still = run_scenarios([*scenarios, still_scenario()], seeds, factories, env_config,
                                        progress=progress)
        for name in names:
            for i, cfg in enumerate(candidates[name]):
                history[name].append((cfg, score_of(results, f"{name}#{i}", still)))
        log(f"round {round_index + 1}: " + ", ".join(
            f"{n} best {max(h, key=lambda item: _rank(item[1]))[1].within_band_pct:.1f} %" for n, h in history.items()))
    wall = time.monotonic() - start
    date = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    out = []
    for name in names:
        best_cfg, best_score = max(history[name], key=lambda item: _rank(item[1]))
        record = TuningRecord(
            method=(f"two-round random search, seed {seed}: the designed defaults + {first - 1} Latin-hypercube "
                    f"samples of the search space, then {budget - first} Gaussian perturbations (σ = "
                    f"{PERTURBATION_SIGMA} of each range) of round 1's best"),
            command=command, date=date, budget_parameter_sets=budget,
            objective=(f"max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, "
                       f"among sets holding the still paper chest within {STILL_SURFACE_MAX_RMSE_N} N RMSE"),
            scenarios=(f"{scenarios_description or PAPER_TUNING_SCENARIOS.format(n=len(scenarios))}; "
                       f"{scenarios[0].cycles} breaths per episode, the first not scored"),
            seeds=list(seeds), cycles=scenarios[0].cycles, wall_s=round(wall, 1),
            designed=history[name][0][1], chosen=best_score,
            candidates=[Candidate(params=_params(cfg), score=score) for cfg, score in history[name]])
        out.append(TuneResult(name, best_cfg, record))
    return out


def score_of(results: list[ScenarioResult], key: str, still: ScenarioResult | None = None) -> Score:
    """Mean % within band and mean RMSE of one controller key over every scenario and seed, and its worst RMSE on
    the still chest when that was run."""
    band, rmse = [], []
    for result in results:
        for episode in result.episodes.get(key, []) if result.error is None else []:
            band.append(episode["within_band_pct"] or 0.0)
            rmse.append(episode["rmse_n"] if episode["rmse_n"] is not None else NO_FORCE_RMSE_N)
        if result.error is not None:
            band.append(0.0)
            rmse.append(NO_FORCE_RMSE_N)
    still_episodes = still.episodes.get(key, []) if still is not None and still.error is None else []
    still_rmse = None
    if still_episodes and all(e["rmse_n"] is not None and not e["ended_by_supervisor"] for e in still_episodes):
        still_rmse = round(float(max(e["rmse_n"] for e in still_episodes)), 4)
    return Score(within_band_pct=round(float(np.mean(band)), 3), rmse_n=round(float(np.mean(rmse)), 4),
                 still_rmse_n=still_rmse)


def write_baselines_file(path: Path, results: list[TuneResult]) -> None:
    """Write the tuned values and their records (other baselines already in the file are kept)."""
    existing: dict = {}
    if path.is_file():
        loaded = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        existing = loaded.get("baselines", {}) if isinstance(loaded, dict) else {}
    for r in results:
        existing[r.name] = {"params": _params(r.chosen), "tuning": r.record.model_dump(mode="json")}
    doc = {"description": ("Classical baselines' parameters for auscult eval, tuned by `auscult tune-baselines` "
                           "with equal budgets (auscult.evaluation.tuning); every field's unit and designed value "
                           "are documented in auscult.controllers."),
           "baselines": existing}
    BaselinesFile.model_validate(doc)
    header = ("# Written by `auscult tune-baselines` (auscult.evaluation.tuning). Each baseline: the chosen params and\n"
              "# the tuning record (method, budget, objective, scenarios, seeds, designed vs chosen score, every\n"
              "# evaluated candidate). Edit by hand only with a note of why; rerun the command to retune.\n")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(header + yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=110), encoding="utf-8")


def _rank(score: Score) -> tuple[bool, float, float]:
    stable = score.still_rmse_n is not None and score.still_rmse_n <= STILL_SURFACE_MAX_RMSE_N
    return stable, score.within_band_pct, -score.rmse_n


def _to_unit(cfg: BaselineConfig) -> np.ndarray:
    return np.array([r.to_unit(float(getattr(cfg, f))) for f, r in type(cfg).search_space().items()])


def _params(cfg: BaselineConfig) -> dict[str, float]:
    return {k: (v if isinstance(v, int) else float(f"{v:.6g}")) for k, v in cfg.model_dump().items()}
