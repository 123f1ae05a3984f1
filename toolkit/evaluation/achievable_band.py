"""The "achievable band": how well each controller can hold ±0.5 N as the sensor gets noisier and the arm slower.

On the paper's nominal scenario (3800 N/m, ±1 cm, T = 4 s, 5 N), two one-factor sweeps, each with and without the
passive spring mount: F/T force noise from a perfect sensor to UR5e-built-in class at the UR5e's 35 ms latency, and
command latency from 0 to 60 ms at the paper preset's 0.3 N noise. The curve tells a user whether the built-in wrist
sensor is good enough or an external F/T sensor is needed, and what a faster interface would buy.

UR5e class: the built-in sensor's precision is ±3.5 N (docs/reference.md §7, second-hand figure); read as ±3σ that is
σ ≈ 1.2 N, as ±2σ σ ≈ 1.75 N — both levels are swept (an assumption, not a datasheet noise density).
"""

from __future__ import annotations

from auscult.evaluation.scenarios import Scenario, ScenarioEntry, resolve_scenario
from auscult.randomization import load_randomization

NOISE_LEVELS_N = (0.0, 0.3, 0.6, 1.2, 1.75)
"""Force noise std per axis [N]: perfect, the paper preset's filtered wrist sensor, and UR5e-class (±3.5 N as ±3σ,
±2σ)."""
UR5E_NOISE_N = (1.2, 1.75)
LATENCIES_S = (0.0, 0.01, 0.02, 0.035, 0.05, 0.06)
"""Command latency [s]: 0 to 60 ms, the UR5e's ≈ 35 ms among them."""
NOMINAL_LATENCY_S = 0.035
NOMINAL_NOISE_N = 0.3
BAND_SEEDS = (3000, 3001)
BAND_CYCLES = 2
"""Breaths per band episode: one to settle, one scored (keeps `auscult eval --grid paper` under 3 minutes)."""
BASE = "paper"


def band_points() -> list[dict]:
    """Every point of the sweeps: {'sweep', 'value', 'spring_mount', 'scenario'} (the shared nominal point is one
    scenario used by both sweeps)."""
    points = []
    for mount in (False, True):
        for noise in NOISE_LEVELS_N:
            points.append({"sweep": "noise", "value": noise, "spring_mount": mount,
                           "scenario": _name(noise, NOMINAL_LATENCY_S, mount)})
        for latency in LATENCIES_S:
            points.append({"sweep": "latency", "value": latency, "spring_mount": mount,
                           "scenario": _name(NOMINAL_NOISE_N, latency, mount)})
    return points


def band_scenarios(cycles: int = BAND_CYCLES) -> list[Scenario]:
    """The distinct scenarios behind `band_points`, in point order."""
    base = load_randomization(BASE)
    seen: dict[str, Scenario] = {}
    for p in band_points():
        if p["scenario"] in seen:
            continue
        noise = p["value"] if p["sweep"] == "noise" else NOMINAL_NOISE_N
        latency = p["value"] if p["sweep"] == "latency" else NOMINAL_LATENCY_S
        entry = ScenarioEntry(name=p["scenario"], values={"noise": noise, "latency": latency},
                              spring_mount=p["spring_mount"])
        seen[p["scenario"]] = resolve_scenario(entry, base, BASE, cycles)
    return list(seen.values())


def _name(noise_n: float, latency_s: float, mount: bool) -> str:
    return f"noise={noise_n:g} latency={latency_s:g}" + (" spring mount" if mount else "")
