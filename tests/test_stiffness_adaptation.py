"""pi_feedforward's stiffness adaptation: the fit above the breath recovers k from a ring, believes nothing from a
quietly tracked breath, and in closed loop keeps a soft patient that the fixed k̂ rings on (the supervisor ends it)."""

import numpy as np
import pytest

from auscult.controllers.pi_feedforward import PIFeedforwardConfig, StiffnessFit
from auscult.env_config import EnvConfig
from auscult.evaluation.baselines import baseline_factory
from auscult.evaluation.runner import run_scenarios
from auscult.evaluation.scenarios import ScenarioEntry, resolve_scenario
from auscult.randomization import load_randomization

DT_S = 0.002
BREATH_M, PERIOD_S = 0.01, 4.0


def _run_fit(height_m: np.ndarray, force_n: np.ndarray) -> np.ndarray:
    fit = StiffnessFit(1, DT_S, forget_s=0.5, motion_m=PIFeedforwardConfig().adaptation_motion_m)
    return np.array([fit(np.array([z]), np.array([f]), np.array([5.0]))[0] for z, f in zip(height_m, force_n)])


@pytest.mark.parametrize("stiffness_n_per_m", [1500.0, 2500.0])  # the soft patients a fixed 3800 N/m k̂ rings on
def test_a_ring_on_a_breathing_chest_gives_the_chest_stiffness(stiffness_n_per_m):
    """F = k·(s − P_z): the 2 Hz ring of the flange (as a fixed k̂ starts on 1500 N/m) is the regressor, the breath
    below it drops out."""
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 4.0, DT_S)
    chest = BREATH_M * np.sin(2 * np.pi * t / PERIOD_S)
    height = chest - 5.0 / stiffness_n_per_m + 0.002 * np.sin(2 * np.pi * 2.0 * t)
    force = stiffness_n_per_m * (chest - height) + rng.normal(0.0, 0.05, t.size)
    k = _run_fit(height, force)
    assert np.isfinite(k[-1]) and k[-1] == pytest.approx(stiffness_n_per_m, rel=0.05)


def test_a_quietly_tracked_breath_is_not_believed():
    """A flange that follows the chest holds the force: its breath leaks through the high-pass with no force change,
    which read as a fit would say k ≈ 0; below the motion threshold the fit says nothing (NaN)."""
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 8.0, DT_S)
    height = BREATH_M * np.sin(2 * np.pi * t / PERIOD_S) - 5.0 / 3800.0 + rng.normal(0.0, 2e-6, t.size)
    force = 5.0 + rng.normal(0.0, 0.05, t.size)
    assert np.isnan(_run_fit(height, force)).all()


def test_a_soft_patient_the_fixed_stiffness_rings_on_is_held_with_the_adaptation():
    """The paper patient at 1500 N/m (k̂ = 3800 N/m, 35 ms): the designed controller rings and the supervisor ends the
    episode; with the adaptation it is held in the band."""
    entry = ScenarioEntry(name="soft", values={"stiffness": 1500.0, "period": 4.0})
    scenario = resolve_scenario(entry, load_randomization("paper"), "paper", cycles=2)
    factories = {"fixed": baseline_factory("pi_feedforward", PIFeedforwardConfig()),
                 "adapted": baseline_factory("pi_feedforward", PIFeedforwardConfig(stiffness_adaptation_s=0.5))}
    (result,) = run_scenarios([scenario], seeds=(7,), controllers=factories, env_config=EnvConfig(), workers=1)
    fixed, adapted = result.episodes["fixed"][0], result.episodes["adapted"][0]
    assert fixed["ended_by_supervisor"]
    assert not adapted["ended_by_supervisor"], adapted["faults"]
    assert adapted["within_band_pct"] >= 95.0


def test_a_fast_deep_breath_leaking_through_the_band_is_not_believed():
    """A 2 s ±15 mm breath followed 60 ms late moves the band-passed flange 0.5–0.9 mm with the force all but still in
    the band (traced on `wide`: believed, the fit read a 3800 N/m chest as 600 N/m and the loop it scheduled hit the
    hard limit). It never swings from one side to the other twice within a band period, so nothing is believed."""
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 8.0, DT_S)
    breath = lambda s: 0.015 * np.sin(2 * np.pi * s / 2.0)  # noqa: E731
    height = breath(t - 0.06) - 5.0 / 3800.0
    force = 3800.0 * (breath(t) - height) + rng.normal(0.0, 0.3, t.size)
    assert np.isnan(_run_fit(height, force)).all()


def test_each_world_of_a_batched_fit_is_the_fit_run_alone():
    """The compiled step loops over worlds with its state indexed by world: three worlds (two soft patients ringing,
    one quiet), one of them reset halfway, give bit for bit what each gives in a fit of its own."""
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 3.0, DT_S)
    k = np.array([1500.0, 2500.0, 3800.0])
    ring = np.array([0.002, 0.0015, 0.0])
    chest = BREATH_M * np.sin(2 * np.pi * t / PERIOD_S)[:, None]
    height = chest - 5.0 / k + ring * np.sin(2 * np.pi * 2.0 * t)[:, None]
    force = k * (chest - height) + rng.normal(0.0, 0.05, height.shape)
    motion = PIFeedforwardConfig().adaptation_motion_m
    batch = StiffnessFit(3, DT_S, forget_s=0.5, motion_m=motion)
    alone = [StiffnessFit(1, DT_S, forget_s=0.5, motion_m=motion) for _ in range(3)]
    reset_at = t.size // 2
    together, apart = [], []
    for step in range(t.size):
        if step == reset_at:
            batch.reset(np.array([False, True, False]))
            alone[1].reset(np.array([True]))
        together.append(batch(height[step], force[step], np.full(3, 5.0)))
        apart.append([fit(height[step, i:i + 1], force[step, i:i + 1], np.array([5.0]))[0]
                      for i, fit in enumerate(alone)])
    together, apart = np.array(together), np.array(apart)
    assert np.isfinite(together[-1, :2]).all()  # the soft, ringing worlds were fitted
    np.testing.assert_array_equal(together, apart)


def test_inputs_of_another_number_of_worlds_are_refused():
    """The kernel writes the state of each input's world: more inputs than worlds must not reach it."""
    fit = StiffnessFit(1, DT_S, forget_s=0.5, motion_m=PIFeedforwardConfig().adaptation_motion_m)
    with pytest.raises(ValueError, match="worlds"):
        fit(np.zeros(2), np.zeros(2), np.full(2, 5.0))
