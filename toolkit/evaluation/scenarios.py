"""Evaluation grids as data: which scenarios every controller runs, for how many breaths, with which seeds.

A grid file (YAML; shipped: grids/paper.yaml, grids/wide.yaml) names a base randomisation (a preset or a YAML file,
relative paths from the grid file), pins parameters per scenario — the cartesian product of `axes` plus the explicit
`scenarios` — and lists the held-out seeds. Parameter names are RandomizationConfig fields or the short aliases of
auscult.envs.overrides (`stiffness`, `period`, `amplitude`, `noise`, `latency`, ...). Anything the base leaves
randomised stays randomised, the same draw for every controller: with `draws: per_seed` (the default) one draw per
seed shared by every scenario, so scenarios differ by their pinned values alone; with `draws: per_scenario` a draw
per seed and scenario (salted with the scenario's name), so a grid of many scenarios covers many draws of the
terms it leaves random. `baselines:` names the baselines file tuned for the grid's distribution (relative paths
start at the grid's folder; default: the paper-tuned shipped file). `calibration:` says what every controller is told of
the arm's command latency (the policy's latency input, the feed-forward's horizon): `calibrated` the scenario's
true one, `uncalibrated` the robot description's nominal one, as on an arm nobody measured; a grid listing both runs
every scenario in each (named `<scenario> · <mode>`, the same episodes). A file that cannot be used raises
ConfigError naming the file, the field and the problem.
"""

from __future__ import annotations

import dataclasses
import difflib
import itertools
import math
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, NonNegativeInt

from auscult.config_io import FILE_FIELD, load_yaml_model
from auscult.envs.overrides import SHORT_NAMES
from auscult.errors import ConfigError
from auscult.randomization import PRESETS, RandomizationConfig, load_randomization

GRID_DIR = Path(__file__).resolve().parent / "grids"
SHIPPED_GRIDS = ("paper", "wide", "sensitivity", "servo")
ALIASES = {full: short for short, full in SHORT_NAMES.items()}
"""Full field name → short alias, for scenario names."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


MAX_STIFFNESS_STEP = 4.0
"""The largest stiffness step a grid may ask for: 4 × the stiffest `wide` chest (8 kN/m) is 32 kN/m, already far
beyond tissue, and much stiffer skins outrun the 0.5 ms physics step (a ×1000 step made MuJoCo diverge)."""


class StiffnessStep(_Strict):
    """The patient's stiffness jumps mid-episode (a different tissue under the head, a tensed muscle)."""

    at_cycles: float = Field(1.5, gt=0, description="when, in breathing periods after the hand-over [-]")
    scale: float = Field(gt=0, le=MAX_STIFFNESS_STEP, description="factor on the skin stiffness from then on [-]")


class ScenarioEntry(_Strict):
    """One explicit scenario of a grid file."""

    name: str = Field(min_length=1)
    values: dict[str, float] = Field(default_factory=dict, description="parameters pinned in this scenario")
    spring_mount: bool = Field(False, description="fit the passive spring mount")
    stiffness_step: StiffnessStep | None = None


Calibration = Literal["calibrated", "uncalibrated"]


class GridFile(_Strict):
    """A grid file's schema."""

    description: str = ""
    base: str = Field("paper", description="randomisation preset or YAML file the scenarios pin values on")
    cycles: Annotated[int, Field(ge=2, description="breathing cycles per episode; the first settles [-]")] = 3
    seeds: list[NonNegativeInt] = Field(min_length=1, description="held-out episode seeds (each runs every "
                                        "controller) [-]")
    draws: Literal["per_seed", "per_scenario"] = Field(
        "per_seed", description="the randomised terms: one draw per seed for every scenario, or one per seed and "
                                "scenario")
    axes: dict[str, list[float]] = Field(default_factory=dict, description="cartesian product of pinned values")
    scenarios: list[ScenarioEntry] = Field(default_factory=list)
    spring_mount: bool = Field(False, description="fit the spring mount in the axes' scenarios")
    traces: list[str] = Field(default_factory=list, description="scenarios whose first seed's traces are kept")
    baselines: str | None = Field(None, description="the baselines' tuned parameters for this grid (a file, relative "
                                                    "to the grid's folder; default: the paper-tuned shipped file)")
    calibration: list[Calibration] = Field(["calibrated"], min_length=1, description=(
        "what the controllers are told of the latency: the true one, the robot description's nominal one, or both "
        "(each scenario run in each)"))


