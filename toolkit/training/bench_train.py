"""`auscult bench train`: wall time and environment steps from `auscult train` start to a quality criterion.

It trains exactly as `auscult train` does (same config, same run folder), in chunks of iterations continued with
`resume`, and scores the exported bundle after each chunk with auscult.training.criterion. Scoring time is reported
separately and excluded from the training time; the wall time includes it.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from auscult.controllers.bundle import load_bundle
from auscult.training.config import TrainConfig
from auscult.training.criterion import CRITERIA, ScenarioScore, score
from auscult.training.train import resume, train


@dataclass
class Checkpoint:
    iteration: int
    env_steps: int
    train_s: float
    wall_s: float
    in_band: float
    """The worst scenario's fraction in band."""
    scores: list[ScenarioScore]


@dataclass
class BenchTrainResult:
    criterion: str
    description: str
    min_in_band: float
    train_randomize: str
    run_dir: str
    reached: bool
    checkpoints: list[Checkpoint] = field(default_factory=list)

    def to_json(self) -> dict:
        return asdict(self)


def bench_train(criterion_name: str, cfg: TrainConfig, run_dir: Path, *, chunk_iterations: int = 100,
                max_iterations: int = 2000, budget_s: float = 1800.0, seeds: int = 4, report=print) -> BenchTrainResult:
    """Train `cfg` with the criterion's randomisation until the criterion holds, the budget or max_iterations."""
    crit = CRITERIA[criterion_name]
    cfg = cfg.retargeted(crit.train_randomize).with_overrides(max_iterations=max_iterations)
    result = BenchTrainResult(crit.name, crit.description, crit.min_in_band, crit.train_randomize, str(run_dir),
                              reached=False)
    start = time.perf_counter()
    scoring_s = 0.0
    done = 0
    while done < max_iterations and time.perf_counter() - start < budget_s:
        todo = min(chunk_iterations, max_iterations - done)
        if done == 0:
            session = train(cfg.with_overrides(max_iterations=todo), run_dir, command=f"auscult bench train "
                            f"{criterion_name}", show_progress=False)
        else:
            session = resume(run_dir, iterations=todo, command=f"auscult bench train {criterion_name}",
                             show_progress=False)
        done = session.iterations
        t0 = time.perf_counter()
        scores = score(load_bundle(session.bundle_dir), crit.regime, crit.scenarios, seeds=seeds)
        scoring_s += time.perf_counter() - t0
        wall = time.perf_counter() - start
        point = Checkpoint(done, done * cfg.num_envs * cfg.num_steps_per_env, wall - scoring_s, wall,
                           min(s.in_band for s in scores), scores)
        result.checkpoints.append(point)
        report(f"iteration {done:5d}  env steps {point.env_steps:9d}  train {point.train_s:7.1f} s  "
               f"worst scenario in band {100 * point.in_band:5.1f} %  (" +
               ", ".join(f"{100 * s.in_band:.0f}" for s in scores) + ")")
        if session.interrupted:
            break
        if point.in_band >= crit.min_in_band:
            result.reached = True
            break
    return result
