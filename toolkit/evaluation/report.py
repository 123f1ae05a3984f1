"""report.md and a self-contained report.html from a results document (results.json) alone.

Figures (matplotlib, Agg): force tracking like the paper's Fig. 6 (desired vs true contact force), surface
deformation like Fig. 7, the controller comparison like Fig. 8 (force error overlay and per-scenario bars with 95 %
confidence intervals over seeds), heat maps of % within band and RMSE over stiffness × period per controller like
Fig. 9, and the achievable-band curves. In report.html every image is embedded (base64 PNG); report.md links the
same PNGs, written to figures/. Tables are built once as rows and rendered to both formats.
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from auscult.config_io import read_json
from auscult.errors import ConfigError
from auscult.evaluation.metrics import summarize

RESULTS_SCHEMA = "auscult-eval-results/1"

EVIDENCE_NOTE = ("**Simulation evidence only.** Every number here comes from a MuJoCo model of a UR5e and a "
                 "spring-damper chest. It supports deciding whether a policy is worth a supervised dry run; it is "
                 "not evidence of safety or performance on a person.")
LABELS = {"ppo": "PPO policy", "pi_feedforward": "PI + predictive FF", "pi": "PI", "avic": "AVIC (Duan 2018)",
          "explicit_force": "explicit force (Zhang 2020)"}
STYLE = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
         "table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:3px 7px;"
         "text-align:right}th{background:#eee}td:first-child,th:first-child{text-align:left}img{max-width:100%}"
         ".note{background:#fff4d6;border-left:4px solid #e0a800;padding:.6em 1em}")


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


# -- tables ------------------------------------------------------------------------------------------------------------
def _fmt(value, digits: int = 2, scale: float = 1.0) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return f"{value * scale:.{digits}f}"


def _pm(summary: dict, digits: int = 1, scale: float = 1.0, signed: bool = False) -> str:
    if summary["mean"] is None:
        return "–"
    ci = "" if summary["ci95"] is None else f" ± {summary['ci95'] * scale:.{digits}f}"
    return f"{summary['mean'] * scale:{'+' if signed else ''}.{digits}f}{ci}"


def ranking_table(doc: dict) -> list[list[str]]:
    means = grid_means(doc["scenarios"], doc["controllers"])
    order = sorted(means, key=lambda c: (-means[c]["within_band_pct"], means[c]["rmse_n"]))
    best_counts = {c: 0 for c in doc["controllers"]}
    for s in doc["scenarios"]:
        rmses = {c: mean_of(s, c, "rmse_n") for c in doc["controllers"] if not s["error"]}
        rmses = {c: r for c, r in rmses.items() if r is not None}
        if rmses:
            best_counts[min(rmses, key=rmses.get)] += 1
    rows = [["rank", "controller", "% within ±0.5 N (mean over scenarios)", "worst scenario %", "RMSE [N]",
             "lowest RMSE in", "ended by supervisor"]]
    for rank, c in enumerate(order, 1):
        m = means[c]
        rows.append([str(rank), label(c), _fmt(m["within_band_pct"], 1), _fmt(m["worst_within_band_pct"], 1),
                     _fmt(m["rmse_n"], 3), f"{best_counts[c]}/{len(doc['scenarios'])}",
                     f"{m['ended']}/{m['episodes']}"])
    return rows


def scenario_table(doc: dict, scenarios: Sequence[dict], metric: str, digits: int) -> list[list[str]]:
    rows = [["scenario", *map(label, doc["controllers"])]]
    for s in scenarios:
        if s["error"]:
            rows.append([s["name"], *([f"failed: {s['error']}"] + [""] * (len(doc["controllers"]) - 1))])
            continue
        rows.append([s["name"], *(_pm(s["controllers"][c]["summary"][metric], digits) if c in s["controllers"]
                                  else "–" for c in doc["controllers"])])
    return rows


def other_metrics_table(doc: dict) -> list[list[str]]:
    """Per controller, the other metrics averaged over the grid's scenarios."""
    specs = [("max_abs_error_n", "max |error| [N]", 2, 1.0), ("mean_force_n", "mean force [N]", 2, 1.0),
             ("settling_time_s", "settling time [s]", 2, 1.0), ("max_deformation_m", "max deformation [mm]", 2, 1e3),
             ("chatter_rms_n", "chatter > 5 Hz [N rms]", 3, 1.0), ("interventions", "interventions", 0, 1.0)]
    rows = [["controller", *(title for _, title, _, _ in specs), "settled episodes"]]
    for c in doc["controllers"]:
        cells = []
        for metric, _, digits, scale in specs:
            values = [mean_of(s, c, metric) for s in doc["scenarios"] if not s["error"]]
            values = [v for v in values if v is not None]
            cells.append(_fmt(float(np.mean(values)) if values else None, digits, scale))
        settled = [e["settling_time_s"] is not None for s in doc["scenarios"] if not s["error"]
                   for e in s["controllers"].get(c, {}).get("episodes", [])]
        rows.append([label(c), *cells, f"{sum(settled)}/{len(settled)}"])
    return rows


