"""The policy bundle: what a deployment needs from a training run, runnable with onnxruntime alone.

A bundle directory holds `policy.onnx` (one file; input "obs" [1, D], output "actions" [1, 1] in units of the Δz
bound, the observation normaliser folded in) and `manifest.json` (`BundleManifest`: observation layout with units,
action scale and filter, control rate, history settings, the randomisation trained on and the training record). Loading imports
no torch, so the ROS 2 runtime and evaluation machines need onnxruntime and numpy only. The reader lives beside the
controllers that run it; training writes bundles (`auscult.training.export`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import onnxruntime as ort
from auscult.config_io import read_json, validation_problems
from auscult.controllers.context import bounded_dz
from auscult.env_config import EnvConfig, ResidualConfig
from auscult.errors import ConfigError
from auscult.observations import LATENCY_TERM
from auscult.randomization import RandomizationConfig
from auscult.randomization.params import SERVO_MEMBER_FIELDS
from auscult.robots.description import ControlDescription
from onnxruntime.capi.onnxruntime_pybind11_state import (
    Fail,
    InvalidArgument,
    InvalidProtobuf,
    NoSuchFile,
)
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

MANIFEST_VERSION = 3
"""Bumped whenever a reader of an older manifest would misread a newer one (3: `action.residual_on`)."""
READABLE_MANIFEST_VERSIONS = (2, 3)
"""Versions this reader reads: a version 2 manifest is a version 3 one without a residual base."""
POLICY_FILE = "policy.onnx"
MANIFEST_FILE = "manifest.json"
DEFAULT_BUNDLE_DIR = Path(__file__).resolve().parent.parent / "policies" / "default"
"""The shipped default policy (trained `wide`; its command and metrics are in its manifest)."""
ONNX_OPSET = 18
ONNX_INPUT = "obs"
ONNX_OUTPUT = "actions"
SIMULATED_SERVOJ = (2000.0, 0.03)
"""servoj (gain, lookahead_time [s]) every simulated member stands for: the driver defaults with which the UR's
≈ 35 ms was measured (robots/ur5e/ur5e.yaml). The randomisation does not model the settings, so another gain or
lookahead lies outside every trained family until someone measures its member."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class ObservationEntry(_Strict):
    """One contiguous block of the observation vector, in index order."""

    name: str
    size: int = Field(ge=0)
    unit: str
    description: str


class Normalization(_Strict):
    """The running observation statistics, already applied inside policy.onnx (recorded for inspection only)."""

    folded_into_onnx: bool
    mean: list[float] | None = None
    std: list[float] | None = None
    eps: float | None = None


class ActionSpec(_Strict):
    """Network output → command: Δz [m] = low-pass(clip(clip(actions, ±1) × scale_m_per_unit, ±bound_m)), per
    control step (scale_m_per_unit is bound_m, or a residual's share of it);
    the low-pass is `auscult.action_filter.ActionFilter` with filter_time_constant_s (0: none). With `residual_on`
    the network's Δz is a correction: Δz = clip(base Δz + low-pass(…), ±bound_m), the base the named classical
    controller with the parameters given, told the same robot facts as in evaluation and deployment."""

    name: str = "dz_m"
    scale_m_per_unit: float = Field(gt=0)
    bound_m: float = Field(gt=0)
    filter_time_constant_s: float = Field(ge=0)
    residual_on: ResidualConfig | None = None
    description: str = "Δz of the flange setpoint along base z for one control step"


class HistorySpec(_Strict):
    """How the force-error and Δz histories in the observation are sampled."""

    history_len: int = Field(ge=0)
    history_stride: int = Field(ge=1)
    span_s: float = Field(ge=0)
    pz_history_len: int = Field(0, ge=0)
    pz_history_stride: int = Field(50, ge=1)


class DesiredForceSpec(_Strict):
    """The desired force is an observation input, and the error history is measured against it."""

    observation_term: str = "desired_force_n"
    training_range_n: tuple[float, float]
    description: str = ("set desired_force_n in the observation; force_error_history_n is filtered force minus it; "
                        "values outside training_range_n were never trained on")


