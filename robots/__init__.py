"""Robot descriptions: MJCF models written from published data, limits, frames and ROS 2 interface names."""
