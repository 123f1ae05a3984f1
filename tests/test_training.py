"""Training runs, resume, Ctrl-C, the policy bundle and the train CLI, on tiny configs (8 worlds × 8 steps)."""

import contextlib
import hashlib
import io
import json
import os
import shutil
import signal
import subprocess
import sys

import numpy as np
import pytest
import torch
import yaml
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils import resolve_class
from tensordict import TensorDict
from typer.testing import CliRunner

from auscult.cli.main import app
from auscult.config_io import load_yaml_model
from auscult.envs.vec_env import AuscultationVecEnv
from auscult.errors import ConfigError
from auscult.randomization import RandomizationConfig, load_randomization
from auscult.controllers.bundle import MANIFEST_FILE, POLICY_FILE, load_bundle
from auscult.training.config import TrainConfig, load_train_config, runner_config
from auscult.training.averaging import window
from auscult.training.train import Distributed, resolve_device, resume, train
from auscult.training import train as train_module

TINY = {"randomize": "wide", "curriculum": [], "num_envs": 8, "num_steps_per_env": 8, "max_iterations": 3,
        "save_interval": 1,
        "actor": {"hidden_dims": [16, 16]}, "critic": {"hidden_dims": [16, 16]}, "ppo": {"num_mini_batches": 2}}


@pytest.fixture(scope="module")
def tiny_cfg():
    return TrainConfig.model_validate(TINY)


@pytest.fixture(scope="module")
def run(tmp_path_factory, tiny_cfg):
    return train(tiny_cfg, tmp_path_factory.mktemp("runs") / "tiny", command="pytest tiny", show_progress=False)


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _actor_from_checkpoint(cfg, checkpoint, obs_size):
    actor_class, actor_cfg = resolve_class(runner_config(cfg)["actor"])
    obs = TensorDict({"policy": torch.zeros(1, obs_size)}, batch_size=[1])
    actor = actor_class(obs, {"actor": ["policy"]}, "actor", 1, **actor_cfg)
    actor.load_state_dict(torch.load(checkpoint, weights_only=False)["actor_state_dict"])
    return actor.eval()


def test_shipped_default_yaml_spells_out_the_model_defaults():
    assert load_train_config() == TrainConfig()


def test_runner_config_builds_rsl_rl_ppo_with_the_configured_networks(tiny_cfg):
    env = AuscultationVecEnv(2, randomize="none", num_threads=1)
    runner = OnPolicyRunner(env, runner_config(tiny_cfg), log_dir=None, device="cpu")
    alg = runner.alg
    assert alg.entropy_coef == 0.0 and alg.gamma == tiny_cfg.ppo.gamma and alg.num_mini_batches == 2
    assert torch.allclose(alg.actor.distribution.std_param, torch.tensor([0.2]))
    assert [m.out_features for m in alg.actor.mlp if isinstance(m, torch.nn.Linear)] == [16, 16, 1]
    assert alg.actor.obs_dim == env.core.observations.size and alg.critic.obs_dim == env.core.observations.size + 6
    assert alg.actor.obs_normalization and alg.critic.obs_normalization


def test_untrained_policy_commands_almost_nothing_and_its_noise_has_a_floor(tiny_cfg):
    # Its own seed: the initial weights otherwise come from whatever torch state earlier tests left (one clean-clone
    # run drew 0.057; seeds 0-39 give 0.011-0.030).
    torch.manual_seed(0)
    env = AuscultationVecEnv(4, randomize="paper", num_threads=1)
    runner = OnPolicyRunner(env, runner_config(tiny_cfg), log_dir=None, device="cpu")
    actor = runner.alg.actor
    obs = env.get_observations()
    actor.update_normalization(obs)
    mean = actor(obs)[:, 0]
    # A default last layer commands ~±0.5 of the Δz bound (50 mm/s); the shrunk one stays near zero.
    assert mean.abs().max() < 0.05
    with torch.no_grad():
        actor.distribution.std_param.fill_(1e-4)
    actor(obs, stochastic_output=True)
    assert torch.allclose(actor.output_std, torch.tensor(tiny_cfg.actor.min_noise_std))


def test_run_folder_holds_config_randomization_record_checkpoints_events_and_bundle(run, tiny_cfg):
    d = run.run_dir
    assert load_yaml_model(d / "config.yaml", TrainConfig) == tiny_cfg
    assert load_yaml_model(d / "randomization.yaml", RandomizationConfig) == load_randomization("wide")
    record = json.loads((d / "run.json").read_text())
    assert record["seed"] == 0 and record["package_version"]
    (session,) = record["sessions"]
    assert session["command"] == "pytest tiny" and session["code_version"] and session["start_time"]
    assert session["last_iteration"] == 2 and not session["interrupted"]
    assert sorted(p.name for p in d.glob("model_*.pt")) == ["model_0.pt", "model_1.pt", "model_2.pt"]
    assert run.checkpoint == d / "model_2.pt" and run.iterations == 3 and not run.interrupted
    assert list(d.glob("events.out.tfevents.*"))
    assert sorted(p.name for p in run.bundle_dir.iterdir()) == [MANIFEST_FILE, POLICY_FILE]  # one-file ONNX
    manifest = json.loads((run.bundle_dir / MANIFEST_FILE).read_text())
    assert manifest["obs_size"] == sum(t["size"] for t in manifest["observation"]) == 60
    assert manifest["action"]["scale_m_per_unit"] == tiny_cfg.env.action_bound_m
    assert manifest["control_rate_hz"] == pytest.approx(500.0)
    assert manifest["randomization"]["preset"] == "wide"
    assert manifest["randomization"]["values"]["desired_force_n"]["max"] == 7.0
    assert manifest["training"]["iterations"] == 3 and manifest["training"]["seed"] == 0
    assert {"mean_step_reward", "force_abs_error_n", "force_within_band"} <= set(manifest["training"]["metrics"])


def test_the_run_reports_where_an_iteration_s_time_goes(run):
    """Env stepping, the rest of the collection (inference and storage) and the PPO update, each measured."""
    from auscult.training.progress import format_time_split

    m = run.metrics
    assert m["mean_env_step_s"] > 0 and m["mean_inference_s"] >= 0 and m["mean_update_s"] > 0
    assert format_time_split(m).startswith("mean iteration: env stepping ")
    split = format_time_split({"mean_env_step_s": 0.5, "mean_inference_s": 0.25, "mean_update_s": 0.25})
    assert split == ("mean iteration: env stepping 0.500 s (50 %), policy inference and rollout storage 0.250 s "
                     "(25 %), PPO update 0.250 s (25 %)")
    assert format_time_split({"mean_step_reward": 1.0}) == ""


