"""The Gymnasium env with a policy bundle and rendering: the README's snippet run as written, Gymnasium's own checks,
render modes, RecordVideo, and the refusals of a bundle or render mode the env cannot serve."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import auscult
from auscult.env_config import EnvConfig
from auscult.envs import ENV_ID
from auscult.envs.gym_env import UR5eAuscultationEnv
from auscult.errors import ConfigError
from auscult.evaluation.metrics import EpisodeTrace, episode_metrics
from auscult.randomization import load_randomization

README = Path(__file__).resolve().parents[1] / "README.md"
README_SNIPPET = README.read_text(encoding="utf-8").split("## The environment", 1)[1].split("```python\n", 1)[1].split(
    "```", 1)[0]
"""The README's policy-in-env snippet, read from the README itself so the two cannot drift apart."""


def test_the_readme_snippet_holds_the_force_on_the_paper_patient(monkeypatch):
    """The snippet verbatim (each step's info recorded on the side): ≥ 90 % of the settled steps, the evaluation's
    window from one breathing period after first contact, within ±0.5 N of the true contact force."""
    infos = []
    step = UR5eAuscultationEnv.step

    def recording_step(self, action):
        out = step(self, action)
        infos.append(out[4])
        return out

    monkeypatch.setattr(UR5eAuscultationEnv, "step", recording_step)
    scope: dict = {}
    exec(README_SNIPPET, scope)  # noqa: S102 — the documented snippet, exactly
    assert scope["truncated"] and not scope["terminated"]
    force = np.array([i["contact_force_n"] for i in infos])
    paper = load_randomization("paper").period_s
    trace = EpisodeTrace(force_n=force, desired_n=infos[0]["desired_force_n"], deformation_m=np.zeros(force.size),
                         dt_s=EnvConfig().control_dt_s, period_s=0.5 * (paper.min + paper.max))
    assert episode_metrics(trace)["within_band_pct"] >= 90.0


def test_the_policy_takes_the_env_observation_and_restarts_its_filter_with_each_episode():
    env = gym.make(ENV_ID, policy_bundle=auscult.DEFAULT_POLICY_DIR, randomize="paper")
    policy = auscult.load_policy()
    assert env.observation_space.shape == (policy.bundle.obs_size,)  # 61: the bundle observes the latency
    obs, _ = env.reset(seed=3)
    first = policy.act(obs)
    assert first.shape == (1,) and env.action_space.contains(first)
    for _ in range(50):
        obs, *_ = env.step(policy.act(obs))
    obs, _ = env.reset(seed=3)
    np.testing.assert_array_equal(policy.act(obs), first)  # no reset() call: the empty Δz history restarts it
    env.close()


def test_check_env_passes_with_and_without_a_policy_bundle():
    for kwargs in ({}, {"policy_bundle": auscult.DEFAULT_POLICY_DIR, "randomize": "paper",
                        "render_mode": "rgb_array"}):
        env = gym.make(ENV_ID, **kwargs)
        check_env(env.unwrapped)
        env.close()


def test_rgb_array_frames_show_the_world_without_changing_it():
    plain = gym.make(ENV_ID, render_mode=None, randomize="paper")
    seen = gym.make(ENV_ID, render_mode="rgb_array", randomize="paper")
    assert "rgb_array" in seen.metadata["render_modes"] and 25 <= seen.metadata["render_fps"] <= 50
    a, _ = plain.reset(seed=1)
    b, _ = seen.reset(seed=1)
    assert plain.render() is None
    frame = seen.render()
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8 and frame.std() > 10  # a picture, not a blank
    for _ in range(20):
        a, *_ = plain.step(np.full(1, 1e-5))
        b, *_ = seen.step(np.full(1, 1e-5))
        seen.render()
    np.testing.assert_array_equal(a, b)
    plain.close()
    seen.close()
    seen.close()  # closing twice is allowed


def test_record_video_writes_a_clip(tmp_path):
    pytest.importorskip("moviepy")
    env = gym.wrappers.RecordVideo(gym.make(ENV_ID, render_mode="rgb_array"), str(tmp_path), disable_logger=True,
                                   episode_trigger=lambda episode: True)
    env.reset(seed=0)
    for _ in range(30):
        env.step(np.zeros(1))
    env.close()
    clips = list(tmp_path.glob("*.mp4"))
    assert len(clips) == 1 and clips[0].stat().st_size > 1000


def test_render_modes_and_bundles_the_env_cannot_serve_are_one_line_errors(monkeypatch, tmp_path):
    with pytest.raises(ConfigError, match="render_mode 'ansi'"):
        UR5eAuscultationEnv(render_mode="ansi")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    env = UR5eAuscultationEnv(render_mode="human")
    with pytest.raises(ConfigError, match="no display"):
        env.reset(seed=0)
    env.close()
    with pytest.raises(ConfigError, match="manifest.json: missing"):
        UR5eAuscultationEnv(policy_bundle=tmp_path)
    with pytest.raises(ConfigError, match="history_len = 10 .the policy's is 25"):
        UR5eAuscultationEnv(policy_bundle=auscult.DEFAULT_POLICY_DIR, config=EnvConfig(history_len=10))
    with pytest.raises(ConfigError, match="desired force of 9 N"):
        UR5eAuscultationEnv(policy_bundle=auscult.DEFAULT_POLICY_DIR, desired_force=9.0)