class TrainingRecord(_Strict):
    """Where the policy came from and how it scored at the end of training."""

    command: str
    seed: int
    iterations: int = Field(ge=0)
    code_version: str
    metrics: dict[str, float]
    exported_from: str | None = None
    """For a bundle exported from a chosen checkpoint (`auscult export`): that checkpoint and the export command."""
    averaged_iterations: list[int] | None = None
    """The checkpoints whose actor weights the network is the mean of (`average_checkpoints`), oldest first; None:
    the last checkpoint's own weights."""
    warm_started_from: str | None = None
    """For a run whose networks started from another run's checkpoint (`--init-from`): that checkpoint and the
    source run's first command, so the chain can be reproduced."""


class RandomizationRecord(_Strict):
    """The randomisation trained on: the name it was given and every value."""

    preset: str
    values: dict[str, Any]


class BundleManifest(_Strict):
    """manifest.json of a policy bundle."""

    manifest_version: int
    observation: list[ObservationEntry]
    obs_size: int = Field(ge=1)
    normalization: Normalization
    action: ActionSpec
    control_rate_hz: float = Field(gt=0)
    history: HistorySpec
    desired_force: DesiredForceSpec
    randomization: RandomizationRecord
    training: TrainingRecord

    @property
    def observes_command_latency(self) -> bool:
        """Whether the policy takes the arm's nominal command latency as an input (LATENCY_TERM)."""
        return any(term.name == LATENCY_TERM.name for term in self.observation)

    def fixed_env(self) -> dict[str, Any]:
        """The EnvConfig fields the policy's observation layout and training fix: history, control period, inputs.
        Every env that runs the policy (evaluation, scoring) takes these."""
        return {"history_len": self.history.history_len, "history_stride": self.history.history_stride,
                "pz_history_len": self.history.pz_history_len, "pz_history_stride": self.history.pz_history_stride,
                "control_dt_s": 1.0 / self.control_rate_hz, "observe_command_latency": self.observes_command_latency}

    @model_validator(mode="after")
    def _layout_matches_size(self) -> BundleManifest:
        total = sum(term.size for term in self.observation)
        if total != self.obs_size:
            raise ValueError(f"obs_size {self.obs_size} but the observation layout adds up to {total}")
        return self


@dataclass(frozen=True)
class _Binding:
    """Input and output buffers of one batch size, bound to the session once."""

    io: ort.IOBinding
    obs: np.ndarray
    actions: np.ndarray


MAX_BOUND_BATCH_SIZES = 8
"""Batch sizes whose buffers a bundle keeps bound (a run uses one or two; more start the set afresh)."""


