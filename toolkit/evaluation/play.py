"""`auscult play`: one rollout you can watch, offscreen to an MP4 or live in MuJoCo's viewer.

The rollout is the evaluation's own: the controllers come from the evaluation's factories (the policy bundle through
`PolicyController`, the baselines with their tuned parameters), the env takes the policy's observation layout
(`policy_bundle=`), and the pipeline is the one `AuscultationCore` runs everywhere. A video frame is the MuJoCo
picture of the world (`auscult.envs.render`) over a strip chart of the true contact force, the ±0.5 N band around
the desired force and the chest's breathing displacement, drawn up to the frame's time. The chart's axes, labels and
legend are drawn once with matplotlib; each frame only adds its traces with numpy (a matplotlib draw per frame
costs more than the MuJoCo picture).

Frames are taken every 20 control steps (25 fps, `auscult.envs.render.RENDER_FPS`), so the clip plays in real time.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from auscult.config_io import validation_problems
from auscult.controllers.base import Controller
from auscult.env_config import EnvConfig
from auscult.envs.gym_env import UR5eAuscultationEnv
from auscult.envs.overrides import resolve_randomization
from auscult.envs.render import FRAME_WIDTH_PX, RENDER_FPS, WorldRenderer, WorldViewer, display_available
from auscult.errors import ConfigError
from auscult.evaluation.baselines import BASELINES_FILE, POLICY_NAME, baseline_factory, load_baselines, policy_factory
from auscult.evaluation.metrics import BAND_N
from auscult.evaluation.runner import controller_context
from auscult.evaluation.scenarios import Scenario
from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, load_bundle

CHART_HEIGHT_PX = 192
"""With the 480 px picture a 672 px frame: a multiple of 16, as H.264 players want."""
FORCE_SPAN_N = 3.0
"""The chart shows the desired force ± this; forces beyond it are drawn at the edge."""
FORCE_RGB = (31, 119, 180)
BREATHING_RGB = (255, 127, 14)


class PlaySettings(BaseModel):
    """What `auscult play` runs: the rollout's controller, patient, length and seed, and where it goes."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    policy_dir: Path = Field(DEFAULT_BUNDLE_DIR, description="policy bundle: the env's observation layout, and the "
                                                             "controller unless `controller` names a baseline")
    controller: str = Field(POLICY_NAME, description="ppo (the policy) or a baseline's registry name")
    randomize: str = Field("paper", description="randomisation preset or YAML file the patient is drawn from")
    seconds: float = Field(8.0, gt=0, le=600, description="rollout length [s]")
    seed: int = Field(0, ge=0, description="the episode's world seed [-]")
    video: Path | None = Field(None, description="MP4 to write; None opens the passive viewer (needs a display)")
    baselines_file: Path = Field(BASELINES_FILE, description="the baselines' parameters (default: paper-tuned)")

    @classmethod
    def parse(cls, **values) -> PlaySettings:
        """Validated settings; every problem as one ConfigError line."""
        try:
            return cls(**{k: v for k, v in values.items() if v is not None})
        except ValidationError as exc:
            raise ConfigError(validation_problems(exc, "play", cls)) from None


@dataclass
class Rollout:
    """What a rollout recorded, one sample per control step."""

    dt_s: float
    desired_force_n: float
    force_n: list[float] = field(default_factory=list)
    breathing_m: list[float] = field(default_factory=list)
    ended_at_s: float | None = None
    frames: int = 0
    wall_s: float = 0.0


@dataclass(frozen=True)
class _Setup:
    env: UR5eAuscultationEnv
    controller: Controller
    scenario: Scenario
    world_seed: list[int]


def setup(settings: PlaySettings, scenario: Scenario | None = None, env_config: EnvConfig | None = None,
          world_seed: list[int] | None = None) -> _Setup:
    """The env and controller of a rollout: the settings' preset and seed, or an evaluation scenario replayed with
    its episode seed (the eval report's clip). Every bad input fails here, before anything is simulated."""
    bundle = load_bundle(settings.policy_dir)
    baselines = load_baselines(settings.baselines_file)
    factories = {POLICY_NAME: policy_factory(bundle, str(settings.policy_dir)),
                 **{name: baseline_factory(name, cfg) for name, (cfg, _) in baselines.items()}}
    if settings.controller not in factories:
        raise ConfigError(f"--controller {settings.controller}: unknown controller; choose from {', '.join(factories)}")
    if scenario is None:
        scenario = Scenario("play", {}, resolve_randomization(settings.randomize), settings.randomize)
    config = (env_config or EnvConfig()).model_copy(update={"spring_mount": scenario.spring_mount})
    env = UR5eAuscultationEnv(randomize=scenario.randomization, config=config, policy_bundle=settings.policy_dir)
    controller = factories[settings.controller](controller_context([scenario], env.env_config,
                                                                   env.core.robot.control.command_latency_s))
    return _Setup(env, controller, scenario, world_seed if world_seed is not None else [settings.seed])


