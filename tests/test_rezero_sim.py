"""The re-zero cycle in the simulated world (docs/safety.md §16): the core zeroes the modelled sensor when the
supervisor asks, the episode goes on through the cycle, and the controller takes over again afresh."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from supervisor_bench import limits_with

from auscult.env_config import EnvConfig
from auscult.envs.overrides import resolve_randomization
from auscult.faults.harness import IntegralForceController
from auscult.robots import load_robot
from auscult.safety.state import State
from auscult.sim.core import AuscultationCore

DRIFT_N_PER_S = 0.5
"""Reads low by 0.5 N more each second (a positive offset on Fz, where pressing is negative)."""


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One world, no randomisation, a drifting sensor, a 5 s hold budget (a 20 mm/s approach makes the re-approach
    2.25 s, so the limits allow it), 16.5 s under the integral force loop."""
    path = tmp_path_factory.mktemp("limits") / "limits.yaml"
    path.write_text(yaml.safe_dump(limits_with(drift__sensor_rate_n_per_s=1.0, drift__force_budget_n=5.0, drift__clearance_m=0.005,
                                               approach__speed_m_per_s=0.02)
                                   .model_dump()))
    core = AuscultationCore(load_robot("ur5e"), resolve_randomization("none", ft_drift_n_per_s=DRIFT_N_PER_S),
                            EnvConfig(safety_limits=str(path), episode_length_s=40.0), num_worlds=1, seed=3)
    everyone = np.ones(1, dtype=bool)
    core.reset(everyone)
    controller = IntegralForceController()
    rows = []
    for _ in range(round(16.5 / core.config.control_dt_s)):
        result = core.step(controller.act(core.actor_observation()))
        info = result.info
        if info["handed_over"][0]:
            controller.reset(everyone)
        rows.append((core.time_s, int(info["supervisor_state"][0]), bool(info["in_cycle"][0]),
                     bool(info["handed_over"][0]), bool(result.terminated[0]), float(result.reward[0]),
                     float(info["contact_force_n"][0]), float(core.filtered_force_n[0]),
                     int(core.supervisor_output.rezeros[0]), core.actor_observation()[0]))
    names = ("t", "state", "in_cycle", "handed", "terminated", "reward", "true_n", "sensed_n", "rezeros", "obs")
    return {name: np.array(column) for name, column in zip(names, zip(*rows))}


def test_the_episode_goes_on_through_two_cycles_and_earns_nothing_in_them(run) -> None:
    assert not run["terminated"].any()
    assert run["rezeros"][-1] == 2
    cycle = run["in_cycle"]
    assert np.all(run["reward"][cycle] == 0.0) and np.all(run["reward"][~cycle] != 0.0)
    starts = np.flatnonzero(np.diff(cycle.astype(int)) == 1) + 1
    # The first cycle starts when 5 s have passed since the reset, the second 5 s after the first zeroing.
    assert run["t"][starts[0]] == pytest.approx(5.0, abs=0.01)
    zeroed = np.flatnonzero(np.diff(run["rezeros"]) == 1) + 1
    assert run["t"][starts[1]] - run["t"][zeroed[0]] == pytest.approx(5.0, abs=0.01)
    assert run["handed"].sum() == 2 and np.all(run["state"][run["handed"]] == State.TRACK)


def test_the_zeroing_removes_the_drift_the_reading_had_gathered(run) -> None:
    zeroed = int(np.flatnonzero(np.diff(run["rezeros"]) == 1)[0]) + 1
    waiting = (run["state"] == State.REZERO_WAIT) & (np.arange(run["t"].size) < zeroed)
    # Off the chest before the zeroing the reading is minus the offset drifted since the reset (≈ 3 N at ~6 s).
    before = run["sensed_n"][waiting][-50:].mean()
    assert before == pytest.approx(-DRIFT_N_PER_S * run["t"][zeroed], abs=0.3)
    # After it, still off the chest, the reading is back near zero (and drifts on from there).
    after = run["sensed_n"][zeroed + 10:zeroed + 60].mean()
    assert abs(after) < 0.3


def test_the_controller_takes_over_again_at_contact_with_a_fresh_history(run) -> None:
    handed = np.flatnonzero(run["handed"])
    for k in handed:
        assert run["state"][k - 1] == State.APPROACH and run["in_cycle"][k - 1]
        # A fresh onset and history: the height above the onset starts near 0 (pz_m, the first term) and the force
        # error history (25 entries from the 11th column) holds the hand-over's error but for the newest entry.
        obs = run["obs"][k]
        assert abs(obs[0]) < 5e-4
        assert np.unique(obs[10:35]).size <= 2
    # Tracking again after the second hand-over: the true force is back near the target 1–2 s later.
    settled = slice(handed[-1] + 500, handed[-1] + 1000)
    assert np.abs(run["true_n"][settled] - 5.0).mean() < 2.0