@dataclass(frozen=True)
class PolicyBundle:
    """A loaded bundle: the manifest and an onnxruntime session on one CPU thread (deterministic, no spin)."""

    manifest: BundleManifest
    session: ort.InferenceSession
    _bindings: dict[int, _Binding] = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def obs_size(self) -> int:
        return self.manifest.obs_size

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """Raw network output (the policy mean, units of the Δz bound): (D,) → (), (B, D) → (B,).

        The session runs on buffers bound once per batch size: inside the 2 ms deploy cycle a plain `session.run`
        (which builds its input and output values every call) cost ~15-20 µs more per call (`auscult bench loop`).
        """
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim not in (1, 2) or obs.shape[-1] != self.obs_size:
            raise ValueError(f"observation shape {obs.shape}: this bundle takes ({self.obs_size},) or "
                             f"(B, {self.obs_size})")
        rows = obs.reshape(-1, self.obs_size)
        binding = self._binding(rows.shape[0])
        np.copyto(binding.obs, rows)
        self.session.run_with_iobinding(binding.io)
        out = binding.actions[:, 0].copy()
        return out[0] if obs.ndim == 1 else out

    def _binding(self, batch: int) -> _Binding:
        binding = self._bindings.get(batch)
        if binding is None:
            if len(self._bindings) >= MAX_BOUND_BATCH_SIZES:
                self._bindings.clear()
            obs, actions = np.zeros((batch, self.obs_size), np.float32), np.zeros((batch, 1), np.float32)
            io = self.session.io_binding()
            io.bind_ortvalue_input(ONNX_INPUT, ort.OrtValue.ortvalue_from_numpy(obs))
            io.bind_ortvalue_output(ONNX_OUTPUT, ort.OrtValue.ortvalue_from_numpy(actions))
            binding = self._bindings[batch] = _Binding(io, obs, actions)
        return binding

    def require_observation_layout(self, source: str) -> None:
        """Refuse a bundle whose observation blocks (names, sizes, order) are not the ones this auscult builds for its
        history settings: inputs in another order would be fed to the wrong weights."""
        m = self.manifest
        expected = [(t.name, t.size) for t in EnvConfig(**m.fixed_env()).actor_terms()]
        if [(t.name, t.size) for t in m.observation] != expected:
            raise ConfigError(f"{source}: the bundle's observation layout is not the one this auscult builds "
                              f"({expected}); re-export it with this auscult")

    def require_trained_desired_force(self, low_n: float, high_n: float, asked_by: str) -> None:
        """Refuse a desired force outside the training range: the normaliser scales the term by its training spread,
        so an untrained value is extrapolated wildly (a 5 N-only policy asked for 6.3 N hit the hard force limit in
        0.1 s)."""
        _require_inside(self.manifest.desired_force.training_range_n, low_n, high_n, 1.0, "N",
                        f"{asked_by} asks a desired force of", "a desired force")

    def require_trained_command_latency(self, latency_s: float, asked_by: str) -> None:
        """Refuse an arm whose latency the policy never trained on, for the desired force's reason; a policy that
        does not observe the latency is not asked."""
        if self.manifest.observes_command_latency:
            r = self.manifest.randomization.values["command_latency_s"]
            _require_inside((r["min"], r["max"]), latency_s, latency_s, 1e3, "ms",
                            f"{asked_by} gives a command latency of", "an arm's latency")

    def require_trained_servo_member(self, control: ControlDescription, asked_by: str) -> None:
        """Refuse an arm whose servo member (the latency's split, the smoothing's form and damping) or servoj settings
        lie outside the family the policy trained on: the measured figures say the member decides whether the
        policy holds the band (docs/evaluation.md, the `servo` grid). A bundle from before the family trained on
        its nominal member only."""
        values = self.manifest.randomization.values
        trained = {name: values.get(name, {"min": spec.nominal, "max": spec.nominal})
                   for name, spec in RandomizationConfig.specs().items() if name in SERVO_MEMBER_FIELDS}
        servoj = control.servoj
        if (servoj.gain, servoj.lookahead_time_s) != SIMULATED_SERVOJ:
            raise ConfigError(f"{asked_by} sets servoj gain {servoj.gain:g}, lookahead_time {servoj.lookahead_time_s:g} "
                              f"s, but this policy's servo family was simulated for gain {SIMULATED_SERVOJ[0]:g}, "
                              f"lookahead_time {SIMULATED_SERVOJ[1]:g} s only; drive the arm with those settings")
        member = control.servo_randomization()
        fraction = trained["servo_dead_time_fraction"]
        _require_inside((fraction["min"], fraction["max"]), member["servo_dead_time_fraction"],
                        member["servo_dead_time_fraction"], 100.0, "% of the latency",
                        f"{asked_by} gives a servo dead time (control.servo_model.dead_time_s) of",
                        "an arm whose dead time's share of the latency is")
        share = trained["servo_second_order_share"]
        form = "second_order" if member["servo_second_order_share"] else "first_order"
        if share["max" if form == "second_order" else "min"] == (0.0 if form == "second_order" else 1.0):
            raise ConfigError(f"{asked_by} gives a {form} servo (control.servo_model.form), but this policy was "
                              f"trained on the other form only; use a policy trained on {form} servos")
        if form == "second_order":
            zeta = trained["servo_damping_ratio"]
            _require_inside((zeta["min"], zeta["max"]), member["servo_damping_ratio"], member["servo_damping_ratio"],
                            1.0, "", f"{asked_by} gives a servo damping ratio of", "a damping ratio")

    def act(self, obs: np.ndarray) -> float | np.ndarray:
        """Δz [m] clipped to the trained bound, before the stateful action filter (`PolicyController` applies it):
        a float for (D,), (B,) for (B, D)."""
        a = self.manifest.action
        dz = bounded_dz(np.minimum(np.maximum(self.actions(obs), -1.0), 1.0) * a.scale_m_per_unit, a.bound_m)
        return float(dz) if np.ndim(dz) == 0 else dz