def conditions_table(scenarios: Sequence[dict]) -> list[list[str]]:
    rows = [["scenario", "base preset", "pinned", "latency [ms]", "F/T noise [N]", "mount", "event",
             "still randomised"]]
    for s in scenarios:
        pinned = ", ".join(f"{k}={v:g}" for k, v in s["pinned"].items())
        noise = "random" if s["ft_force_noise_n"] is None else f"{s['ft_force_noise_n']:g}"
        step = s["stiffness_step"]
        event = f"stiffness ×{step['scale']:g} at {step['at_cycles']:g} T" if step else ""
        rows.append([s["name"], s["base"], pinned, f"{s['latency_s'] * 1e3:g}", noise,
                     "yes" if s["spring_mount"] else "no", event, ", ".join(s["randomized_terms"]) or "nothing"])
    return rows


def band_table(doc: dict) -> list[list[str]]:
    band = doc["achievable_band"]
    by_name = {s["name"]: s for s in band["scenarios"]}
    rows = [["sweep", "value", "mount", *(f"{label(c)} % / RMSE" for c in doc["controllers"])]]
    for p in band["points"]:
        s = by_name[p["scenario"]]
        unit = "N" if p["sweep"] == "noise" else "ms"
        value = p["value"] if p["sweep"] == "noise" else p["value"] * 1e3
        cells = []
        for c in doc["controllers"]:
            b, r = mean_of(s, c, "within_band_pct"), mean_of(s, c, "rmse_n")
            cells.append("failed" if s["error"] else f"{_fmt(b, 0)} / {_fmt(r, 2)}")
        rows.append([p["sweep"], f"{value:g} {unit}", "spring" if p["spring_mount"] else "rigid", *cells])
    return rows


def tuning_table(doc: dict) -> list[list[str]]:
    rows = [["baseline", "parameters", "budget", "designed % / RMSE", "chosen % / RMSE", "tuned on"]]
    for c in doc["controllers"]:
        entry = doc["baselines"].get(c)
        if entry is None:
            continue
        params = ", ".join(f"{k}={v:.4g}" for k, v in entry["params"].items())
        t = entry["tuning"]
        if t is None:
            rows.append([label(c), params, "–", "designed defaults, not tuned", "", ""])
            continue
        rows.append([label(c), params, f"{t['budget_parameter_sets']} sets",
                     f"{t['designed']['within_band_pct']:.1f} / {t['designed']['rmse_n']:.2f}",
                     f"{t['chosen']['within_band_pct']:.1f} / {t['chosen']['rmse_n']:.2f}",
                     f"{t['scenarios']}; seeds {t['seeds']}; {t['date']}"])
    return rows


def _md_table(rows: list[list[str]]) -> str:
    cells = [[c.replace("|", "\\|") for c in r] for r in rows]
    return "\n".join(["| " + " | ".join(cells[0]) + " |", "|" + "---|" * len(cells[0]),
                      *("| " + " | ".join(r) + " |" for r in cells[1:])]) + "\n"


def _html_table(rows: list[list[str]]) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows[1:])
    return f"<table><tr>{head}</tr>{body}</table>\n"


# -- figures -----------------------------------------------------------------------------------------------------------
def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    _pyplot().close(fig)
    return buf.getvalue()


def _colors(controllers: Sequence[str]) -> dict[str, str]:
    palette = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf"]
    return {c: palette[i % len(palette)] for i, c in enumerate(controllers)}


