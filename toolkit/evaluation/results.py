"""The results document of `auscult eval` (results.json): its schema, reading it, and the summaries that both the
report's tables and its figures are built from."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from auscult.config_io import read_json
from auscult.errors import ConfigError

RESULTS_SCHEMA = "auscult-eval-results/1"
LABELS = {"ppo": "PPO policy", "pi_feedforward": "PI + predictive FF", "pi": "PI", "avic": "AVIC (Duan 2018)",
          "explicit_force": "explicit force (Zhang 2020)"}


def load_results(path: str | Path) -> dict:
    """Read a results.json; a file that is not one is a one-line ConfigError."""
    path = Path(path)
    doc = read_json(path, "file not found")
    if not isinstance(doc, dict) or doc.get("schema") != RESULTS_SCHEMA:
        got = doc.get("schema") if isinstance(doc, dict) else type(doc).__name__
        raise ConfigError(f"{path}: schema {got!r} is not {RESULTS_SCHEMA!r}; is it a results.json of auscult eval?")
    return doc


def label(name: str) -> str:
    return LABELS.get(name, name)


def mean_of(record: dict, controller: str, metric: str) -> float | None:
    """A scenario's mean over seeds of one metric (None when missing or failed, or from a results.json older than
    the metric)."""
    entry = record.get("controllers", {}).get(controller)
    summary = None if entry is None else entry["summary"].get(metric)
    return None if summary is None else summary["mean"]


def grid_means(scenarios: Sequence[dict], controllers: Sequence[str]) -> dict[str, dict]:
    """Per controller: mean over scenarios of % within band and RMSE, worst scenario, episodes ended early.
    A failed scenario counts 0 % and is left out of the RMSE."""
    out = {}
    for c in controllers:
        band = [mean_of(s, c, "within_band_pct") if not s["error"] else 0.0 for s in scenarios]
        rmse = [mean_of(s, c, "rmse_n") for s in scenarios if not s["error"]]
        episodes = [e for s in scenarios if not s["error"] for e in s["controllers"].get(c, {}).get("episodes", [])]
        band = [0.0 if b is None else b for b in band]
        rmse = [r for r in rmse if r is not None]
        ceiling = [v for s in scenarios if not s["error"] and (v := mean_of(s, c, "offset_ceiling_pct")) is not None]
        out[c] = {"within_band_pct": float(np.mean(band)) if band else math.nan,
                  "offset_ceiling_pct": float(np.mean(ceiling)) if ceiling else None,
                  "worst_within_band_pct": float(np.min(band)) if band else math.nan,
                  "rmse_n": float(np.mean(rmse)) if rmse else math.nan,
                  "ended": sum(bool(e["ended_by_supervisor"]) for e in episodes), "episodes": len(episodes)}
    return out
