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
