"""Randomisation presets, sampling and validation of hand-written randomisation files."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from auscult.config_io import validate_yaml_model
from auscult.errors import ConfigError
from auscult.randomization import (
    PRESETS,
    ParamRange,
    RandomizationConfig,
    load_randomization,
    parameter_table_markdown,
    preset_path,
)

FIELDS = list(RandomizationConfig.model_fields)
NONE_TEXT = preset_path("none").read_text()


@pytest.mark.parametrize("name", PRESETS)
def test_each_preset_loads_and_lists_every_field_once(name: str) -> None:
    cfg = load_randomization(name)
    keys = re.findall(r"^(\w+):", preset_path(name).read_text(), flags=re.MULTILINE)
    assert keys == FIELDS
    assert load_randomization(preset_path(name)) == cfg


def test_none_pins_everything_at_nominal() -> None:
    cfg = load_randomization("none")
    assert cfg == RandomizationConfig.nominal()
    assert cfg.randomized_fields() == []
    assert cfg.command_latency_s.min == 0.035


def test_ideal_and_paper_differ_from_none_only_where_specified() -> None:
    none = load_randomization("none").model_dump()
    ideal = load_randomization("ideal").model_dump()
    paper = load_randomization("paper").model_dump()
    assert {k for k in FIELDS if ideal[k] != none[k]} == {"command_latency_s", "obs_latency_s"}
    assert ideal["command_latency_s"]["min"] == 0.002 and ideal["obs_latency_s"]["min"] == 0.0
    assert {k for k in FIELDS if paper[k] != none[k]} == {"ft_force_noise_n", "ft_torque_noise_nm"}
    assert paper["ft_force_noise_n"]["min"] == 0.3 and paper["ft_torque_noise_nm"]["min"] == 0.01


def test_paper_robot_is_the_papers_patient_with_wides_tool_placement_servo_and_noise_terms() -> None:
    forces = load_randomization("paper_forces").model_dump()
    robot = load_randomization("paper_robot").model_dump()
    wide = load_randomization("wide").model_dump()
    widened = {k for k in FIELDS if robot[k] != forces[k]}
    assert widened == {"skin_damping_n_s_per_m", "ft_force_noise_n", "ft_torque_noise_nm", "ft_bandwidth_hz",
                       "obs_latency_s",
                       "command_latency_jitter_s", "servo_gain_scale", "tool_mass_kg", "surface_offset_m",
                       "surface_tilt_deg", "surface_friction", "surface_tangential_amplitude_m"}
    assert all(robot[k] == wide[k] for k in widened)
    # The patient, the latency and what no controller sees in its force stay the paper's.
    for k in ("stiffness_n_per_m", "period_s", "amplitude_m", "command_latency_s", "ft_bias_n", "ft_drift_n_per_s"):
        assert robot[k]["min"] == robot[k]["max"] == forces[k]["min"], k


def test_narrow_surrounds_paper_and_wide_surrounds_narrow() -> None:
    paper, narrow, wide = (load_randomization(name) for name in ("paper", "narrow", "wide"))
    for name in FIELDS:
        p, n, w = (getattr(cfg, name) for cfg in (paper, narrow, wide))
        assert w.min <= n.min <= p.min <= n.max <= w.max, name


WIDE_MUST_COVER = {
    "stiffness_n_per_m": (1500, 8000),
    "period_s": (2, 6),
    "amplitude_m": (0.002, 0.015),
    "ft_force_noise_n": (0, 1),
    "command_latency_s": (0.020, 0.060),
    "surface_tilt_deg": (0, 20),
    "inhale_fraction": (0.33, 0.5),
    "period_variability": (0, 0.2),
    "amplitude_variability": (0, 0.3),
    "heartbeat_amplitude_m": (0, 0.0015),
    "heartbeat_rate_hz": (1, 2),
    "ft_bias_n": (-0.5, 0.5),
    "ft_drift_n_per_s": (-0.05, 0.05),
    "command_latency_jitter_s": (0, 0.004),
    "servo_gain_scale": (0.8, 1.3),
    "tool_mass_kg": (0.15, 0.3),
    "surface_friction": (0.3, 1.0),
    "skin_damping_n_s_per_m": (5, 50),
    "surface_offset_m": (0, 0.01),
    "surface_tangential_amplitude_m": (0, 0.002),
    "mount_stiffness_n_per_m": (300, 500),
    "desired_force_n": (3, 7),
    "ft_bandwidth_hz": (100, 500),
    "obs_latency_s": (0, 0.004),
}


def test_wide_covers_the_required_ranges() -> None:
    cfg = load_randomization("wide")
    for name, (low, high) in WIDE_MUST_COVER.items():
        r = getattr(cfg, name)
        assert r.min <= low and r.max >= high, name
    assert cfg.stiffness_n_per_m.distribution == "log_uniform"


@pytest.mark.parametrize("name", [p for p in PRESETS if p != "ideal"])
def test_nominal_ur5e_latency_inside_every_realistic_preset(name: str) -> None:
    latency = load_randomization(name).command_latency_s
    assert latency.min <= 0.035 <= latency.max


def test_sampling_is_deterministic_shaped_and_bounded() -> None:
    cfg = load_randomization("wide")
    a = cfg.sample(np.random.default_rng(7), 500)
    b = cfg.sample(np.random.default_rng(7), 500)
    assert list(a) == FIELDS
    for name, spec in RandomizationConfig.specs().items():
        r = getattr(cfg, name)
        assert a[name].shape == (500,)
        np.testing.assert_array_equal(a[name], b[name])
        if spec.probability:  # each world's either/or, with the probability drawn from the range
            assert set(np.unique(a[name])) == {0.0, 1.0} and r.min <= a[name].mean() <= r.max, name
        else:
            assert r.min <= a[name].min() < a[name].max() <= r.max, name
    assert not np.array_equal(a["period_s"], cfg.sample(np.random.default_rng(8), 500)["period_s"])


def test_pinned_fields_sample_exactly_and_leave_other_draws_unchanged() -> None:
    wide = load_randomization("wide")
    ablated = wide.pinned(stiffness_n_per_m=5000.0, inhale_fraction=0.4)
    a = wide.sample(np.random.default_rng(3), 100)
    b = ablated.sample(np.random.default_rng(3), 100)
    assert np.all(b["stiffness_n_per_m"] == 5000.0) and np.all(b["inhale_fraction"] == 0.4)
    for name in set(FIELDS) - {"stiffness_n_per_m", "inhale_fraction"}:
        np.testing.assert_array_equal(a[name], b[name])
    assert set(wide.randomized_fields()) - set(ablated.randomized_fields()) == {"stiffness_n_per_m", "inhale_fraction"}
    nominal = load_randomization("none").sample(np.random.default_rng(0), 4)
    assert all(np.all(nominal[k] == spec.nominal) for k, spec in RandomizationConfig.specs().items())


def test_log_uniform_median_is_the_geometric_mean() -> None:
    r = ParamRange(min=1500, max=8000, distribution="log_uniform")
    draws = r.quantile(np.random.default_rng(0).random(20_000))
    assert np.median(draws) == pytest.approx(math.sqrt(1500 * 8000), rel=0.02)
    assert np.median(ParamRange(min=1500, max=8000).quantile(np.random.default_rng(0).random(20_000))) == pytest.approx(
        4750, rel=0.02
    )


def test_pinned_rejects_unknown_names_and_impossible_values() -> None:
    cfg = RandomizationConfig.nominal()
    with pytest.raises(ConfigError, match=r"stifness.*valid names: stiffness_n_per_m, skin_damping"):
        cfg.pinned(stifness=3000)
    with pytest.raises(ConfigError) as caught:
        cfg.pinned(stiffness_n_per_m=-1.0, desired_force_n=50)
    assert len(caught.value.problems) == 2
    assert caught.value.problems[0].startswith("pinned(): stiffness_n_per_m: value -1 N/m is outside")


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ({"min": 5, "max": 3}, "min 5 is greater than max 3"),
        ({"min": 0, "max": 3, "distribution": "log_uniform"}, "log_uniform needs min > 0"),
        ({"min": 1, "max": 2, "distribution": "gaussian"}, "'uniform' or 'log_uniform'"),
        (float("nan"), "finite"),
        (True, "expected a number"),
    ],
)
def test_param_range_rejects_inconsistent_values(value: object, message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        ParamRange.model_validate(value)


def malformed(tmp_path: Path, old: str, new: str) -> Path:
    assert old in NONE_TEXT
    path = tmp_path / "bad.yaml"
    path.write_text(NONE_TEXT.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    ("old", "new", "field", "fragment"),
    [
        ("desired_force_n: 5.0", "desired_force_n: 5.0\ndesired_forse_n: 5", "desired_forse_n", "did you mean"),
        ("period_s: 4.0", "period_s: {min: 4, max: 3}", "period_s", "min 4 is greater than max 3"),
        ("stiffness_n_per_m: 3800", "stiffness_n_per_m: -3800", "stiffness_n_per_m", "outside the physical bounds > 0"),
        ("amplitude_m: 0.01", "amplitude_m: {min: 0, max: 0.08}", "amplitude_m", "max 0.08 m is outside"),
        ("stiffness_n_per_m: 3800", 'stiffness_n_per_m: "stiff"', "stiffness_n_per_m", "got str 'stiff'"),
        ("period_s: 4.0", 'period_s: {min: "3", max: 4}', "period_s.min", "valid number"),
        ("ft_bias_n: 0.0", "ft_bias_n: .nan", "ft_bias_n", "finite"),
        ("ft_bias_n: 0.0", "ft_bias_n: {min: -.inf, max: 0}", "ft_bias_n.min", "finite"),
        ("period_s: 4.0", "period_s: [4.0", "(file)", "invalid YAML at line"),
        ("tool_mass_kg: 0.2", "", "tool_mass_kg", "missing required field"),
        ("period_s: 4.0", "period_s: {min: 3, max: 5, mean: 4}", "period_s.mean", "unknown key"),
    ],
)
def test_malformed_file_names_file_and_field(tmp_path: Path, old: str, new: str, field: str, fragment: str) -> None:
    path = malformed(tmp_path, old, new)
    with pytest.raises(ConfigError) as caught:
        load_randomization(path)
    [line] = caught.value.problems
    assert line.startswith(f"{path}: {field}: ") and fragment in line, line


def test_not_a_mapping_is_rejected(tmp_path: Path) -> None:
    path = tmp_path / "list.yaml"
    path.write_text("- stiffness_n_per_m: 3800\n")
    with pytest.raises(ConfigError, match=r"list.yaml: \(top level\): expected a mapping"):
        load_randomization(path)


def test_all_problems_reported_at_once(tmp_path: Path) -> None:
    text = (
        NONE_TEXT.replace("stiffness_n_per_m: 3800", "stiffness_n_per_m: -1")
        .replace("period_s: 4.0", "period_s: {min: 5, max: 3}")
        .replace("tool_mass_kg: 0.2", "tool_mass: 0.2")
    )
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    problems = validate_yaml_model(path, RandomizationConfig)
    assert [line.split(": ")[1] for line in problems] == ["stiffness_n_per_m", "period_s", "tool_mass_kg", "tool_mass"]


def test_unknown_preset_lists_the_presets() -> None:
    presets = "ideal, none, paper, paper_forces, paper_robot, narrow, wide"
    with pytest.raises(ConfigError, match=f"neither a preset \\({presets}\\)"):
        load_randomization("widest")
    with pytest.raises(ConfigError, match="presets: ideal, none"):
        preset_path("widest")


def test_readme_contains_the_generated_parameter_table() -> None:
    readme = (Path(__file__).parents[1] / "randomization" / "README.md").read_text()
    assert parameter_table_markdown() in readme
