"""The report's figures (matplotlib, Agg), each a PNG's bytes from the results document alone: the paper's Fig. 6
(force tracking), Fig. 7 (surface deformation), Fig. 8 (controller comparison), Fig. 9 (heat maps over stiffness ×
period), and the achievable-band curves."""

from __future__ import annotations

import io
from collections.abc import Sequence

import numpy as np

from auscult.evaluation.results import label, mean_of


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
