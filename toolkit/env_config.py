"""Typed configuration of the auscultation environment: timing, action bound, observation history, reward.

Defaults are the values the shipped policies train with (recipe N adds a residual base, the latency input and a
400 ms history: its config file); every field carries its unit. Randomised physics lives in auscult.randomization, and every limit that protects the patient (force limits, workspace, smoother limits, when an
episode must end) in the safety-limit file the env loads (auscult.safety.limits), not here.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from auscult.errors import ConfigError
from auscult.observations import ObservationTerm, actor_terms


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class RewardConfig(_Strict):
    """Per-step reward terms.

    `auscult` (default) keeps the paper's three terms — success bonus, force term, range penalty — but makes the
    per-step reward non-negative, so ending an episode can never pay: with the paper's values a step at |e| > 1 N
    is negative and the -100 termination costs only ~25 such steps, which teaches a struggling policy to leave.
    The force term is a fine plus a coarse bell (docs/architecture.md) so errors of several newtons still carry gradient.
    `paper` is the paper's reward exactly: 20·[|e| ≤ band] + 1 − |e| − 0.1·|F − F_last|, −100 on leaving the range.
    """

    kind: Literal["auscult", "paper"] = "auscult"
    success_band_n: float = Field(0.5, gt=0, description="success band half-width around the desired force [N]")
    success_bonus: float = Field(0.5, ge=0, description="auscult: bonus per step inside the band [-]")
    fine_scale_n: float = Field(0.5, gt=0, description="auscult: width of the fine force bell [N]")
    coarse_scale_n: float = Field(3.0, gt=0, description="auscult: width of the coarse force bell [N]")
    coarse_weight: float = Field(0.3, ge=0, description="auscult: weight of the coarse bell [-]")
    force_rate_weight_per_n: float = Field(0.02, ge=0, description="penalty per N of step-to-step force change [1/N]")
    termination_penalty: float = Field(10.0, ge=0, description="auscult: penalty when the supervisor takes over [-]")


class ResidualConfig(_Strict):
    """The classical controller a residual policy corrects: told each world's latency and the nominal stiffness, as
    in evaluation and deployment."""

    controller: Literal["pi_feedforward"] = Field(description="the base controller (auscult.controllers)")
    params: dict[str, float] = Field(default_factory=dict, description=(
        "its parameters that differ from the designed ones, each in the unit its config class documents"))
    authority: float = Field(1.0, gt=0, le=1, description=(
        "the correction's reach, as a fraction of the Δz bound (action_bound_m): one unit of network output; the "
        "sum with the base is clipped to the bound [-]"))
    leak_s: float = Field(0.0, ge=0, description=(
        "time constant over which the correction's summed displacement decays back to the base's [s]; 0: none, "
        "each correction's Δz stays in the arm's position (auscult.action_filter.CorrectionLeak)"))


class PipelineConfig(_Strict):
    """Pipeline settings that are not safety limits (those come from the safety-limit file)."""

    filter_measurement_noise_n: float = Field(0.3, gt=0, description="Kalman measurement noise std [N]")
    filter_force_rate_noise_n_per_s2: float = Field(3000.0, gt=0, description="Kalman process noise [N/s²]")


class EnvConfig(_Strict):
    """Everything about the environment except the randomised physics."""

    control_dt_s: float = Field(0.002, gt=0, description="control period (500 Hz, the UR e-Series rate) [s]")
    episode_length_s: float = Field(12.0, gt=0, description="truncation length (3 nominal breaths) [s]")
    action_bound_m: float = Field(0.0002, gt=0, description="max |Δz| per control step (0.1 m/s) [m]")
    action_filter_time_constant_s: float = Field(0.005, ge=0, description=(
        "first-order low-pass on the policy's clipped Δz, in training and in the bundle (0: off; "
        "auscult.action_filter) [s]"))
    residual: ResidualConfig | None = Field(None, description=(
        "the policy's Δz is a correction added to this classical controller's; None: the policy's Δz is the command"))
    safety_limits: str = Field("ur5e", description="shipped safety-limit name or a YAML path (auscult.safety)")
    history_len: int = Field(25, ge=0, description="number of past samples of force error and Δz observed [-]")
    history_stride: int = Field(4, ge=1, description="control steps between history samples [-]")
    pz_history_len: int = Field(0, ge=0, description=(
        "number of past samples of the flange height above the contact onset observed over the breath (0: none) [-]"))
    pz_history_stride: int = Field(50, ge=1, description="control steps between those samples [-]")
    observe_command_latency: bool = Field(False, description=(
        "append the arm's nominal command latency to the actor observation (auscult.observations.LATENCY_TERM)"))
    max_latency_s: float = Field(0.08, gt=0, description="longest command latency + jitter supported [s]")
    spring_mount: bool | None = Field(None, description="fit the spring mount; None uses the robot description")
    reward: RewardConfig = RewardConfig()
    pipeline: PipelineConfig = PipelineConfig()

    def fixed_by_policy(self, fixed: dict[str, float | bool], source: str) -> EnvConfig:
        """These settings with a policy's fixed fields (`BundleManifest.fixed_env`: history, control rate, inputs)
        taken over; a field `source` set explicitly to another value is refused, since the policy's observation
        layout and training fix it."""
        clashes = [f"{name} = {getattr(self, name):g} (the policy's is {value:g})" for name, value in fixed.items()
                   if name in self.model_fields_set and abs(getattr(self, name) - value) > 1e-12]
        if clashes:
            raise ConfigError(f"{source}: {', '.join(clashes)}: the policy bundle fixes its observation history and "
                              "control rate")
        return self.model_copy(update=fixed)

    @property
    def action_scale_m(self) -> float:
        """Δz of one unit of network output [m]: the bound, or a residual correction's share of it."""
        return self.action_bound_m * (self.residual.authority if self.residual is not None else 1.0)

    def actor_terms(self) -> tuple[ObservationTerm, ...]:
        """The actor observation layout these settings give (auscult.observations.actor_terms)."""
        return actor_terms(self.history_len, self.history_stride, self.control_dt_s, self.observe_command_latency,
                           self.pz_history_len, self.pz_history_stride)
