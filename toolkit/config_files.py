"""Which schema a user's YAML file follows, and its problems: the library side of `auscult check-config`."""

from __future__ import annotations

from pathlib import Path

import yaml
from pydantic import BaseModel

from auscult.config_io import load_yaml_model, validate_yaml_model
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.evaluation.baselines import BaselinesFile, load_baselines
from auscult.evaluation.scenarios import GridFile, load_grid
from auscult.randomization import RandomizationConfig
from auscult.robots.description import RobotDescription, load_robot
from auscult.safety.limits import SafetyLimits
from auscult.training.config import TrainConfig

SCHEMAS: dict[str, type[BaseModel]] = {
    "randomization": RandomizationConfig,
    "env": EnvConfig,
    "safety": SafetyLimits,
    "train": TrainConfig,
    "baselines": BaselinesFile,  # before "grid": a baselines file's two keys are also a grid's
    "grid": GridFile,
    "robot": RobotDescription,
}
"""Every kind `auscult check-config` knows; on a tie of shared keys, detection takes the first."""


def detect_kind(path: Path) -> str:
    """Guess the schema from the top-level keys (the one sharing most keys); unreadable files count as randomization
    so the loader reports the real problem."""
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return "randomization"
    keys = set(data) if isinstance(data, dict) else set()
    return max(SCHEMAS, key=lambda k: len(keys & set(SCHEMAS[k].model_fields)))


def check_file(path: Path, kind: str = "auto") -> tuple[list[str], str]:
    """Problems in `path` (empty when valid) and the schema it was checked against."""
    if kind != "auto" and kind not in SCHEMAS:
        return [f"--kind: unknown kind {kind!r}; choose auto or one of {', '.join(SCHEMAS)}"], kind
    chosen = detect_kind(path) if kind == "auto" else kind
    problems = validate_yaml_model(path, SCHEMAS[chosen])
    if not problems and chosen in _LOADERS:
        problems = _LOADERS[chosen](path)
    return problems, chosen


def _loads(load):
    """The problems of what `load(path)` finds beyond the schema (names, paths, resolved values)."""
    def problems(path: Path) -> list[str]:
        try:
            load(path)
        except ConfigError as exc:
            return list(exc.problems)
        return []
    return problems


def _stage_problems(path: Path) -> list[str]:
    """A training config is only usable if every stage's randomisation (a preset or a file) loads, as `train` needs."""
    cfg = load_yaml_model(path, TrainConfig)
    problems: list[str] = []
    loads = [(f"curriculum[{i}]", stage.randomization) for i, stage in enumerate(cfg.curriculum)]
    for field, load in [*loads, ("randomize", cfg.randomization)]:
        try:
            load()
        except ConfigError as exc:
            problems += [f"{path}: {field}: {line}" for line in exc.problems]
    staged = sum(stage.iterations for stage in cfg.curriculum)
    if cfg.curriculum and staged >= cfg.max_iterations:
        problems.append(f"{path}: curriculum: its {staged} iterations leave none of max_iterations "
                        f"({cfg.max_iterations}) to randomize ({cfg.randomize}); a run's --iterations may stop early")
    return problems


_LOADERS = {"train": _stage_problems, "grid": _loads(load_grid), "baselines": _loads(load_baselines),
            "robot": _loads(lambda path: load_robot(str(path)))}