def rollout(run: _Setup, seconds: float, on_frame: Callable[[Rollout], bool] | None = None) -> Rollout:
    """Run the controller for `seconds`, until the supervisor ends the episode, or until `on_frame(rollout)`, called
    at the start and every frame's worth of control steps (RENDER_FPS), returns False."""
    core = run.env.core
    dt = core.config.control_dt_s
    every = frame_steps(dt)
    everyone = np.ones(1, dtype=bool)
    core.reset(everyone, world_seeds=[run.world_seed])
    run.controller.reset(everyone)
    step_at, scale = -1, 1.0
    if run.scenario.stiffness_step is not None:
        step_at = round(run.scenario.stiffness_step.at_cycles * run.scenario.period_s / dt)
        scale = run.scenario.stiffness_step.scale
    out = Rollout(dt, float(core.params["desired_force_n"][0]))
    start = time.monotonic()
    if on_frame is not None and not on_frame(out):
        return out
    for k in range(round(seconds / dt)):
        if k == step_at:
            core.hooks.stiffness_scale[0] = scale
        result = core.step(run.controller.act(core.actor_observation()))
        out.force_n.append(float(result.info["contact_force_n"][0]))
        out.breathing_m.append(float(core.breathing.displacement_m[0]))
        if result.terminated[0]:
            out.ended_at_s = (k + 1) * dt
        if on_frame is not None and ((k + 1) % every == 0 or out.ended_at_s is not None) and not on_frame(out):
            break
        if out.ended_at_s is not None:
            break
    out.wall_s = time.monotonic() - start
    return out


def frame_steps(control_dt_s: float) -> int:
    """Control steps per video frame: real time at RENDER_FPS (20 steps of 2 ms)."""
    return max(1, round(1.0 / (RENDER_FPS * control_dt_s)))


class StripChart:
    """The force, band and breathing chart under a video frame: a static background drawn once, traces per frame."""

    def __init__(self, width_px: int, seconds: float, desired_force_n: float, breathing_span_m: float):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D

        dpi = 100
        fig = Figure(figsize=(width_px / dpi, CHART_HEIGHT_PX / dpi), dpi=dpi)
        ax = fig.add_axes((0.09, 0.2, 0.82, 0.66))
        self.force_lim_n = (desired_force_n - FORCE_SPAN_N, desired_force_n + FORCE_SPAN_N)
        self.breathing_lim_m = (-breathing_span_m, breathing_span_m)
        ax.set_xlim(0.0, seconds)
        ax.set_ylim(*self.force_lim_n)
        ax.axhspan(desired_force_n - BAND_N, desired_force_n + BAND_N, color="#2ca02c", alpha=0.2, lw=0)
        ax.axhline(desired_force_n, color="#2ca02c", lw=0.8, ls="--")
        ax.set_xlabel("time [s]", fontsize=8, labelpad=1)
        ax.set_ylabel("force [N]", fontsize=8)
        ax.tick_params(labelsize=7)
        right = ax.twinx()
        right.set_ylim(*(v * 1e3 for v in self.breathing_lim_m))
        right.set_ylabel("chest [mm]", fontsize=8)
        right.tick_params(labelsize=7)
        rgb = [tuple(c / 255 for c in FORCE_RGB), tuple(c / 255 for c in BREATHING_RGB)]
        fig.legend([Line2D([], [], color=rgb[0]), Line2D([], [], color=rgb[1]),
                    Line2D([], [], color="#2ca02c", alpha=0.4, lw=6)],
                   ["true contact force", "chest breathing", f"desired ±{BAND_N} N"], loc="upper center",
                   ncol=3, fontsize=7, frameon=False)
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        self.background = np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
        box = ax.get_window_extent()
        height = self.background.shape[0]
        self._x0, self._x1 = box.x0, box.x1
        self._row_top, self._row_bottom = height - box.y1, height - box.y0
        self._seconds = seconds

    def draw(self, rollout: Rollout) -> np.ndarray:
        """The chart with the rollout's traces so far."""
        image = self.background.copy()
        n = len(rollout.force_n)
        if n:
            t = (np.arange(n) + 1) * rollout.dt_s
            cols = np.round(self._x0 + (self._x1 - self._x0) * t / self._seconds).astype(int)
            self._trace(image, cols, np.asarray(rollout.breathing_m), self.breathing_lim_m, BREATHING_RGB)
            self._trace(image, cols, np.asarray(rollout.force_n), self.force_lim_n, FORCE_RGB)
        return image

    def _trace(self, image: np.ndarray, cols: np.ndarray, values: np.ndarray, lim: tuple[float, float],
               rgb: tuple[int, int, int]) -> None:
        """One trace, 2 px wide: per pixel column the span of its samples joined to the previous column's last."""
        frac = np.clip((values - lim[0]) / (lim[1] - lim[0]), 0.0, 1.0)
        rows = np.round(self._row_bottom - frac * (self._row_bottom - self._row_top)).astype(int)
        starts = np.flatnonzero(np.r_[True, cols[1:] != cols[:-1]])
        low, high = np.minimum.reduceat(rows, starts), np.maximum.reduceat(rows, starts)
        last = rows[np.r_[starts[1:] - 1, rows.size - 1]]
        low[1:], high[1:] = np.minimum(low[1:], last[:-1]), np.maximum(high[1:], last[:-1])
        for col, lo, hi in zip(cols[starts], low, high):
            image[lo - 1:hi + 1, col:col + 2] = rgb