def test_resume_continues_after_the_latest_checkpoint_without_touching_old_ones(run, tmp_path, monkeypatch):
    d = tmp_path / "resumed"
    shutil.copytree(run.run_dir, d)
    before = {p.name: _digest(p) for p in d.glob("model_*.pt")}
    monkeypatch.setattr(train_module, "code_version", lambda: "resumed code")  # the code changed between sessions
    result = resume(d, iterations=2, command="pytest resume", show_progress=False)
    assert {p.name: _digest(p) for p in d.glob("model_*.pt") if p.name in before} == before
    assert sorted(p.name for p in d.glob("model_*.pt")) == [f"model_{i}.pt" for i in range(5)]
    assert torch.load(d / "model_4.pt", weights_only=False)["iter"] == 4 and result.iterations == 5
    sessions = json.loads((d / "run.json").read_text())["sessions"]
    assert [s["start_iteration"] for s in sessions] == [0, 3] and sessions[1]["env_seed"] != sessions[0]["env_seed"]
    with pytest.raises(ConfigError, match="already trained 5 of max_iterations 3"):
        resume(d, show_progress=False)
    # an exported checkpoint names the code of the session that trained it
    for iteration, version in ((2, sessions[0]["code_version"]), (4, "resumed code")):
        train_module.export_checkpoint(d, iteration, tmp_path / f"bundle{iteration}", command="pytest export")
        assert load_bundle(tmp_path / f"bundle{iteration}").manifest.training.code_version == version
    assert sessions[0]["code_version"] != "resumed code"


def test_a_curriculum_trains_its_stages_in_order_and_a_resume_picks_up_the_stage(tiny_cfg, tmp_path, monkeypatch):
    cfg = tiny_cfg.with_overrides(randomize="paper", max_iterations=4,
                                  curriculum=[{"randomize": "ideal", "iterations": 2}])
    seen = []
    init = AuscultationVecEnv.__init__

    def record(self, num_envs, randomize, *args, **kwargs):
        seen.append(randomize.command_latency_s.max)
        init(self, num_envs, randomize, *args, **kwargs)

    monkeypatch.setattr(AuscultationVecEnv, "__init__", record)
    ideal, paper = (load_randomization(name).command_latency_s.max for name in ("ideal", "paper"))
    assert ideal != paper
    first = train(cfg.with_overrides(max_iterations=1), tmp_path / "cur", show_progress=False)
    assert seen == [ideal] and load_bundle(first.bundle_dir).manifest.randomization.preset == "ideal"
    # The run's config keeps max_iterations 1; continue it across the stage boundary.
    done = resume(tmp_path / "cur", iterations=3, show_progress=False)
    assert seen == [ideal, ideal, paper] and done.iterations == 4
    assert load_bundle(done.bundle_dir).manifest.randomization.preset == "paper"
    assert yaml.safe_load((tmp_path / "cur" / "curriculum.yaml").read_text())["stages"][0]["end_iteration"] == 2


def test_a_stage_can_widen_a_presets_range_and_an_unknown_parameter_is_refused(tiny_cfg, tmp_path):
    """An observed input must vary from the first stage on (a constant one gives the normaliser no spread)."""
    stage = {"randomize": "paper_forces", "iterations": 1, "ranges": {"command_latency_s": {"min": 0.02, "max": 0.06}}}
    cfg = tiny_cfg.with_overrides(max_iterations=1, curriculum=[stage])
    assert load_randomization("paper_forces").command_latency_s.is_pinned
    done = train(cfg, tmp_path / "ranged", show_progress=False)
    [frozen] = yaml.safe_load((tmp_path / "ranged" / "curriculum.yaml").read_text())["stages"]
    assert frozen["randomize"] == "paper_forces with command_latency_s"
    assert (frozen["values"]["command_latency_s"]["min"], frozen["values"]["command_latency_s"]["max"]) == (0.02, 0.06)
    assert frozen["values"]["desired_force_n"] == load_randomization("paper_forces").desired_force_n.model_dump()
    assert load_bundle(done.bundle_dir).manifest.randomization.preset == "paper_forces with command_latency_s"
    with pytest.raises(ConfigError, match=r"curriculum.0.ranges: .*unknown parameter\(s\) latency_s"):
        tiny_cfg.with_overrides(curriculum=[{**stage, "ranges": {"latency_s": 0.03}}])
    with pytest.raises(ConfigError, match="command_latency_s: min -0.01 .* outside the physical bounds"):
        train(tiny_cfg.with_overrides(curriculum=[{**stage, "ranges": {"command_latency_s": {"min": -0.01, "max": 0}}}]),
              tmp_path / "bad", show_progress=False)
    assert not (tmp_path / "bad").exists()


def test_the_last_stage_takes_ranges_too_and_a_new_target_drops_them(tiny_cfg, tmp_path):
    ranges = {"command_latency_s": {"min": 0.02, "max": 0.06}, "servo_dead_time_fraction": {"min": 0.1, "max": 1.0}}
    cfg = tiny_cfg.with_overrides(randomize="paper_forces", max_iterations=1, ranges=ranges)
    done = train(cfg, tmp_path / "ranged", show_progress=False)
    trained = load_yaml_model(tmp_path / "ranged" / "randomization.yaml", RandomizationConfig)
    for name, r in ranges.items():
        assert (getattr(trained, name).min, getattr(trained, name).max) == (r["min"], r["max"])
    assert trained.desired_force_n == load_randomization("paper_forces").desired_force_n
    manifest = load_bundle(done.bundle_dir).manifest
    assert manifest.randomization.preset == "paper_forces with command_latency_s, servo_dead_time_fraction"
    assert cfg.retargeted("wide").ranges == {}
    with pytest.raises(ConfigError, match=r"ranges: .*unknown parameter\(s\) latency_s"):
        tiny_cfg.with_overrides(ranges={"latency_s": 0.03})


