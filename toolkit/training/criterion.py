"""The training quality bar as code: a policy bundle scored on fixed scenarios, in the regime the bar names.

Scoring is the evaluation's own (`auscult.evaluation.metrics.episode_metrics`): the true contact force, steps
counted once the episode has settled (one full breath after the first contact), every step after an early end (the
supervisor took over) out of band. `auscult bench train` trains until a criterion holds; the shipped-policy test scores the bundle with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auscult.controllers.context import ControllerContext
from auscult.controllers.policy import PolicyController
from auscult.sim.core import AuscultationCore
from auscult.env_config import EnvConfig
from auscult.envs.overrides import resolve_randomization
from auscult.evaluation.metrics import EpisodeTrace, episode_metrics
from auscult.robots.description import load_robot
from auscult.controllers.bundle import PolicyBundle

PAPER_SCENARIO = {"stiffness": 3800.0, "period": 4.0}
"""Zhang et al. 2023's training scenario (±1 cm and 5 N come from the presets)."""
PAPER_GENERALISATION = tuple({"stiffness": k, "period": t} for k in (1500.0, 5000.0) for t in (3.0, 5.0))
"""The corners of the paper's Fig. 9 generalisation set."""


@dataclass(frozen=True)
class Criterion:
    """A quality bar: train with `train_randomize`, score on `scenarios` under `regime`, pass at `min_in_band`."""

    name: str
    train_randomize: str
    regime: str
    scenarios: tuple[dict[str, float], ...]
    min_in_band: float
    description: str


CRITERIA = {
    "paper": Criterion("paper", "ideal", "ideal", (PAPER_SCENARIO, *PAPER_GENERALISATION), 0.95,
                       "paper reproduction: trained `ideal`, paper scenario + generalisation set, ideal regime"),
    "robot": Criterion("robot", "paper_robot", "paper", (PAPER_SCENARIO,), 0.90,
                       "real-robot regime: the shipped recipe (the default config: `paper_forces`, then "
                       "`paper_robot`), paper scenario at 35 ms latency with 0.3 N F/T noise"),
}


@dataclass(frozen=True)
class ScenarioScore:
    scenario: dict[str, float]
    in_band: float
    """Fraction of settled steps with |true force − desired| ≤ band, over the seeds."""
    rmse_n: float
    """Over the settled steps before any early end (episodes weighted equally)."""
    ended_early: int
    """Episodes (of len(seeds)) the supervisor ended."""


def score(bundle: PolicyBundle, regime: str, scenarios: tuple[dict[str, float], ...], *, seeds: int = 4,
          breaths: float = 2.0, band_n: float = 0.5, seed: int = 10_000) -> list[ScenarioScore]:
    """Run the bundle on every scenario × `seeds` episodes (random breathing phase each) through the env pipeline,
    scored by the evaluation's `episode_metrics` over `breaths` breaths after settling.

    Held-out seeds by default: training worlds are seeded from small integers.
    """
    configs = [resolve_randomization(regime, **pins) for pins in scenarios for _ in range(seeds)]
    n = len(configs)
    periods = np.array([c.period_s.max for c in configs])
    manifest = bundle.manifest
    env = EnvConfig(episode_length_s=float((1.0 + breaths) * periods.max()) + 1.0,
                    action_bound_m=manifest.action.bound_m, **manifest.fixed_env())
    core = AuscultationCore(load_robot("ur5e"), configs, env, n, seed=seed)
    controller = PolicyController(bundle, ControllerContext.for_env(env, core.params["command_latency_s"],
                                                                    core.nominal_mount_stiffness_n_per_m))
    controller.reset(np.ones(n, dtype=bool))
    lengths = np.round((1.0 + breaths) * periods / env.control_dt_s).astype(int)  # episodes start in contact
    steps = int(lengths.max())
    force, deformation = np.zeros((steps, n)), np.zeros((steps, n))
    ended = np.full(n, steps)
    for t in range(steps):
        result = core.step(controller.act(core.actor_observation()))
        ended = np.where(result.terminated & (ended == steps), t, ended)
        force[t], deformation[t] = result.info["contact_force_n"], result.info["deformation_m"]
    desired = core.params["desired_force_n"]
    metrics = [episode_metrics(EpisodeTrace(
        force_n=force[:lengths[i], i], desired_n=float(desired[i]), deformation_m=deformation[:lengths[i], i],
        dt_s=env.control_dt_s, period_s=float(periods[i]),
        ended_step=int(ended[i]) if ended[i] < lengths[i] else None), band_n) for i in range(n)]
    out = []
    for s, pins in enumerate(scenarios):
        runs = metrics[s * seeds:(s + 1) * seeds]
        rmses = [r["rmse_n"] for r in runs if r["rmse_n"] is not None]
        out.append(ScenarioScore(
            dict(pins), float(np.mean([(r["within_band_pct"] or 0.0) / 100.0 for r in runs])),
            float(np.sqrt(np.mean(np.square(rmses)))) if rmses else float("nan"),
            sum(bool(r["ended_by_supervisor"]) for r in runs)))
    return out

PAPER_GRID = tuple({"stiffness": k, "period": t} for k in (1500.0, 3800.0, 5000.0) for t in (3.0, 4.0, 5.0))
"""The paper's training scenario and its Fig. 9 generalisation set, in full."""


def paper_grid_metrics(bundle: PolicyBundle, regime: str, seeds: int = 4) -> dict[str, float]:
    """Figures a manifest records: the paper scenario and the mean over the paper grid in `regime`."""
    scores = score(bundle, regime, PAPER_GRID, seeds=seeds)
    nominal = next(s for s in scores if s.scenario == PAPER_SCENARIO)
    return {"paper_scenario_in_band": nominal.in_band, "paper_scenario_rmse_n": nominal.rmse_n,
            "paper_grid_mean_in_band": sum(s.in_band for s in scores) / len(scores),
            "paper_grid_worst_in_band": min(s.in_band for s in scores),
            "paper_grid_episodes_ended": float(sum(s.ended_early for s in scores))}
