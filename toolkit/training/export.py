"""Writing a policy bundle (`auscult.controllers.bundle` reads it): the ONNX export and the manifest of a trained actor."""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

from auscult.config_io import write_atomic
from auscult.controllers.bundle import (MANIFEST_FILE, MANIFEST_VERSION, ONNX_INPUT, ONNX_OPSET, ONNX_OUTPUT,
                                        POLICY_FILE, ActionSpec, BundleManifest, DesiredForceSpec, HistorySpec,
                                        Normalization, ObservationEntry, RandomizationRecord, TrainingRecord)
from auscult.env_config import EnvConfig
from auscult.randomization import RandomizationConfig

if TYPE_CHECKING:
    from rsl_rl.models import MLPModel


def export_bundle(policy: MLPModel, bundle_dir: Path, env_config: EnvConfig, randomization: RandomizationConfig,
                  randomization_name: str, training: TrainingRecord) -> Path:
    """Write policy.onnx (legacy exporter: one file, unlike dynamo's .onnx.data) and manifest.json; return the dir."""
    import torch  # only here: loading a bundle must not need torch

    onnx_model = policy.as_onnx(verbose=False).to("cpu").eval()
    bundle_dir.mkdir(parents=True, exist_ok=True)
    tmp = bundle_dir / f".{POLICY_FILE}.tmp"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # the legacy exporter warns about its own deprecation
        torch.onnx.export(onnx_model, onnx_model.get_dummy_inputs(), str(tmp), export_params=True,
                          opset_version=ONNX_OPSET, input_names=[ONNX_INPUT], output_names=[ONNX_OUTPUT],
                          dynamic_axes={ONNX_INPUT: {0: "batch"}, ONNX_OUTPUT: {0: "batch"}}, dynamo=False)
    os.replace(tmp, bundle_dir / POLICY_FILE)
    manifest = build_manifest(policy, env_config, randomization, randomization_name, training)
    write_atomic(bundle_dir / MANIFEST_FILE, manifest.model_dump_json(indent=2) + "\n")
    return bundle_dir


def build_manifest(policy: MLPModel, env_config: EnvConfig, randomization: RandomizationConfig,
                   randomization_name: str, training: TrainingRecord) -> BundleManifest:
    """The manifest describing `policy` trained on `env_config` and `randomization`."""
    terms = env_config.actor_terms()
    if policy.obs_normalization:
        norm = policy.obs_normalizer
        normalization = Normalization(folded_into_onnx=True, mean=norm.mean.tolist(), std=norm.std.tolist(),
                                      eps=float(norm.eps))
    else:
        normalization = Normalization(folded_into_onnx=False)
    desired = randomization.desired_force_n
    return BundleManifest(
        manifest_version=MANIFEST_VERSION,
        observation=[ObservationEntry(name=t.name, size=t.size, unit=t.unit, description=t.description)
                     for t in terms],
        obs_size=policy.obs_dim,
        normalization=normalization,
        action=ActionSpec(scale_m_per_unit=env_config.action_scale_m,
                          bound_m=env_config.action_bound_m,
                          filter_time_constant_s=env_config.action_filter_time_constant_s,
                          residual_on=env_config.residual),
        control_rate_hz=1.0 / env_config.control_dt_s,
        history=HistorySpec(history_len=env_config.history_len, history_stride=env_config.history_stride,
                            span_s=env_config.history_len * env_config.history_stride * env_config.control_dt_s,
                            pz_history_len=env_config.pz_history_len,
                            pz_history_stride=env_config.pz_history_stride),
        desired_force=DesiredForceSpec(training_range_n=(desired.min, desired.max)),
        randomization=RandomizationRecord(preset=randomization_name, values=randomization.model_dump(mode="json")),
        training=training,
    )
