"""Evaluation: scenario grids, the batched runner, metrics, fair baseline tuning and robustness reports."""
