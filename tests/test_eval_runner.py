"""The evaluation runner: identical episodes for every controller, and a crash loses only its own scenario."""

import numpy as np
import pytest

from auscult.controllers.context import ControllerContext
from auscult.controllers.pi import PIConfig, PIController
from auscult.env_config import EnvConfig
from auscult.evaluation.runner import run_scenarios
from auscult.evaluation.scenarios import ScenarioEntry, resolve_scenario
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


class _Bar:
    def __init__(self, total):
        self.n, self.peak, self.total = 0.0, 0.0, total

    def update(self, k):
        self.n += k
        self.peak = max(self.peak, self.n)