def write_video(run: _Setup, seconds: float, path: Path, progress: bool = False) -> Rollout:
    """Render the rollout offscreen into an H.264 MP4 at RENDER_FPS (picture over chart); return what it recorded."""
    frames_writer = video_writer()
    renderer = WorldRenderer(run.env.core)
    breathing_span_m = 1.2 * run.scenario.randomization.amplitude_m.max
    from tqdm import tqdm

    total = round(seconds / run.env.core.config.control_dt_s) // frame_steps(run.env.core.config.control_dt_s) + 1
    writer = chart = None
    with tqdm(total=total, desc=f"rendering {path.name}", unit="frame", disable=not progress, mininterval=1.0) as bar:
        def on_frame(rec: Rollout) -> bool:
            nonlocal writer, chart
            if chart is None:  # after the rollout's reset drew the episode's desired force
                chart = StripChart(FRAME_WIDTH_PX, seconds, rec.desired_force_n, breathing_span_m)
            frame = np.vstack([renderer.render(), chart.draw(rec)])
            if writer is None:
                writer = frames_writer(str(path), (frame.shape[1], frame.shape[0]), fps=RENDER_FPS,
                                       codec="libx264", pix_fmt_out="yuv420p", macro_block_size=16)
                writer.send(None)
            writer.send(np.ascontiguousarray(frame))
            rec.frames += 1
            bar.update(1)
            return True

        try:
            out = rollout(run, seconds, on_frame)
        finally:
            if writer is not None:
                writer.close()
            renderer.close()
    return out


def watch(run: _Setup, seconds: float) -> Rollout:
    """The rollout live in MuJoCo's passive viewer, paced to real time; closing the window ends it early."""
    viewer = WorldViewer(run.env.core)
    dt_frame = 1.0 / RENDER_FPS
    start = time.monotonic()

    def on_frame(rec: Rollout) -> bool:
        if not viewer.is_running:
            return False
        viewer.sync()
        lag = start + rec.frames * dt_frame - time.monotonic()
        if lag > 0:
            time.sleep(lag)
        rec.frames += 1
        return True

    try:
        return rollout(run, seconds, on_frame)
    finally:
        viewer.close()


def video_writer():
    """imageio-ffmpeg's frame writer, or a one-line error naming the extra that installs it."""
    try:
        from imageio_ffmpeg import write_frames
    except ImportError:
        raise ConfigError("writing a video needs imageio-ffmpeg: pip install 'auscult[video]'") from None
    return write_frames


def play(settings: PlaySettings, progress: bool = False) -> Rollout:
    """`auscult play`: the rollout to settings.video, else in the viewer (a one-line error without a display)."""
    if settings.video is None and not display_available():
        raise ConfigError("no display for the viewer (DISPLAY is unset); pass --video out.mp4 to render offscreen")
    if settings.video is not None:
        if settings.video.suffix.lower() != ".mp4":
            raise ConfigError(f"--video {settings.video}: expected an .mp4 path")
        if not settings.video.parent.is_dir():
            raise ConfigError(f"--video {settings.video}: folder {settings.video.parent} does not exist")
        video_writer()
    run = setup(settings)
    if settings.video is None:
        return watch(run, settings.seconds)
    return write_video(run, settings.seconds, settings.video, progress)
