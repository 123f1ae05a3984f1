"""Load YAML files into pydantic models, reporting every problem as one `file: field: message` line.

Users edit these files by hand, so a bad file must produce a complete, readable list of what to fix (syntax errors with
line and column, unknown keys with a suggestion, wrong types, NaN/inf, missing fields, consistency checks) instead of a
traceback. The loader is generic: any `BaseModel` with `extra="forbid"` works (randomisation presets, safety limits).
"""

from __future__ import annotations

import difflib
import json
import os
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from auscult.errors import ConfigError

M = TypeVar("M", bound=BaseModel)

FILE_FIELD = "(file)"
"""Field column for problems with the file itself (missing, unreadable, unparseable)."""
TOP_LEVEL_FIELD = "(top level)"
"""Field column for problems with the document as a whole (not a mapping, root-model consistency checks)."""


def read_json(path: Path, missing: str | None = None) -> Any:
    """Parse a JSON file; an unreadable one is a one-line ConfigError ("{path}: {missing}" when it does not exist
    and `missing` is given)."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        if missing is None:
            raise ConfigError(f"{path}: not readable JSON ({exc})") from None
        raise ConfigError(f"{path}: {missing}") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: not readable JSON ({exc})") from None


def load_yaml_model(path: str | Path, model_cls: type[M]) -> M:
    """Parse and validate `path` as `model_cls`; raise `ConfigError` listing every problem at once."""
    model, problems = _load(path, model_cls)
    if problems:
        raise ConfigError(problems)
    assert model is not None
    return model


def validate_yaml_model(path: str | Path, model_cls: type[BaseModel]) -> list[str]:
    """Return every problem in `path` as `model_cls`, one line each; an empty list means the file is valid."""
    return _load(path, model_cls)[1]


def validation_problems(error: ValidationError, source: str, model_cls: type[BaseModel] | None = None) -> list[str]:
    """Turn a pydantic `ValidationError` into `"{source}: {dotted.field}: {message}"` lines.

    `model_cls` (the validated model) lets an unknown key be answered with the closest valid field name.
    """
    problems = []
    for err in error.errors(include_url=False):
        loc = err["loc"]
        field = ".".join(str(part) for part in loc) or TOP_LEVEL_FIELD
        problems.append(f"{source}: {field}: {_message(err, model_cls)}")
    return problems


def _load(path: str | Path, model_cls: type[M]) -> tuple[M | None, list[str]]:
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        return None, [f"{source}: {FILE_FIELD}: file not found"]
    except (OSError, UnicodeDecodeError) as exc:
        return None, [f"{source}: {FILE_FIELD}: cannot read file: {exc}"]

    loader = _StrictLoader(text)
    try:
        data = loader.get_single_data()
    except yaml.YAMLError as exc:
        return None, [f"{source}: {FILE_FIELD}: {_yaml_error_text(exc)}"]
    finally:
        loader.dispose()
    problems = [f"{source}: {key}: {msg}" for key, msg in loader.duplicates]

    if not isinstance(data, dict):
        got = "an empty document" if data is None else f"a {type(data).__name__}"
        problems.append(f"{source}: {TOP_LEVEL_FIELD}: expected a mapping of field names to values, got {got}")
        return None, problems
    try:
        model = model_cls.model_validate(data)
    except ValidationError as exc:
        return None, problems + validation_problems(exc, source, model_cls)
    return (None, problems) if problems else (model, [])


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that records duplicate mapping keys, which plain PyYAML silently resolves to the last value."""

    def __init__(self, stream: str):
        super().__init__(stream)
        self.duplicates: list[tuple[str, str]] = []

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, (str, int, float, bool)):
                continue  # unhashable keys: the base class reports them as a YAML error
            if key in seen:
                line = key_node.start_mark.line + 1
                self.duplicates.append((str(key), f"duplicate key at line {line} would silently replace the first"))
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _yaml_error_text(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    if mark is None:
        return f"invalid YAML: {problem}"
    return f"invalid YAML at line {mark.line + 1}, column {mark.column + 1}: {problem}"


def _message(err: Any, model_cls: type[BaseModel] | None) -> str:
    kind = err["type"]
    if kind == "missing":
        return "missing required field"
    if kind == "extra_forbidden":
        parent = _model_at(model_cls, err["loc"][:-1])
        close = difflib.get_close_matches(str(err["loc"][-1]), list(parent.model_fields), n=1) if parent else []
        return "unknown key" + (f"; did you mean '{close[0]}'?" if close else "")
    msg = err["msg"].removeprefix("Value error, ").removeprefix("Assertion failed, ")
    if kind in ("value_error", "assertion_error"):
        return msg  # our own validators already phrase the value into the message
    shown = repr(err["input"])
    return f"{msg} (got {shown if len(shown) <= 60 else shown[:57] + '...'})"


def _model_at(model_cls: type[BaseModel] | None, loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The nested model class that `loc` points into, or None where the path leaves plain models."""
    for part in loc:
        field = model_cls.model_fields.get(str(part)) if model_cls else None
        model_cls = field.annotation if field else None
        if not (isinstance(model_cls, type) and issubclass(model_cls, BaseModel)):
            return None
    return model_cls


def write_atomic(path: Path, text: str) -> None:
    """Write via a temporary file and rename, so a crash never leaves a half-written file."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