@dataclass(frozen=True)
class Scenario:
    """A resolved scenario: what every controller faces in it."""

    name: str
    pinned: dict[str, float]
    """Parameters this scenario pins (full field names)."""
    randomization: RandomizationConfig
    base: str
    spring_mount: bool = False
    stiffness_step: StiffnessStep | None = None
    cycles: int = 3
    draw_salt: int | None = None
    """Mixed into every episode seed of this scenario (`draws: per_scenario`); None: the seed alone."""
    calibrated: bool = True
    """Whether the controllers are told the true latency (else the robot description's nominal one)."""
    cell: str = ""
    """The scenario's name without its calibration mode (its name where the grid has one mode)."""

    @property
    def period_s(self) -> float:
        """Mean breathing period: the settling window is one of it."""
        r = self.randomization.period_s
        return 0.5 * (r.min + r.max)

    @property
    def duration_s(self) -> float:
        """Episode length: `cycles` of the longest period the scenario allows."""
        return self.cycles * self.randomization.period_s.max

    @property
    def latency_s(self) -> float:
        """The robot's command latency in this scenario (range mid-point where randomised)."""
        r = self.randomization.command_latency_s
        return 0.5 * (r.min + r.max)

    def value(self, field: str) -> float | None:
        """The scenario's value of a parameter when it is fixed, else None."""
        r = getattr(self.randomization, field)
        return r.min if r.is_pinned else None

    def describe(self) -> dict:
        """What the numbers of this scenario used: for results.json and the report."""
        return {"name": self.name, "base": self.base, "pinned": self.pinned, "spring_mount": self.spring_mount,
                "stiffness_step": self.stiffness_step.model_dump() if self.stiffness_step else None,
                "cycles": self.cycles, "period_s": self.period_s, "latency_s": self.latency_s,
                "ft_force_noise_n": self.value("ft_force_noise_n"),
                "randomized_terms": self.randomization.randomized_fields(), "draw_salt": self.draw_salt,
                "calibrated": self.calibrated, "cell": self.cell or self.name}


@dataclass(frozen=True)
class Grid:
    """A loaded grid: its scenarios (in file order), seeds and the traces to keep."""

    name: str
    source: str
    description: str
    scenarios: tuple[Scenario, ...]
    seeds: tuple[int, ...]
    traces: tuple[str, ...]
    baselines: Path | None = None
    """The baselines file tuned for this grid's distribution (None: the shipped paper-tuned one)."""


def grid_path(name_or_path: str | Path) -> Path:
    """A shipped grid by name, or any file."""
    if isinstance(name_or_path, str) and name_or_path in SHIPPED_GRIDS:
        return GRID_DIR / f"{name_or_path}.yaml"
    return Path(name_or_path)


def load_grid(name_or_path: str | Path) -> Grid:
    """Load and resolve a grid; every problem in it is one line of the ConfigError."""
    path = grid_path(name_or_path)
    if not path.is_file():
        raise ConfigError(f"{path}: {FILE_FIELD}: neither a shipped grid ({', '.join(SHIPPED_GRIDS)}) nor an "
                          "existing file")
    spec = load_yaml_model(path, GridFile)
    source = str(path)
    base = _load_base(spec.base, path)
    entries = _axis_entries(spec, source) + list(spec.scenarios)
    problems: list[str] = []
    if not entries:
        problems.append(f"{source}: axes: the grid has no scenarios (give axes or scenarios)")
    scenarios = []
    for index, entry in enumerate(entries):
        try:
            scenarios.append(resolve_scenario(entry, base, spec.base, spec.cycles))
        except ConfigError as exc:
            problems += [f"{source}: scenario '{entry.name}' (#{index + 1}): {p}" for p in exc.problems]
    names = [s.name for s in scenarios]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        problems.append(f"{source}: scenarios: duplicate scenario name(s) {', '.join(duplicates)}")
    unknown = [t for t in spec.traces if t not in names]
    if unknown and not problems:
        problems.append(f"{source}: traces: unknown scenario(s) {', '.join(map(repr, unknown))}; scenarios: "
                        f"{', '.join(map(repr, names[:6]))}{', ...' if len(names) > 6 else ''}")
    if len(set(spec.seeds)) != len(spec.seeds):
        problems.append(f"{source}: seeds: repeated seed(s) in {spec.seeds}")
    if len(set(spec.calibration)) != len(spec.calibration):
        problems.append(f"{source}: calibration: repeated mode(s) in {spec.calibration}")
    baselines = None
    if spec.baselines is not None:
        baselines = _beside(path, spec.baselines)
        if not baselines.is_file():
            problems.append(f"{source}: baselines: {spec.baselines!r} is not a file ({baselines}: relative paths start "
                            "at the grid's folder)")
    if problems:
        raise ConfigError(problems)
    if spec.draws == "per_scenario":
        scenarios = [dataclasses.replace(s, draw_salt=scenario_salt(s.name)) for s in scenarios]
    traces = tuple(spec.traces) or (names[0],)
    if len(spec.calibration) > 1:
        scenarios = [dataclasses.replace(s, name=f"{s.name} · {mode}", cell=s.name, calibrated=mode == "calibrated")
                     for s in scenarios for mode in spec.calibration]
        traces = tuple(f"{t} · {mode}" for t in traces for mode in spec.calibration)
    else:
        scenarios = [dataclasses.replace(s, calibrated=spec.calibration[0] == "calibrated") for s in scenarios]
    name = path.stem if path.parent != GRID_DIR else str(name_or_path)
    return Grid(name, source, spec.description, tuple(scenarios), tuple(spec.seeds), traces, baselines)


