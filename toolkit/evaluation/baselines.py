"""The baselines' parameter file (configs/baselines.yaml): tuned values and how they were obtained.

Each baseline has `params` (validated by its config class in auscult.controllers) and a `tuning` record written by
`auscult tune-baselines`: the method, the budget, the objective, the scenarios and seeds, the score of the designed
defaults and of the chosen set, and every evaluated candidate. A baseline missing from the file runs with its
designed defaults. Controller factories for the runner are built here too.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from auscult.config_io import load_yaml_model, validation_problems
from auscult.controllers.config import BaselineConfig
from auscult.controllers.context import ControllerContext
from auscult.controllers.policy import PolicyController
from auscult.controllers.registry import BASELINES
from auscult.errors import ConfigError
from auscult.evaluation.runner import ControllerFactory
from auscult.controllers.bundle import PolicyBundle

BASELINES_FILE = Path(__file__).resolve().parent / "configs" / "baselines.yaml"
POLICY_NAME = "ppo"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Score(_Strict):
    """Mean over the tuning scenarios."""

    within_band_pct: float
    rmse_n: float
    still_rmse_n: float | None = None
    """RMSE on the paper's patient at rest (the stability check); None when the supervisor ended that episode."""


class Candidate(_Strict):
    params: dict[str, float]
    score: Score


class TuningRecord(_Strict):
    """How a baseline's values were chosen."""

    method: str
    command: str
    date: str
    budget_parameter_sets: int = Field(ge=1)
    objective: str
    scenarios: str
    seeds: list[int]
    cycles: int
    wall_s: float
    designed: Score
    chosen: Score
    candidates: list[Candidate]


class BaselineEntry(_Strict):
    params: dict[str, float] = Field(default_factory=dict)
    tuning: TuningRecord | None = None


class BaselinesFile(_Strict):
    description: str = ""
    baselines: dict[str, BaselineEntry]


def shipped_baselines() -> list[str]:
    """The names `load_baselines` takes for the shipped files (configs/baselines_NAME.yaml)."""
    return sorted(p.stem.removeprefix("baselines_") for p in BASELINES_FILE.parent.glob("baselines_*.yaml"))


def resolve_baselines(path: str | Path) -> Path:
    """A baselines file by path, or a shipped one by name (`identifying`: configs/baselines_identifying.yaml)."""
    given = Path(path).expanduser()
    if given.suffix or given.exists() or len(given.parts) > 1:
        return given
    shipped = BASELINES_FILE.parent / f"baselines_{path}.yaml"
    if not shipped.is_file():
        raise ConfigError(f"{path}: no such baselines file, nor a shipped one of that name "
                          f"({', '.join(shipped_baselines())})")
    return shipped


def load_baselines(path: str | Path | None = None) -> dict[str, tuple[BaselineConfig, TuningRecord | None]]:
    """Every baseline's config (the file's values over the designed defaults) and tuning record; `path` is a file
    or a shipped file's name (`shipped_baselines()`)."""
    path = resolve_baselines(path) if path is not None else BASELINES_FILE
    spec = load_yaml_model(path, BaselinesFile)
    unknown = sorted(set(spec.baselines) - set(BASELINES))
    if unknown:
        raise ConfigError(f"{path}: baselines.{unknown[0]}: unknown baseline; known: {', '.join(BASELINES)}")
    out, problems = {}, []
    for name, baseline in BASELINES.items():
        entry = spec.baselines.get(name, BaselineEntry())
        fields = baseline.config_cls.model_fields
        params = {k: (round(v) if fields.get(k) and fields[k].annotation is int else v)
                  for k, v in entry.params.items()}
        try:
            out[name] = (baseline.config_cls.model_validate(params), entry.tuning)
        except ValidationError as exc:
            problems += validation_problems(exc, f"{path}: baselines.{name}.params", baseline.config_cls)
    if problems:
        raise ConfigError(problems)
    return out


def baseline_factory(name: str, config: BaselineConfig) -> ControllerFactory:
    baseline = BASELINES[name]
    return lambda context: baseline.build(config, context)


def policy_factory(bundle: PolicyBundle, source: str) -> ControllerFactory:
    """The policy as a runner factory; refuses a bundle whose observation layout is not the env's."""

    def build(context: ControllerContext) -> PolicyController:
        size = context.view.size
        if bundle.obs_size != size:
            raise ConfigError(f"{source}: the policy takes {bundle.obs_size} observations, the evaluation env "
                              f"gives {size}")
        return PolicyController(bundle, context)

    return build