def fig_traces(doc: dict, scenario: str) -> bytes | None:
    """Fig. 6: desired vs true contact force, one panel per controller."""
    traces = [t for t in doc["traces"] if t["scenario"] == scenario]
    if not traces:
        return None
    plt = _pyplot()
    colors = _colors(doc["controllers"])
    fig, axes = plt.subplots(len(traces), 1, figsize=(9, 1.7 * len(traces) + 0.6), sharex=True, squeeze=False)
    for ax, t in zip(axes[:, 0], traces):
        time_s = np.arange(len(t["force_n"])) * t["dt_s"]
        d = t["desired_force_n"]
        ax.axhspan(d - doc["band_n"], d + doc["band_n"], color="#ccc", alpha=0.5, lw=0)
        ax.plot(time_s, np.full_like(time_s, d), "k--", lw=1, label="desired")
        ax.plot(time_s, t["force_n"], color=colors.get(t["controller"]), lw=1, label="measured (true contact)")
        if t["ended_at_s"] is not None:
            ax.axvline(t["ended_at_s"], color="k", lw=1, ls=":")
        ax.set_ylabel("force [N]")
        ax.set_ylim(max(0.0, d - 4), d + 4)
        ax.set_title(label(t["controller"]), fontsize=9, loc="left")
    axes[0, 0].legend(loc="upper right", fontsize=7)
    axes[-1, 0].set_xlabel("time since hand-over [s]")
    fig.suptitle(f"Force tracking, {scenario} (seed {traces[0]['seed']}; grey: ±{doc['band_n']} N)", fontsize=10)
    return _png(fig)


def _overlay(doc: dict, scenario: str, series, ylabel: str, title: str, band: bool) -> bytes | None:
    """Every controller's kept trace of one scenario on one axis; series(trace) gives the values."""
    traces = [t for t in doc["traces"] if t["scenario"] == scenario]
    if not traces:
        return None
    plt = _pyplot()
    colors = _colors(doc["controllers"])
    fig, ax = plt.subplots(figsize=(9, 3))
    for t in traces:
        values = series(t)
        ax.plot(np.arange(len(values)) * t["dt_s"], values, color=colors.get(t["controller"]), lw=0.8,
                label=label(t["controller"]))
    if band:
        ax.axhspan(-doc["band_n"], doc["band_n"], color="#ccc", alpha=0.5, lw=0)
        ax.set_ylim(-4, 4)
    ax.set_xlabel("time since hand-over [s]")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, ncol=3)
    ax.set_title(f"{title}, {scenario}", fontsize=10)
    return _png(fig)


def fig_deformation(doc: dict, scenario: str) -> bytes | None:
    """Fig. 7: skin indentation under each controller."""
    return _overlay(doc, scenario, lambda t: np.asarray(t["deformation_m"]) * 1e3, "surface deformation [mm]",
                    "Surface deformation", band=False)


def fig_error_overlay(doc: dict, scenario: str) -> bytes | None:
    """Fig. 8 (traces): force error of every controller in one scenario."""
    return _overlay(doc, scenario, lambda t: np.asarray(t["force_n"]) - t["desired_force_n"], "force error [N]",
                    "Force error", band=True)


def fig_comparison(doc: dict) -> bytes:
    """Fig. 8: per scenario, % within band and RMSE of every controller (95 % CI over seeds)."""
    plt = _pyplot()
    colors = _colors(doc["controllers"])
    scenarios = [s for s in doc["scenarios"] if not s["error"]]
    names = [s["name"] for s in scenarios]
    width = 0.8 / max(len(doc["controllers"]), 1)
    fig, axes = plt.subplots(2, 1, figsize=(max(8, 0.9 * len(names) + 3), 6), sharex=True)
    x = np.arange(len(names))
    for k, c in enumerate(doc["controllers"]):
        for ax, metric, (lo, hi) in zip(axes, ("within_band_pct", "rmse_n"), ((0.0, 100.0), (0.0, np.inf))):
            summaries = [s["controllers"].get(c, {}).get("summary", {}).get(metric) for s in scenarios]
            mean = np.array([np.nan if m is None or m["mean"] is None else m["mean"] for m in summaries])
            ci = np.array([0.0 if m is None or m["ci95"] is None else m["ci95"] for m in summaries])
            # A t interval over 2-3 seeds can reach past 100 % or below 0 N: draw it up to the metric's range.
            whiskers = np.nan_to_num([np.minimum(ci, mean - lo), np.minimum(ci, hi - mean)])
            ax.bar(x + (k - (len(doc["controllers"]) - 1) / 2) * width, mean, width, yerr=whiskers, capsize=2,
                   color=colors[c], label=label(c))
    axes[0].set_ylabel("% within ±0.5 N")
    axes[0].set_ylim(0, 105)
    axes[1].set_ylabel("RMSE [N]")
    axes[0].legend(fontsize=7, ncol=3)
    axes[1].set_xticks(x, names, rotation=45 if len(names) > 4 else 0, ha="right" if len(names) > 4 else "center",
                       fontsize=7)
    fig.suptitle("Controller comparison (bars: mean over seeds, whiskers: 95 % CI within the metric's range)",
                 fontsize=10)
    return _png(fig)


