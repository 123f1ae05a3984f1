"""auscult: constant-force robotic auscultation, from MuJoCo training to a UR5e over ROS 2."""

__version__ = "0.1.0"

from auscult import envs as _register_envs  # noqa: E402,F401  (registers auscult/UR5eAuscultation-v0 with Gymnasium)
