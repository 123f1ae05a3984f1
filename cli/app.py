"""The `auscult` Typer app and what its commands share: one line per problem on stderr and exit code 1 for every
user-fixable problem (a ConfigError), never a traceback; numeric options checked for NaN, which typer lets through."""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import wraps
from pathlib import Path

import typer

from auscult.errors import ConfigError

app = typer.Typer(help="auscult: constant-force robotic auscultation on a breathing chest (UR5e, MuJoCo, "
                       "rsl-rl, ROS 2).", no_args_is_help=True, pretty_exceptions_enable=False)
bench_app = typer.Typer(help="Benchmarks that print measured figures.", no_args_is_help=True)
app.add_typer(bench_app, name="bench")


def fail(problems: list[str]) -> None:
    for line in problems:
        typer.echo(f"error: {line}", err=True)
    raise typer.Exit(1)


def require(option: str, value: float | None, at_least: float | None = None, above: float | None = None) -> None:
    """A numeric option (skipped when None) must be finite and within its bound; typer's own range checks let NaN
    through (every comparison with it is False)."""
    if value is None:
        return
    bound = (f" ≥ {at_least:g}" if at_least is not None else "") + (f" > {above:g}" if above is not None else "")
    if not (math.isfinite(value) and (at_least is None or value >= at_least) and (above is None or value > above)):
        raise ConfigError(f"{option}: expected a finite number{bound}, got {value}")


def baselines_out(path: Path) -> None:
    """Where `tune-baselines` may write: a new file in an existing folder, or a baselines file it replaces (a retune);
    never anything else (a safety-limit file, a folder)."""
    from auscult.config_files import check_file

    if not path.parent.is_dir():
        raise ConfigError(f"--out {path}: folder {path.parent} does not exist")
    if path.exists() and (path.is_dir() or check_file(path, "baselines")[0]):
        raise ConfigError(f"--out {path}: exists and is not a baselines file; choose another path (nothing is "
                          "overwritten)")


def user_errors(fn: Callable) -> Callable:
    """Turn ConfigError into one line per problem and exit 1."""

    @wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except ConfigError as exc:
            fail(exc.problems)

    return wrapper