def heatmap_axes(scenarios: Sequence[dict]) -> tuple[list[float], list[float]] | None:
    """Distinct stiffness and period values when the grid spans at least 2 × 2 of them."""
    ks = sorted({s["pinned"].get("stiffness_n_per_m") for s in scenarios} - {None})
    ts = sorted({s["pinned"].get("period_s") for s in scenarios} - {None})
    return (ks, ts) if len(ks) >= 2 and len(ts) >= 2 else None


def fig_heatmaps(doc: dict) -> bytes | None:
    """Fig. 9: % within band and RMSE over stiffness × period, per controller (other factors averaged)."""
    axes_values = heatmap_axes(doc["scenarios"])
    if axes_values is None:
        return None
    ks, ts = axes_values
    plt = _pyplot()
    n = len(doc["controllers"])
    fig, axes = plt.subplots(2, n, figsize=(2.6 * n + 1, 5.4), squeeze=False)
    for col, c in enumerate(doc["controllers"]):
        for row, (metric, cmap, vmin, vmax) in enumerate((("within_band_pct", "viridis", 0, 100),
                                                          ("rmse_n", "magma_r", 0, 3))):
            grid = np.full((len(ks), len(ts)), np.nan)
            for i, k in enumerate(ks):
                for j, t in enumerate(ts):
                    cell = [s for s in doc["scenarios"] if s["pinned"].get("stiffness_n_per_m") == k
                            and s["pinned"].get("period_s") == t]
                    vals = [(0.0 if metric == "within_band_pct" else None) if s["error"] else mean_of(s, c, metric)
                            for s in cell]
                    vals = [v for v in vals if v is not None]
                    grid[i, j] = np.mean(vals) if vals else np.nan
            ax = axes[row, col]
            ax.imshow(grid, cmap=cmap, vmin=vmin, vmax=vmax, origin="lower", aspect="auto")
            for i in range(len(ks)):
                for j in range(len(ts)):
                    if not np.isnan(grid[i, j]):
                        ax.text(j, i, f"{grid[i, j]:.0f}" if row == 0 else f"{grid[i, j]:.2f}", ha="center",
                                va="center", fontsize=8, color="w" if row == 0 and grid[i, j] < 60 else "k")
            ax.set_xticks(range(len(ts)), [f"{t:g}" for t in ts], fontsize=7)
            ax.set_yticks(range(len(ks)), [f"{k:g}" for k in ks], fontsize=7)
            if row == 0:
                ax.set_title(label(c), fontsize=8)
            if col == 0:
                ax.set_ylabel(("% within ±0.5 N" if row == 0 else "RMSE [N]") + "\nstiffness [N/m]", fontsize=8)
            if row == 1:
                ax.set_xlabel("period [s]", fontsize=8)
    fig.suptitle("Over stiffness × period (mean over seeds and other factors)", fontsize=10)
    return _png(fig)


