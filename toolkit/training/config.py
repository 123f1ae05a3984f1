"""Typed training configuration and its mapping onto rsl-rl 5.5's OnPolicyRunner dict config.

The shipped `configs/default.yaml` spells these defaults out (a test keeps them equal); a user file may list only the
fields it changes. Defaults fit a fresh 2-core CPU machine: 64 worlds × 32 steps ≈ 0.2 s per PPO iteration.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, PositiveInt, ValidationError, field_validator, model_validator

from auscult.config_io import load_yaml_model, validation_problems
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.randomization import ParamRange, RandomizationConfig, load_randomization

DEFAULT_CONFIG_PATH = Path(__file__).resolve().parent / "configs" / "default.yaml"

MODEL_CLASS = "auscult.training.model:NormEpsMLPModel"
"""rsl-rl resolves "module:Attr" class names; this one is rsl-rl's MLPModel with a configurable normaliser eps."""
Activation = Literal["elu", "selu", "relu", "crelu", "lrelu", "tanh", "sigmoid", "softplus", "gelu", "swish", "mish"]
"""The activations rsl-rl's `resolve_nn_activation` knows."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class PPOConfig(_Strict):
    """rsl-rl PPO hyper-parameters (its constructor arguments of the same names)."""

    learning_rate: float = Field(1e-3, gt=0, description="Adam step size; adapted by the KL schedule [-]")
    schedule: Literal["adaptive", "fixed"] = Field("adaptive", description="adapt the step size to desired_kl")
    desired_kl: float = Field(0.01, gt=0, description="target KL between successive policies [nats]")
    num_learning_epochs: int = Field(5, ge=1, description="passes over each rollout [-]")
    num_mini_batches: int = Field(4, ge=1, description="mini-batches per pass [-]")
    clip_param: float = Field(0.2, gt=0, description="PPO ratio clip [-]")
    gamma: float = Field(0.995, gt=0, le=1, description="discount per 2 ms control step (horizon ~0.4 s) [-]")
    lam: float = Field(0.98, ge=0, le=1, description="GAE λ; high so credit reaches past the ~35 ms delay [-]")
    value_loss_coef: float = Field(1.0, ge=0, description="weight of the value loss [-]")
    entropy_coef: float = Field(0.0, ge=0, description="entropy bonus; 0 because Δz noise integrates into position")
    max_grad_norm: float = Field(1.0, gt=0, description="gradient-norm clip [-]")
    use_clipped_value_loss: bool = Field(True, description="clip the value update like the policy ratio")


class NetworkConfig(_Strict):
    """An MLP (rsl-rl's `MLPModel` with a configurable normaliser epsilon, `NormEpsMLPModel`)."""

    hidden_dims: tuple[PositiveInt, ...] = Field((128, 128), min_length=1, description="hidden layer widths [-]")
    activation: Activation = "elu"
    obs_normalization: bool = Field(True, description="running mean/std normalisation of the inputs")
    obs_normalization_eps: float = Field(1e-6, gt=0, description="added to the running std; rsl-rl's 0.01 would "
                                         "flatten the metre-valued terms (auscult.training.model) [obs unit]")


class ActorConfig(NetworkConfig):
    """The policy network; its Gaussian starts narrow because exploration noise in Δz integrates into position."""

    hidden_dims: tuple[PositiveInt, ...] = Field((64, 64), min_length=1, description="hidden layer widths [-]; 64 x 64 "
                                         "scored as 128 x 128 did within ~2 points, in a third of the bundle")

    init_noise_std: float = Field(0.2, gt=0, description="initial action std, in units of the Δz bound [-]")
    min_noise_std: float = Field(0.05, gt=0, description="floor of the action std, in units of the Δz bound: "
                                 "without it the std collapsed (0.2 → 0.001 in 400 iterations), the adaptive "
                                 "learning rate followed it to zero and learning stopped [-]")
    output_init_gain: float = Field(0.01, ge=0, le=1, description="scale of the initial last-layer weights of the "
                                    "action mean, so the untrained policy commands ~0 instead of a drift; 0 "
                                    "starts a residual policy exactly at its base [-]")
    output_decay: float = Field(0.0, ge=0, description="decoupled weight decay of the action mean's last layer "
                                "toward zero, per unit of learning rate (auscult.training.anchor); a residual "
                                "policy's zero is its base controller, so the correction must keep earning its "
                                "size. Only with env.residual [-]")


def _known_parameters(ranges: dict[str, ParamRange]) -> dict[str, ParamRange]:
    unknown = sorted(set(ranges) - set(RandomizationConfig.model_fields))
    if unknown:
        raise ValueError(f"unknown parameter(s) {', '.join(unknown)}")
    return ranges


class CurriculumStage(_Strict):
    """Iterations trained on an easier randomisation before the run's own `randomize`."""

    randomize: str = Field(min_length=1, description="randomisation preset name or YAML path")
    iterations: int = Field(ge=1, description="PPO iterations of this stage [-]")
    ranges: dict[str, ParamRange] = Field({}, description="parameter ranges replacing the preset's in this stage, "
                                          "by preset field name, in the parameter's unit (a number pins), e.g. "
                                          "`command_latency_s: {min: 0.02, max: 0.06}`")

    _known_ranges = field_validator("ranges")(_known_parameters)

    @property
    def label(self) -> str:
        """The stage's name in the progress bar, the run's files and a bundle's manifest."""
        return f"{self.randomize} with {', '.join(self.ranges)}" if self.ranges else self.randomize

    def randomization(self) -> RandomizationConfig:
        """The stage's values: the preset or file, with `ranges` replaced (ConfigError if either is unusable)."""
        return load_randomization(self.randomize).with_ranges(self.ranges, f"curriculum stage {self.label}")


class TrainConfig(_Strict):
    """Everything one training run needs besides the randomisation values (which `randomize` names)."""

    randomize: str = Field("paper_robot", min_length=1, description="randomisation preset name or YAML path of "
                           "the last stage")
    ranges: dict[str, ParamRange] = Field({}, description="parameter ranges replacing `randomize`'s in the last "
                                          "stage, as a curriculum stage's `ranges` (in each parameter's unit)")
    num_envs: int = Field(64, ge=1, description="parallel MuJoCo worlds (per GPU process under torchrun) [-]")
    num_steps_per_env: int = Field(32, ge=1, description="control steps per world per PPO iteration [-]")
    max_iterations: int = Field(1800, ge=1, description="PPO iterations of the run (a resume runs up to this) [-]")
    save_interval: int = Field(50, ge=1, description="iterations between checkpoints [-]")
    average_checkpoints: int = Field(1, ge=1, description="the bundle's actor network is the mean of the weights of "
                                     "the last checkpoint and the latest ones before it on the save_interval "
                                     "grid, this many in all (stochastic weight averaging, "
                                     "auscult.training.averaging); 1: the last alone [-]")
    seed: int = Field(0, ge=0, description="seed of the worlds and of the network initialisation [-]")
    device: str = Field("cpu", pattern=r"^(cpu|cuda(:\d+)?)$", description="torch device for the networks")
    torch_threads: int = Field(1, ge=1, description="CPU threads for torch; 1 leaves the cores to the MuJoCo worlds "
                               "(with 2 on 2 busy cores a PPO update took 8.5 s instead of 0.15 s) [-]")
    curriculum: tuple[CurriculumStage, ...] = Field((CurriculumStage(randomize="paper_forces", iterations=1400),),
                                                    description="stages trained in order before `randomize`, "
                                                    "which gets the remaining iterations (a run shorter than the "
                                                    "stages ends inside one)")
    actor_frozen_iterations: int = Field(0, ge=0, description=(
        "first iterations of the run in which PPO trains only the critic, so a residual policy's near-zero "
        "correction is not moved by advantages from an untrained critic [-]"))
    actor: ActorConfig = ActorConfig()
    critic: NetworkConfig = NetworkConfig()
    ppo: PPOConfig = PPOConfig()
    env: EnvConfig = EnvConfig()

    _known_ranges = field_validator("ranges")(_known_parameters)

    @model_validator(mode="after")
    def _consistent(self) -> TrainConfig:
        if self.actor.min_noise_std > self.actor.init_noise_std:
            raise ValueError("actor.min_noise_std must not exceed actor.init_noise_std")
        if self.actor.output_decay > 0 and self.env.residual is None:
            raise ValueError("actor.output_decay anchors a residual policy to its base: set env.residual or use 0")
        return self

    def retargeted(self, randomize: str) -> TrainConfig:
        """This config training `randomize` instead: a curriculum leads to the config's own `randomize`, so it is
        dropped when that changes."""
        if randomize == self.randomize:
            return self
        return self.with_overrides(randomize=randomize, curriculum=[], ranges={})

    @property
    def label(self) -> str:
        """The last stage's name, as a curriculum stage's `label`."""
        return f"{self.randomize} with {', '.join(self.ranges)}" if self.ranges else self.randomize

    def randomization(self) -> RandomizationConfig:
        """The last stage's values: `randomize` with `ranges` replaced (ConfigError if either is unusable)."""
        return load_randomization(self.randomize).with_ranges(self.ranges, "the run's ranges")

    def with_overrides(self, source: str = "command line", **values: Any) -> TrainConfig:
        """A validated copy with top-level fields replaced (None means keep); problems raise ConfigError."""
        data = self.model_dump() | {k: v for k, v in values.items() if v is not None}
        try:
            return TrainConfig.model_validate(data)
        except ValidationError as exc:
            raise ConfigError(validation_problems(exc, source, TrainConfig)) from None


def load_train_config(path: str | Path | None = None) -> TrainConfig:
    """A TrainConfig from a YAML file, or the shipped defaults when `path` is None."""
    return load_yaml_model(DEFAULT_CONFIG_PATH if path is None else path, TrainConfig)


def runner_config(cfg: TrainConfig) -> dict[str, Any]:
    """rsl-rl 5.5 OnPolicyRunner `train_cfg`: actor on the `policy` group, privileged critic on `critic`.

    A fresh dict every call: the runner writes into it (`obs_groups`, `multi_gpu`).
    """
    return {
        "num_steps_per_env": cfg.num_steps_per_env,
        "save_interval": cfg.save_interval,
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "algorithm": {"class_name": "PPO", **cfg.ppo.model_dump()},
        "actor": {
            **_mlp(cfg.actor), "output_init_gain": cfg.actor.output_init_gain,
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": cfg.actor.init_noise_std,
                                 "std_range": (cfg.actor.min_noise_std, 1.0e6), "std_type": "scalar"},
        },
        "critic": {**_mlp(cfg.critic), "distribution_cfg": None},
        "logger": "tensorboard",
        "check_for_nan": True,
    }


def _mlp(net: NetworkConfig) -> dict[str, Any]:
    return {"class_name": MODEL_CLASS, "hidden_dims": list(net.hidden_dims), "activation": net.activation,
            "obs_normalization": net.obs_normalization, "obs_normalization_eps": net.obs_normalization_eps}
