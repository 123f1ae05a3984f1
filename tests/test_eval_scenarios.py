"""Evaluation grids: the shipped files load as documented; a file that cannot be used is a clear one-line error."""

import pytest

from auscult.errors import ConfigError
from auscult.evaluation.baselines import load_baselines
from auscult.evaluation.achievable_band import band_points, band_scenarios
from auscult.evaluation.scenarios import load_grid
from auscult.randomization import RandomizationConfig, load_randomization


def test_paper_grid_is_the_papers_nine_scenarios_at_ur5e_latency_and_noise():
    grid = load_grid("paper")
    assert len(grid.scenarios) == 9 and grid.seeds == (1000, 1001, 1002)
    cells = {(s.value("stiffness_n_per_m"), s.value("period_s")) for s in grid.scenarios}
    assert cells == {(k, t) for k in (1500.0, 3800.0, 5000.0) for t in (3.0, 4.0, 5.0)}
    for s in grid.scenarios:
        assert s.value("amplitude_m") == 0.01 and s.value("desired_force_n") == 5.0
        assert s.latency_s == 0.035 and s.value("ft_force_noise_n") == 0.3
        assert s.randomization.randomized_fields() == []
    assert grid.traces == ("stiffness=3800 period=4",)


def test_wide_grid_spans_the_wide_preset_and_has_the_events():
    grid = load_grid("wide")
    names = {s.name for s in grid.scenarios}
    assert {"asymmetric breathing", "heartbeat ripple", "stiffness step", "spring mount"} <= names
    assert len(grid.scenarios) == 3 * 3 * 2 * 2 * 2 + 6
    step = next(s for s in grid.scenarios if s.name == "stiffness step")
    assert step.stiffness_step.scale == 1.5
    assert "surface_tilt_deg" in step.randomization.randomized_fields()  # the rest of `wide` stays random
    salts = {s.draw_salt for s in grid.scenarios}  # `draws: per_scenario`: every scenario its own draws
    assert None not in salts and len(salts) == len(grid.scenarios)
    assert all(s.draw_salt is None for s in load_grid("paper").scenarios)  # the default: one draw per seed
    # its baselines are tuned on random draws of `wide` (the paper grid's default: the paper-tuned file)
    assert grid.baselines.name == "baselines_wide.yaml" and load_grid("paper").baselines is None
    assert "random draws of `wide`" in load_baselines(grid.baselines)["pi"][1].scenarios


def test_sensitivity_grid_moves_one_wide_term_at_a_time_to_a_wide_end():
    grid = load_grid("sensitivity")
    wide = load_randomization("wide")
    nominal = next(s for s in grid.scenarios if s.name == "nominal")
    assert nominal.randomization.randomized_fields() == [] and nominal.latency_s == 0.035
    fields = list(RandomizationConfig.model_fields)
    for s in grid.scenarios:
        moved = {f for f in fields if s.value(f) != nominal.value(f)}
        assert (len(moved) == 1 or moved == {"surface_tilt_deg", "surface_friction"}) or s is nominal, s.name
        for f in moved:
            r = getattr(wide, f)
            assert s.value(f) in (r.min, r.max) or f == "surface_tilt_deg", (s.name, f)
    assert len(grid.scenarios) == 21


def test_band_sweeps_share_the_nominal_point():
    points = band_points()
    assert {p["sweep"] for p in points} == {"noise", "latency"}
    assert len(band_scenarios()) == 2 * (5 + 6 - 1)


@pytest.mark.parametrize("text, expected", [
    ("seeds: [1]\naxes: {stiffnes: [1500]}\n", "axes.stiffnes: unknown parameter; did you mean 'stiffness'?"),
    ("seeds: [1]\naxes: {latency: [0.5]}\n", "command_latency_s: value 0.5 s is outside the physical bounds"),
    ("seeds: [1]\naxis: {period: [3]}\n", "axis: unknown key; did you mean 'axes'?"),
    ("axes: {period: [3]}\n", "seeds: missing required field"),
    ("seeds: [1]\n", "the grid has no scenarios"),
    ("seeds: [1]\naxes: {period: [3]}\ntraces: [nope]\n", "traces: unknown scenario(s) 'nope'"),
    ("seeds: [1, 1]\naxes: {period: [3]}\n", "seeds: repeated seed(s)"),
    ("seeds: [1]\nbase: nowhere.yaml\naxes: {period: [3]}\n", "base: 'nowhere.yaml' is neither"),
    ("seeds: [1\n", "invalid YAML at line"),
    ("seeds: [1]\nbaselines: none.yaml\naxes: {period: [3]}\n", "baselines: 'none.yaml' is not a file ("),
    ("seeds: [1]\ndraws: per_world\naxes: {period: [3]}\n",
     "draws: Input should be 'per_seed' or 'per_scenario' (got 'per_world')"),
])
def test_a_bad_grid_file_is_one_clear_line(tmp_path, text, expected):
    path = tmp_path / "grid.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_grid(path)
    assert len(err.value.problems) == 1
    assert str(path) in err.value.problems[0] and expected in err.value.problems[0]


def test_missing_grid_names_the_shipped_ones(tmp_path):
    with pytest.raises(ConfigError, match="neither a shipped grid"):
        load_grid(tmp_path / "absent.yaml")


def test_a_grid_names_its_baselines_file_relative_to_its_own_folder(tmp_path, monkeypatch):
    (tmp_path / "grids").mkdir()
    (tmp_path / "tuned.yaml").write_text("baselines: {}\n")
    (tmp_path / "grids" / "mine.yaml").write_text("seeds: [1]\nbaselines: ../tuned.yaml\naxes: {period: [3]}\n")
    monkeypatch.chdir(tmp_path / "grids")  # wherever it is run from
    assert load_grid(tmp_path / "grids" / "mine.yaml").baselines.resolve() == (tmp_path / "tuned.yaml").resolve()


def test_servo_grid_runs_every_cell_calibrated_and_uncalibrated_on_the_same_episodes():
    grid = load_grid("servo")
    assert len(grid.scenarios) == 2 * (4 * 3 + 4) and set(grid.seeds).isdisjoint({0, 1, 2, 1000, 2000, 3000})
    cells = {}
    for s in grid.scenarios:
        cells.setdefault(s.cell, []).append(s)
        assert s.name == f"{s.cell} · {'calibrated' if s.calibrated else 'uncalibrated'}"
        assert s.draw_salt is None  # both modes meet the same episode
        r = s.randomization
        assert r.randomized_fields() == [] and r.stiffness_n_per_m.min == 3800 and r.period_s.min == 4
    assert all([m.calibrated for m in modes] == [True, False] for modes in cells.values())
    latencies = sorted({s.latency_s for s in grid.scenarios})
    assert latencies == [0.02, 0.035, 0.05, 0.06]
    second = [s for s in grid.scenarios if s.value("servo_second_order_share") == 1.0]
    assert len(second) == 8 and {s.value("servo_damping_ratio") for s in second} == {0.6}
    assert {s.value("servo_dead_time_fraction") for s in grid.scenarios} == {0.1, 0.5, 0.9}


def test_a_repeated_calibration_mode_is_one_line(tmp_path):
    path = tmp_path / "g.yaml"
    path.write_text("seeds: [1]\naxes: {period: [3]}\ncalibration: [calibrated, calibrated]\n")
    with pytest.raises(ConfigError, match="calibration: repeated mode"):
        load_grid(path)
