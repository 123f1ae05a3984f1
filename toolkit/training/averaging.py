"""A bundle's actor as the mean of a run's latest checkpoints (stochastic weight averaging, Izmailov et al. 2018).

Why: late in a residual run the KL-adaptive step size swings over a decade between updates, and checkpoints 50
iterations apart differ on a slice of the patients: one seed of recipe N held 3 s breaths at 99 % in band at
iteration 850, 38 % at 950 and 46 % at 1050, and the mean of its last five checkpoints' weights held 96 %
(docs/training.md, recipe N with averaging). The mean of weights from one basin is steadier than any one of them.

Only the network's weights are averaged; the input normaliser and the action std are the last checkpoint's. The
checkpoints stay as trained, so a resumed run continues from its last checkpoint's own weights.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import torch

from auscult.errors import ConfigError

AVERAGED_PREFIX = "mlp."
"""The actor's state-dict entries that are averaged: its MLP's weights and biases (rsl-rl's MLPModel)."""


def latest_iterations(iterations: list[int], last: int, count: int) -> list[int]:
    """The `count` latest of a run's checkpoint `iterations` up to `last` (which must be one), oldest first; fewer
    when the run has fewer."""
    if last not in iterations:
        raise ConfigError(f"no checkpoint model_{last}.pt to average up to")
    return sorted(it for it in iterations if it <= last)[-count:]


def average_actor(actor: torch.nn.Module, checkpoints: list[Path]) -> None:
    """Set `actor`'s network weights to their mean over `checkpoints` (rsl-rl checkpoint files), in file order."""
    states = []
    for path in checkpoints:
        try:
            states.append(torch.load(path, map_location="cpu", weights_only=False)["actor_state_dict"])
        except (OSError, RuntimeError, KeyError, EOFError, pickle.UnpicklingError) as exc:
            raise ConfigError(f"{path}: cannot average this checkpoint ({str(exc).splitlines()[0]})") from None
    own = actor.state_dict()
    for name, value in own.items():
        if name.startswith(AVERAGED_PREFIX):
            own[name] = (sum(state[name] for state in states) / len(states)).to(value.device)
    actor.load_state_dict(own)
