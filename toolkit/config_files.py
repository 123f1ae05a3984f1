"""Which schema a user's YAML file follows, and its problems: the library side of `auscult check-config`."""

from __future__ import annotations

from pathlib import Path

import yaml
from pydantic import BaseModel

from auscult.config_io import validate_yaml_model
from auscult.env_config import EnvConfig
from auscult.randomization import RandomizationConfig
from auscult.safety.limits import SafetyLimits

SCHEMAS: dict[str, type[BaseModel]] = {
    "randomization": RandomizationConfig,
    "env": EnvConfig,
    "safety": SafetyLimits,
}


def detect_kind(path: Path) -> str:
    """Guess the schema from the top-level keys (the one sharing most keys); unreadable files count as randomization
    so the loader reports the real problem."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError):
        return "randomization"
    keys = set(data) if isinstance(data, dict) else set()
    return max(SCHEMAS, key=lambda k: len(keys & set(SCHEMAS[k].model_fields)))


def check_file(path: Path, kind: str = "auto") -> tuple[list[str], str]:
    """Problems in `path` (empty when valid) and the schema it was checked against."""
    if kind != "auto" and kind not in SCHEMAS:
        return [f"--kind: unknown kind {kind!r}; choose auto or one of {', '.join(SCHEMAS)}"], kind
    chosen = detect_kind(path) if kind == "auto" else kind
    return validate_yaml_model(path, SCHEMAS[chosen]), chosen
