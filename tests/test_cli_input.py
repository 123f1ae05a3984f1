"""Bad command-line input: one `error:` line and exit code 1 before anything runs, and nothing already written is
replaced. (Config-file problems are tested with their loaders; these are the options and output paths.)"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from auscult.cli.main import app
from auscult.safety.limits import shipped_limits_path


def _refused(args: list[str], *expected: str) -> str:
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 1, (args, result.output)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), (args, result.stderr)
    for fragment in expected:
        assert fragment in lines[0], (args, lines[0])
    return lines[0]


@pytest.mark.parametrize("args, option", [
    (["deploy", "--dry-run", "--watchdog-timeout", "nan"], "--watchdog-timeout"),
    (["deploy", "--dry-run", "--watchdog-timeout", "0"], "--watchdog-timeout"),
    (["deploy", "--dry-run", "--controller", "pi", "--rate-hz", "0"], "--rate-hz"),
    (["deploy", "--dry-run", "--controller", "pi", "--rate-hz", "nan"], "--rate-hz"),
    (["deploy", "--dry-run", "--twin-start-z", "inf"], "--twin-start-z"),
    (["deploy", "--dry-run", "--connect-timeout", "-1"], "--connect-timeout"),
    (["sim-driver", "--start-z", "nan"], "--start-z"),
    (["sim-driver", "--start-z", "0", "--duration", "1"], "off the tool's line, which runs from 0.3050"),
    (["sim-driver", "--duration", "-1"], "--duration"),
    (["sim-driver", "--duration", "nan"], "--duration"),
    (["sim-driver", "--ft-bias", "inf"], "--ft-bias"),
    (["sim-driver", "--seed", "-1"], "--seed"),
    (["watchdog", "--timeout", "nan"], "--timeout"),
    (["bench", "sim", "--envs", "0"], "--envs"),
    (["bench", "sim", "--seconds", "nan"], "--seconds"),
    (["bench", "safety", "--kinds", ","], "--kinds"),
    (["bench", "safety", "--seed", "-1"], "--seed"),
    (["bench", "train", "--budget-min", "0"], "--budget-min"),
    (["bench", "train", "--chunk", "0"], "--chunk"),
    (["bench", "loop", "--seconds", "0"], "--seconds"),
    (["tune-baselines", "--seed", "-1", "--out", "/tmp/auscult-never-written.yaml"], "--seed"),
])
def test_numeric_options_out_of_range_or_not_finite_are_refused(args, option):
    _refused(args, option)


def test_tune_baselines_refuses_to_replace_anything_but_a_baselines_file_before_tuning(tmp_path):
    safety = tmp_path / "limits.yaml"
    shutil.copy(shipped_limits_path("ur5e"), safety)
    before = safety.read_bytes()
    _refused(["tune-baselines", "--out", str(safety)], "not a baselines file")
    assert safety.read_bytes() == before
    _refused(["tune-baselines", "--out", str(tmp_path)], "not a baselines file")
    _refused(["tune-baselines", "--out", str(tmp_path / "missing" / "b.yaml")], "does not exist")


def test_outputs_that_exist_are_not_overwritten(tmp_path):
    results = tmp_path / "eval"
    results.mkdir()
    (results / "results.json").write_text("{}")
    _refused(["eval", "--out", str(results)], "holds results already")
    assert (results / "results.json").read_text() == "{}"
    a_file = tmp_path / "a_file"
    a_file.write_text("keep")
    _refused(["eval", "--out", str(a_file)], "is a file")
    _refused(["report", str(results / "results.json"), "--out", str(a_file)], "is a file")
    onnx_only = tmp_path / "bundle"
    onnx_only.mkdir()
    (onnx_only / "policy.onnx").write_text("keep")
    _refused(["export", str(tmp_path), "--out", str(onnx_only), "--no-score"], "not an empty folder")
    _refused(["export", str(tmp_path), "--out", str(a_file), "--no-score"], "not an empty folder")
    assert (onnx_only / "policy.onnx").read_text() == "keep" and a_file.read_text() == "keep"


def test_a_damaged_results_file_writes_no_part_of_a_report(tmp_path):
    from auscult.evaluation.results import RESULTS_SCHEMA

    damaged = tmp_path / "results.json"
    damaged.write_text(f'{{"schema": "{RESULTS_SCHEMA}", "grid": null}}')
    _refused(["report", str(damaged), "--out", str(tmp_path / "out")], "nothing was written")
    assert not (tmp_path / "out").exists()


def test_a_binary_file_is_a_one_line_config_problem(tmp_path: Path):
    binary = tmp_path / "limits.yaml"
    binary.write_bytes(b"\xff\xfe\x00junk")
    _refused(["check-config", str(binary)], "cannot read file")


def test_eval_exits_1_naming_the_first_failed_scenario_after_writing_its_results(tmp_path, monkeypatch):
    """The results and report of a grid with a crashed scenario are written as usual; the exit status says the run is
    incomplete."""
    import auscult.evaluation.evaluate as evaluate

    doc = {"scenarios": [{"name": "ok", "error": None}, {"name": "stiff", "error": "RuntimeError: boom"}]}
    monkeypatch.setattr(evaluate, "run_evaluation", lambda request, progress: doc)
    monkeypatch.setattr(evaluate, "format_summary", lambda d: "summary")
    line = _refused(["eval", "--out", str(tmp_path / "out")], "1 of 2 scenarios failed (stiff: RuntimeError: boom)")
    assert "Failed scenarios" in line
