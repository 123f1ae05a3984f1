"""Decoupled weight decay of the action mean's last layer toward zero, for a residual policy.

On a residual policy a zero mean head is the base controller. docs/training.md (recipes F–H) measured PPO's updates
on these batches as mostly noise: Adam turns a noise-dominated gradient into full-size steps, and the correction
walked away from a base that already held the servo family. Shrinking the head by lr·decay after every optimiser
step (AdamW's decoupled decay, Loshchilov & Hutter 2019, on one layer only) bounds that walk: a random walk of
Adam-sized steps settles near sqrt(lr / (2·decay)) per weight, while a gradient that keeps its sign holds a weight
near 1 / decay. The correction has to keep earning its size.
"""

from __future__ import annotations

import torch
from torch import nn

from auscult.training.model import last_linear


def anchor_mean_head(actor: nn.Module, optimizer: torch.optim.Optimizer, decay: float) -> None:
    """After each `optimizer` step, scale `actor`'s last linear layer (weights and bias) by 1 − lr·`decay`.

    The layer is skipped while the actor is frozen (no gradient), so a critic warm-up leaves it where it started.
    """
    if decay <= 0:
        return
    last = last_linear(actor)

    def shrink(opt: torch.optim.Optimizer, *_: object) -> None:
        if not last.weight.requires_grad:
            return
        factor = 1.0 - opt.param_groups[0]["lr"] * decay
        with torch.no_grad():
            last.weight.mul_(max(factor, 0.0))
            last.bias.mul_(max(factor, 0.0))

    optimizer.register_step_post_hook(shrink)