def test_a_warm_start_adds_the_latency_input_without_changing_what_either_network_computes(run, tiny_cfg):
    from auscult.training.warm_start import warm_start

    target = tiny_cfg.with_overrides(env={"observe_command_latency": True})
    env = AuscultationVecEnv(16, load_randomization("wide"), target.env, seed=3, device="cpu")
    with contextlib.redirect_stdout(io.StringIO()):
        runner = OnPolicyRunner(env, runner_config(target), log_dir=None, device="cpu")
    obs = env.get_observations()
    assert warm_start(runner, run.checkpoint, tiny_cfg.env, target.env, obs) == ["command_latency_s"]
    width = obs["policy"].shape[1] - 1  # the latency is the last actor term
    source = torch.load(run.checkpoint, weights_only=False)
    actor = _actor_from_checkpoint(tiny_cfg, run.checkpoint, width)
    with torch.no_grad():
        before = actor(TensorDict({"policy": obs["policy"][:, :width]}, batch_size=[16]))
        after = runner.alg.get_policy().eval()(obs)
    torch.testing.assert_close(after, before, rtol=0, atol=1e-6)
    critic = runner.alg.critic.state_dict()
    keep = [i for i in range(obs["critic"].shape[1]) if i != width]
    torch.testing.assert_close(critic["mlp.0.weight"][:, keep], source["critic_state_dict"]["mlp.0.weight"])
    assert not critic["mlp.0.weight"][:, width].any()
    latency = obs["policy"][:, width]
    stats = runner.alg.get_policy().state_dict()
    assert float(stats["obs_normalizer._mean"][0, width]) == pytest.approx(float(latency.mean()), rel=1e-6)
    assert float(stats["obs_normalizer._std"][0, width]) == pytest.approx(float(latency.std(unbiased=False)), rel=1e-5)
    assert 0.005 < float(stats["obs_normalizer._std"][0, width]) < 0.02  # 16 draws of wide's 20-60 ms
    # The optimiser continues: the adaptive learning rate, and Adam's moments widened like the weights.
    assert runner.alg.learning_rate == source["optimizer_state_dict"]["param_groups"][0]["lr"]
    first = runner.alg.get_policy().mlp[0].weight
    moments = runner.alg.optimizer.state[first]
    assert moments["exp_avg_sq"].shape == first.shape and moments["exp_avg_sq"][:, :width].any()
    assert not moments["exp_avg"][:, width].any() and not moments["exp_avg_sq"][:, width].any()


def test_a_warm_start_adding_the_height_history_normalises_it_like_pz_and_changes_nothing(run, tiny_cfg):
    """A history filled at reset has no spread to seed from (it would read as thousands of standard deviations);
    its samples are Pz, so they take the source's Pz statistics."""
    from auscult.training.warm_start import warm_start

    target = tiny_cfg.with_overrides(env={"pz_history_len": 5, "pz_history_stride": 10})
    env = AuscultationVecEnv(16, load_randomization("wide"), target.env, seed=3, device="cpu")
    with contextlib.redirect_stdout(io.StringIO()):
        runner = OnPolicyRunner(env, runner_config(target), log_dir=None, device="cpu")
    obs = env.get_observations()
    assert warm_start(runner, run.checkpoint, tiny_cfg.env, target.env, obs) == ["pz_history_m"]
    width = obs["policy"].shape[1] - 5  # the history is the last actor term here
    new = slice(width, width + 5)
    assert not obs["policy"][:, new].any()  # what the batch would have seeded: no spread at all
    source = torch.load(run.checkpoint, weights_only=False)["actor_state_dict"]
    stats = runner.alg.get_policy().state_dict()
    for key in ("obs_normalizer._mean", "obs_normalizer._std"):
        torch.testing.assert_close(stats[key][0, new], source[key][0, 0].expand(5))  # column 0: pz_m
        torch.testing.assert_close(stats[key][0, :width], source[key][0])
    critic = runner.alg.critic.state_dict()
    assert not critic["mlp.0.weight"][:, new].any() and not stats["mlp.0.weight"][:, new].any()
    actor = _actor_from_checkpoint(tiny_cfg, run.checkpoint, width)
    shifted = obs["policy"].clone()
    shifted[:, new] = 0.01  # zero weights: whatever the history holds, the policy starts as the source's
    with torch.no_grad():
        before = actor(TensorDict({"policy": obs["policy"][:, :width]}, batch_size=[16]))
        after = runner.alg.get_policy().eval()(TensorDict({"policy": shifted, "critic": obs["critic"]},
                                                         batch_size=[16]))
    torch.testing.assert_close(after, before, rtol=0, atol=1e-6)


def test_a_warm_started_run_records_its_source_and_a_changed_history_is_refused(run, tiny_cfg, tmp_path):
    done = train(tiny_cfg.with_overrides(max_iterations=1, env={"observe_command_latency": True}), tmp_path / "warm",
                 show_progress=False, init_from=run.run_dir)
    session = json.loads((tmp_path / "warm" / "run.json").read_text())["sessions"][0]
    assert session["init_added_terms"] == ["command_latency_s"] and str(run.checkpoint) in session["init_from"]
    manifest = load_bundle(done.bundle_dir).manifest
    assert manifest.observes_command_latency and "pytest tiny" in manifest.training.warm_started_from
    from auscult.training.criterion import score  # what `auscult export` scores with: it must feed the latency

    [scored] = score(load_bundle(done.bundle_dir), "paper", ({"stiffness": 3800.0},), seeds=1, breaths=0.2)
    assert 0.0 <= scored.in_band <= 1.0
    with pytest.raises(ConfigError, match="force_error_history_n has 25 values in the source run and 10") as info:
        train(tiny_cfg.with_overrides(env={"history_len": 10}), tmp_path / "other", show_progress=False,
              init_from=run.run_dir)
    assert len(info.value.problems) == 1 and not (tmp_path / "other").exists()
    wider = tiny_cfg.model_dump()
    wider["actor"]["hidden_dims"] = [32, 32]
    with pytest.raises(ConfigError, match=r"keeps the networks' hidden layers \(actor \[16, 16\]"):
        train(TrainConfig.model_validate(wider), tmp_path / "wider", show_progress=False, init_from=run.run_dir)
    assert not (tmp_path / "wider").exists()


def test_a_bundle_with_the_height_history_is_scored_and_deployed_with_the_same_observation(run, tiny_cfg, tmp_path):
    from auscult.deploy.controllers import load_controller
    from auscult.deploy.line import DeployLine
    from auscult.deploy.pipeline import DeployPipeline
    from auscult.robots import load_robot
    from auscult.safety.limits import load_safety_limits, shipped_limits_path
    from auscult.training.criterion import score

    done = train(tiny_cfg.with_overrides(max_iterations=1, env={"pz_history_len": 5, "pz_history_stride": 10}),
                 tmp_path / "pz", show_progress=False, init_from=run.run_dir)
    bundle = load_bundle(done.bundle_dir)
    history = bundle.manifest.history
    assert (history.pz_history_len, history.pz_history_stride) == (5, 10)
    assert [t.name for t in bundle.manifest.observation][-1] == "pz_history_m"
    [scored] = score(bundle, "paper", ({"stiffness": 3800.0},), seeds=1, breaths=0.2)
    assert 0.0 <= scored.in_band <= 1.0
    robot, limits = load_robot("ur5e"), load_safety_limits(shipped_limits_path("ur5e"))
    pipe = DeployPipeline(DeployLine(robot, limits),
                          limits, load_controller("policy", done.bundle_dir, robot, 500.0, limits.force.desired_n),
                          0.002)
    assert (pipe.observations.size, pipe.observations.pz_history_len) == (bundle.manifest.obs_size, 5)


