"""Typed domain-randomisation parameters: one range per physical quantity, validated against physical bounds.

Every parameter of the simulated patient, sensor, robot and task is a `ParamRange`; a file must list all of them so a
preset never inherits a silent default. Each field carries a `ParamSpec` (unit, nominal value, physical bounds, source),
the single place where nominal values live: `nominal()`, validation and the README table all read it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, ValidationInfo, field_validator, model_validator

from auscult.config_io import FILE_FIELD, load_yaml_model, validation_problems
from auscult.errors import ConfigError

Distribution = Literal["uniform", "log_uniform"]
FiniteFloat = Annotated[float, Field(strict=True, allow_inf_nan=False)]

PRESETS: tuple[str, ...] = ("ideal", "none", "paper", "paper_forces", "paper_robot", "narrow", "wide")
"""Shipped presets, from the paper's idealised simulation to broad sim-to-real randomisation."""
PRESET_DIR = Path(__file__).resolve().parent / "presets"

ZHANG = "Zhang et al. 2023"
SERVO_NOMINAL_DEAD_TIME_FRACTION = 0.005 / 0.035
"""The servo member every release before the family had: 5 ms of dead time and 30 ms of smoothing in 35 ms."""
SERVO_MEMBER_FIELDS = ("servo_dead_time_fraction", "servo_second_order_share", "servo_damping_ratio")
"""The parameters that make a servo member, besides the latency."""


class ParamRange(BaseModel):
    """Closed range a parameter is drawn from; `min == max` pins it. In YAML a plain number means pinned."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    min: FiniteFloat
    """Lower bound, in the parameter's unit."""
    max: FiniteFloat
    """Upper bound, in the parameter's unit."""
    distribution: Distribution = "uniform"
    """`uniform` in the value, or `log_uniform` (uniform in log space, for scale-like quantities spanning decades)."""

    @classmethod
    def pin(cls, value: float) -> ParamRange:
        """A range holding exactly `value`."""
        return cls(min=value, max=value)

    @property
    def is_pinned(self) -> bool:
        """True when the range holds a single value, which sampling returns exactly."""
        return self.min == self.max

    @model_validator(mode="before")
    @classmethod
    def _number_means_pinned(cls, data: Any) -> Any:
        if isinstance(data, (dict, ParamRange)):
            return data
        if isinstance(data, bool) or not isinstance(data, (int, float)):
            raise ValueError(
                "expected a number (pinned) or a mapping {min, max, distribution}, "
                f"got {type(data).__name__} {data!r}"
            )
        if not math.isfinite(data):
            raise ValueError(f"must be a finite number, got {data}")
        return {"min": data, "max": data}

    @model_validator(mode="after")
    def _consistent(self) -> ParamRange:
        if self.min > self.max:
            raise ValueError(f"min {self.min:g} is greater than max {self.max:g}")
        if self.distribution == "log_uniform" and self.min <= 0:
            raise ValueError(f"log_uniform needs min > 0, got min {self.min:g}")
        return self

    def quantile(self, u: np.ndarray) -> np.ndarray:
        """Map uniform draws `u` in [0, 1) onto this range's distribution (pinned ranges return exactly `min`)."""
        if self.is_pinned:
            return np.full(np.shape(u), self.min)
        if self.distribution == "log_uniform":
            lo, hi = math.log(self.min), math.log(self.max)
            return np.clip(np.exp(lo + u * (hi - lo)), self.min, self.max)
        return self.min + u * (self.max - self.min)

    def describe(self) -> str:
        """Compact text for tables: `3800` when pinned, `[3000, 4600] log` otherwise."""
        if self.is_pinned:
            return f"{self.min:g}"
        return f"[{self.min:g}, {self.max:g}]" + (" log" if self.distribution == "log_uniform" else "")


