"""Robot descriptions: MJCF models written from published data, limits, frames and ROS 2 interface names."""

from auscult.robots.description import KNOWN_ROBOTS, RobotDescription, load_robot

__all__ = ["KNOWN_ROBOTS", "RobotDescription", "load_robot"]