def test_resume_from_a_corrupt_checkpoint_is_refused_and_changes_nothing(run, tmp_path):
    d = tmp_path / "corrupt"
    shutil.copytree(run.run_dir, d)
    (d / "model_9.pt").write_bytes(b"not a checkpoint")
    before = {p.name: _digest(p) for p in d.rglob("*") if p.is_file()}
    with pytest.raises(ConfigError, match="model_9.pt: cannot resume from this checkpoint") as info:
        resume(d, iterations=1, show_progress=False)
    assert len(info.value.problems) == 1
    assert {p.name: _digest(p) for p in d.rglob("*") if p.is_file()} == before


def test_ctrl_c_stops_after_the_iteration_and_still_checkpoints_and_exports(tiny_cfg, tmp_path, monkeypatch):
    step = AuscultationVecEnv.step
    calls = []

    def step_then_interrupt(self, actions):
        calls.append(1)
        if len(calls) == tiny_cfg.num_steps_per_env + 3:  # inside the second iteration's rollout
            os.kill(os.getpid(), signal.SIGINT)
        return step(self, actions)

    monkeypatch.setattr(AuscultationVecEnv, "step", step_then_interrupt)
    result = train(tiny_cfg.with_overrides(max_iterations=50), tmp_path / "stopped", show_progress=False)
    assert result.interrupted and result.iterations == 2 and result.checkpoint.name == "model_1.pt"
    assert result.checkpoint.exists() and load_bundle(result.bundle_dir).manifest.training.iterations == 2
    assert json.loads((tmp_path / "stopped" / "run.json").read_text())["sessions"][0]["interrupted"]


def test_onnx_bundle_matches_the_torch_policy_with_its_normaliser(run, tiny_cfg):
    bundle = load_bundle(run.bundle_dir)
    actor = _actor_from_checkpoint(tiny_cfg, run.checkpoint, bundle.obs_size)
    assert actor.obs_normalizer.count > 0  # the normaliser has statistics, so folding it in is being tested
    norm = actor.obs_normalizer
    obs = (norm.mean + norm.std * torch.randn(32, bundle.obs_size, generator=torch.Generator().manual_seed(0)))
    with torch.no_grad():
        expected = actor(TensorDict({"policy": obs}, batch_size=[32]))[:, 0].numpy()
    np.testing.assert_allclose(bundle.actions(obs.numpy()), expected, atol=1e-5, rtol=0)
    scale = bundle.manifest.action.scale_m_per_unit
    np.testing.assert_allclose(bundle.act(obs.numpy()), np.clip(expected * scale, -scale, scale), atol=1e-5 * scale)
    assert isinstance(bundle.act(obs[0].numpy()), float)
    with pytest.raises(ValueError, match="observation shape"):
        bundle.act(np.zeros(bundle.obs_size + 1))


def test_the_policy_controller_applies_the_action_filter_the_env_trained_with(run, tiny_cfg):
    """What VecEnv.step hands the core and what PolicyController outputs are the same Δz, step after step."""
    from auscult.controllers import PolicyController

    bundle = load_bundle(run.bundle_dir)
    action = bundle.manifest.action
    assert action.filter_time_constant_s == tiny_cfg.env.action_filter_time_constant_s > 0
    env = AuscultationVecEnv(4, "none", tiny_cfg.env)
    applied, core_step = [], env.core.step
    env.core.step = lambda dz, *args: applied.append(np.array(dz)) or core_step(dz, *args)
    controller = PolicyController(bundle)
    controller.reset(np.ones(4, dtype=bool))
    for k in range(6):
        obs = env.get_observations()["policy"].numpy()
        raw = bundle.actions(obs)
        expected = controller.act(obs)
        env.step(torch.as_tensor(raw)[:, None])
        np.testing.assert_allclose(applied[-1], expected, rtol=1e-6)
        if k == 0:  # from rest, one step passes α = 1 − exp(−dt/τ) of the clipped command
            alpha = 1 - np.exp(-tiny_cfg.env.control_dt_s / action.filter_time_constant_s)
            np.testing.assert_allclose(expected, alpha * np.clip(raw * action.scale_m_per_unit, -action.bound_m,
                                                                 action.bound_m), rtol=1e-6)


def test_bound_buffers_give_the_sessions_own_outputs_call_after_call():
    """The bundle runs its session on buffers bound per batch size: every call must still answer its own input
    (not an earlier call's, nor a view a later call overwrites), at every batch size, as a plain session.run does."""
    from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, MAX_BOUND_BATCH_SIZES, ONNX_INPUT

    bundle = load_bundle(DEFAULT_BUNDLE_DIR)
    rng = np.random.default_rng(0)
    kept = []
    for batch in [1, 5, 1, 64, 5, *range(2, 3 + MAX_BOUND_BATCH_SIZES), 1]:
        obs = rng.normal(0.0, 3.0, (batch, bundle.obs_size)).astype(np.float32)
        plain = bundle.session.run(None, {ONNX_INPUT: obs})[0][:, 0]
        got = bundle.actions(obs)
        np.testing.assert_array_equal(got, plain)
        assert np.ptp(got) > 0 or batch == 1  # distinct inputs give distinct outputs: the test can tell rows apart
        kept.append((got, plain))
        assert bundle.actions(obs[0]) == plain[0]  # (D,) gives the first row's value as a scalar
    for got, plain in kept:  # later calls left earlier results alone
        np.testing.assert_array_equal(got, plain)
    assert len(bundle._bindings) <= MAX_BOUND_BATCH_SIZES


def test_bundle_loads_and_acts_with_torch_unimportable(run):
    code = ("import sys; sys.modules['torch'] = None\n"
            "import numpy as np\n"
            "from auscult.controllers.bundle import load_bundle\n"
            f"b = load_bundle({str(run.bundle_dir)!r})\n"
            "print(b.act(np.zeros(b.obs_size)))\n")
    result = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert abs(float(result.stdout)) <= 2e-4


def _break_json(d):
    (d / MANIFEST_FILE).write_text('{"manifest_version": 1, ')


def _drop_onnx(d):
    (d / POLICY_FILE).unlink()


def _corrupt_onnx(d):
    (d / POLICY_FILE).write_bytes(b"not a protobuf")


def _edit_manifest(d, change):
    path = d / MANIFEST_FILE
    manifest = json.loads(path.read_text())
    change(manifest)
    path.write_text(json.dumps(manifest))