@dataclass(frozen=True)
class ParamSpec:
    """Unit, nominal value, physical bounds and source of one parameter (attached to its field as metadata)."""

    unit: str
    nominal: float
    source: str
    gt: float | None = None
    ge: float | None = None
    le: float | None = None
    own_stream: bool = False
    """Drawn from a child stream of the world's generator, not the main one: parameters added after the shipped
    policy take it, so every seed's older parameters and everything drawn after them stay what they were."""
    probability: bool = False
    """The range is a probability: each draw is 1.0 with the drawn probability, else 0.0 (a world's either/or)."""

    def violation(self, value: float) -> str | None:
        """Why `value` is physically impossible for this parameter, or None if it is allowed."""
        too_low = (self.gt is not None and value <= self.gt) or (self.ge is not None and value < self.ge)
        too_high = self.le is not None and value > self.le
        if too_low or too_high:
            return f"{value:g} {self.unit} is outside the physical bounds {self.bounds_text()}"
        return None

    def bounds_text(self) -> str:
        """The physical bounds as text for messages and tables, e.g. `> 0, ≤ 20`."""
        lower = f"> {self.gt:g}" if self.gt is not None else f"≥ {self.ge:g}" if self.ge is not None else ""
        upper = f"≤ {self.le:g}" if self.le is not None else ""
        return ", ".join(part for part in (lower, upper) if part) or "any"