def fig_band(doc: dict) -> bytes | None:
    """Achievable band: % within band and RMSE against F/T noise and command latency, rigid and spring mount."""
    band = doc.get("achievable_band")
    if not band:
        return None
    plt = _pyplot()
    colors = _colors(doc["controllers"])
    by_name = {s["name"]: s for s in band["scenarios"]}
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5))
    for col, sweep in enumerate(("noise", "latency")):
        for mount, style in ((False, "-"), (True, "--")):
            points = [p for p in band["points"] if p["sweep"] == sweep and p["spring_mount"] == mount]
            x = [p["value"] * (1e3 if sweep == "latency" else 1.0) for p in points]
            for c in doc["controllers"]:
                for row, metric in enumerate(("within_band_pct", "rmse_n")):
                    y = [(0.0 if metric == "within_band_pct" else np.nan) if by_name[p["scenario"]]["error"]
                         else mean_of(by_name[p["scenario"]], c, metric) for p in points]
                    y = [np.nan if v is None else v for v in y]
                    axes[row, col].plot(x, y, style, marker="o", ms=3, color=colors[c],
                                        label=f"{label(c)}{' (spring)' if mount else ''}")
        for row in range(2):
            ax = axes[row, col]
            if sweep == "latency":
                ax.axvline(band["nominal_latency_s"] * 1e3, color="k", lw=1, ls=":")
                ax.text(band["nominal_latency_s"] * 1e3, 0.98, " UR5e ≈ 35 ms", transform=ax.get_xaxis_transform(),
                        fontsize=7, va="top")
            else:
                for level in band["ur5e_noise_n"]:
                    ax.axvline(level, color="k", lw=1, ls=":")
                ax.text(band["ur5e_noise_n"][0], 0.02, "UR5e built-in (±3.5 N) ", transform=ax.get_xaxis_transform(),
                        fontsize=7, va="bottom", ha="right")
            ax.set_ylabel("% within ±0.5 N" if row == 0 else "RMSE [N]")
            ax.set_xlabel("F/T force noise σ [N] (35 ms latency)" if sweep == "noise"
                          else "command latency [ms] (0.3 N noise)")
        axes[0, col].set_ylim(0, 105)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(doc["controllers"]), fontsize=7,
               bbox_to_anchor=(0.5, -0.06))
    fig.suptitle("Achievable band on the paper scenario (solid: rigid mount, dashed: spring mount)", fontsize=10)
    return _png(fig)


# -- the report --------------------------------------------------------------------------------------------------------
def paired_difference(doc: dict, a: str, b: str, metric: str = "within_band_pct") -> dict | None:
    """`metric` of controller a minus b over the episodes both ran (same scenario, seed and patient draw), with a
    95 % interval over those pairs (`summarize`): the comparison a grid of shared draws allows, which the spread of
    either controller's own mean hides. None when no episode pairs up."""
    diffs = []
    for s in doc["scenarios"]:
        if s["error"] or a not in s["controllers"] or b not in s["controllers"]:
            continue
        theirs = {e["seed"]: e[metric] for e in s["controllers"][b]["episodes"]}
        diffs += [e[metric] - theirs[e["seed"]] for e in s["controllers"][a]["episodes"]
                  if e["seed"] in theirs and e[metric] is not None and theirs[e["seed"]] is not None]
    if not diffs:
        return None
    return {**summarize(diffs), "ahead": sum(d > 0 for d in diffs), "behind": sum(d < 0 for d in diffs)}


def paired_table(doc: dict) -> list[list[str]] | None:
    """The policy against each baseline, paired by episode; None without a policy and a baseline."""
    controllers = doc["controllers"]
    if "ppo" not in controllers or len(controllers) < 2:
        return None
    rows = [["baseline", "policy − baseline, % within band (95 %)", "policy − baseline, RMSE [N] (95 %)",
             "episodes: policy ahead / behind in band"]]
    for c in controllers:
        if c == "ppo" or (band := paired_difference(doc, "ppo", c)) is None:
            continue
        rmse = paired_difference(doc, "ppo", c, "rmse_n")
        rows.append([label(c), _pm(band, 1, signed=True), "–" if rmse is None else _pm(rmse, 3, signed=True),
                     f"{band['ahead']} / {band['behind']} of {band['n']}"])
    return rows if len(rows) > 1 else None


def offset_ceiling_line(doc: dict) -> str | None:
    """What the F/T read-out's bias and drift alone leave of the grid (`offset_ceiling_pct`), when they cost anything.

    Every controller of an episode meets the same draw, so the first controller's records say it for all.
    """
    if not doc["controllers"]:
        return None
    ceiling = grid_means([s for s in doc["scenarios"] if not s["error"]], doc["controllers"][:1])
    value = next(iter(ceiling.values()))["offset_ceiling_pct"]
    if value is None or value >= 100.0 - 0.05:
        return None
    return (f"F/T bias and drift alone hold this grid to {value:.1f} % within ±{doc['band_n']} N for a controller "
            "that keeps the sensed force exactly on target: they sit in the reading it regulates, so perfect "
            "tracking of the sensor scores that.")


