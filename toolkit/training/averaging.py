"""A bundle's actor as the mean of a run's latest checkpoints (stochastic weight averaging, Izmailov et al. 2018).

Why: late in a residual run the KL-adaptive step size swings over a decade between updates, and checkpoints 50
iterations apart differ on a slice of the patients: one seed of recipe N held 3 s breaths at 99 % in band at
iteration 850, 38 % at 950 and 46 % at 1050, and the mean of its last five checkpoints' weights held 96 %
(docs/training.md, recipe N averaged). The mean of weights from one basin is steadier than any one of them.

Only the network's weights are averaged; the input normaliser and the action std are the last checkpoint's. Late in
a run the normaliser has seen millions of samples and barely moves between checkpoints, so the weights of all of
them read their inputs on the same scale. The checkpoints stay as trained, so a resumed run continues from its last
checkpoint's own weights.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import torch

from auscult.errors import ConfigError

UNREADABLE_CHECKPOINT = (OSError, RuntimeError, KeyError, EOFError, pickle.UnpicklingError)
"""What torch.load and load_state_dict raise on a missing, truncated or foreign checkpoint file."""

AVERAGED_PREFIX = "mlp."
"""The actor's state-dict entries that are averaged: its MLP's weights and biases (rsl-rl's MLPModel)."""


def window(iterations: list[int], last: int, count: int, save_interval: int) -> list[int]:
    """The checkpoints to average up to `last`, oldest first: `last` and the `count` − 1 latest before it on the
    `save_interval` grid. Off-grid files (a session's final checkpoint, 699 beside 700; a Ctrl-C one) would crowd
    the window with near twins; fewer when the run has fewer."""
    before = sorted(it for it in iterations if it < last and it % save_interval == 0)
    return [*before[max(0, len(before) - (count - 1)):], last] if count > 1 else [last]


def average_actor(actor: torch.nn.Module, checkpoints: list[Path]) -> None:
    """Set `actor`'s network weights to their mean over `checkpoints` (rsl-rl checkpoint files), in file order;
    ConfigError (one line) for a file that is unreadable or holds another network."""
    own = actor.state_dict()
    names = [name for name in own if name.startswith(AVERAGED_PREFIX)]
    states = []
    for path in checkpoints:
        try:
            state = torch.load(path, map_location="cpu", weights_only=False)["actor_state_dict"]
        except UNREADABLE_CHECKPOINT as exc:
            raise ConfigError(f"{path}: cannot average this checkpoint ({str(exc).splitlines()[0]})") from None
        wrong = [n for n in names if n not in state or state[n].shape != own[n].shape]
        if wrong:
            raise ConfigError(f"{path}: cannot average this checkpoint (its actor differs from the run's: {wrong[0]})")
        states.append(state)
    for name in names:
        own[name] = (sum(state[name] for state in states) / len(states)).to(own[name].device)
    actor.load_state_dict(own)
