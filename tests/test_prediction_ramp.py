"""pi_feedforward's prediction ramp: at the hand-over the fit window holds one estimate copied, and the first real
samples read as a kink the quadratic extrapolates steeply. Ramping the extrapolation's lead in over
`prediction_ramp_s` lands the tool without the overshoot and bounce the step gives through a long dead time, and
changes nothing once the ramp has run."""

import dataclasses

import numpy as np
import torch

from auscult.controllers.context import ControllerContext
from auscult.controllers.pi_feedforward import PIFeedforwardConfig, PIFeedforwardController
from auscult.env_config import EnvConfig
from auscult.envs.vec_env import AuscultationVecEnv
from auscult.evaluation.baselines import baseline_factory
from auscult.evaluation.runner import run_scenarios
from auscult.evaluation.scenarios import load_grid

IDENTIFYING = {"latency_identification_s": 2.0, "stiffness_adaptation_s": 0.5}


def test_after_the_ramp_the_controller_is_the_unramped_one_and_during_it_is_not():
    """Fed the same observations (open loop, a breathing chest), the ramped and the unramped controller command
    the same Δz once the ramp has run, and a different one during it."""
    cfg = EnvConfig()
    env = AuscultationVecEnv(1, "narrow", cfg, seed=2)
    context = ControllerContext.for_env(cfg, np.array([0.035]), None)
    step = PIFeedforwardController(PIFeedforwardConfig(), dataclasses.replace(context))
    ramp_s = 0.2
    ramped = PIFeedforwardController(PIFeedforwardConfig(prediction_ramp_s=ramp_s), dataclasses.replace(context))
    steps = round(ramp_s / cfg.control_dt_s)
    differed = False
    for k in range(steps + 50):
        obs = env.core.actor_observation()
        a, b = step.act(obs), ramped.act(obs)
        if k > steps:
            np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
        else:
            differed |= not np.allclose(a, b, rtol=0, atol=1e-9)
        env.step(torch.zeros(1, 1))
    assert differed


def test_the_ramped_prediction_lands_without_the_bounce_of_the_step():
    """The `servo` grid's 60 ms, 90 %-dead-time arm, calibrated, held-out seed 4000: the identifying controller with
    the designed step presses to 13.3 N and swings down to 1.5 N after it (before the stiffness fit stopped
    believing a breath, to 0 N, off the skin); ramped over 1 s it peaks below 8 N and stays above 4 N."""
    (scenario,) = [s for s in load_grid("servo").scenarios if s.name == "latency=0.06 dead_time=0.9 · calibrated"]
    scenario = dataclasses.replace(scenario, cycles=1)
    factories = {"step": baseline_factory("pi_feedforward", PIFeedforwardConfig(**IDENTIFYING)),
                 "ramped": baseline_factory("pi_feedforward", PIFeedforwardConfig(**IDENTIFYING,
                                                                                  prediction_ramp_s=1.0))}
    (result,) = run_scenarios([scenario], seeds=(4000,), controllers=factories, env_config=EnvConfig(),
                              traces={scenario.name}, workers=1)
    landing = {}
    for name in factories:
        trace = result.traces[name]
        force, second = np.asarray(trace["force_n"]), round(1.0 / trace["dt_s"])
        first = int(np.argmax(force >= 4.5))  # the first time the force reaches the band's lower half
        landing[name] = (force.max(), force[first:first + second].min())  # peak, least force in the second after
    assert landing["step"][0] > 12.0 and landing["step"][1] < 2.0, landing
    assert landing["ramped"][0] < 8.0 and landing["ramped"][1] > 3.0, landing
