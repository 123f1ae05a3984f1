"""The Gymnasium env contract, reproducibility, and the batched rsl-rl env against it."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

import auscult  # noqa: F401  (registers the env id)
from auscult.envs import ENV_ID
from auscult.envs.vec_env import AuscultationVecEnv
from auscult.errors import ConfigError
from auscult.observations import actor_terms
from auscult.safety.fault import Fault
from auscult.safety.state import State

STEPS = 150


def rollout_gym(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    forces = []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(np.array([a]))
        out.append(obs)
        forces.append(info["contact_force_n"])
        if terminated or truncated:
            break
    return np.array(out), np.array(forces)


def test_env_passes_gymnasium_checker_without_warnings_that_matter():
    env = gym.make(ENV_ID, randomize="paper")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    # Unbounded observations are normal for physical quantities (Gymnasium's own MuJoCo envs declare ±inf).
    relevant = [w for w in caught if "infinity" not in str(w.message)]
    assert relevant == []


def test_observation_starts_with_the_papers_state_and_is_relative():
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=3)
    names = [t.name for t in actor_terms(25, 4)]
    assert names[:6] == ["pz_m", "vz_m_per_s", "force_xy_n", "force_z_n", "torque_n_m", "desired_force_n"]
    assert obs.shape == env.observation_space.shape
    assert obs[0] == 0.0  # Pz is measured from the contact-onset height, never absolute
    assert obs[4] < 0  # pressing: Fz of the external force on the tool is negative
    assert obs[8] == 5.0  # desired force of the nominal scenario
    assert info["contact_force_n"] == pytest.approx(1.0)  # hand-over at the contact-detect force


def test_seeded_runs_are_reproducible_and_seeds_differ():
    env = gym.make(ENV_ID, randomize="wide")
    actions = np.random.default_rng(0).normal(0, 5e-5, STEPS)
    a, fa = rollout_gym(env, actions, seed=7)
    b, fb = rollout_gym(env, actions, seed=7)
    c, _ = rollout_gym(env, actions, seed=8)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(fa, fb)
    assert not np.array_equal(a[: len(c)], c[: len(a)])


def test_gym_env_and_batched_env_produce_identical_trajectories():
    """World 0 of a 3-world VecEnv and the Gymnasium env, same seed and actions: the same numbers."""
    actions = np.random.default_rng(1).normal(0, 5e-5, STEPS)
    env = gym.make(ENV_ID, randomize="wide")
    gym_obs, gym_forces = rollout_gym(env, actions, seed=11)
    vec = AuscultationVecEnv(3, randomize="wide", seed=11, num_threads=2)
    vec_obs = [vec.core.actor_observation()[0]]
    vec_forces = []
    for a in actions[: len(gym_forces)]:
        result = vec.core.step(np.array([a, 0.0, -a]))
        vec_obs.append(vec.core.actor_observation()[0])
        vec_forces.append(result.info["contact_force_n"][0])
    np.testing.assert_array_equal(np.array(vec_obs), gym_obs)
    np.testing.assert_array_equal(np.array(vec_forces), gym_forces)


def test_overrides_pin_parameters_and_typos_are_refused():
    env = gym.make(ENV_ID, randomize="wide", stiffness=5000.0, period=3.0, noise=0.0)
    env.reset(seed=0)
    params = env.unwrapped.core.params
    assert params["stiffness_n_per_m"][0] == 5000.0
    assert params["period_s"][0] == 3.0
    assert params["ft_force_noise_n"][0] == 0.0
    with pytest.raises(ConfigError, match="stifness"):
        gym.make(ENV_ID, stifness=5000.0)


def test_per_term_rewards_and_ground_truth_in_info():
    env = gym.make(ENV_ID, amplitude=0.0)  # a still chest, so force and indentation settle
    env.reset(seed=0)
    for _ in range(50):
        _, reward, _, _, info = env.step(np.array([-2e-5]))
    for key in ("contact_force_n", "deformation_m", "reward_success", "reward_force", "reward_smoothness"):
        assert key in info
    assert reward >= 0  # the default reward is non-negative per step: ending never pays
    assert info["deformation_m"] == pytest.approx(info["contact_force_n"] / 3800.0, rel=0.05)


def test_supervisor_override_ends_the_episode_and_is_judged_before_any_clamp():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    _, _, terminated, _, info = env.step(np.array([np.nan]))
    assert terminated and info["overridden"]
    assert info["faults"] & Fault.CONTROLLER_INVALID
    env.reset(seed=0)
    _, _, terminated, _, info = env.step(np.array([3e-4]))  # beyond the 0.2 mm step limit: refused, not clamped
    assert terminated and info["faults"] & Fault.CONTROLLER_RANGE
    env.reset(seed=0)
    for _ in range(600):  # keep lifting at the bound: contact is lost, the supervisor takes over
        _, _, terminated, truncated, info = env.step(np.array([2e-4]))
        if terminated:
            break
    assert terminated and info["faults"] & (Fault.LOST_CONTACT | Fault.WORKSPACE)
    assert info["supervisor_state"] == State.RETRACT


def test_vec_env_follows_the_rsl_rl_contract():
    vec = AuscultationVecEnv(4, randomize="narrow", seed=0, num_threads=1)
    obs = vec.get_observations()
    assert set(obs.keys()) == {"policy", "critic"}
    assert obs["policy"].shape == (4, vec.core.observations.size)
    assert obs["critic"].shape[1] > obs["policy"].shape[1]
    vec.episode_length_buf = torch.full((4,), vec.max_episode_length - 2)
    for _ in range(2):
        obs, rew, dones, extras = vec.step(torch.zeros(4, 1))
    assert rew.shape == (4,) and dones.shape == (4,)
    assert dones.all() and extras["time_outs"].all()  # truncated at max_episode_length, flagged as time-outs
    assert torch.all(vec.episode_length_buf == 0)  # and reset by the env itself
    assert {"force/abs_error_n", "force/within_band"} <= set(extras["log"])


def test_an_observed_command_latency_is_each_worlds_drawn_latency_without_its_jitter():
    from auscult.env_config import EnvConfig

    vec = AuscultationVecEnv(6, randomize="wide", config=EnvConfig(observe_command_latency=True), seed=5,
                             num_threads=1)
    plain = AuscultationVecEnv(6, randomize="wide", seed=5, num_threads=1)
    obs, base = vec.get_observations()["policy"].numpy(), plain.get_observations()["policy"].numpy()
    assert obs.shape[1] == base.shape[1] + 1 == vec.core.observations.size
    latency = vec.core.params["command_latency_s"]
    assert np.ptp(latency) > 0.01 and np.all((latency >= 0.02) & (latency <= 0.06))  # wide: 20-60 ms
    np.testing.assert_allclose(obs[:, -1], latency, rtol=1e-6)
    np.testing.assert_array_equal(obs[:, :-1], base)  # the same worlds: the term only appends
    for _ in range(3):
        obs = vec.step(torch.zeros(6, 1))[0]["policy"].numpy()
        np.testing.assert_allclose(obs[:, -1], latency, rtol=1e-6)


def test_the_height_history_holds_the_flanges_past_heights_above_the_onset_newest_first():
    """Every `stride` steps back, Pz as the actor's own Pz term read it then: the breath's rhythm, not a copy."""
    from auscult.env_config import EnvConfig

    stride, length = 3, 4
    vec = AuscultationVecEnv(2, randomize="paper", config=EnvConfig(pz_history_len=length, pz_history_stride=stride),
                             seed=2, num_threads=1)
    names = [t.name for t in vec.core.config.actor_terms()]
    start = sum(t.size for t in vec.core.config.actor_terms()[:names.index("pz_history_m")])
    first = vec.get_observations()["policy"].numpy()
    assert first.shape[1] == vec.core.observations.size == start + length
    np.testing.assert_array_equal(first[:, start:], 0.0)  # at the onset height, as the episode starts
    pz = [first[:, 0]]
    for k in range(12):
        obs = vec.step(torch.full((2, 1), 0.3 if k < 6 else -0.3))[0]["policy"].numpy()
        pz.append(obs[:, 0])
    np.testing.assert_allclose(obs[:, start:], np.stack([pz[-1 - i * stride] for i in range(length)], axis=1),
                               rtol=0, atol=1e-12)
    assert np.ptp(obs[:, start:]) > 1e-5  # the arm moved: the samples differ
