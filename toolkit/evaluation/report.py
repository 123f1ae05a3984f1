"""report.md and a self-contained report.html from a results document (results.json) alone.

Figures (`auscult.evaluation.figures`): force tracking like the paper's Fig. 6 (desired vs true contact force),
surface deformation like Fig. 7, the controller comparison like Fig. 8 (force error overlay and per-scenario bars
with 95 % confidence intervals over seeds), heat maps of % within band and RMSE over stiffness × period per
controller like Fig. 9, and the achievable-band curves. In report.html every image is embedded (base64 PNG); report.md links the
same PNGs, written to figures/. Tables are built once as rows and rendered to both formats.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from auscult.evaluation.figures import (fig_band, fig_comparison, fig_deformation, fig_error_overlay, fig_heatmaps,
                                        fig_traces)
from auscult.evaluation.metrics import summarize
from auscult.evaluation.results import grid_means, label, mean_of

EVIDENCE_NOTE = ("**Simulation evidence only.** Every number here comes from a MuJoCo model of a UR5e and a "
                 "spring-damper chest. It supports deciding whether a policy is worth a supervised dry run; it is "
                 "not evidence of safety or performance on a person.")
STYLE = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
         "table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:3px 7px;"
         "text-align:right}th{background:#eee}td:first-child,th:first-child{text-align:left}img{max-width:100%}"
         ".note{background:#fff4d6;border-left:4px solid #e0a800;padding:.6em 1em}")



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
             ("chatter_rms_n", "chatter > 5 Hz [N rms]", 3, 1.0), ("interventions", "interventions", 0, 1.0),
             ("rezero_cycles", "re-zero cycles", 1, 1.0), ("cycle_time_s", "in cycles [s]", 1, 1.0),
             ("duty_cycle_pct", "on the chest [%]", 1, 1.0)]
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


def ended_text(episodes: Sequence[dict]) -> str:
    """`1/3: FORCE_HARD 1` — the episodes the supervisor ended, out of all, by the fault kind that ended them."""
    kinds: dict[str, int] = {}
    for e in episodes:
        if e["ended_by_supervisor"]:
            for kind in [f.split(":")[0] for f in e["faults"]] + (["physics error"] if e["physics_error"] else []):
                kinds[kind] = kinds.get(kind, 0) + 1
    ended = sum(bool(e["ended_by_supervisor"]) for e in episodes)
    return f"{ended}/{len(episodes)}" + (": " + ", ".join(f"{k} {n}" for k, n in kinds.items()) if kinds else "")


def terminations_table(doc: dict) -> list[list[str]] | None:
    """Per scenario and controller, the episodes the supervisor ended and the fault kinds; None when none ended."""
    ok = [s for s in doc["scenarios"] if not s["error"]]
    if not any(e["ended_by_supervisor"] for s in ok for c in s["controllers"].values() for e in c["episodes"]):
        return None
    rows = [["scenario", *map(label, doc["controllers"])]]
    for s in ok:
        rows.append([s["name"], *(ended_text(s["controllers"][c]["episodes"]) if c in s["controllers"] else "–"
                                  for c in doc["controllers"])])
    return rows


def calibration_table(doc: dict) -> list[list[str]] | None:
    """Each cell of a grid run in both calibration modes, the controllers' % within band side by side (episodes the
    supervisor ended in brackets); None for a grid run in one mode."""
    cells: dict[str, dict[bool, dict]] = {}
    for s in doc["scenarios"]:
        cells.setdefault(s.get("cell") or s["name"], {})[s.get("calibrated", True)] = s
    if not any(len(modes) == 2 for modes in cells.values()):
        return None
    rows = [["cell", *(f"{label(c)} {mode}" for c in doc["controllers"] for mode in ("calibrated", "uncalibrated"))]]
    for cell, modes in cells.items():
        row = [cell]
        for c in doc["controllers"]:
            for calibrated in (True, False):
                s = modes.get(calibrated)
                if s is None or s["error"] or c not in s["controllers"]:
                    row.append("–" if s is None or not s["error"] else "failed")
                    continue
                episodes = s["controllers"][c]["episodes"]
                ended = sum(bool(e["ended_by_supervisor"]) for e in episodes)
                row.append(f"{_fmt(mean_of(s, c, 'within_band_pct'), 1)} ({ended}/{len(episodes)} ended)")
        rows.append(row)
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
    if (calibration := calibration_table(doc)) is not None:
        sections += [("h", 2, "Calibrated against uncalibrated"),
                     ("p", ("Each cell run twice on the same episodes: every controller told the cell's true command "
                            "latency (calibrated), and told the robot description's nominal one (uncalibrated, an "
                            "arm nobody measured). % of settled steps within ±0.5 N, mean over seeds; in brackets "
                            "the episodes the supervisor ended.")),
                     ("table", calibration)]
    sections += [("h", 2, "% of settled steps within ±0.5 N"), ("table", scenario_table(doc, doc["scenarios"],
                                                                                      "within_band_pct", 1)),
                 ("h", 2, "RMSE of the force error [N]"), ("table", scenario_table(doc, doc["scenarios"], "rmse_n", 3)),
                 ("h", 2, "Other metrics (mean over scenarios)"), ("table", other_metrics_table(doc))]
    if (terminations := terminations_table(doc)) is not None:
        sections += [("h", 2, "Supervisor terminations by kind"),
                     ("p", "Episodes the supervisor ended, out of all, and the fault kinds that ended them."),
                     ("table", terminations)]
    sections.append(("h", 2, "Figures"))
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
