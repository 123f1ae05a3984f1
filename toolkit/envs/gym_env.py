"""`auscult/UR5eAuscultation-v0`: one UR5e holding a stethoscope on a breathing chest, Gymnasium API.

## Task
Keep the true normal contact force at the desired force (5 N by default) while the chest rises and falls. The
episode starts at the approach's hand-over (tool at rest on the skin at the contact-detect force, random breathing
phase); the controller is in charge from then on.

## Action space
`Box(-action_bound_m, action_bound_m, (1,))`: Δz of the flange setpoint along base z, metres per 2 ms control step
(default bound 0.2 mm = 0.1 m/s). It passes the safety pipeline before reaching the arm: step clamp, workspace clamp,
Ruckig jerk-limited smoother, differential IK, the UR's ~35 ms servoj delay line, a stiff joint servo.

## Observation space
`Box(-inf, inf, (D,))`, float64, layout `auscult.observations.actor_terms` (printed by `auscult env-info`):
the paper's S = [Pz, V, Fx, Fy, Fz, Tx, Ty, Tz] first (SI units; Pz relative to the contact-onset height; wrench =
external force/torque on the tool in the tool frame, tool weight removed, Fz Kalman-filtered, pressing negative),
then desired force, filtered force rate, and histories of force error and commanded Δz (defaults 25 samples every
4 steps = 200 ms) so a policy can anticipate the breathing through the servo delay.

## Rewards
`reward.kind = auscult` (default): 0.5·[|e| ≤ 0.5 N] + exp(−(e/0.5)²) + 0.3·exp(−(e/3)²) − 0.02·|ΔF|, clipped at 0
per step so ending never pays, −10 when the episode terminates. `paper`: the paper's 20·[|e| ≤ 0.5] + 1 − |e| −
0.1·|ΔF| and −100. e is the true contact force error. Each term is in `info` as `reward_<term>`.

## Termination and truncation
Terminated when the safety supervisor (auscult.safety.supervisor, limits from `safety/configs/ur5e.yaml`) takes
over from the controller: a Δz that is not finite or exceeds the step limit, a target outside the workspace or
deeper than the allowed indentation (all judged before any clamp), the raw force at the hard limit, the filtered
force above the soft limit for too long, lost contact, a stale or lying sensor; or on a physics error. Truncated
after `episode_length_s` (default 12 s = 3 nominal breaths). A re-zero cycle (the limits' hold budget spent,
docs/safety.md §16) does not terminate: the supervisor lifts the head, zeroes the sensor and re-approaches while the
action is ignored and the reward is 0 (`in_cycle`), then hands over again (`handed_over`: a fresh history).

## Info
`contact_force_n` (true normal force at the skin), `deformation_m` (skin indentation), `desired_force_n`,
`force_error_n`, `filtered_force_n`, `supervisor_state`, `faults` (auscult.safety.fault.Fault bits),
`overridden`, `in_cycle`, `handed_over`, `physics_error` and `reward_<term>`.

## Arguments
`gym.make("auscult/UR5eAuscultation-v0", render_mode=None, randomize="none", robot="ur5e", config=None,
policy_bundle=None, **overrides)`:
`render_mode` None, `"rgb_array"` (`render()` returns the world as an H×W×3 uint8 frame, 480×640, from MuJoCo's
offscreen renderer; EGL where no display is set) or `"human"` (MuJoCo's passive viewer, updated on every step; needs
a display: without one, the first reset raises a one-line ConfigError, and `metadata["render_modes"]` lists
`rgb_array` only); `randomize` a preset (`ideal`, `none`, `paper`, `paper_forces`, `paper_robot`, `narrow`, `wide`) or a
YAML path; `config` an EnvConfig or YAML path; `policy_bundle` a policy bundle directory (e.g.
`auscult.DEFAULT_POLICY_DIR`) whose manifest fixes the observation layout (history lengths,
`observe_command_latency`) and control rate, so the observation is the one `auscult.load_policy(dir).act` takes
(a `config` that sets those fields otherwise, or a randomisation outside the policy's trained desired force or
latency, is refused); overrides pin randomised parameters by field name or alias (`stiffness=5000`, `period=3`,
`noise=0`).

## Rendering
`metadata["render_fps"]` = 25: one frame per 20 control steps (40 ms) is real time. Gymnasium's `RecordVideo` grabs a
frame on every 2 ms step and writes it at that rate, so its clips play 20× slower than real time (pass it `fps=500`
for real time); `auscult play --video out.mp4` records real time at 25 fps with the force drawn over the picture.

## Version history
v0: first release. Since then, within v0 (no change to dynamics, observations or rewards): `render_mode` and
`metadata["render_modes"]`/`render_fps` (before, rendering was not offered and `render_mode` was refused as an
unknown randomisation parameter), and `policy_bundle`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from auscult.config_io import load_yaml_model
from auscult.env_config import EnvConfig
from auscult.envs.overrides import resolve_randomization
from auscult.envs.render import RENDER_FPS, RENDER_MODES, WorldRenderer, WorldViewer, available_render_modes
from auscult.errors import ConfigError
from auscult.randomization import RandomizationConfig
from auscult.robots import load_robot
from auscult.sim.core import AuscultationCore
from auscult.controllers.bundle import load_bundle


def load_env_config(config: EnvConfig | str | Path | None) -> EnvConfig:
    """An EnvConfig from an instance, a YAML path, or None for the defaults."""
    if config is None:
        return EnvConfig()
    if isinstance(config, EnvConfig):
        return config
    return load_yaml_model(config, EnvConfig)


class UR5eAuscultationEnv(gym.Env):
    """Single-world Gymnasium adapter over `AuscultationCore` (see the module docstring for the contract)."""

    metadata = {"render_modes": available_render_modes(), "render_fps": RENDER_FPS}

    def __init__(self, render_mode: str | None = None, randomize: str | Path | RandomizationConfig = "none",
                 robot: str = "ur5e", config: EnvConfig | str | Path | None = None,
                 policy_bundle: str | Path | None = None, **overrides: float):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ConfigError(f"render_mode {render_mode!r}: expected None or one of {', '.join(RENDER_MODES)}")
        self.render_mode = render_mode
        self.env_config = load_env_config(config)
        self.randomization = resolve_randomization(randomize, **overrides)
        if policy_bundle is not None:
            self.env_config = _fit_to_policy(policy_bundle, self.env_config, self.randomization)
        self.core = AuscultationCore(load_robot(robot), self.randomization, self.env_config, num_worlds=1,
                                     num_threads=1)
        bound = self.env_config.action_bound_m
        self.action_space = gym.spaces.Box(-bound, bound, shape=(1,), dtype=np.float64)
        size = self.core.observations.size
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
        self._all = np.ones(1, dtype=bool)
        self._renderer: WorldRenderer | None = None
        self._viewer: WorldViewer | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.core.reset(self._all, seed=seed)
        if self.render_mode == "human":
            self.render()
        return self.core.actor_observation()[0], self._info_at_reset()

    def step(self, action):
        result = self.core.step(np.asarray(action, dtype=float).reshape(1))
        info = {k: v[0].item() for k, v in result.info.items()}
        if self.render_mode == "human":
            self.render()
        return (self.core.actor_observation()[0], float(result.reward[0]), bool(result.terminated[0]),
                bool(result.truncated[0]), info)

    def _info_at_reset(self) -> dict[str, float]:
        return {"contact_force_n": float(self.core.contact_force_n[0]),
                "deformation_m": float(self.core.deformation_m[0]),
                "desired_force_n": float(self.core.params["desired_force_n"][0])}

    def render(self) -> np.ndarray | None:
        """`rgb_array`: the world now, H×W×3 uint8; `human`: the viewer window shows it; no render_mode: None."""
        if self.render_mode == "rgb_array":
            if self._renderer is None:
                self._renderer = WorldRenderer(self.core)
            return self._renderer.render()
        if self.render_mode == "human":
            if self._viewer is None:
                self._viewer = WorldViewer(self.core)
            self._viewer.sync()
        return None

    def close(self) -> None:
        """Free the offscreen renderer's GL context and close the viewer window."""
        for drawer in (self._renderer, self._viewer):
            if drawer is not None:
                drawer.close()
        self._renderer = self._viewer = None
        super().close()


def _fit_to_policy(bundle_dir: str | Path, env_config: EnvConfig, randomization: RandomizationConfig) -> EnvConfig:
    """The env settings a bundle's policy runs in (its manifest's observation layout and control rate), after
    refusing a bundle or randomisation it cannot run on: the checks `auscult eval` makes."""
    bundle = load_bundle(bundle_dir)
    source = f"policy_bundle {bundle_dir}"
    env_config = env_config.fixed_by_policy(bundle.manifest.fixed_env(), source)
    bundle.require_observation_layout(source)
    if bundle.manifest.action.bound_m > env_config.action_bound_m:
        raise ConfigError(f"{source}: the policy's Δz bound {bundle.manifest.action.bound_m:g} m exceeds the env's "
                          f"action_bound_m {env_config.action_bound_m:g} m")
    desired, latency = randomization.desired_force_n, randomization.command_latency_s
    bundle.require_trained_desired_force(desired.min, desired.max, "the env's randomisation")
    for latency_s in (latency.min, latency.max):
        bundle.require_trained_command_latency(latency_s, "the env's randomisation")
    return env_config