class RandomizationConfig(BaseModel):
    """Ranges for every randomised quantity of the auscultation task; all fields are required in a file."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    # Nominal values and sources live here and nowhere else. The paper (Zhang et al., Sensors 2023) gives the training
    # scenario; the other figures come from the project's reference notes (docs/reference.md §3 randomisation practice,
    # §4 breathing and chest, §7 UR5e); "assumption" marks values no source pins down.

    # --- chest surface ---
    stiffness_n_per_m: Annotated[
        ParamRange, ParamSpec("N/m", 3800.0, f"{ZHANG}: 3800 (1500/5000 in tests); in-vivo unsourced", gt=0)
    ]
    """Normal stiffness of the chest tissue under the stethoscope."""
    skin_damping_n_s_per_m: Annotated[
        ParamRange, ParamSpec("N·s/m", 20.0, "assumption (no sourced in-vivo value)", ge=0)
    ]
    """Normal damping of the tissue, so contact does not ring like an ideal spring."""

    # --- breathing and heartbeat ---
    period_s: Annotated[ParamRange, ParamSpec("s", 4.0, f"{ZHANG}: 2000 samples at 500 Hz; adults 12–20 /min", gt=0)]
    """Mean breathing period."""
    period_variability: Annotated[
        ParamRange, ParamSpec("fraction", 0.0, "Tobin et al. 1988: ~21 % breath-to-breath rate", ge=0, le=0.5)
    ]
    """Standard deviation of the breath-to-breath period, as a fraction of the mean period."""
    amplitude_m: Annotated[
        ParamRange, ParamSpec("m", 0.01, f"{ZHANG}: ±1 cm; chest wall 3–5 mm quiet, 10–20 mm deep", ge=0, le=0.05)
    ]
    """Peak displacement of the chest surface from its mean position."""
    amplitude_variability: Annotated[
        ParamRange, ParamSpec("fraction", 0.0, "Tobin et al. 1988: ~33 % tidal volume", ge=0, le=0.5)
    ]
    """Standard deviation of the breath-to-breath amplitude, as a fraction of the mean amplitude."""
    inhale_fraction: Annotated[
        ParamRange, ParamSpec("fraction", 0.5, f"0.5: {ZHANG} sinusoid; quiet breathing 0.33–0.4", ge=0.2, le=0.8)
    ]
    """Share of each breath spent inhaling; 0.5 is the symmetric sinusoid, quiet breathing is about 1:2."""
    heartbeat_amplitude_m: Annotated[ParamRange, ParamSpec("m", 0.0, "cardiac chest motion ~0.2–2 mm", ge=0)]
    """Peak chest displacement added by the heartbeat."""
    heartbeat_rate_hz: Annotated[ParamRange, ParamSpec("Hz", 1.2, "~1–2 Hz; 72 bpm nominal (assumption)", gt=0)]
    """Heartbeat frequency."""

    # --- force/torque sensor ---
    ft_force_noise_n: Annotated[
        ParamRange, ParamSpec("N", 0.0, "Isaac Lab FORGE 1.0 N; UR wrist sensor precision ±3.5 N", ge=0)
    ]
    """Standard deviation of white noise on each force axis."""
    ft_torque_noise_nm: Annotated[ParamRange, ParamSpec("N·m", 0.0, "assumption, scaled with the force noise", ge=0)]
    """Standard deviation of white noise on each torque axis."""
    ft_bias_n: Annotated[ParamRange, ParamSpec("N", 0.0, "assumption (UR wrist sensor accuracy ±4 N unzeroed)")]
    """Residual bias on the normal force after the sensor is zeroed before contact; may be negative."""
    ft_drift_n_per_s: Annotated[ParamRange, ParamSpec("N/s", 0.0, "assumption")]
    """Linear drift of the normal-force bias during an episode; may be negative."""
    ft_bandwidth_hz: Annotated[ParamRange, ParamSpec("Hz", 250.0, "assumption (half the 500 Hz sensor rate)", gt=0)]
    """Cutoff of the sensor's first-order low-pass response."""

    # --- timing and servo ---
    obs_latency_s: Annotated[ParamRange, ParamSpec("s", 0.002, "assumption: one 500 Hz control cycle", ge=0)]
    """Delay between a physical state and the policy observing it."""
    command_latency_s: Annotated[
        ParamRange, ParamSpec("s", 0.035, "UR servoj delay ≈ 34–35 ms (UR driver issues #86, #1311)", ge=0, le=0.2)
    ]
    """Delay between a commanded position and the arm starting to move."""
    command_latency_jitter_s: Annotated[ParamRange, ParamSpec("s", 0.0, "assumption", ge=0)]
    """Random extra command delay per step, on top of `command_latency_s`."""
    servo_dead_time_fraction: Annotated[ParamRange, ParamSpec(
        "fraction", SERVO_NOMINAL_DEAD_TIME_FRACTION, "5 ms of 35 ms: 4–6 ms measured without the servoj call "
        "(Client Library issue #86); the split inside servoj is not published", ge=0, le=1, own_stream=True)]
    """Share of `command_latency_s` that is pure dead time (never below one control period); servoj's smoothing
    (auscult.sim.servo_stream) takes the rest."""
    servo_second_order_share: Annotated[ParamRange, ParamSpec(
        "probability", 0.0, "assumption: servoj's loop form is not published", ge=0, le=1, own_stream=True,
        probability=True)]
    """Probability that a world's smoothing is the second-order position loop instead of the first-order lag."""
    servo_damping_ratio: Annotated[ParamRange, ParamSpec(
        "–", 0.7, "assumption: a position loop tuned for little overshoot", gt=0, own_stream=True)]
    """Damping ratio ζ of the second-order form (0.5–1 overshoots a step by 16 %–0 %); unused by first-order worlds."""
    servo_gain_scale: Annotated[
        ParamRange, ParamSpec("×", 1.0, "walk-these-ways Kp ×0.8–1.3; FORGE gains ±41 %", gt=0)
    ]
    """Multiplier on the joint servo gains, for an imperfectly identified position loop."""
    tool_mass_kg: Annotated[ParamRange, ParamSpec("kg", 0.2, "assumption: stethoscope and holder", gt=0)]
    """Mass of the stethoscope and its holder below the wrist sensor."""

    # --- placement and contact ---
    surface_offset_m: Annotated[ParamRange, ParamSpec("m", 0.0, "assumption", ge=0)]
    """Radius of the horizontal error in placing the probe over the target point."""
    surface_tilt_deg: Annotated[ParamRange, ParamSpec("deg", 0.0, "assumption", ge=0, le=30)]
    """Tilt of the chest surface normal away from the tool axis."""
    surface_friction: Annotated[
        ParamRange, ParamSpec("–", 0.5, "FORGE friction 0.25–1.25; nominal 0.5 (assumption)", gt=0)
    ]
    """Coulomb friction coefficient between probe and skin."""
    surface_tangential_amplitude_m: Annotated[ParamRange, ParamSpec("m", 0.0, "assumption", ge=0)]
    """Peak in-plane motion of the chest surface during breathing."""
    mount_stiffness_n_per_m: Annotated[ParamRange, ParamSpec("N/m", 400.0, "assumption", gt=0)]
    """Stiffness of the compliant probe mount; used only when the spring mount is fitted."""

    # --- task ---
    desired_force_n: Annotated[
        ParamRange, ParamSpec("N", 5.0, f"{ZHANG}: 5 N; far below ISO/TS 15066 chest 140 N", gt=0, le=20)
    ]
    """Target normal contact force."""

    @field_validator("*", mode="after")
    @classmethod
    def _within_physical_bounds(cls, value: ParamRange, info: ValidationInfo) -> ParamRange:
        spec = cls.specs()[info.field_name]
        ends = {"value": value.min} if value.is_pinned else {"min": value.min, "max": value.max}
        problems = [f"{end} {why}" for end, x in ends.items() if (why := spec.violation(x))]
        if problems:
            raise ValueError("; ".join(problems))
        return value

    @classmethod
    @functools.cache
    def specs(cls) -> Mapping[str, ParamSpec]:
        """Unit, nominal, bounds and source of every parameter, in declaration order."""
        fields = cls.model_fields.items()
        return MappingProxyType({name: next(m for m in f.metadata if isinstance(m, ParamSpec)) for name, f in fields})

    @classmethod
    def nominal(cls) -> RandomizationConfig:
        """Every parameter pinned at its nominal value (the `none` preset)."""
        return cls(**{name: ParamRange.pin(spec.nominal) for name, spec in cls.specs().items()})

    def pinned(self, **overrides: float) -> RandomizationConfig:
        """A copy with the named parameters pinned to the given values (validated against physical bounds)."""
        return self.with_ranges(overrides, "pinned()")

    def with_ranges(self, ranges: Mapping[str, ParamRange | float], source: str) -> RandomizationConfig:
        """A copy with the named parameters' ranges (a number pins) replaced, validated against physical bounds;
        problems raise ConfigError naming `source`."""
        names = type(self).model_fields
        unknown = sorted(set(ranges) - set(names))
        if unknown:
            raise ConfigError(f"{source}: unknown parameter(s) {', '.join(unknown)}; valid names: {', '.join(names)}")
        data = {name: getattr(self, name) for name in names} | dict(ranges)
        try:
            return type(self).model_validate(data)
        except ValidationError as exc:
            raise ConfigError(validation_problems(exc, source)) from None

    def randomized_fields(self) -> list[str]:
        """Names of the parameters that actually vary."""
        return [name for name in type(self).model_fields if not getattr(self, name).is_pinned]

    def sample(self, rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
        """Draw `n` independent values of every parameter, each as a float array of shape (n,).

        Every parameter consumes `n` uniform draws in declaration order, pinned or not, so pinning one parameter
        leaves the samples of all the others unchanged for the same seed (clean one-factor ablations); parameters
        with `ParamSpec.own_stream` draw the same way from one child stream of `rng` (`Generator.spawn`, which leaves
        `rng` where it was), and a `ParamSpec.probability` parameter turns each drawn probability into 0.0 or 1.0.
        """
        child = rng.spawn(1)[0]
        draws = {}
        for name, spec in self.specs().items():
            stream = child if spec.own_stream else rng
            value = getattr(self, name).quantile(stream.random(n))
            draws[name] = (stream.random(n) < value).astype(float) if spec.probability else value
        return draws


def preset_path(name: str) -> Path:
    """Path of the shipped preset `name`."""
    if name not in PRESETS:
        raise ConfigError(f"{name}: {FILE_FIELD}: unknown randomisation preset; presets: {', '.join(PRESETS)}")
    return PRESET_DIR / f"{name}.yaml"


def load_randomization(preset_or_path: str | Path) -> RandomizationConfig:
    """Load a shipped preset by name, or any YAML file by path (a preset name wins; use `./ideal` for a local file)."""
    if isinstance(preset_or_path, str) and preset_or_path in PRESETS:
        return load_yaml_model(preset_path(preset_or_path), RandomizationConfig)
    if not Path(preset_or_path).exists():
        raise ConfigError(
            f"{preset_or_path}: {FILE_FIELD}: neither a preset ({', '.join(PRESETS)}) nor an existing file"
        )
    return load_yaml_model(preset_or_path, RandomizationConfig)


def parameter_table_markdown() -> str:
    """Markdown table of every parameter with its unit, nominal value, bounds, each preset's range and source."""
    presets = {name: load_randomization(name) for name in PRESETS}
    header = ["Parameter", "Unit", "Nominal", "Physical bounds", *(f"`{name}`" for name in PRESETS), "Source"]
    rows = [header, ["---"] * len(header)]
    for name, spec in RandomizationConfig.specs().items():
        cells = [getattr(cfg, name).describe() for cfg in presets.values()]
        rows.append([f"`{name}`", spec.unit, f"{spec.nominal:g}", spec.bounds_text(), *cells, spec.source])
    return "\n".join("| " + " | ".join(row) + " |" for row in rows) + "\n"