def load_bundle(bundle_dir: str | Path) -> PolicyBundle:
    """Load and cross-check a bundle; any missing, corrupt or inconsistent part raises ConfigError (one line)."""
    bundle_dir = Path(bundle_dir)
    manifest = read_manifest(bundle_dir / MANIFEST_FILE)
    onnx_path = bundle_dir / POLICY_FILE
    if not onnx_path.is_file():
        raise ConfigError(f"{onnx_path}: missing; a policy bundle holds {MANIFEST_FILE} and {POLICY_FILE}")
    options = ort.SessionOptions()
    options.intra_op_num_threads = options.inter_op_num_threads = 1
    try:
        session = ort.InferenceSession(str(onnx_path), options, providers=["CPUExecutionProvider"])
    except (Fail, InvalidArgument, InvalidProtobuf, NoSuchFile) as exc:
        raise ConfigError(f"{onnx_path}: not a loadable ONNX model ({_first_line(exc)})") from None
    inputs, outputs = session.get_inputs(), session.get_outputs()
    got = [(i.name, list(i.shape)) for i in inputs]
    if got != [(ONNX_INPUT, ["batch", manifest.obs_size])]:
        raise ConfigError(f"{onnx_path}: inputs {got} do not match {MANIFEST_FILE} (expected "
                          f"[('{ONNX_INPUT}', ['batch', {manifest.obs_size}])]); the two files come from different "
                          f"runs or an older auscult")
    if [o.name for o in outputs] != [ONNX_OUTPUT] or list(outputs[0].shape) != ["batch", 1]:
        raise ConfigError(f"{onnx_path}: expected one output '{ONNX_OUTPUT}' of shape ['batch', 1], got "
                          f"{[(o.name, o.shape) for o in outputs]}")
    return PolicyBundle(manifest, session)


def read_manifest(path: Path) -> BundleManifest:
    """Parse and validate manifest.json, checking its version before its fields."""
    data = read_json(path, f"missing; is {path.parent} a policy bundle directory?")
    version = data.get("manifest_version") if isinstance(data, dict) else None
    if version not in READABLE_MANIFEST_VERSIONS:
        raise ConfigError(f"{path}: manifest_version {version!r} is not supported (this auscult reads "
                          f"{', '.join(map(str, READABLE_MANIFEST_VERSIONS))}); re-export the bundle or use a "
                          f"matching auscult")
    try:
        return BundleManifest.model_validate(data)
    except ValidationError as exc:
        raise ConfigError("; ".join(validation_problems(exc, str(path), BundleManifest))) from None


def _require_inside(trained: tuple[float, float], low: float, high: float, scale: float, unit: str, asks: str,
                    what: str) -> None:
    """ConfigError unless [low, high] lies inside the trained range, all in SI; `scale` converts to the `unit` the
    message shows."""
    lo, hi, low, high = trained[0] * scale, trained[1] * scale, low * scale, high * scale
    tol = 1e-9 * max(1.0, abs(hi))
    if not (lo - tol <= low <= high <= hi + tol):
        asked = f"{low:g} {unit}" if low == high else f"{low:g}–{high:g} {unit}"
        span = f"{lo:g} {unit}" if lo == hi else f"{lo:g}–{hi:g} {unit}"
        raise ConfigError(f"{asks} {asked}, but this policy was trained at {span} only; use a policy trained on "
                          f"that range or {what} inside it")


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]
