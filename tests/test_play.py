"""`auscult play` and `auscult eval --video`: playable MP4s with the right number of frames, the overlay on them, and
one-line errors for every bad input before anything is simulated."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from typer.testing import CliRunner

from auscult.cli.main import app
from auscult.evaluation.evaluate import EvalRequest, run_evaluation
from auscult.evaluation.play import PlaySettings, StripChart, rollout, setup
from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR

imageio = pytest.importorskip("imageio")
pytest.importorskip("imageio_ffmpeg")


def _frames(path) -> tuple[int, tuple[int, int, int]]:
    reader = imageio.get_reader(str(path))
    try:
        return reader.count_frames(), reader.get_data(0).shape
    finally:
        reader.close()


def test_play_writes_a_real_time_mp4_of_the_policy(tmp_path):
    out = tmp_path / "clip.mp4"
    result = CliRunner().invoke(app, ["play", "--video", str(out), "--seconds", "1.2", "--seed", "2"])
    assert result.exit_code == 0, result.output
    assert "wrote" in result.stdout and "(31 frames)" in result.stdout
    frames, shape = _frames(out)
    assert frames == 31  # the start and one frame per 40 ms: 1.2 s at 25 fps
    assert shape == (672, 640, 3)  # the 480 px picture over the 192 px chart


def test_play_runs_a_baseline_by_its_registry_name(tmp_path):
    out = tmp_path / "pi.mp4"
    result = CliRunner().invoke(app, ["play", "--controller", "pi", "--video", str(out), "--seconds", "0.4"])
    assert result.exit_code == 0, result.output
    assert "of pi in" in result.stdout and _frames(out)[0] == 11


def test_the_chart_draws_force_and_breathing_over_its_background():
    run = setup(PlaySettings(seconds=0.5))
    rec = rollout(run, 0.5)
    chart = StripChart(640, 0.5, rec.desired_force_n, 0.012)
    image = chart.draw(rec)
    assert image.shape == (192, 640, 3) and image.dtype == np.uint8
    changed = np.any(image != chart.background, axis=2)
    assert changed[:, 60:580].any(axis=0).mean() > 0.8  # traces across the plotted time
    assert len(rec.force_n) == 250 and rec.ended_at_s is None


def _corrupt_bundle(tmp_path):
    bundle = tmp_path / "bundle"
    shutil.copytree(DEFAULT_BUNDLE_DIR, bundle)
    (bundle / "policy.onnx").write_bytes(b"not onnx")
    return bundle


@pytest.mark.parametrize("args, fragment", [
    (["--policy", "MISSING", "--video", "OUT"], "manifest.json: missing"),
    (["--policy", "CORRUPT", "--video", "OUT"], "not a loadable ONNX model"),
    (["--controller", "nope", "--video", "OUT"], "--controller nope: unknown controller"),
    (["--randomize", "nope", "--video", "OUT"], "neither a preset"),
    (["--seconds", "nan", "--video", "OUT"], "--seconds"),
    (["--video", "NODIR"], "does not exist"),
    ([], "no display"),
])
def test_bad_play_input_is_one_line_and_exit_1(tmp_path, monkeypatch, args, fragment):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    paths = {"MISSING": str(tmp_path / "none"), "CORRUPT": str(_corrupt_bundle(tmp_path)),
             "OUT": str(tmp_path / "x.mp4"), "NODIR": str(tmp_path / "no" / "x.mp4")}
    result = CliRunner().invoke(app, ["play", *(paths.get(a, a) for a in args)])
    assert result.exit_code == 1, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], result.stderr
    assert not (tmp_path / "x.mp4").exists()


def test_eval_video_embeds_a_clip_of_the_traced_scenario(tmp_path):
    grid = tmp_path / "one.yaml"
    grid.write_text("base: paper\ncycles: 2\nseeds: [11]\naxes: {amplitude: [0.002], period: [1.0]}\n"
                    'traces: ["amplitude=0.002 period=1"]\n')
    doc = run_evaluation(EvalRequest(policy_dir=None, grid=str(grid), out_dir=tmp_path / "out", band=False,
                                     controllers=("ppo",), clip_seconds=0.4, workers=1))
    assert doc["clip"] == {"file": "clip.mp4", "scenario": "amplitude=0.002 period=1", "seed": 11,
                           "controller": "ppo", "seconds": 0.4, "frames": 11, "ended_at_s": None}
    assert _frames(tmp_path / "out" / "clip.mp4")[0] == 11
    page = (tmp_path / "out" / "report.html").read_text()
    assert '<video controls muted src="clip.mp4"' in page
    plain = run_evaluation(EvalRequest(policy_dir=None, grid=str(grid), out_dir=tmp_path / "plain", band=False,
                                       controllers=("ppo",), workers=1))
    assert "clip" not in plain and "<video" not in (tmp_path / "plain" / "report.html").read_text()
    assert not (tmp_path / "plain" / "clip.mp4").exists()
