"""Domain randomisation: typed parameter ranges, samplers and YAML presets."""

from auscult.randomization.params import (
    PRESETS,
    ParamRange,
    ParamSpec,
    RandomizationConfig,
    load_randomization,
    parameter_table_markdown,
    preset_path,
)

__all__ = [
    "PRESETS",
    "ParamRange",
    "ParamSpec",
    "RandomizationConfig",
    "load_randomization",
    "parameter_table_markdown",
    "preset_path",
]
