"""The controller a deployment runs, by name: the policy bundle (default) or a classical baseline.

Every choice is a `auscult.controllers.Controller` for one robot, fed the same actor observation as in training. The
policy's manifest fixes the control rate and the observation layout; the baselines run at any rate and take the
observation layout of `EnvConfig`'s history settings.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from auscult.controllers import Controller, PolicyController
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.robots import RobotDescription

CONTROLLER_NAMES = ("policy", "pi", "pi_feedforward")


@dataclass(frozen=True)
class DeployController:
    """A controller with what the runtime must know about it."""

    controller: Controller
    rate_hz: float | None
    """The rate it must run at (a policy's training rate), or None for any rate."""
    history_len: int
    history_stride: int
    action_bound_m: float
    label: str
    command_latency_s: float | None = None
    """The arm's latency, fed to a policy that observes it (None: not observed)."""
    pz_history_len: int = 0
    pz_history_stride: int = 50
    """The breath-long height history a policy observes (`EnvConfig.pz_history_len`; 0: none)."""


def load_controller(name: str, policy_dir: Path | None, robot: RobotDescription, rate_hz: float,
                    desired_force_n: float, baselines: Path | None = None) -> DeployController:
    """Build the named controller for one robot at `rate_hz` (the policy ignores it: its manifest decides); a policy
    must have been trained at the safety file's desired force. A classical controller runs its designed parameters,
    or those of `baselines` (a file as `auscult eval --baselines` takes)."""
    from auscult.controllers.context import ControllerContext

    mount = robot.tool.spring_mount
    latency_s = robot.control.command_latency_s
    # Behind a fitted mount the gains are scheduled on the spring in series, as in evaluation.
    mount_n_per_m = mount.stiffness_n_per_m if mount.fitted else None
    if name == "policy":
        if baselines is not None:
            raise ConfigError("--baselines: the policy takes no baseline parameters (a classical --controller does)")
        from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, load_bundle

        bundle_dir = policy_dir or DEFAULT_BUNDLE_DIR
        bundle = load_bundle(bundle_dir)
        m = bundle.manifest
        bundle.require_observation_layout(str(bundle_dir))
        bundle.require_trained_desired_force(desired_force_n, desired_force_n,
                                             f"the safety file (force.desired_n) for policy {bundle_dir}")
        bundle.require_trained_command_latency(
            latency_s, f"the robot description ({robot.name}: control.command_latency_s) for policy {bundle_dir}")
        bundle.require_trained_servo_member(robot.control, f"the robot description ({robot.name}) for policy "
                                                           f"{bundle_dir}")
        env = EnvConfig(**m.fixed_env(), action_bound_m=m.action.bound_m)
        controller = PolicyController(bundle, ControllerContext.for_env(env, [latency_s], mount_n_per_m))
        return DeployController(controller, m.control_rate_hz, m.history.history_len,
                                m.history.history_stride, m.action.bound_m, f"policy {bundle_dir}",
                                latency_s if m.observes_command_latency else None, m.history.pz_history_len,
                                m.history.pz_history_stride)
    if policy_dir is not None:
        raise ConfigError(f"--policy: only the 'policy' controller takes a bundle, not {name!r}")
    if name not in CONTROLLER_NAMES:
        raise ConfigError(f"--controller: unknown controller {name!r}; choose one of {', '.join(CONTROLLER_NAMES)}")
    from auscult.controllers.registry import BASELINES

    if baselines is None:
        config = BASELINES[name].config_cls()
    else:
        from auscult.evaluation.baselines import load_baselines, resolve_baselines

        baselines = resolve_baselines(baselines)  # a shipped file by name: the label names the file
        config = load_baselines(baselines)[name][0]
    env = EnvConfig(control_dt_s=1.0 / rate_hz)
    controller: Controller = BASELINES[name].build(config, ControllerContext.for_env(env, [latency_s], mount_n_per_m))
    label = name if baselines is None else f"{name} ({baselines})"
    return DeployController(controller, None, env.history_len, env.history_stride, env.action_bound_m, label)
