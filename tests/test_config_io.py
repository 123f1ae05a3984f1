"""The generic YAML loader reports every problem as one `file: field: message` line, never a traceback."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import BaseModel, ConfigDict, Field, model_validator

from auscult.config_io import load_yaml_model, validate_yaml_model
from auscult.errors import ConfigError


class Window(BaseModel):
    model_config = ConfigDict(extra="forbid")
    low_n: float = Field(allow_inf_nan=False)
    high_n: float = Field(allow_inf_nan=False)

    @model_validator(mode="after")
    def _ordered(self) -> Window:
        if self.low_n > self.high_n:
            raise ValueError("low_n must not exceed high_n")
        return self


class Limits(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    force: Window


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "limits.yaml"
    path.write_text(text)
    return path


def test_valid_file_loads(tmp_path: Path) -> None:
    path = write(tmp_path, "name: chest\nforce: {low_n: 1, high_n: 8}\n")
    assert load_yaml_model(path, Limits) == Limits(name="chest", force=Window(low_n=1, high_n=8))
    assert validate_yaml_model(path, Limits) == []


@pytest.mark.parametrize(
    ("text", "field", "fragment"),
    [
        ("name: a\nforce: {low_n: 1, high_n: 2, width: 3}\n", "force.width", "unknown key"),
        ("name: a\nforce: {low_n: 1}\n", "force.high_n", "missing required field"),
        ("name: a\nforce: {low_n: stiff, high_n: 2}\n", "force.low_n", "'stiff'"),
        ("name: a\nforce: {low_n: .nan, high_n: 2}\n", "force.low_n", "finite"),
        ("name: a\nforce: {low_n: 1, high_n: -.inf}\n", "force.high_n", "finite"),
        ("name: a\nforce: {low_n: 3, high_n: 2}\n", "force", "low_n must not exceed high_n"),
        ("name: a\nname: b\nforce: {low_n: 1, high_n: 2}\n", "name", "duplicate key at line 2"),
        ("- name: a\n", "(top level)", "expected a mapping"),
        ("", "(top level)", "empty document"),
        ("name: a\nforce: {low_n: 1, high_n: 2\n", "(file)", "invalid YAML at line 3, column 1"),
    ],
)
def test_each_problem_is_one_line_naming_file_and_field(tmp_path: Path, text: str, field: str, fragment: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as caught:
        load_yaml_model(path, Limits)
    [line] = caught.value.problems
    assert line.startswith(f"{path}: {field}: ")
    assert fragment in line
    assert validate_yaml_model(path, Limits) == [line]


def test_misspelt_key_suggests_the_field(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\nforce: {low_n: 1, hihg_n: 2}\n")
    assert validate_yaml_model(path, Limits) == [
        f"{path}: force.high_n: missing required field",
        f"{path}: force.hihg_n: unknown key; did you mean 'high_n'?",
    ]


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "absent.yaml"
    assert validate_yaml_model(path, Limits) == [f"{path}: (file): file not found"]


def test_all_problems_reported_at_once(tmp_path: Path) -> None:
    path = write(tmp_path, "force: {low_n: .nan, high_n: x, extra: 1}\ncolour: red\n")
    problems = validate_yaml_model(str(path), Limits)
    fields = sorted(line.split(": ")[1] for line in problems)
    assert fields == ["colour", "force.extra", "force.high_n", "force.low_n", "name"]
    assert all(line.startswith(f"{path}: ") and "\n" not in line for line in problems)


def test_check_config_knows_a_training_config_and_checks_every_stages_randomisation(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from auscult.cli.main import app
    from auscult.training.config import DEFAULT_CONFIG_PATH

    shipped = CliRunner().invoke(app, ["check-config", str(DEFAULT_CONFIG_PATH)])
    assert shipped.exit_code == 0 and shipped.stdout.strip() == f"{DEFAULT_CONFIG_PATH}: ok (train)"
    path = tmp_path / "train.yaml"
    path.write_text("randomize: wide\nnum_envs: 8\ncurriculum:\n  - {randomize: paper, iterations: 3}\n"
                    f"  - {{randomize: {tmp_path / 'gone.yaml'}, iterations: 3}}\n")
    result = CliRunner().invoke(app, ["check-config", str(path)])
    assert result.exit_code == 1 and "Traceback" not in result.output
    [line] = result.stderr.splitlines()
    assert line.startswith(f"error: {path}: curriculum[1]: {tmp_path / 'gone.yaml'}: ")
    path.write_text("randomize: paper\nranges: {command_latency_s: {min: -0.01, max: 0.02}}\n")
    result = CliRunner().invoke(app, ["check-config", str(path)])
    assert result.exit_code == 1 and "Traceback" not in result.output
    [line] = result.stderr.splitlines()
    assert line.startswith(f"error: {path}: randomize: ") and "command_latency_s: min -0.01" in line


def test_check_config_knows_grids_and_baselines_files_and_checks_what_they_name(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from auscult.cli.main import app
    from auscult.evaluation.baselines import BASELINES_FILE
    from auscult.evaluation.scenarios import grid_path

    shipped = CliRunner().invoke(app, ["check-config", str(grid_path("wide")), str(BASELINES_FILE)])
    assert shipped.exit_code == 0
    assert shipped.stdout.splitlines() == [f"{grid_path('wide')}: ok (grid)", f"{BASELINES_FILE}: ok (baselines)"]
    grid = tmp_path / "grid.yaml"  # the schema holds; what it names does not
    grid.write_text("seeds: [1]\nbase: nowhere.yaml\nbaselines: none.yaml\naxes: {period: [3]}\n")
    tuned = tmp_path / "tuned.yaml"
    tuned.write_text("baselines: {pid: {params: {}}}\n")
    result = CliRunner().invoke(app, ["check-config", str(grid), str(tuned)])
    assert result.exit_code == 1 and "Traceback" not in result.output
    lines = result.stderr.splitlines()
    assert any(f"{grid}: base: 'nowhere.yaml' is neither" in line for line in lines)
    assert any(f"{tuned}: baselines.pid: unknown baseline" in line for line in lines)


@pytest.mark.parametrize("text, kind, fragment", [
    ("seeds: [-1]\naxes: {period: [3]}\n", "grid", "seeds.0: Input should be greater than or equal to 0"),
    ("seeds: [1]\nscenarios: [{name: s, stiffness_step: {scale: 1000}}]\n", "grid",
     "stiffness_step.scale: Input should be less than or equal to 4"),
    ("actor: {hidden_dims: [64, 0]}\n", "train", "actor.hidden_dims.1: Input should be greater than 0"),
    ("max_iterations: 100\ncurriculum: [{randomize: paper, iterations: 100}]\n", "train",
     "curriculum: its 100 iterations leave none of max_iterations (100)"),
])
def test_check_config_refuses_values_a_run_cannot_use(tmp_path: Path, text: str, kind: str, fragment: str) -> None:
    """Each would start a run that fails or misleads later: a seed numpy refuses, a stiffness step that outruns the
    physics, a zero-width layer, a curriculum that leaves the run's own randomisation no iterations."""
    from auscult.config_files import check_file

    path = tmp_path / "file.yaml"
    path.write_text(text)
    problems, detected = check_file(path, kind)
    assert detected == kind and len(problems) == 1 and fragment in problems[0], problems
