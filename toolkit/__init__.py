"""auscult: constant-force robotic auscultation, from MuJoCo training to a UR5e over ROS 2."""

__version__ = "0.1.0"
