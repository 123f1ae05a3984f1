"""The package's import graph: no cycles, and no stage importing a later one (docs/architecture.md, Layout).

Every import counts, also one inside a function or under `TYPE_CHECKING`: a lazy import is still a dependency, and
a cycle through one is still a cycle. The only exempt module is the root package `auscult`, whose one job is to
register the Gymnasium env (and which every module may import for `__version__`).
"""

from __future__ import annotations

import ast
from collections.abc import Mapping
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
FOLDERS = {"auscult": "toolkit", "auscult.robots": "robots", "auscult.safety": "safety",
           "auscult.randomization": "randomization", "auscult.cli": "cli"}
"""Import name → folder, as pyproject.toml's package-dir maps them."""

STAGES = (
    ("auscult.errors", "auscult.config_io", "auscult.compiled"),
    ("auscult.robots", "auscult.randomization"),
    ("auscult.safety",),
    ("auscult.kinematics", "auscult.line_ik", "auscult.observations", "auscult.env_config", "auscult.action_filter"),
    ("auscult.sim",),
    ("auscult.controllers",),
    ("auscult.envs",),
    ("auscult.evaluation",),
    ("auscult.training",),
    ("auscult.faults",),
    ("auscult.deploy",),
    ("auscult.calibration",),
    # `config_files` gathers every config kind for `auscult check-config`, so it sits with the CLI it serves.
    ("auscult.config_files", "auscult.cli"),
)
"""The stages in the order data and dependencies flow: a module may import its own stage or an earlier one."""

ROOT = "auscult"


def discover_modules() -> dict[str, Path]:
    """Every module of the package by its import name."""
    modules = {}
    for package, folder in FOLDERS.items():
        for path in (REPO / folder).rglob("*.py"):
            parts = list(path.relative_to(REPO / folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            name = ".".join([package, *parts])
            if package == ROOT and parts and f"{ROOT}.{parts[0]}" in FOLDERS:
                continue  # a folder mapped to its own package elsewhere (none today; kept honest)
            modules[name] = path
    return modules


def imports_of(name: str, path: Path, modules: Mapping[str, Path]) -> set[str]:
    """The package modules `name` imports anywhere in its source."""
    is_package = path.name == "__init__.py"
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")[:len(name.split(".")) - node.level + int(is_package)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            submodules = [f"{module}.{alias.name}" for alias in node.names if f"{module}.{alias.name}" in modules]
            # `from pkg import sub` depends on pkg/sub.py; only names that are not submodules come from pkg itself.
            targets = submodules if len(submodules) == len(node.names) else [module, *submodules]
        else:
            continue
        for target in targets:
            while target not in modules and "." in target:
                target = target.rsplit(".", 1)[0]
            if target in modules and target != name:
                found.add(target)
    return found


def stage_of(name: str) -> int:
    matches = [(len(prefix), i) for i, stage in enumerate(STAGES) for prefix in stage
               if name == prefix or name.startswith(prefix + ".")]
    if not matches:
        raise KeyError(f"{name} belongs to no stage: add it to STAGES")
    return max(matches)[1]


def backward_imports(graph: Mapping[str, set[str]]) -> list[str]:
    return sorted(f"{src} (stage {stage_of(src)}) imports {dst} (stage {stage_of(dst)})"
                  for src, targets in graph.items() for dst in targets if stage_of(dst) > stage_of(src))


def cycles(graph: Mapping[str, set[str]]) -> list[list[str]]:
    """One cycle per strongly connected component of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for succ in sorted(graph.get(node, ())):
            if succ not in index:
                visit(succ)
                low[node] = min(low[node], low[succ])
            elif succ in on_stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def package_graph() -> dict[str, set[str]]:
    modules = discover_modules()
    return {name: imports_of(name, path, modules) - {ROOT} for name, path in modules.items() if name != ROOT}


def test_the_package_has_no_import_cycle():
    assert cycles(package_graph()) == []


def test_no_stage_imports_a_later_one():
    assert backward_imports(package_graph()) == []


def test_every_module_belongs_to_a_stage():
    for name in package_graph():
        stage_of(name)


def test_the_checks_find_a_cycle_and_a_backward_import():
    graph = {"auscult.sim.core": {"auscult.deploy.line"}, "auscult.deploy.line": {"auscult.sim.core"},
             "auscult.safety.limits": set()}
    assert cycles(graph) == [["auscult.deploy.line", "auscult.sim.core"]]
    assert backward_imports(graph) == ["auscult.sim.core (stage 4) imports auscult.deploy.line (stage 10)"]
    with pytest.raises(KeyError, match="no stage"):
        stage_of("auscult.somewhere_new")


def test_a_lazy_import_counts(tmp_path):
    module = tmp_path / "probe.py"
    module.write_text("def f():\n    from auscult.deploy import ros_io\n    import auscult.sim.core\n")
    modules = {"auscult.probe": module, "auscult.deploy": module, "auscult.deploy.ros_io": module,
               "auscult.sim.core": module}
    assert imports_of("auscult.probe", module, modules) == {"auscult.deploy.ros_io", "auscult.sim.core"}
