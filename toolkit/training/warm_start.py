"""Warm start: a new run's actor and critic from another run's checkpoint, with new observation inputs added.

Why: the recipe that learns the paper's patient best (many small batches) is not the one that learns `wide` best
(more worlds per iteration), and `wide` is learnt better with an input the first stages need not have (the arm's
command latency). Resuming cannot change a run's observation; a warm start can, without retraining what the first
run learnt. Each input the source lacks enters with zero weights into the first layers, so the policy starts out
acting exactly as the source's, and its normaliser statistics are seeded from the new run's first observation across
its worlds (a constant seed would leave the input a zero spread, and a later change in it would reach the network
as thousands of standard deviations). The optimiser's state (Adam's moments, the adaptive learning rate) continues
too, widened with zeros: a fresh Adam at the config's initial learning rate takes its first steps at full size on
a policy that is already good.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import torch

from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.observations import ObservationTerm

FIRST_LAYER = "mlp.0.weight"
NORMALIZER = ("obs_normalizer._mean", "obs_normalizer._var", "obs_normalizer._std")


def _starts(terms: tuple[ObservationTerm, ...]) -> dict[str, tuple[int, int]]:
    """Each term's (first column, size) in an observation laid out as `terms`."""
    starts, index = {}, 0
    for term in terms:
        starts[term.name] = (index, term.size)
        index += term.size
    return starts


def column_sources(source: tuple[ObservationTerm, ...], target: tuple[ObservationTerm, ...]) -> list[int | None]:
    """For each column of the target observation, the source column it continues, or None for a new input.

    The target must hold every source term, unchanged in size and in the same order; anything else (a different
    history length, a removed term) is a different policy, not an extended one.
    """
    starts = _starts(source)
    columns: list[int | None] = []
    kept = []
    for term in target:
        if term.name in starts:
            start, size = starts[term.name]
            if size != term.size:
                raise ConfigError(f"--init-from: observation term {term.name} has {size} values in the source run and "
                                  f"{term.size} in this one; only new terms can be added")
            columns += list(range(start, start + size))
            kept.append(term.name)
        else:
            columns += [None] * term.size
    if kept != [term.name for term in source]:
        missing = [term.name for term in source if term.name not in kept]
        raise ConfigError(f"--init-from: this run's observation drops or reorders the source's terms "
                          f"({', '.join(missing) or 'order'}); only new terms can be added")
    return columns


def _widen_columns(matrix: torch.Tensor, columns: list[int | None]) -> torch.Tensor:
    """`matrix` (rows × source inputs) as rows × target inputs: the source's columns moved, zeros for new ones."""
    old = [i for i, c in enumerate(columns) if c is not None]
    widened = matrix.new_zeros((matrix.shape[0], len(columns)))
    widened[:, old] = matrix[:, [c for c in columns if c is not None]]
    return widened


def sampled_sources(source: tuple[ObservationTerm, ...], target: tuple[ObservationTerm, ...]) -> dict[int, int]:
    """Target column -> source column, for each new history sample of a term the source observes (`sampled_from`)."""
    starts = _starts(source)
    return {column: starts[term.sampled_from][0] for term, (first, size) in zip(target, _starts(target).values())
            if term.name not in starts and term.sampled_from in starts for column in range(first, first + size)}


def _widened(state: dict[str, torch.Tensor], columns: list[int | None], first_obs: torch.Tensor,
             sampled: dict[int, int]) -> dict:
    """`state` with its input widened to `columns`: zero weights for the new inputs, and normaliser statistics from
    the sampled term (`sampled`) or else from the batch."""
    new = [i for i, c in enumerate(columns) if c is None]
    out = dict(state)
    out[FIRST_LAYER] = _widen_columns(state[FIRST_LAYER], columns)
    if NORMALIZER[0] in state:
        mean = first_obs[:, new].mean(dim=0)
        var = first_obs[:, new].var(dim=0, unbiased=False)
        for key, fresh in zip(NORMALIZER, (mean, var, var.sqrt()), strict=True):
            out[key] = _widen_columns(state[key], columns)  # (1, inputs): one row, widened like the weights
            out[key][:, new] = fresh.to(out[key].dtype)
            for target, source in sampled.items():
                out[key][:, target] = state[key][:, source]
    return out


def added_terms(source_env: EnvConfig, target_env: EnvConfig) -> list[str]:
    """The observation terms a warm start from `source_env` to `target_env` adds; ConfigError if it cannot."""
    source, target = source_env.actor_terms(), target_env.actor_terms()
    column_sources(source, target)
    return [t.name for t in target if t.name not in {s.name for s in source}]


def _widened_optimizer(runner: Any, state: dict, actor_columns: list[int | None],
                       critic_columns: list[int | None]) -> dict:
    """The source's optimiser state for this run's parameters (actor's, then critic's, as rsl-rl's PPO orders them):
    the moments of each first-layer weight widened like the weight itself."""
    params = runner.alg.optimizer.param_groups[0]["params"]
    first = {id(runner.alg.get_policy().state_dict(keep_vars=True)[FIRST_LAYER]): actor_columns,
             id(runner.alg.critic.state_dict(keep_vars=True)[FIRST_LAYER]): critic_columns}
    moments = {}
    for index, values in state["state"].items():
        columns = first.get(id(params[index]))
        moments[index] = values if columns is None else {
            key: _widen_columns(v, columns) if key in ("exp_avg", "exp_avg_sq") else v for key, v in values.items()}
    return {**state, "state": moments}


def warm_start(runner: Any, checkpoint: Path, source_env: EnvConfig, target_env: EnvConfig,
               first_obs: dict[str, torch.Tensor]) -> list[str]:
    """Load `checkpoint`'s actor and critic into `runner`, widened to this run's observation; the added terms."""
    terms = source_env.actor_terms(), target_env.actor_terms()
    actor_columns = column_sources(*terms)
    source_width = sum(t.size for t in terms[0])
    privileged = first_obs["critic"].shape[1] - len(actor_columns)
    critic_columns = actor_columns + list(range(source_width, source_width + privileged))
    sampled = sampled_sources(*terms)
    try:
        loaded = torch.load(checkpoint, weights_only=False, map_location="cpu")
        states = {"actor_state_dict": _widened(loaded["actor_state_dict"], actor_columns, first_obs["policy"].cpu(),
                                               sampled),
                  "critic_state_dict": _widened(loaded["critic_state_dict"], critic_columns,
                                                first_obs["critic"].cpu(), sampled),
                  "optimizer_state_dict": _widened_optimizer(runner, loaded["optimizer_state_dict"],
                                                             actor_columns, critic_columns)}
        runner.alg.load(states, {"actor": True, "critic": True, "optimizer": True}, strict=True)
    except (OSError, RuntimeError, KeyError, EOFError, IndexError, pickle.UnpicklingError) as exc:
        why = str(exc).splitlines()[0]
        raise ConfigError(f"{checkpoint}: cannot warm-start from this checkpoint ({why})") from None
    return added_terms(source_env, target_env)