def scenario_salt(name: str) -> int:
    """A scenario's seed salt: stable across runs, machines and the order of the grid's scenarios. Never 0: numpy's
    SeedSequence reads a trailing 0 as absent, which would give the scenario the unsalted draw."""
    return zlib.crc32(name.encode()) or 1


def resolve_scenario(entry: ScenarioEntry, base: RandomizationConfig, base_name: str, cycles: int) -> Scenario:
    """Pin the entry's values on the base randomisation (names checked, values validated)."""
    pinned = {}
    for key, value in entry.values.items():
        field = field_name(key, "values")
        if not math.isfinite(value):
            raise ConfigError(f"values.{key}: must be finite, got {value}")
        pinned[field] = float(value)
    try:
        randomization = base.pinned(**pinned)
    except ConfigError as exc:
        raise ConfigError([p.removeprefix("pinned(): ") for p in exc.problems]) from None
    return Scenario(entry.name, pinned, randomization, base_name, entry.spring_mount, entry.stiffness_step, cycles)


def field_name(key: str, where: str) -> str:
    """The RandomizationConfig field a grid key names (a field or a short alias); ConfigError otherwise."""
    field = SHORT_NAMES.get(key, key)
    if field not in RandomizationConfig.model_fields:
        close = difflib.get_close_matches(key, list(RandomizationConfig.model_fields) + list(SHORT_NAMES), n=1)
        raise ConfigError(f"{where}.{key}: unknown parameter" + (f"; did you mean '{close[0]}'?" if close else ""))
    return field


def scenario_name(values: dict[str, float]) -> str:
    """`stiffness=3800 period=4`: the name of an axes scenario."""
    return " ".join(f"{ALIASES.get(SHORT_NAMES.get(k, k), k)}={v:g}" for k, v in values.items())


def _axis_entries(spec: GridFile, source: str) -> list[ScenarioEntry]:
    if not spec.axes:
        return []
    empty = [k for k, v in spec.axes.items() if not v]
    if empty:
        raise ConfigError(f"{source}: axes.{empty[0]}: needs at least one value")
    for key in spec.axes:
        try:
            field_name(key, "axes")
        except ConfigError as exc:
            raise ConfigError(f"{source}: {exc.problems[0]}") from None
    keys = list(spec.axes)
    entries = []
    for combo in itertools.product(*(spec.axes[k] for k in keys)):
        values = dict(zip(keys, combo))
        entries.append(ScenarioEntry(name=scenario_name(values), values=values, spring_mount=spec.spring_mount))
    return entries


def _load_base(base: str, grid_file: Path) -> RandomizationConfig:
    if base in PRESETS:
        return load_randomization(base)
    candidate = _beside(grid_file, base)
    if not candidate.is_file():
        raise ConfigError(f"{grid_file}: base: {base!r} is neither a randomisation preset ({', '.join(PRESETS)}) "
                          f"nor a file next to the grid")
    return load_randomization(candidate)


def _beside(grid_file: Path, name: str) -> Path:
    """A file a grid names: absolute as given, relative from the grid's folder."""
    return Path(name) if Path(name).is_absolute() else grid_file.parent / name
