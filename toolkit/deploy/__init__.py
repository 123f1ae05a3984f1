"""Deployment: the ROS 2 runtime, its watchdog, the MuJoCo twin of the UR driver and the dry run that joins them.

Modules, each with one job:
- `line`: the vertical line the tool moves on, built from the robot description (frames, IK, workspace reference);
- `joint_check`: joint-name mapping and the joint-command checks of docs/safety.md §6;
- `pipeline`: one control cycle for one robot (filter → observation → controller → supervisor → IK → check);
- `controllers`: the controller a deployment runs (policy bundle or a classical baseline), by name;
- `ros_io`: rclpy import guard, QoS from the robot description, polling of subscriptions, real-time priority;
- `runtime_node`: the runtime (start-up checks, clock-ticked loop, shutdown paths, heartbeat);
- `exclusivity`: the run's mark, and who else publishes its topics before and during the run (docs/safety.md §14);
- `rearm`: the operator's one-time re-arm code (docs/safety.md §15);
- `summary`: what a run reports: the runtime's bounded record, the summary built from it, the status line and
  printout;
- `watchdog`: the separate process that retracts when the runtime's heartbeat stops;
- `twin_driver`: `auscult sim-driver`, the UR driver's interface served from the training scene;
- `foreign_publisher`: the twin's someone-else-at-the-controls process;
- `recorder`: the MCAP log, streamed; `dry_run`: `auscult deploy`; `bench_loop`: `auscult bench loop`; `soak`:
  `auscult bench soak`.

Nothing here imports rclpy at module import time except through `ros_io.require_ros`, so a machine without ROS 2
gets a one-line error, not a traceback.
"""
