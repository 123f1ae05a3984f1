"""auscult: constant-force robotic auscultation, from MuJoCo training to a UR5e over ROS 2."""

import os as _os
import sys as _sys

__version__ = "0.1.0"

if _sys.platform.startswith("linux") and not (_os.environ.get("DISPLAY") or _os.environ.get("WAYLAND_DISPLAY")):
    # Before anything imports mujoco, which picks its OpenGL backend at import: headless Linux machines render
    # offscreen through EGL (GLFW needs a display; macOS and Windows have their own). A value the user set is kept.
    _os.environ.setdefault("MUJOCO_GL", "egl")

from auscult import envs as _register_envs  # noqa: E402,F401  (registers auscult/UR5eAuscultation-v0 with Gymnasium)


def __getattr__(name: str):
    """`auscult.load_policy` and `auscult.DEFAULT_POLICY_DIR`, imported on first use (they pull in onnxruntime)."""
    if name == "load_policy":
        from auscult.controllers.policy import load_policy

        return load_policy
    if name == "DEFAULT_POLICY_DIR":
        from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR

        return DEFAULT_BUNDLE_DIR
    raise AttributeError(f"module 'auscult' has no attribute {name!r}")
