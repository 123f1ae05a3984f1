"""`auscult eval` end to end on a tiny grid, the report it renders, `auscult report`, and one-line CLI errors."""

import copy
import json
import shutil
from html.parser import HTMLParser

import pytest
import yaml
from typer.testing import CliRunner

from auscult.cli.main import app
from auscult.evaluation.achievable_band import band_points
from auscult.evaluation.evaluate import EvalRequest, format_summary, run_evaluation
from auscult.evaluation.report import offset_ceiling_line, paired_difference, write_report
from auscult.evaluation.results import grid_means, load_results
from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, MANIFEST_FILE

TINY_GRID = """\
description: two short scenarios for the tests
base: paper
cycles: 2
seeds: [11]
axes:
  amplitude: [0.002]
  period: [1.0]
  stiffness: [3800, 5000]
traces: ["amplitude=0.002 period=1 stiffness=3800"]
"""


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    root = tmp_path_factory.mktemp("eval")
    grid = root / "tiny.yaml"
    grid.write_text(TINY_GRID)
    doc = run_evaluation(EvalRequest(policy_dir=None, grid=str(grid), out_dir=root / "out", band=False))
    return doc, root / "out"


class _Collector(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.tables, self.tags = [], 0, []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        self.tables += tag == "table"


def _parse(path):
    parser = _Collector()
    parser.feed(path.read_text(encoding="utf-8"))
    parser.close()
    return parser


def test_results_hold_every_controller_scenario_metric_and_what_it_used(evaluated):
    _, out = evaluated
    on_disk = load_results(out / "results.json")
    assert on_disk["controllers"] == ["ppo", "pi_feedforward", "pi", "avic", "explicit_force"]
    assert len(on_disk["scenarios"]) == 2 and on_disk["versions"]["mujoco"]
    for s in on_disk["scenarios"]:
        assert s["error"] is None and s["latency_s"] == 0.035 and s["ft_force_noise_n"] == 0.3
        for c in on_disk["controllers"]:
            summary = s["controllers"][c]["summary"]
            assert set(summary) >= {"within_band_pct", "rmse_n", "chatter_rms_n", "ended_by_supervisor"}
            assert s["controllers"][c]["episodes"][0]["seed"] == 11
    assert {t["controller"] for t in on_disk["traces"]} == set(on_disk["controllers"])
    assert on_disk["baselines"]["pi"]["tuning"]["budget_parameter_sets"] >= 1


def test_the_report_states_what_sensor_bias_and_drift_leave_of_the_grid(evaluated, tmp_path):
    doc, _ = evaluated
    assert all(s["controllers"]["ppo"]["summary"]["offset_ceiling_pct"]["mean"] == 100.0 for s in doc["scenarios"])
    assert offset_ceiling_line(doc) is None  # the paper preset has no bias or drift
    capped = copy.deepcopy(doc)
    capped["controllers"] = ["ppo"]  # a policy-only report states it too
    for s, mean in zip(capped["scenarios"], (70.0, 90.0)):
        for c in s["controllers"].values():
            c["summary"]["offset_ceiling_pct"]["mean"] = mean
    assert "hold this grid to 80.0 % within ±0.5 N" in offset_ceiling_line(capped)
    write_report(capped, tmp_path)
    assert "hold this grid to 80.0 %" in (tmp_path / "report.md").read_text()
    assert "(F/T bias and drift alone hold this grid to 80.0 %" in format_summary(capped)


def test_the_report_pairs_the_policy_with_each_baseline_by_episode(evaluated, tmp_path):
    doc = copy.deepcopy(evaluated[0])
    means = grid_means(doc["scenarios"], doc["controllers"])  # the terminal summary names the best baseline
    baseline = max((c for c in doc["controllers"] if c != "ppo"), key=lambda c: means[c]["within_band_pct"])
    # Policy and baseline in band by hand, scenario by scenario and seed by seed: differences +10, +20, +30, +40.
    values = iter([(60.0, 50.0), (70.0, 50.0), (80.0, 50.0), (90.0, 50.0)])
    for s in doc["scenarios"]:
        for c in ("ppo", baseline):  # a second seed beside the tiny grid's one
            episodes = s["controllers"][c]["episodes"]
            episodes.append({**episodes[0], "seed": episodes[0]["seed"] + 1})
        for mine, theirs in zip(s["controllers"]["ppo"]["episodes"], s["controllers"][baseline]["episodes"]):
            mine["within_band_pct"], theirs["within_band_pct"] = next(values)
    assert next(values, None) is None
    paired = paired_difference(doc, "ppo", baseline)
    # mean 25, sample std sqrt(500/3), t(3 dof) = 3.182: half-width 3.182 * 12.91 / 2 = 20.54
    assert paired["mean"] == pytest.approx(25.0) and paired["ci95"] == pytest.approx(20.54, abs=0.01)
    assert (paired["ahead"], paired["behind"], paired["n"]) == (4, 0, 4)
    write_report(doc, tmp_path)
    assert "| +25.0 ± 20.5 |" in (tmp_path / "report.md").read_text()
    assert f"policy − {baseline}" in format_summary(doc) and "+25.0 ± 20.5 points within band" in format_summary(doc)


def test_report_html_is_self_contained_with_images(evaluated):
    _, out = evaluated
    html = _parse(out / "report.html")
    assert html.tags[0] == "html" and html.tables >= 5
    assert len(html.images) >= 4 and all(src.startswith("data:image/png;base64,") for src in html.images)
    md = (out / "report.md").read_text()
    assert "Simulation evidence only" in md and "figures/fig6_traces_0.png" in md
    assert (out / "figures" / "fig6_traces_0.png").stat().st_size > 1000


def test_auscult_report_rerenders_the_achievable_band_and_failed_scenarios(evaluated, tmp_path):
    doc, _ = evaluated
    doc = copy.deepcopy(doc)
    template = doc["scenarios"][0]
    points = band_points()
    scenarios = {p["scenario"]: {**copy.deepcopy(template), "name": p["scenario"]} for p in points}
    doc["achievable_band"] = {"seeds": [1], "noise_levels_n": [0.0], "ur5e_noise_n": [1.2, 1.75],
                              "latencies_s": [0.035], "nominal_latency_s": 0.035, "nominal_noise_n": 0.3,
                              "points": points, "scenarios": list(scenarios.values()),
                              "baselines_file": "/elsewhere/paper_tuned.yaml"}
    doc["scenarios"][1] = {**doc["scenarios"][1], "error": "RuntimeError: boom", "controllers": {}}
    (tmp_path / "results.json").write_text(json.dumps(doc))
    result = CliRunner().invoke(app, ["report", str(tmp_path / "results.json"), "--out", str(tmp_path / "r")])
    assert result.exit_code == 0, result.output
    html = _parse(tmp_path / "r" / "report.html")
    text = (tmp_path / "r" / "report.md").read_text()
    assert "Achievable band" in text and "RuntimeError: boom" in text
    assert "the achievable band's from /elsewhere/paper_tuned.yaml" in text  # when not the grid's file
    assert (tmp_path / "r" / "figures" / "band.png").is_file() and len(html.images) >= 5


@pytest.mark.parametrize("args, message", [
    (["eval", "--grid", "GRID"], "seeds: missing required field"),
    (["eval", "--policy", "NOWHERE"], "manifest.json: missing"),
    (["eval", "--controllers", "ppo,pid"], "--controllers: unknown controller(s) pid"),
    (["report", "BADJSON"], "not readable JSON"),
    (["eval", "--grid", "HARDGRID"], "asks a desired force of 9 N, but this policy was trained at"),
    (["eval", "--env", "ENVHISTORY"], "history_len = 3 (the policy's is 25): the policy bundle fixes"),
    (["eval", "--env", "ENVTYPO"], "pipeline.filter_measurement_noise: unknown key; did you mean "
                                   "'filter_measurement_noise_n'"),
    (["eval", "--env", "ENVBOUND"], "action_bound_m: the Δz bound 0.001 m exceeds the safety limit"),
    (["eval", "--policy", "SWAPPED"], "observation layout is not the one this auscult builds"),
    (["tune-baselines", "--randomize", "NOWHERE"], "neither a preset"),
    (["tune-baselines", "--randomize", "wide", "--episodes", "0"], "--episodes: need at least 1 draw"),
])
def test_cli_errors_are_one_line_without_traceback(tmp_path, args, message):
    grid = tmp_path / "grid.yaml"
    grid.write_text("axes: {period: [3]}\n")
    hard = tmp_path / "hard.yaml"
    hard.write_text("base: paper\nseeds: [1]\naxes: {desired_force_n: [9]}\n")
    bad = tmp_path / "results.json"
    bad.write_text("{")
    (tmp_path / "history.yaml").write_text("history_len: 3\n")
    (tmp_path / "typo.yaml").write_text("pipeline: {filter_measurement_noise: 1.0}\n")
    (tmp_path / "bound.yaml").write_text("action_bound_m: 0.001\n")
    swapped = tmp_path / "swapped"
    shutil.copytree(DEFAULT_BUNDLE_DIR, swapped)
    manifest = json.loads((swapped / MANIFEST_FILE).read_text())
    manifest["observation"][:2] = manifest["observation"][1::-1]  # the same sizes, in another order
    (swapped / MANIFEST_FILE).write_text(json.dumps(manifest))
    files = {"GRID": grid, "HARDGRID": hard, "NOWHERE": tmp_path / "none", "BADJSON": bad,
             "ENVHISTORY": tmp_path / "history.yaml", "ENVTYPO": tmp_path / "typo.yaml",
             "ENVBOUND": tmp_path / "bound.yaml", "SWAPPED": swapped}
    args = [str(files[a]) if a in files else a for a in args]
    result = CliRunner().invoke(app, [*args, "--out", str(tmp_path / "o")] if args[0] == "eval" else args)
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], result.output
    assert "Traceback" not in result.output


