"""The design-card folders install under the single `auscult` namespace; nothing generic lands at top level."""

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN_TOP_LEVEL = {"safety", "cli", "robots", "toolkit", "randomization", "tests"}


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(ROOT)],
                   check=True, capture_output=True, timeout=300)
    return next(out.glob("auscult-*.whl"))


def test_wheel_has_one_top_level_package_with_its_data(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    top = {n.split("/")[0] for n in names if not n.split("/")[0].endswith((".dist-info", ".data"))}
    assert top == {"auscult"}
    for data in ("auscult/robots/ur5e/ur5e.xml", "auscult/robots/ur5e/ur5e.yaml",
                 "auscult/randomization/presets/wide.yaml", "auscult/safety/__init__.py", "auscult/cli/main.py",
                 "auscult/evaluation/grids/paper.yaml", "auscult/evaluation/configs/baselines.yaml"):
        assert data in names


def test_installed_package_imports_from_site_packages_not_the_checkout():
    """Run outside the checkout so only the installed package can be found."""
    code = ("import importlib.util, auscult.safety.smoother, auscult.robots, auscult.cli.main;"
            "print(all(importlib.util.find_spec(m) is None for m in %r))" % sorted(FORBIDDEN_TOP_LEVEL))
    result = subprocess.run([sys.executable, "-c", code], cwd="/", capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "True"


def test_help_shows_bracketed_units_and_syntax_as_written():
    """Typer's rich help reads "[s]" as markup and drops it; option help escapes it, and every bracketed unit or
    syntax piece (a unit like [m], KIND@[c]START) must reach the user."""
    import re

    import typer
    from typer.testing import CliRunner

    from auscult.cli.main import app

    command = typer.main.get_command(app)
    checked = 0
    for path, sub in _commands(command):
        shown = " ".join(CliRunner().invoke(app, [*path, "--help"], terminal_width=200).output.split())
        for param in sub.params:
            for token in re.findall(r"\\?\[[^\]\s]*\]", getattr(param, "help", None) or ""):
                assert token.lstrip("\\") in shown, (path, param.name, token)
                checked += 1
    assert checked >= 7


def _commands(group, path=()):
    for name, sub in group.commands.items():
        if hasattr(sub, "commands"):  # a group such as `bench`
            yield from _commands(sub, (*path, name))
        else:
            yield (*path, name), sub
