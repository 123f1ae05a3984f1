"""Evaluation metrics on synthetic traces against values computed by hand."""

import math

import numpy as np
import pytest

from auscult.evaluation.metrics import (EpisodeTrace, chatter_rms_n, episode_metrics, offset_ceiling_pct, summarize,
                                       t_quantile_975)

DT = 0.01
PERIOD = 1.0  # settled window starts 100 samples after first contact


def _trace(ended_step=None):
    """400 samples: no contact for 10, settling 10..109 (5 N but 1 N at sample 10), then in the settled window
    90 samples at 5.2 N, 50 at 6.0 N, 150 at 4.9 N."""
    force = np.concatenate([np.zeros(10), [1.0], np.full(99, 5.0), np.full(90, 5.2), np.full(50, 6.0),
                            np.full(150, 4.9)])
    deformation = force / 5000.0
    deformation[300] = 0.01  # deepest point, at sample 300
    return EpisodeTrace(force_n=force, desired_n=5.0, deformation_m=deformation, dt_s=DT, period_s=PERIOD,
                        ended_step=ended_step, interventions=3)


def test_metrics_of_a_full_episode_match_hand_computed_values():
    m = episode_metrics(_trace())
    assert m["within_band_pct"] == pytest.approx(100 * 240 / 290)
    assert m["rmse_n"] == pytest.approx(math.sqrt((90 * 0.2**2 + 50 * 1.0**2 + 150 * 0.1**2) / 290))
    assert m["max_abs_error_n"] == pytest.approx(1.0)
    assert m["mean_force_n"] == pytest.approx((90 * 5.2 + 50 * 6.0 + 150 * 4.9) / 290)
    assert m["settling_time_s"] == pytest.approx((249 + 1 - 10) * DT)  # last sample outside the band: 249
    assert m["max_deformation_m"] == pytest.approx(0.01)
    assert m["interventions"] == 3
    assert m["ended_by_supervisor"] is False and m["ended_at_s"] is None


def test_offset_ceiling_is_the_settled_share_where_bias_plus_drift_stays_in_band():
    trace = _trace()  # settled window: samples 110..399 (290); sample k carries (k + 1)·10 ms of drift
    assert offset_ceiling_pct(trace, 0.0, 0.0) == 100.0
    assert offset_ceiling_pct(trace, 0.2505, 0.1) == pytest.approx(100 * 139 / 290)  # out from k + 1 = 250 on
    assert offset_ceiling_pct(trace, -0.8995, 0.1) == pytest.approx(100 * 1 / 290)  # back in at k + 1 = 400
    assert offset_ceiling_pct(trace, 0.6, 0.0) == 0.0
    no_contact = EpisodeTrace(force_n=np.zeros(50), desired_n=5.0, deformation_m=np.zeros(50), dt_s=DT,
                              period_s=PERIOD)
    assert offset_ceiling_pct(no_contact, 0.0, 0.0) is None


def test_an_early_end_counts_the_rest_as_out_of_band():
    m = episode_metrics(_trace(ended_step=300))
    # controlled settled samples 110..299: 90 at 5.2 N, 50 at 6.0 N, 50 at 4.9 N; the window is still 290 long
    assert m["within_band_pct"] == pytest.approx(100 * 140 / 290)
    assert m["rmse_n"] == pytest.approx(math.sqrt((90 * 0.04 + 50 * 1.0 + 50 * 0.01) / 190))
    assert m["mean_force_n"] == pytest.approx((90 * 5.2 + 50 * 6.0 + 50 * 4.9) / 190)
    assert m["settling_time_s"] is None
    assert m["max_deformation_m"] == pytest.approx(6.0 / 5000.0)  # sample 300 is no longer the controller's
    assert m["ended_by_supervisor"] is True and m["ended_at_s"] == pytest.approx(3.0)


def test_settling_time_edge_cases():
    always_in = EpisodeTrace(np.full(300, 5.1), 5.0, np.zeros(300), DT, PERIOD)
    assert episode_metrics(always_in)["settling_time_s"] == 0.0
    ends_outside = EpisodeTrace(np.r_[np.full(299, 5.0), 6.0], 5.0, np.zeros(300), DT, PERIOD)
    assert episode_metrics(ends_outside)["settling_time_s"] is None
    # exactly at the band edge counts as inside
    edge = EpisodeTrace(np.full(300, 5.5), 5.0, np.zeros(300), DT, PERIOD)
    assert episode_metrics(edge)["within_band_pct"] == 100.0