def test_results_json_round_trips(evaluated):
    doc, out = evaluated
    assert json.loads((out / "results.json").read_text())["scenarios"][0]["name"] == doc["scenarios"][0]["name"]


def test_an_env_file_changes_the_simulation_and_the_results_say_so(tmp_path):
    """A sensitivity study of the simulator: a Kalman filter told of 1 N of sensor noise, for one controller."""
    grid = tmp_path / "one.yaml"
    grid.write_text(TINY_GRID.replace("stiffness: [3800, 5000]", "stiffness: [3800]"))
    env = tmp_path / "noisy_filter.yaml"
    env.write_text("pipeline: {filter_measurement_noise_n: 1.0}\n")
    runs = {}
    for name, env_file in (("default", None), ("1 N", env)):
        runs[name] = run_evaluation(EvalRequest(policy_dir=None, grid=str(grid), out_dir=tmp_path / name, band=False,
                                                controllers=("pi_feedforward",), env_file=env_file))
    assert runs["1 N"]["env"]["pipeline"]["filter_measurement_noise_n"] == 1.0
    assert runs["default"]["env"]["pipeline"]["filter_measurement_noise_n"] == 0.3
    assert runs["1 N"]["env"]["history_len"] == runs["default"]["env"]["history_len"]  # the policy's, kept
    episodes = [r["scenarios"][0]["controllers"]["pi_feedforward"]["episodes"][0] for r in runs.values()]
    assert episodes[0]["rmse_n"] != episodes[1]["rmse_n"]  # the simulation really changed


