"""pi_feedforward's online latency identification: the fit finds a known round trip in synthetic setpoints and heights
(a pure delay, and dead time + first-order smoothing, whose ramp lag is their sum), says nothing without motion or a
full window, and in closed loop an arm told the nominal 35 ms that is really 20 ms mostly dead time (the `servo`
grid's worst uncalibrated cell for the designed controller) is identified and held."""

import dataclasses

import numpy as np
import pytest
from scipy import signal

from auscult.controllers.base import online_estimates
from auscult.controllers.context import residual_dz
from auscult.controllers.latency_fit import LatencyFit
from auscult.controllers.pi_feedforward import PIFeedforwardConfig
from auscult.env_config import EnvConfig
from auscult.evaluation.baselines import baseline_factory
from auscult.evaluation.runner import run_scenarios
from auscult.evaluation.scenarios import load_grid

DT_S = 0.002
OFFSET_S = 0.004


def _fit(window_s: float = 2.0) -> LatencyFit:
    return LatencyFit(1, DT_S, window_s, max_lag_s=0.1, offset_s=OFFSET_S, min_motion_m=0.001)


def _arm(setpoint_m: np.ndarray, dead_s: float, tau_s: float) -> np.ndarray:
    """The measured height: the setpoint after a dead time and a first-order lag, offset by a static error."""
    delayed = np.concatenate([np.full(round(dead_s / DT_S), setpoint_m[0]), setpoint_m])[:setpoint_m.size]
    if tau_s == 0:
        return delayed + 0.003
    alpha = -np.expm1(-DT_S / tau_s)
    return signal.lfilter([alpha], [1.0, alpha - 1.0], delayed - delayed[0]) + delayed[0] + 0.003


@pytest.mark.parametrize(("dead_s", "tau_s"), [(0.024, 0.0), (0.006, 0.018), (0.022, 0.002), (0.008, 0.05)])
def test_the_fit_finds_the_round_trip_of_a_breath_through_the_arm(dead_s, tau_s):
    """A ±1 cm 4 s breath with the PI's small noise-driven corrections on top: the identified latency is the dead
    time + the smoothing (the ramp lag) minus the offset, within 1 ms."""
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 3.0, DT_S)
    setpoint = 0.01 * np.sin(2 * np.pi * t / 4.0) + np.cumsum(rng.normal(0.0, 2e-6, t.size))
    measured = _arm(setpoint, dead_s, tau_s)
    fit = _fit()
    for z, m in zip(setpoint, measured):
        fit.push(np.array([z]), np.array([m]))
    assert fit.estimate_s()[0] == pytest.approx(dead_s + tau_s - OFFSET_S, abs=0.001)


def test_without_a_full_window_or_without_motion_it_says_nothing():
    fit = _fit()
    t = np.arange(0.0, 3.0, DT_S)
    breath = 0.01 * np.sin(2 * np.pi * t / 4.0)
    for z in breath[:fit.length - 1]:
        fit.push(np.array([z]), np.array([z]))
    assert np.isnan(fit.estimate_s()[0])  # one sample short of the window and its lags
    for z in breath[fit.length - 1:]:
        fit.push(np.array([z]), np.array([z]))
    assert np.isfinite(fit.estimate_s()[0])
    fit.reset(np.array([True]))
    assert np.isnan(fit.estimate_s()[0])
    still = _fit()
    for _ in range(still.length):
        still.push(np.array([1e-5]), np.array([2e-5]))  # held on a still chest: no motion to align
    assert np.isnan(still.estimate_s()[0])


def test_an_arm_told_35_ms_that_is_20_ms_of_mostly_dead_time_is_identified_and_held():
    """The designed controller predicts 15 ms too far ahead and holds < 90 % in band; identifying, it moves its
    latency to the arm's (within 3 ms, slew-limited) and holds ≥ 97 %."""
    grid = load_grid("servo")
    (scenario,) = [s for s in grid.scenarios if s.name == "latency=0.02 dead_time=0.9 · uncalibrated"]
    scenario = dataclasses.replace(scenario, cycles=2)
    built = []
    identifying = baseline_factory("pi_feedforward", PIFeedforwardConfig(latency_identification_s=2.0))
    factories = {"designed": baseline_factory("pi_feedforward", PIFeedforwardConfig()),
                 "identifying": lambda context: built.append(identifying(context)) or built[-1]}
    (result,) = run_scenarios([scenario], seeds=(4000,), controllers=factories, env_config=EnvConfig(), workers=1)
    designed, found = result.episodes["designed"][0], result.episodes["identifying"][0]
    assert designed["within_band_pct"] < 90.0
    assert found["within_band_pct"] >= 97.0, found
    (controller,) = built
    assert controller.context.latency_s[0] == pytest.approx(0.035)  # told the nominal latency ...
    # ... and found the arm's round trip (the simulator's flange reading has no delay of its own), less the offset
    assert controller.latency_s[0] == pytest.approx(0.020 - controller.config.identification_offset_s, abs=0.003)
    # what a deployment reports of it: the same figures, by name and unit
    assert online_estimates(controller) == {"latency_told_s": pytest.approx(0.035),
                                            "latency_used_s": pytest.approx(controller.latency_s[0])}
    assert online_estimates(factories["designed"](controller.context)) == {}  # a controller that identifies nothing


class _Residual:
    """A residual policy stand-in: the identifying base plus a correction the base never commanded (a 0.6 mm,
    1.3 Hz sine), summed by `residual_dz` as the env and the bundle sum them."""

    name = "residual"

    def __init__(self, base, dt_s: float, bound_m: float):
        self.base, self.dt_s, self.bound_m, self.t_s = base, dt_s, bound_m, 0.0

    def reset(self, mask: np.ndarray) -> None:
        self.base.reset(mask)
        self.t_s = 0.0

    def act(self, obs: np.ndarray) -> np.ndarray:
        self.t_s += self.dt_s
        omega = 2 * np.pi * 1.3
        correction = np.full(len(obs), 0.0006 * omega * self.dt_s * np.cos(omega * self.t_s))
        return residual_dz(self.base, obs, correction, self.bound_m)


def test_under_a_residual_the_fit_aligns_what_the_arm_was_sent():
    """A residual's correction moves the arm too: the base's latency fit is told the sum (`observe_sent`), so it
    still finds the arm's latency (16.1 ms, the 20 ms less the offset); aligned with the base's own setpoints the
    correction reads as latency (20-36 ms estimates, 24.5 ms at the end)."""
    grid = load_grid("servo")
    (scenario,) = [s for s in grid.scenarios if s.name == "latency=0.02 dead_time=0.9 · uncalibrated"]
    scenario = dataclasses.replace(scenario, cycles=2)
    built = {}

    def residual(told: bool):
        def build(context):
            base = baseline_factory("pi_feedforward", PIFeedforwardConfig(latency_identification_s=2.0))(context)
            if not told:
                base.observe_sent = lambda dz: None  # the base left to align its own setpoints
            built[told] = base
            return _Residual(base, context.control_dt_s, context.action_bound_m)
        return build

    run_scenarios([scenario], seeds=(4000,), controllers={"told": residual(True), "untold": residual(False)},
                  env_config=EnvConfig(), workers=1)
    expected_s = 0.020 - built[True].config.identification_offset_s
    assert built[True].latency_s[0] == pytest.approx(expected_s, abs=0.003)
    assert abs(built[False].latency_s[0] - expected_s) > 0.003, built[False].latency_s