def _grow_observation(m):
    m["obs_size"] += 1
    m["observation"][0]["size"] += 1


def _bad_version(m):
    m["manifest_version"] = 99


def _layout_disagrees(m):
    m["obs_size"] += 1


@pytest.mark.parametrize("damage, expected", [
    (_break_json, "not readable JSON"),
    (lambda d: (d / MANIFEST_FILE).unlink(), "manifest.json: missing"),
    (_drop_onnx, "policy.onnx: missing"),
    (_corrupt_onnx, "not a loadable ONNX model"),
    (lambda d: _edit_manifest(d, _grow_observation), "do not match manifest.json"),
    (lambda d: _edit_manifest(d, _bad_version), "manifest_version 99 is not supported"),
    (lambda d: _edit_manifest(d, _layout_disagrees), "observation layout adds up to 60"),
])
def test_damaged_bundles_are_rejected_with_one_clear_line(run, tmp_path, damage, expected):
    d = tmp_path / "bundle"
    shutil.copytree(run.bundle_dir, d)
    damage(d)
    with pytest.raises(ConfigError) as info:
        load_bundle(d)
    assert len(info.value.problems) == 1 and "\n" not in info.value.problems[0]
    assert expected in info.value.problems[0]


def test_multi_process_runs_need_cuda():
    assert resolve_device("cpu", Distributed()) == "cpu"
    with pytest.raises(ConfigError, match="WORLD_SIZE=2"):
        resolve_device("cpu", Distributed(world_size=2, rank=1, local_rank=1))


def test_train_cli_runs_a_tiny_config(tmp_path):
    """--randomize other than the config's skips the config's curriculum, and says so; an averaged bundle is named."""
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(TINY | {"max_iterations": 2, "average_checkpoints": 2,
                                             "curriculum": [{"randomize": "ideal", "iterations": 5}]}))
    result = CliRunner().invoke(app, ["train", "--config", str(config), "--randomize", "none", "--run-dir",
                                      str(tmp_path / "run"), "--seed", "3"])
    assert result.exit_code == 0, result.output
    assert "done: 2 iterations" in result.stdout
    assert "bundle's actor: the mean of checkpoints 0, 1" in result.stdout
    assert "its curriculum (ideal) is skipped" in result.stderr
    assert not (tmp_path / "run" / "curriculum.yaml").exists()
    assert load_bundle(tmp_path / "run" / "bundle").manifest.randomization.preset == "none"
    assert json.loads((tmp_path / "run" / "run.json").read_text())["seed"] == 3


@pytest.mark.parametrize("args, expected", [
    (["--config", "{tmp}/missing.yaml"], "missing.yaml: (file): file not found"),
    (["--config", "{tmp}/malformed.yaml"], "invalid YAML at line"),
    (["--randomize", "windy"], "windy: (file): neither a preset"),
    (["--num-envs", "0"], "num_envs: Input should be greater than or equal to 1"),
    (["--resume", "{tmp}/empty"], "no checkpoints"),
    (["--resume", "{tmp}/empty", "--seed", "1"], "--seed: cannot be combined with --resume"),
    (["--run-dir", "{tmp}/existing"], "already exists and is not an empty directory"),
    (["--run-dir", "{tmp}/failed"], "holds no checkpoint (a start that failed before its first one?)"),
    pytest.param(["--device", "cuda"], "CUDA is not available here",
                 marks=pytest.mark.skipif(torch.cuda.is_available(), reason="CUDA is available")),
])
def test_train_cli_rejects_bad_input_with_one_line_and_touches_nothing(tmp_path, monkeypatch, args, expected):
    monkeypatch.chdir(tmp_path)  # where a default runs/<timestamp> directory would appear
    (tmp_path / "malformed.yaml").write_text("num_envs: [8\n")
    (tmp_path / "empty").mkdir()
    (tmp_path / "existing").mkdir()
    (tmp_path / "existing" / "model_0.pt").write_bytes(b"precious")
    (tmp_path / "failed").mkdir()
    (tmp_path / "failed" / "config.yaml").write_text("what a start writes before its first checkpoint\n")
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    result = CliRunner().invoke(app, ["train", *[a.format(tmp=tmp_path) for a in args]])
    assert result.exit_code == 1
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("error: ") and expected in result.stderr
    assert "Traceback" not in result.output
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    assert (tmp_path / "existing" / "model_0.pt").read_bytes() == b"precious"


def test_export_writes_a_chosen_checkpoint_as_a_bundle_that_names_it(run, tmp_path, monkeypatch):
    out = tmp_path / "chosen"
    monkeypatch.setattr(train_module, "code_version", lambda: "edited since")  # the tree changed after training
    result = CliRunner().invoke(app, ["export", str(run.run_dir), "--iteration", "1", "--out", str(out), "--no-score"])
    assert result.exit_code == 0, result.output
    bundle = load_bundle(out)
    record = bundle.manifest.training
    assert record.iterations == 2 and record.exported_from.startswith(f"model_1.pt of {run.run_dir}")
    trained = json.loads((run.run_dir / "run.json").read_text())["sessions"][0]["code_version"]
    assert record.code_version == trained != "edited since"  # the code that trained it, not the exporting tree
    assert record.command == "pytest tiny" and bundle.manifest.randomization.preset == "wide"
    actor = _actor_from_checkpoint(TrainConfig.model_validate(TINY), run.run_dir / "model_1.pt", bundle.obs_size)
    obs = torch.randn(4, bundle.obs_size)
    expected = actor(TensorDict({"policy": obs}, batch_size=[4]))[:, 0].detach().numpy()
    assert np.allclose(bundle.actions(obs.numpy()), expected, atol=1e-5)
    again = CliRunner().invoke(app, ["export", str(run.run_dir), "--out", str(out), "--no-score"])
    assert again.exit_code == 1 and "already holds a bundle" in again.stderr
    missing = CliRunner().invoke(app, ["export", str(run.run_dir), "--iteration", "99", "--out", str(tmp_path / "x")])
    assert missing.exit_code == 1 and "model_99.pt: no such checkpoint" in missing.stderr


def _mean_actor(cfg, checkpoints, obs_size):
    """The actor of the last checkpoint with its MLP weights replaced by their arithmetic mean over all of them."""
    actor = _actor_from_checkpoint(cfg, checkpoints[-1], obs_size)
    states = [torch.load(c, weights_only=False)["actor_state_dict"] for c in checkpoints]
    own = actor.state_dict()
    for name in own:
        if name.startswith("mlp."):
            own[name] = torch.stack([s[name] for s in states]).mean(dim=0)
    actor.load_state_dict(own)
    return actor