def test_a_grids_baselines_file_drives_its_scenarios_and_the_band_keeps_the_paper_tuned_one(tmp_path, monkeypatch):
    from auscult.evaluation import achievable_band
    from auscult.evaluation.baselines import BASELINES_FILE

    # Which file the band's baselines come from is the property; two of its points on one seed show it (the whole
    # band took 39 s of the suite).
    points = achievable_band.band_points()[:2]
    monkeypatch.setattr(achievable_band, "band_points", lambda: points)
    monkeypatch.setattr(achievable_band, "BAND_SEEDS", achievable_band.BAND_SEEDS[:1])

    tuned = yaml.safe_load(BASELINES_FILE.read_text())
    tuned["baselines"]["pi_feedforward"]["params"]["kp_stiffness_ratio"] = 0.002
    (tmp_path / "mine.yaml").write_text(yaml.safe_dump(tuned))
    grid = tmp_path / "grid.yaml"
    grid.write_text(TINY_GRID.replace("traces:", "baselines: mine.yaml\ntraces:").replace("[3800, 5000]", "[3800]"))
    doc = run_evaluation(EvalRequest(policy_dir=None, grid=str(grid), out_dir=tmp_path / "out",
                                     controllers=("pi_feedforward",)))
    assert doc["baselines"]["file"] == str((tmp_path / "mine.yaml").resolve())
    assert doc["baselines"]["pi_feedforward"]["params"]["kp_stiffness_ratio"] == 0.002
    band = doc["achievable_band"]
    assert band["baselines_file"] == str(BASELINES_FILE.resolve())
    assert band["baselines_params"]["pi_feedforward"]["kp_stiffness_ratio"] != 0.002


def test_the_terminal_summary_says_when_a_baseline_ran_untuned(evaluated):
    doc, _ = evaluated
    baseline = next(c for c in doc["controllers"] if c != "ppo")
    assert "designed defaults" not in format_summary(doc)
    doc = copy.deepcopy(doc)
    doc["baselines"][baseline]["tuning"] = None
    assert f"note: {baseline} ran on designed defaults, untuned" in format_summary(doc)


def _episode(ended: bool, faults=(), physics_error=False, band=50.0):
    return {"ended_by_supervisor": ended, "faults": list(faults), "physics_error": physics_error,
            "within_band_pct": band}


def test_terminations_are_reported_by_the_fault_kind_that_ended_them():
    from auscult.evaluation.report import ended_text

    episodes = [_episode(True, ["FORCE_HARD: contact force above the hard limit"]), _episode(False),
                _episode(True, ["FORCE_HARD: x", "SENSOR_LIE: y"]), _episode(True, [], physics_error=True)]
    assert ended_text(episodes) == "3/4: FORCE_HARD 2, SENSOR_LIE 1, physics error 1"
    assert ended_text([_episode(False)]) == "0/1"


def test_a_grid_in_both_calibration_modes_reports_them_side_by_side():
    from auscult.evaluation.report import calibration_table

    def scenario(cell, calibrated, band, ended):
        episodes = [_episode(ended, ["FORCE_HARD: x"] if ended else [], band=band)]
        return {"name": f"{cell} · {'calibrated' if calibrated else 'uncalibrated'}", "cell": cell,
                "calibrated": calibrated, "error": None,
                "controllers": {"ppo": {"episodes": episodes, "summary": {"within_band_pct": {"mean": band}}}}}

    doc = {"controllers": ["ppo"], "scenarios": [scenario("a", True, 99.0, False), scenario("a", False, 10.0, True)]}
    assert calibration_table(doc) == [["cell", "PPO policy calibrated", "PPO policy uncalibrated"],
                                      ["a", "99.0 (0/1 ended)", "10.0 (1/1 ended)"]]
    assert calibration_table({"controllers": ["ppo"], "scenarios": doc["scenarios"][:1]}) is None
