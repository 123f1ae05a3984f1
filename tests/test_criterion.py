"""The training quality bar: its arithmetic, and the shipped default policy against it."""

import numpy as np
import pytest

from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, load_bundle
from auscult.evaluation.metrics import EpisodeTrace, episode_metrics
from auscult.training.criterion import CRITERIA, score


def test_steps_after_an_early_end_count_as_out_of_band():
    # The criterion scores with the evaluation's episode metrics: one period of settling, then the scored steps.
    def traced(errors, ended_step=None):
        force = np.concatenate([np.full(2, 5.0), 5.0 + np.asarray(errors)])
        return episode_metrics(EpisodeTrace(force_n=force, desired_n=5.0, deformation_m=np.zeros(force.size),
                                            dt_s=0.5, period_s=1.0, ended_step=ended_step))["within_band_pct"]
    # In band and alive: all three of the first episode; the second is out at step 0, then ended.
    pooled = (traced([0.1, 0.4, -0.5]) + traced([0.6, -0.2, 0.0], ended_step=3)) / 2
    assert pooled == pytest.approx(100 * 3 / 6)


SHIPPED_MIN_IN_BAND = 0.97
"""The issue's bar (CRITERIA["robot"]) is 90 %: the shipped policy holds 100.0 % on the paper grid's held-out seeds
and on this test's two short episodes; the margin is for seed noise."""


def test_shipped_policy_holds_the_band_on_the_paper_scenario_at_the_robots_latency():
    bundle = load_bundle(DEFAULT_BUNDLE_DIR)
    assert bundle.manifest.training.exported_from is not None  # a chosen checkpoint, named in its manifest
    # recipe N averaged: the mean of the run's last five checkpoints (docs/training.md)
    assert bundle.manifest.training.averaged_iterations == [850, 900, 950, 1000, 1050]
    crit = CRITERIA["robot"]
    (result,) = score(bundle, crit.regime, crit.scenarios, seeds=2, breaths=2.0)
    assert result.ended_early == 0
    assert result.in_band >= SHIPPED_MIN_IN_BAND, f"{100 * result.in_band:.1f} % of settled steps within ±0.5 N"
    assert result.rmse_n < 0.25


def test_shipped_policy_holds_the_band_on_a_tilted_chest():
    """A curved chest tilts the skin under the head: the sensor's z axis is no longer the contact normal and the
    lateral forces and torques grow. The policy shipped before this one (trained on a level chest) pushed 0.2-2.3 N too
    hard at 10-20 deg and held 22 % here; the `paper_robot` stage of the recipe trains on 0-20 deg."""
    bundle = load_bundle(DEFAULT_BUNDLE_DIR)
    crit = CRITERIA["robot"]
    (result,) = score(bundle, crit.regime, ({**crit.scenarios[0], "surface_tilt_deg": 15.0},), seeds=2, breaths=2.0)
    assert result.ended_early == 0
    assert result.in_band >= SHIPPED_MIN_IN_BAND, f"{100 * result.in_band:.1f} % of settled steps within ±0.5 N"