def verdict(doc: dict) -> list[str]:
    """Plain statements about the policy against the baselines (the issue's quality bar), not tuned to please."""
    controllers = doc["controllers"]
    if "ppo" not in controllers or len(controllers) < 2:
        return []
    lines = []
    scenarios = [s for s in doc["scenarios"] if not s["error"]]
    held = [s["name"] for s in scenarios if (mean_of(s, "ppo", "within_band_pct") or 0.0) >= 95.0]
    lines.append(f"The policy holds ≥ 95 % of settled steps within ±{doc['band_n']} N in {len(held)} of "
                 f"{len(doc['scenarios'])} scenarios.")
    for c in controllers:
        if c == "ppo":
            continue
        beaten = [s["name"] for s in scenarios
                  if (mean_of(s, c, "rmse_n") is not None and (mean_of(s, "ppo", "rmse_n") is None
                                                               or mean_of(s, c, "rmse_n") < mean_of(s, "ppo", "rmse_n")))]
        if beaten:
            lines.append(f"{label(c)} has a lower RMSE than the policy in {len(beaten)} of {len(scenarios)} "
                         f"scenarios: {', '.join(beaten[:8])}{' …' if len(beaten) > 8 else ''}.")
        else:
            lines.append(f"The policy's RMSE is lower than {label(c)}'s in every scenario.")
    return lines


def write_report(doc: dict, out_dir: str | Path) -> list[Path]:
    """Render report.md (with figures/*.png) and a self-contained report.html into out_dir; return their paths."""
    out = Path(out_dir)
    sections: list[tuple] = []  # ("h", level, text) | ("p", text) | ("table", rows) | ("img", name, png, caption)
    # | ("video", file beside the report, caption)

    def fig(name: str, png: bytes | None, caption: str) -> None:
        if png is not None:
            sections.append(("img", name, png, caption))

    grid = doc["grid"]
    policy = doc["policy"]
    sections += [("h", 1, f"auscult evaluation — {grid['name']} grid"), ("note", EVIDENCE_NOTE),
                 ("p", f"Grid `{grid['name']}` ({grid['description']}) from {grid['source']}: "
                       f"{len(doc['scenarios'])} scenarios × {len(grid['seeds'])} held-out seeds {grid['seeds']}, "
                       f"{doc['seed_stream']}. Policy: {policy['dir']} (trained on `{policy['trained_on']}`"
                       f"{', the shipped default' if policy['shipped_default'] else ''}). Command: `{doc['command']}`; "
                       f"{doc['created']}; wall time {doc.get('wall_s', 0):.0f} s. Versions: "
                       + ", ".join(f"{k} {v}" for k, v in doc["versions"].items() if v is not None) + "."),
                 ("p", ("Metrics use the true contact force at the skin (not the sensor). % within band: settled "
                        "steps (after the first full breath following first contact) within ±0.5 N, steps after an "
                        "early end counted as out of band. RMSE and the other force metrics: settled steps under "
                        "the controller's charge. ± values are 95 % confidence intervals over seeds (Student's t).")),
                 ("h", 2, "Ranking"), ("table", ranking_table(doc))]
    sections += [("p", line) for line in (*verdict(doc), offset_ceiling_line(doc)) if line]
    if (paired := paired_table(doc)) is not None:
        sections += [("p", ("The policy against each baseline episode by episode: every controller meets the same "
                            "scenario, seed and patient draw, so the differences pair up. ± is a 95 % interval "
                            "over the pairs; RMSE pairs only where both controllers settled.")),
                     ("table", paired)]
    sections += [("h", 2, "% of settled steps within ±0.5 N"), ("table", scenario_table(doc, doc["scenarios"],
                                                                                      "within_band_pct", 1)),
                 ("h", 2, "RMSE of the force error [N]"), ("table", scenario_table(doc, doc["scenarios"], "rmse_n", 3)),
                 ("h", 2, "Other metrics (mean over scenarios)"), ("table", other_metrics_table(doc)),
                 ("h", 2, "Figures")]
    for i, name in enumerate(grid["traces"]):
        fig(f"fig6_traces_{i}", fig_traces(doc, name), f"Force tracking like the paper's Fig. 6: {name}.")
    fig("fig8_comparison", fig_comparison(doc), "Controller comparison like the paper's Fig. 8.")
    for i, name in enumerate(grid["traces"]):
        fig(f"fig8_errors_{i}", fig_error_overlay(doc, name), f"Force error of every controller: {name}.")
        fig(f"fig7_deformation_{i}", fig_deformation(doc, name), f"Surface deformation like the paper's Fig. 7: {name}.")
    fig("fig9_heatmaps", fig_heatmaps(doc), "% within band and RMSE over stiffness × period like the paper's Fig. 9.")
    if (clip := doc.get("clip")) and (out / clip["file"]).is_file():
        ended = "" if clip["ended_at_s"] is None else f"; the supervisor ended it at {clip['ended_at_s']:.2f} s"
        sections.append(("video", clip["file"], f"The policy in {clip['scenario']}, seed {clip['seed']}: the first "
                                                f"{clip['seconds']:g} s of the traced episode{ended}."))
    sections.append(("h", 2, "Achievable band"))
    if doc.get("achievable_band"):
        band = doc["achievable_band"]
        sections.append(("p", ("The paper scenario (3800 N/m, ±1 cm, T = 4 s, 5 N) with one factor swept: F/T "
                               f"force noise {band['noise_levels_n']} N at 35 ms, and command latency "
                               f"{[round(v * 1e3) for v in band['latencies_s']]} ms at 0.3 N, each with a rigid "
                               f"tool and with the 400 N/m spring mount; seeds {band['seeds']}. UR5e built-in "
                               f"class: ±3.5 N precision read as ±3σ and ±2σ, σ = {band['ur5e_noise_n']} N (an "
                               "assumption).")))
        fig("band", fig_band(doc), "% within band and RMSE against F/T noise and command latency.")
        sections.append(("table", band_table(doc)))
    else:
        sections.append(("p", "Not run (`--no-band`)."))
    band_file = (doc.get("achievable_band") or {}).get("baselines_file")
    files = f"Parameters from {doc['baselines']['file']}" + (
        f"; the achievable band's from {band_file} (the paper's patient)" if band_file and band_file !=
        doc["baselines"]["file"] else "") + "."
    sections += [("h", 2, "Baselines and how they were tuned"), ("p", files), ("table", tuning_table(doc)),
                 ("h", 2, "What each number used"), ("table", conditions_table(doc["scenarios"]))]
    failed = [s for s in doc["scenarios"] if s["error"]]
    if failed:
        sections += [("h", 2, "Failed scenarios"), *(("p", f"{s['name']}: {s['error']}") for s in failed)]
    # Everything is rendered before anything is written, so a results file that fails part-way leaves a folder's
    # earlier report whole.
    md, page = _render_md(sections), _render_html(sections, f"auscult evaluation — {grid['name']}")
    (out / "figures").mkdir(parents=True, exist_ok=True)
    for kind, *rest in sections:
        if kind == "img":
            (out / "figures" / f"{rest[0]}.png").write_bytes(rest[1])
    md_path, html_path = out / "report.md", out / "report.html"
    md_path.write_text(md, encoding="utf-8")
    html_path.write_text(page, encoding="utf-8")
    return [md_path, html_path]


