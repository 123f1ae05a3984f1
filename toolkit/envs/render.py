"""Pictures of one simulated world: MuJoCo's offscreen renderer (`rgb_array`) and its passive viewer (`human`).

Both draw a copy of the world's state (`AuscultationCore.load_world`), so looking never changes a trajectory. The
scene has no camera of its own; both use a free camera aimed at the stethoscope's head on the chest, from the side
away from the arm's base and a little above, and hide the sites (the skin's touch-sensor box would cover the skin).
Headless machines render through EGL (`auscult/__init__.py` sets `MUJOCO_GL=egl` when no display is set, unless the
user chose a backend).
"""

from __future__ import annotations

import os

import mujoco
import numpy as np

from auscult.errors import ConfigError
from auscult.sim.core import AuscultationCore

RENDER_MODES = ("rgb_array", "human")
"""Every render mode the env accepts."""
RENDER_FPS = 25
"""Frames per second of a real-time clip: one frame every 20 control steps of 2 ms (40 ms)."""
FRAME_WIDTH_PX, FRAME_HEIGHT_PX = 640, 480
"""The model's default offscreen buffer size (visual/global offwidth × offheight)."""
CAMERA_DISTANCE_M = 0.6
CAMERA_AZIMUTH_DEG = 90.0
CAMERA_ELEVATION_DEG = -12.0
LOOKAT_ABOVE_SITE_M = 0.10
"""The camera aims this far above the auscultation site: at the tool, with the chest below it in the frame."""


def display_available() -> bool:
    """Whether a window can be opened (an X11 or Wayland display is set)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def available_render_modes() -> list[str]:
    """The modes this machine can show: `human` needs a display. The env's metadata lists these, so tools that try
    every listed mode (Gymnasium's `check_env`) pass on a headless machine; `human` there is still accepted and fails
    with a one-line error when the window would open."""
    return [mode for mode in RENDER_MODES if mode != "human" or display_available()]


def _aim(camera: mujoco.MjvCamera, option: mujoco.MjvOption, core: AuscultationCore) -> None:
    option.sitegroup[:] = 0
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = core.layout.chest_base_pos_m + np.array([0.0, 0.0, LOOKAT_ABOVE_SITE_M])
    camera.distance, camera.azimuth, camera.elevation = CAMERA_DISTANCE_M, CAMERA_AZIMUTH_DEG, CAMERA_ELEVATION_DEG


class WorldRenderer:
    """Offscreen RGB frames (H × W × 3 uint8) of one world of a core."""

    def __init__(self, core: AuscultationCore, world: int = 0, width_px: int = FRAME_WIDTH_PX,
                 height_px: int = FRAME_HEIGHT_PX):
        self.core, self.world = core, world
        model = core.models[world]
        self._data = mujoco.MjData(model)
        try:
            self._renderer = mujoco.Renderer(model, height_px, width_px)
        except Exception as exc:  # noqa: BLE001 — no GL backend: every failure of context creation means the same
            backend = os.environ.get("MUJOCO_GL", "(unset)")
            raise ConfigError(f"cannot render offscreen with MUJOCO_GL={backend} ({str(exc).splitlines()[0]}); "
                              "set MUJOCO_GL=egl (or osmesa) before importing mujoco") from None
        self._camera, self._option = mujoco.MjvCamera(), mujoco.MjvOption()
        _aim(self._camera, self._option, core)

    def render(self) -> np.ndarray:
        """The world as it is now."""
        self.core.load_world(self.world, self._data)
        self._renderer.update_scene(self._data, self._camera, self._option)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()


class WorldViewer:
    """MuJoCo's passive viewer window on one world, updated by `sync()`; needs a display."""

    def __init__(self, core: AuscultationCore, world: int = 0):
        if not display_available():
            raise ConfigError("no display to open the viewer on (DISPLAY and WAYLAND_DISPLAY are unset); render "
                              "offscreen instead (render_mode='rgb_array', or `auscult play --video out.mp4`)")
        import mujoco.viewer

        self.core, self.world = core, world
        self._data = mujoco.MjData(core.models[world])
        core.load_world(world, self._data)
        self._viewer = mujoco.viewer.launch_passive(core.models[world], self._data, show_left_ui=False,
                                                    show_right_ui=False)
        with self._viewer.lock():
            _aim(self._viewer.cam, self._viewer.opt, core)

    @property
    def is_running(self) -> bool:
        """False once the user closed the window."""
        return self._viewer.is_running()

    def sync(self) -> None:
        """Show the world as it is now."""
        with self._viewer.lock():
            self.core.load_world(self.world, self._data)
        self._viewer.sync()

    def close(self) -> None:
        self._viewer.close()