def _typical_obs(actor, n):
    """Observations as the run saw them (its normaliser's mean and std): outputs of order one, where a last-bit
    difference in a weight cannot pass for a different network as it can on inputs a million of its std away."""
    norm = actor.obs_normalizer
    mean, std = norm._mean.reshape(-1), norm._std.reshape(-1)
    return mean + std * torch.randn(n, mean.numel())


def test_an_averaged_export_acts_as_the_mean_of_its_checkpoints_weights_and_names_them(run, tmp_path):
    cfg, out = TrainConfig.model_validate(TINY), tmp_path / "averaged"
    result = CliRunner().invoke(app, ["export", str(run.run_dir), "--iteration", "2", "--average", "3", "--out",
                                      str(out), "--no-score"])
    assert result.exit_code == 0, result.output
    bundle = load_bundle(out)
    assert bundle.manifest.training.averaged_iterations == [0, 1, 2]
    mean = _mean_actor(cfg, [run.run_dir / f"model_{i}.pt" for i in range(3)], bundle.obs_size)
    obs = _typical_obs(mean, 16)
    batch = TensorDict({"policy": obs}, batch_size=[16])
    exported, expected = bundle.actions(obs.numpy()), mean(batch)[:, 0].detach().numpy()
    last = _actor_from_checkpoint(cfg, run.run_dir / "model_2.pt", bundle.obs_size)(batch)[:, 0].detach().numpy()
    assert np.allclose(exported, expected, atol=1e-5)
    # the average is not the last checkpoint: far further from it than from the mean
    assert np.abs(exported - last).max() > 100 * max(np.abs(exported - expected).max(), 1e-7)
    single = tmp_path / "single"
    train_module.export_checkpoint(run.run_dir, 2, single, command="pytest export")  # TINY averages 1 checkpoint
    assert load_bundle(single).manifest.training.averaged_iterations is None
    assert np.allclose(load_bundle(single).actions(obs.numpy()), last, atol=1e-5)
    zero = CliRunner().invoke(app, ["export", str(run.run_dir), "--average", "0", "--out", str(tmp_path / "z")])
    assert zero.exit_code == 1 and "--average: expected at least 1 checkpoint, got 0" in zero.stderr
    early = tmp_path / "early"  # up to the chosen iteration, and only as many as the run has there
    train_module.export_checkpoint(run.run_dir, 1, early, command="pytest export", average=5)
    assert load_bundle(early).manifest.training.averaged_iterations == [0, 1]


def test_the_window_keeps_to_the_save_grid_and_ends_at_the_chosen_checkpoint():
    # a 700-iteration session (final checkpoint 699) resumed: 699 beside 700 would count one point twice
    saved = [*range(0, 700, 50), 699, 700, 750, 800, 850, 873]  # 873: a Ctrl-C checkpoint
    assert window(saved, 873, 5, 50) == [700, 750, 800, 850, 873]
    assert window(saved, 750, 5, 50) == [550, 600, 650, 700, 750]
    assert window(saved, 699, 5, 50) == [500, 550, 600, 650, 699]
    assert window(saved, 50, 5, 50) == [0, 50] and window(saved, 850, 1, 50) == [850]


def test_a_checkpoint_of_another_network_is_refused_in_one_line_and_nothing_is_written(run, tmp_path):
    d = tmp_path / "mixed"
    shutil.copytree(run.run_dir, d)
    checkpoint = torch.load(d / "model_1.pt", weights_only=False)
    checkpoint["actor_state_dict"]["mlp.0.weight"] = torch.zeros(3, 3)
    torch.save(checkpoint, d / "model_1.pt")
    result = CliRunner().invoke(app, ["export", str(d), "--iteration", "2", "--average", "3", "--out",
                                      str(tmp_path / "b"), "--no-score"])
    assert result.exit_code == 1 and result.stderr.count("\n") == 1, result.output
    assert "model_1.pt: cannot average this checkpoint (its actor differs from the run's: mlp.0.weight)" in result.stderr
    assert not (tmp_path / "b").exists()


def test_a_run_that_averages_exports_the_mean_and_keeps_its_checkpoints_as_trained(run, tmp_path):
    d = tmp_path / "averaging"
    shutil.copytree(run.run_dir, d)
    config = yaml.safe_load((d / "config.yaml").read_text())
    (d / "config.yaml").write_text(yaml.safe_dump(config | {"average_checkpoints": 2}))
    resume(d, iterations=2, command="pytest resume", show_progress=False)
    bundle = load_bundle(d / "bundle")
    assert bundle.manifest.training.averaged_iterations == [3, 4]
    cfg = TrainConfig.model_validate(TINY)
    mean = _mean_actor(cfg, [d / "model_3.pt", d / "model_4.pt"], bundle.obs_size)
    obs = _typical_obs(mean, 16)
    assert np.allclose(bundle.actions(obs.numpy()), mean(TensorDict({"policy": obs}, batch_size=[16]))[:, 0]
                       .detach().numpy(), atol=1e-5)
    # the checkpoint keeps the weights PPO left, not the average
    last = torch.load(d / "model_4.pt", weights_only=False)["actor_state_dict"]
    assert any(not torch.equal(last[k], mean.state_dict()[k]) for k in last if k.startswith("mlp."))


def test_a_checkpoint_that_cannot_be_averaged_leaves_the_run_its_last_checkpoint_and_its_record(run, tmp_path, capsys):
    d = tmp_path / "corrupt_older"
    shutil.copytree(run.run_dir, d)
    config = yaml.safe_load((d / "config.yaml").read_text())
    (d / "config.yaml").write_text(yaml.safe_dump(config | {"average_checkpoints": 3}))
    (d / "model_1.pt").write_bytes(b"not a checkpoint")
    result = resume(d, iterations=1, command="pytest resume", show_progress=False)
    assert "model_1.pt: cannot average this checkpoint" in capsys.readouterr().err
    assert result.averaged_iterations is None
    bundle = load_bundle(d / "bundle")
    assert bundle.manifest.training.averaged_iterations is None and bundle.manifest.training.iterations == 4
    assert "end_time" in json.loads((d / "run.json").read_text())["sessions"][-1]  # the session's record is whole


def test_average_checkpoints_below_one_is_refused_in_one_line(tmp_path):
    path = tmp_path / "zero.yaml"
    path.write_text(yaml.safe_dump(TINY | {"average_checkpoints": 0}))
    with pytest.raises(ConfigError, match="average_checkpoints") as info:
        load_train_config(path)
    assert len(info.value.problems) == 1


