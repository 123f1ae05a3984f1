"""`auscult bench eval`: an evaluation grid with one worker process and with one per core, side by side.

Alternating runs (1, N, 1, N, ...) so a noisy machine's drift falls on both; it prints each wall time, the ratio of
the means and whether every number in the results matched (worlds do not interact, so they must).
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path
from typing import Any

from auscult.sim.core import available_cores
from auscult.evaluation.evaluate import EvalRequest, run_evaluation


def _numbers(doc: dict) -> str:
    return json.dumps([[s["name"], s["error"], s["controllers"]] for s in doc["scenarios"]], sort_keys=True)


def run_eval_benchmark(grid: str = "paper", repeats: int = 2) -> dict[str, Any]:
    parallel = len(available_cores())
    walls: dict[int, list[float]] = {1: [], parallel: []}
    numbers = set()
    for _ in range(repeats):
        for workers in (1, parallel):
            with tempfile.TemporaryDirectory() as out:
                start = time.perf_counter()
                doc = run_evaluation(EvalRequest(policy_dir=None, grid=grid, out_dir=Path(out), band=False,
                                                 command="auscult bench eval", workers=workers))
                walls[workers].append(time.perf_counter() - start)
            numbers.add(_numbers(doc))
    mean = {w: sum(v) / len(v) for w, v in walls.items()}
    return {"grid": grid, "workers": parallel, "wall_s": {str(w): v for w, v in walls.items()},
            "ratio": mean[parallel] / mean[1], "identical_results": len(numbers) == 1}


def format_eval_benchmark(result: dict[str, Any]) -> str:
    one, many = (result["wall_s"][k] for k in ("1", str(result["workers"])))
    return (f"eval --grid {result['grid']} --no-band, every controller: 1 worker "
            f"{' / '.join(f'{w:.1f}' for w in one)} s, {result['workers']} workers "
            f"{' / '.join(f'{w:.1f}' for w in many)} s wall; ratio of means {result['ratio']:.2f}; identical "
            f"results: {'yes' if result['identical_results'] else 'NO'}")