def _render_md(sections) -> str:
    parts = []
    for kind, *rest in sections:
        if kind == "h":
            parts.append("#" * rest[0] + " " + rest[1] + "\n")
        elif kind in ("p", "note"):
            parts.append(rest[0] + "\n")
        elif kind == "table":
            parts.append(_md_table(rest[0]))
        elif kind == "video":
            parts.append(f"[{rest[1]}]({rest[0]})\n")
        else:
            name, _, caption = rest
            parts.append(f"![{caption}](figures/{name}.png)\n\n*{caption}*\n")
    return "\n".join(parts)


def _render_html(sections, title: str) -> str:
    body = []
    for kind, *rest in sections:
        if kind == "h":
            body.append(f"<h{rest[0]}>{html.escape(rest[1])}</h{rest[0]}>")
        elif kind == "p":
            body.append(f"<p>{_inline(rest[0])}</p>")
        elif kind == "note":
            body.append(f'<p class="note">{_inline(rest[0])}</p>')
        elif kind == "table":
            body.append(_html_table(rest[0]))
        elif kind == "video":
            body.append(f'<figure><video controls muted src="{html.escape(rest[0])}" width="640"></video>'
                        f"<figcaption>{html.escape(rest[1])}</figcaption></figure>")
        else:
            _, png, caption = rest
            data = base64.b64encode(png).decode("ascii")
            body.append(f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">'
                        f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
            f"<style>{STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def _inline(text: str) -> str:
    """Markdown's **bold** and `code` in a paragraph, everything else escaped."""
    import re

    escaped = html.escape(text)
    escaped = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", escaped)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", escaped)
