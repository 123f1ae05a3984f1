"""The classical baselines: each tracks 5 N on a still surface within its documented error; the parameter file
loads, refuses bad values, and the tuning writes a file it can read back."""

import numpy as np
import pytest

from auscult.controllers.context import ControllerContext
from auscult.controllers.pi_feedforward import PIFeedforwardConfig, PIFeedforwardController, extrapolation_weights
from auscult.controllers.registry import BASELINES
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.evaluation.baselines import baseline_factory, load_baselines
from auscult.evaluation.runner import run_scenarios
from auscult.evaluation.scenarios import ScenarioEntry, resolve_scenario
from auscult.evaluation.tuning import (STILL_SURFACE_MAX_RMSE_N, random_draw_scenarios, still_scenario, tune_baselines,
                                      write_baselines_file)
from auscult.randomization import load_randomization

@pytest.fixture(scope="module")
def still_results():
    shipped = load_baselines()
    factories = {f"{n}:designed": baseline_factory(n, b.config_cls()) for n, b in BASELINES.items()}
    factories |= {f"{n}:tuned": baseline_factory(n, shipped[n][0]) for n in BASELINES}
    (result,) = run_scenarios([still_scenario()], seeds=(5,), controllers=factories, env_config=EnvConfig())
    return result.episodes


@pytest.mark.parametrize("name", list(BASELINES))
def test_baseline_tracks_5_n_on_a_still_surface(still_results, name):
    designed = still_results[f"{name}:designed"][0]
    tuned = still_results[f"{name}:tuned"][0]
    for episode, bound in ((designed, BASELINES[name].controller_cls.still_surface_rmse_n),
                           (tuned, STILL_SURFACE_MAX_RMSE_N)):  # a held-out seed: tuning checked seed 0
        assert not episode["ended_by_supervisor"], episode["faults"]
        assert episode["rmse_n"] <= bound
        assert abs(episode["mean_force_n"] - 5.0) <= 0.2


def test_extrapolation_weights_predict_a_polynomial_exactly():
    dt, window = 0.002, 100
    t = -dt * np.arange(window)
    samples = 1.0 + 2.0 * t - 3.0 * t**2
    horizon = np.array([0.0, 0.04])
    w = extrapolation_weights(window, dt, 2, horizon)
    assert w @ samples == pytest.approx(1.0 + 2.0 * horizon - 3.0 * horizon**2)


def test_context_scales_gains_behind_the_spring_mount():
    context = ControllerContext.uniform(2, nominal_stiffness_n_per_m=380.0)
    assert context.stiffness_ratio == pytest.approx([10.0, 10.0])


def test_bad_baselines_file_is_one_line_per_problem(tmp_path):
    path = tmp_path / "b.yaml"
    path.write_text("baselines:\n  pi: {params: {force_pole_rad_per_s: -1}}\n")
    with pytest.raises(ConfigError) as err:
        load_baselines(path)
    assert err.value.problems == [(f"{path}: baselines.pi.params: force_pole_rad_per_s: Input should be greater "
                                   "than 0 (got -1.0)")]
    path.write_text("baselines:\n  pid: {}\n")
    with pytest.raises(ConfigError, match="pid: unknown baseline"):
        load_baselines(path)


def test_a_shipped_baselines_file_is_taken_by_name_and_a_file_of_that_name_wins(tmp_path, monkeypatch):
    """`--baselines identifying` is configs/baselines_identifying.yaml: the identifying pi_feedforward (with 0.7 of the
    curvature), every other field and baseline designed; a file in the working folder named so is the user's, and an unknown name says
    which names there are."""
    found = load_baselines("identifying")
    pi_ff = found["pi_feedforward"][0]
    assert (pi_ff.latency_identification_s, pi_ff.stiffness_adaptation_s, pi_ff.prediction_ramp_s,
            pi_ff.curvature_share) == (2.0, 0.5, 1.0, 0.7)
    designed = BASELINES["pi_feedforward"].config_cls()
    assert pi_ff.model_copy(update={"latency_identification_s": 0.0, "stiffness_adaptation_s": 0.0,
                                    "prediction_ramp_s": 0.0, "curvature_share": 1.0}) == designed
    assert found["pi"][0] == BASELINES["pi"].config_cls()
    monkeypatch.chdir(tmp_path)
    (tmp_path / "identifying").write_text("baselines:\n  pi: {params: {force_pole_rad_per_s: 2}}\n")
    assert load_baselines("identifying")["pi_feedforward"][0] == designed
    with pytest.raises(ConfigError, match=r"nonesuch: no such baselines file, nor a shipped one of that name "
                                          r"\(identifying, wide\)"):
        load_baselines("nonesuch")


def test_tuning_gives_each_baseline_the_same_budget_and_writes_a_readable_file(tmp_path):
    short = ScenarioEntry(name="short", values={"amplitude": 0.002, "period": 0.25})
    scenario = resolve_scenario(short, load_randomization("paper"), "paper", cycles=2)
    results = tune_baselines(budget=2, scenarios=[scenario], seeds=(0,))
    assert {r.name for r in results} == set(BASELINES)
    for r in results:
        assert r.record.budget_parameter_sets == 2 and len(r.record.candidates) == 2
        assert r.record.candidates[0].params == r.record.candidates[0].params | BASELINES[r.name].config_cls().model_dump()
        stable = [c for c in r.record.candidates
                  if c.score.still_rmse_n is not None and c.score.still_rmse_n <= STILL_SURFACE_MAX_RMSE_N]
        if stable:  # a set that chatters on the still chest is never chosen over one that holds it
            assert r.record.chosen.still_rmse_n <= STILL_SURFACE_MAX_RMSE_N
    path = tmp_path / "tuned.yaml"
    write_baselines_file(path, results)
    loaded = load_baselines(path)
    for r in results:
        cfg, record = loaded[r.name]
        assert cfg.model_dump() == pytest.approx(r.chosen.model_dump(), rel=1e-5)  # the file keeps 6 digits
        assert record == r.record


def test_random_draws_pin_their_period_and_latency_and_draw_the_rest_each_its_own():
    wide = load_randomization("wide")
    draws = random_draw_scenarios("wide", 3)
    assert len({d.draw_salt for d in draws}) == 3 and None not in {d.draw_salt for d in draws}
    for d in draws:
        assert set(d.pinned) == {"period_s", "command_latency_s"}
        assert wide.period_s.min <= d.period_s <= wide.period_s.max and d.duration_s == pytest.approx(2 * d.period_s)
        assert wide.command_latency_s.min <= d.latency_s <= wide.command_latency_s.max  # what the baselines are told
        assert set(d.randomization.randomized_fields()) == set(wide.randomized_fields()) - set(d.pinned)
    assert len({d.period_s for d in draws}) == 3


def test_pi_feedforward_refuses_observations_of_another_number_of_worlds():
    """Its compiled step indexes the controller's state by the observation's worlds: more rows than worlds must not
    reach it (they would write past the state)."""
    context = ControllerContext.uniform(1)
    controller = PIFeedforwardController(PIFeedforwardConfig(), context)  # no fit: its own check is not in the way
    with pytest.raises(ValueError, match="worlds"):
        controller.act(np.zeros((2, context.view.size)))
