"""The evaluation runner: identical episodes for every controller, and a crash loses only its own scenario."""

import dataclasses

import numpy as np
import pytest

from auscult.controllers.context import ControllerContext
from auscult.controllers.pi import PIConfig, PIController
from auscult.env_config import EnvConfig
from auscult.evaluation.runner import run_scenarios
from auscult.evaluation.scenarios import ScenarioEntry, resolve_scenario, scenario_salt
from auscult.randomization import load_randomization


def _scenario(name, **values):
    """A short, gentle scenario: 2 mm breathing at T = 1 s, two breaths."""
    entry = ScenarioEntry(name=name, values={"amplitude": 0.002, "period": 1.0, **values})
    return resolve_scenario(entry, load_randomization("paper"), "paper", cycles=2)


def _pi(context: ControllerContext):
    return PIController(PIConfig(), context)


class _Broken:
    """A controller with a bug that shows only at 50 ms latency."""

    name = "broken"

    def __init__(self, context: ControllerContext):
        self.slow = bool(np.any(context.latency_s == 0.05))

    def reset(self, mask):
        pass

    def act(self, obs):
        if self.slow:
            raise RuntimeError("controller bug at 50 ms")
        return np.zeros(obs.shape[0])


def test_every_controller_meets_the_same_episode_and_a_crash_is_isolated():
    scenarios = [_scenario("fine", latency=0.02), _scenario("crashes", latency=0.05)]
    progress = _Bar(total=2)
    results = run_scenarios(scenarios, seeds=(7,), controllers={"a": _pi, "b": _pi, "broken": _Broken},
                            env_config=EnvConfig(), progress=progress, traces=("fine",))
    fine, crashed = results
    assert crashed.error == "RuntimeError: controller bug at 50 ms" and not crashed.episodes
    assert fine.error is None and set(fine.episodes) == {"a", "b", "broken"}
    # the same seed is the same patient and noise in any world: two copies of one controller agree exactly
    a, b = fine.episodes["a"][0], fine.episodes["b"][0]
    assert a["seed"] == 7 and a["rmse_n"] == b["rmse_n"] and a["within_band_pct"] == b["within_band_pct"]
    assert fine.traces["a"]["force_n"] == fine.traces["b"]["force_n"]
    assert progress.n == pytest.approx(2.0) and progress.peak <= progress.total  # the bar never shows over 100 %


def test_per_scenario_draws_differ_between_scenarios_and_match_between_controllers():
    def on_wide(name, salt):
        entry = ScenarioEntry(name=name, values={"amplitude": 0.002, "period": 1.0})
        return dataclasses.replace(resolve_scenario(entry, load_randomization("wide"), "wide", cycles=2),
                                   draw_salt=salt)

    def drawn(scenarios):
        results = run_scenarios(scenarios, seeds=(7,), controllers={"a": _pi, "b": _pi}, env_config=EnvConfig())
        return [{c: r.episodes[c][0]["drawn"] for c in ("a", "b")} for r in results]

    shared = drawn([on_wide("x", None), on_wide("y", None)])
    salted = drawn([on_wide("x", scenario_salt("x")), on_wide("y", scenario_salt("y"))])
    for per_controller in shared + salted:
        assert per_controller["a"] == per_controller["b"]  # every controller meets the same patient
    assert shared[0]["a"] == shared[1]["a"]  # one draw per seed, whatever the scenario
    assert salted[0]["a"]["desired_force_n"] != salted[1]["a"]["desired_force_n"]
    assert salted[0]["a"]["surface_tilt_deg"] != salted[1]["a"]["surface_tilt_deg"]


def test_each_episode_records_the_ceiling_its_own_bias_and_drift_set():
    biased, drifting = _scenario("biased", ft_bias_n=0.6), _scenario("drifting", ft_drift_n_per_s=0.3)
    results = run_scenarios([biased, drifting], seeds=(7,), controllers={"pi": _pi}, env_config=EnvConfig())
    # 2 s episodes of 1000 steps, settled from step 500; sample k reads (k + 1)·2 ms of drift: in band to k = 832
    assert results[0].episodes["pi"][0]["offset_ceiling_pct"] == 0.0
    assert results[1].episodes["pi"][0]["offset_ceiling_pct"] == pytest.approx(100 * 333 / 500)


class _Bar:
    def __init__(self, total):
        self.n, self.peak, self.total = 0.0, 0.0, total

    def update(self, k):
        self.n += k
        self.peak = max(self.peak, self.n)


def _scenarios_for_workers():
    return [_scenario(f"k{k:g}", stiffness=k, latency=lat) for k, lat in ((1500.0, 0.02), (3800.0, 0.035),
                                                                         (5000.0, 0.05))]


def test_worker_processes_give_exactly_the_numbers_of_one_batch():
    one = run_scenarios(_scenarios_for_workers(), seeds=(3, 4), controllers={"pi": _pi}, env_config=EnvConfig(),
                        traces=("k3800",), workers=1)
    bar = _Bar(total=3)
    two = run_scenarios(_scenarios_for_workers(), seeds=(3, 4), controllers={"pi": _pi}, env_config=EnvConfig(),
                        traces=("k3800",), workers=2, progress=bar)
    assert [r.episodes for r in two] == [r.episodes for r in one]
    assert two[1].traces == one[1].traces and two[1].traces["pi"]["force_n"]
    assert bar.n == pytest.approx(3.0) and bar.peak <= bar.total


class _Dies(_Broken):
    """A controller whose process dies outright (as a segfault would) at 50 ms latency."""

    def act(self, obs):
        if self.slow:
            import os

            os._exit(3)
        return np.zeros(obs.shape[0])


def test_a_worker_that_dies_loses_only_its_own_scenarios():
    scenarios = [_scenario("fine", latency=0.02), _scenario("dies", latency=0.05)]
    bar = _Bar(total=2)
    fine, died = run_scenarios(scenarios, seeds=(7,), controllers={"dies": _Dies}, env_config=EnvConfig(),
                               workers=2, progress=bar)
    assert died.error == "evaluation worker died (exit code 3)" and not died.episodes
    assert fine.error is None and fine.episodes["dies"][0]["seed"] == 7
    assert bar.n == pytest.approx(2.0)


class _Recorder:
    """Records what a controller is told: its context's latency and the observation's latency input."""

    name = "recorder"
    seen: list = []

    def __init__(self, context: ControllerContext):
        self.context = context
        _Recorder.seen.append(self)
        self.latency_inputs = []

    def reset(self, mask):
        pass

    def act(self, obs):
        self.latency_inputs.append(obs[:, -1].copy())
        return np.zeros(obs.shape[0])


def test_uncalibrated_scenarios_tell_every_controller_the_nominal_latency_not_the_true_one():
    """The feed-forward's horizon (the context) and the policy's latency input (the observation) both read the
    robot description's 35 ms in an uncalibrated scenario, the scenario's own latency in a calibrated one; the
    plant is the scenario's either way, so the two modes meet the same episode."""
    true = _scenario("true", latency=0.05)
    told = dataclasses.replace(true, name="told", calibrated=False)
    _Recorder.seen = []
    results = run_scenarios([true, told], seeds=(7,), controllers={"r": _Recorder},
                            env_config=EnvConfig(observe_command_latency=True))
    assert all(r.error is None for r in results)
    (recorder,) = _Recorder.seen
    np.testing.assert_array_equal(recorder.context.latency_s, [0.05, 0.035])
    np.testing.assert_array_equal(recorder.latency_inputs[0], [0.05, 0.035])
    assert [r.episodes["r"][0]["drawn"] for r in results] == [{}, {}]
