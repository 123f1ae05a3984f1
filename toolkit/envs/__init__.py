"""Gymnasium and rsl-rl environments; importing this registers `auscult/UR5eAuscultation-v0`."""

import gymnasium as gym

ENV_ID = "auscult/UR5eAuscultation-v0"

if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="auscult.envs.gym_env:UR5eAuscultationEnv")