def test_no_contact_and_an_immediate_end_have_no_force_metrics():
    never = episode_metrics(EpisodeTrace(np.zeros(300), 5.0, np.zeros(300), DT, PERIOD))
    assert never["within_band_pct"] is None and never["rmse_n"] is None
    immediate = episode_metrics(EpisodeTrace(np.full(300, 5.0), 5.0, np.zeros(300), DT, PERIOD, ended_step=0))
    assert immediate["within_band_pct"] == 0.0 and immediate["rmse_n"] is None


def test_chatter_is_the_rms_above_5_hz():
    dt = 0.002
    t = np.arange(1000) * dt  # 2 s: whole periods of both tones
    force = 5.0 + 1.0 * np.sin(2 * np.pi * 1.0 * t) + 0.3 * np.sin(2 * np.pi * 10.0 * t)
    assert chatter_rms_n(force, dt) == pytest.approx(0.3 / math.sqrt(2), rel=1e-9)
    assert chatter_rms_n(5.0 + np.sin(2 * np.pi * t), dt) == pytest.approx(0.0, abs=1e-9)


def test_summary_over_seeds_is_mean_and_student_t_interval():
    s = summarize([1.0, 2.0, 3.0, None])
    assert s["mean"] == 2.0 and s["n"] == 3 and s["missing"] == 1
    assert s["ci95"] == pytest.approx(4.303 * 1.0 / math.sqrt(3))
    assert summarize([True, False])["mean"] == 0.5
    assert summarize([4.0])["ci95"] is None
    assert t_quantile_975(30) == 2.042 and t_quantile_975(120) == pytest.approx(1.98)


def test_a_rezero_cycle_leaves_the_settled_window_with_a_breath_after_it_and_is_counted_beside_it():
    # 600 samples: contact at 0, settled from 100; a cycle over 200..299 (the force 0 off the chest, then 1 N at
    # the hand-over); back at 300, settling again until 399; in band (5.1 N) everywhere else but 50 samples at 6 N
    # inside the resettling breath, which must not count.
    force = np.full(600, 5.1)
    force[200:300] = 0.0
    force[300:350] = 6.0
    cycle = np.zeros(600, dtype=bool)
    cycle[200:300] = True
    zeroed = np.zeros(600, dtype=bool)
    zeroed[250] = True
    trace = EpisodeTrace(force, 5.0, np.zeros(600), DT, PERIOD, in_cycle=cycle, zeroed=zeroed)
    m = episode_metrics(trace)
    assert m["within_band_pct"] == pytest.approx(100.0)  # settled: 100..199 and 400..599
    assert m["rmse_n"] == pytest.approx(0.1)
    assert (m["rezero_cycles"], m["cycle_time_s"]) == (1, pytest.approx(1.0))
    assert m["duty_cycle_pct"] == pytest.approx(100 * 500 / 600)
    # Without the cycle mask the same trace scores the cycle and the resettle as failures.
    plain = episode_metrics(EpisodeTrace(force, 5.0, np.zeros(600), DT, PERIOD))
    assert plain["within_band_pct"] == pytest.approx(100 * 350 / 500)
    assert (plain["rezero_cycles"], plain["duty_cycle_pct"]) == (0, 100.0)
    # The offset ceiling: a 0.01 N/s drift reaches the 0.5 N band at 50 s; a bias of 0.45 N leaves 0.05 N, i.e. 5 s
    # = 500 samples of drift: samples 100..199 are in (t ≤ 2 s), and after the zeroing at 250 the offset restarts.
    assert offset_ceiling_pct(trace, 0.45, 0.01) == pytest.approx(100.0)
    assert offset_ceiling_pct(EpisodeTrace(force, 5.0, np.zeros(600), DT, PERIOD, in_cycle=cycle), 0.48, 0.01) \
        == pytest.approx(100 * 100 / 300)