def test_a_policy_that_observes_the_latency_gets_the_robots_figure_and_refuses_one_it_never_trained_on(
        tmp_path, run):
    from auscult.deploy.controllers import load_controller
    from auscult.deploy.line import DeployLine
    from auscult.deploy.pipeline import DeployPipeline
    from auscult.robots import load_robot
    from auscult.safety.limits import load_safety_limits, shipped_limits_path

    cfg = TrainConfig.model_validate({**TINY, "max_iterations": 1, "env": {"observe_command_latency": True}})
    bundle_dir = train(cfg, tmp_path / "lat", command="pytest lat", show_progress=False).bundle_dir
    bundle = load_bundle(bundle_dir)
    assert bundle.manifest.observes_command_latency and bundle.manifest.observation[-1].name == "command_latency_s"
    assert bundle.obs_size == load_bundle(run.bundle_dir).obs_size + 1
    robot, limits = load_robot("ur5e"), load_safety_limits(shipped_limits_path("ur5e"))
    ctl = load_controller("policy", bundle_dir, robot, 500.0, limits.force.desired_n)
    assert ctl.command_latency_s == robot.control.command_latency_s == pytest.approx(0.035)
    assert DeployPipeline(DeployLine(robot, limits), limits, ctl, 0.002).observations.size == bundle.obs_size
    assert load_controller("policy", run.bundle_dir, robot, 500.0, limits.force.desired_n).command_latency_s is None

    slow = robot.model_copy(update={"control": robot.control.model_copy(update={"command_latency_s": 0.1})})
    with pytest.raises(ConfigError, match=r"command latency of 100 ms, but this policy was trained at 20–60 ms only"):
        load_controller("policy", bundle_dir, slow, 500.0, limits.force.desired_n)


def test_train_wide_on_the_default_config_names_the_shipped_recipe(tmp_path):
    """`auscult train --randomize wide` alone trains `wide` from scratch; it says so and names the recipe the shipped
    policy came from."""
    result = CliRunner().invoke(app, ["train", "--randomize", "wide", "--iterations", "1", "--num-envs", "4",
                                      "--run-dir", str(tmp_path / "run")])
    assert result.exit_code == 0, result.output
    assert "is skipped" in result.stderr and "--init-from runs/robot" in result.stderr


RESIDUAL = {"controller": "pi_feedforward", "params": {"stiffness_scale": 0.8}, "authority": 0.5, "leak_s": 0.05}
"""A leak as short as 50 ms, so that the equivalence below would see a consumer that forgot it."""


@pytest.fixture(scope="module")
def residual_run(tmp_path_factory, tiny_cfg):
    cfg = tiny_cfg.with_overrides(env={"residual": RESIDUAL})
    return cfg, train(cfg, tmp_path_factory.mktemp("runs") / "residual", command="pytest residual",
                      show_progress=False)


def _applied_dz(env):
    applied, core_step = [], env.core.step
    env.core.step = lambda dz, *args: applied.append(np.array(dz)) or core_step(dz, *args)
    return applied


def test_a_residual_policy_adds_its_correction_to_its_base_as_in_training(residual_run):
    """The exported bundle names its base, and PolicyController (eval, deploy) applies base + filtered correction
    exactly as VecEnv.step did in training, on worlds of different latencies."""
    from auscult.controllers import PolicyController
    from auscult.controllers.context import ControllerContext

    cfg, run = residual_run
    bundle = load_bundle(run.bundle_dir)
    assert bundle.manifest.action.residual_on.model_dump() == RESIDUAL
    assert bundle.manifest.action.scale_m_per_unit == 0.5 * bundle.manifest.action.bound_m == 0.5 * cfg.env.action_bound_m
    env = AuscultationVecEnv(4, "narrow", cfg.env, seed=3)
    latency = env.core.params["command_latency_s"]
    assert np.ptp(latency) > 0.005
    applied = _applied_dz(env)
    with pytest.raises(ValueError, match="needs the robot facts"):
        PolicyController(bundle)
    controller = PolicyController(bundle, ControllerContext.for_env(cfg.env, latency, None))
    controller.reset(np.ones(4, dtype=bool))
    for _ in range(40):
        obs = env.get_observations()["policy"]
        expected = controller.act(env.core.actor_observation())  # the pipeline's float64 observation, as deployed
        env.step(torch.as_tensor(bundle.actions(obs.numpy()))[:, None])
        np.testing.assert_allclose(applied[-1], expected, rtol=1e-6, atol=1e-12)
    assert np.abs(np.concatenate(applied)).max() > 1e-6  # the base moved the tool: the test compares motion


def test_a_zero_correction_is_its_base_controller_told_each_worlds_latency(tiny_cfg):
    """With the network's output at zero (its near-zero initial mean) training starts from the base: the applied Δz
    is a standalone PI + FF's, told the latency each world drew, including after an episode ends."""
    from auscult.controllers.context import ControllerContext
    from auscult.controllers.pi_feedforward import PIFeedforwardConfig, PIFeedforwardController

    env_cfg = type(tiny_cfg.env).model_validate({**tiny_cfg.env.model_dump(), "episode_length_s": 0.05,
                                                 "residual": {"controller": "pi_feedforward"}})
    env = AuscultationVecEnv(3, "narrow", env_cfg, seed=5)
    applied = _applied_dz(env)
    first = env.core.params["command_latency_s"].copy()
    reference = PIFeedforwardController(PIFeedforwardConfig(), ControllerContext.for_env(env_cfg, first, None))
    for _ in range(40):  # 25 steps per episode: every world starts a second one, with a new latency
        env.get_observations()
        expected = reference.act(env.core.actor_observation())
        _obs, _reward, done, _extras = env.step(torch.zeros(3, 1))
        np.testing.assert_allclose(applied[-1], expected, rtol=1e-9, atol=1e-15)
        if done.any():
            reference.context.latency_s[done.numpy()] = env.core.params["command_latency_s"][done.numpy()]
            reference.reset(done.numpy())
    assert not np.allclose(env.core.params["command_latency_s"], first)  # the second episodes drew new arms


@pytest.mark.parametrize("leak_s", [0.0, 0.5])
def test_a_correction_with_a_steady_mean_offsets_the_force_only_without_the_leak(tiny_cfg, leak_s):
    """A correction that keeps a small mean c (Δz up each step) is a velocity the base's PI can only follow with a
    steady force error e = −c / (K_i·dt), K_i = pole·(1 + k̂·K_p)/k̂: on the paper patient (k = k̂ = 3800 N/m, where
    the feed-forward's surface estimate does not see the offset) 1 µm a step holds −0.376 N. With the leak the
    correction's displacement is bounded and the base's integral takes the error back to zero."""
    from auscult.controllers.pi_feedforward import PIFeedforwardConfig

    env_cfg = type(tiny_cfg.env).model_validate({
        **tiny_cfg.env.model_dump(), "episode_length_s": 9.0, "action_filter_time_constant_s": 0.0,
        "residual": {"controller": "pi_feedforward", "authority": 1.0, "leak_s": leak_s}})
    env = AuscultationVecEnv(1, "paper", env_cfg, seed=2)
    c_m = 1e-6
    base = PIFeedforwardConfig()
    k_hat = env.core.params["stiffness_n_per_m"][0]
    ki = base.force_pole_rad_per_s * (1.0 + base.kp_stiffness_ratio) / k_hat
    errors = []
    for _ in range(4000):  # 8 s: the last 4 s are one whole breath
        env.get_observations()
        _obs, _reward, done, extras = env.step(torch.full((1, 1), c_m / env_cfg.action_bound_m))
        assert not done.any()
        errors.append(float(env.core.contact_force_n[0] - env.core.params["desired_force_n"][0]))
    offset_n = float(np.mean(errors[-2000:]))
    if leak_s == 0.0:
        assert offset_n == pytest.approx(-c_m / (ki * env_cfg.control_dt_s), rel=0.15)
    else:
        assert abs(offset_n) < 0.03


def test_pi_feedforward_rereads_a_worlds_latency_at_its_reset():
    from auscult.controllers.context import ControllerContext
    from auscult.controllers.pi_feedforward import PIFeedforwardConfig, PIFeedforwardController, extrapolation_weights

    cfg = PIFeedforwardConfig()
    ctrl = PIFeedforwardController(cfg, ControllerContext.for_env(TrainConfig().env, [0.02, 0.05], None))
    kept = ctrl._weights[1].copy()
    ctrl.context.latency_s[0] = 0.06
    ctrl.reset(np.array([True, False]))
    horizon = 0.06 + cfg.lowpass_s + cfg.horizon_extra_s
    np.testing.assert_allclose(ctrl._weights[0], extrapolation_weights(ctrl.window_steps, 0.002, cfg.fit_degree,
                                                                       np.array([horizon]))[0])
    np.testing.assert_array_equal(ctrl._weights[1], kept)


def test_deploy_runs_a_residual_policy_with_its_base_told_the_robots_latency(residual_run):
    from auscult.deploy.controllers import load_controller
    from auscult.robots import load_robot

    _cfg, run = residual_run
    robot = load_robot("ur5e")
    deployed = load_controller("policy", run.bundle_dir, robot, 500.0, 5.0)
    base = deployed.controller.residual.base
    assert type(base).__name__ == "PIFeedforwardController" and base.config.stiffness_scale == 0.8
    np.testing.assert_array_equal(base.context.latency_s, [robot.control.command_latency_s])


def test_a_frozen_actor_keeps_its_weights_while_the_critic_learns(tiny_cfg, tmp_path):
    """`actor_frozen_iterations`: PPO trains only the critic over the first iterations, then both."""
    done = train(tiny_cfg.with_overrides(actor_frozen_iterations=2, max_iterations=3), tmp_path / "frozen",
                 show_progress=False)
    states = [torch.load(tmp_path / "frozen" / f"model_{i}.pt", weights_only=False) for i in range(3)]

    def weights(state, net):
        return {k: v for k, v in state[f"{net}_state_dict"].items() if not k.startswith("obs_normalizer")}

    for name, value in weights(states[0], "actor").items():
        assert torch.equal(value, weights(states[1], "actor")[name]), name
    assert any(not torch.equal(v, weights(states[2], "actor")[k]) for k, v in weights(states[1], "actor").items())
    assert any(not torch.equal(v, weights(states[1], "critic")[k]) for k, v in weights(states[0], "critic").items())
    assert done.iterations == 3


def test_the_anchor_shrinks_only_the_mean_head_by_lr_times_decay_and_not_while_frozen():
    """Decoupled decay: with a zero gradient Adam moves nothing, so after a step the head is exactly w·(1 − lr·d)."""
    from auscult.training.anchor import anchor_mean_head

    torch.manual_seed(0)
    net = torch.nn.Sequential(torch.nn.Linear(3, 4), torch.nn.ELU(), torch.nn.Linear(4, 1))
    optimizer = torch.optim.Adam(net.parameters(), lr=0.01)
    anchor_mean_head(net, optimizer, decay=5.0)
    before = [p.detach().clone() for p in net.parameters()]
    for p in net.parameters():
        p.grad = torch.zeros_like(p)
    optimizer.step()
    hidden_w, hidden_b, head_w, head_b = net.parameters()
    assert torch.equal(hidden_w, before[0]) and torch.equal(hidden_b, before[1])
    torch.testing.assert_close(head_w, before[2] * 0.95, rtol=0, atol=1e-7)
    torch.testing.assert_close(head_b, before[3] * 0.95, rtol=0, atol=1e-7)
    for p in net.parameters():
        p.requires_grad_(False)
    frozen = [p.clone() for p in net.parameters()]
    optimizer.step()
    assert all(torch.equal(p, q) for p, q in zip(net.parameters(), frozen))


def test_a_residual_anchored_without_limit_stays_its_base_and_an_unanchored_one_moves(tiny_cfg, tmp_path):
    """Through train(): a decay with lr·decay ≥ 1 zeroes the head after every update, so the exported policy's
    correction is exactly 0 (the base); without the decay the same run's correction is not."""
    heads = {}
    for decay in (0.0, 1e6):
        cfg = tiny_cfg.with_overrides(env={"residual": RESIDUAL}, actor={"hidden_dims": [16, 16],
                                                                         "output_init_gain": 0.0,
                                                                         "output_decay": decay})
        done = train(cfg, tmp_path / f"d{decay:g}", show_progress=False)
        state = torch.load(done.checkpoint, weights_only=False)["actor_state_dict"]
        last = sorted(k for k in state if k.startswith("mlp.") and k.endswith(".weight"))[-1]
        heads[decay] = state[last]
    assert torch.count_nonzero(heads[1e6]) == 0
    assert torch.count_nonzero(heads[0.0]) > 0


def test_an_anchor_without_a_residual_base_is_refused():
    with pytest.raises(ValueError, match="output_decay anchors a residual policy"):
        TrainConfig.model_validate({**TINY, "actor": {"output_decay": 1.0}})


@pytest.mark.parametrize("name", ["default", "residual", "residual_anchored", "residual_heartbeat", "wide_finetune"])
def test_every_shipped_training_config_validates_and_names_a_loadable_randomisation(name):
    from auscult.training.config import DEFAULT_CONFIG_PATH

    cfg = load_train_config(DEFAULT_CONFIG_PATH.parent / f"{name}.yaml")
    assert cfg.randomization().command_latency_s is not None
