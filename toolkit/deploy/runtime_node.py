"""The ROS 2 runtime: the one pipeline (auscult.deploy.pipeline) between the UR driver's topics and its command stream.

Sequence (docs/safety.md):
1. Connect: wait (bounded) for /joint_states, the wrench, robot_program_running and speed_scaling (and, with a
   spring mount, the I/O states that carry its end-of-travel switch). Nothing answering is a one-line error, never a
   hang.
2. Check before motion: the wrench's frame_id and the TCP pose against the description (§9), the flange on the
   line inside the workspace, a mount's switch open, the program running and speed scaling 1 (§7), and that this
   machine's pipeline fits in the control period (a bundle's rate that cannot be held is refused).
3. Build the pipeline (fed from here on), then zero the F/T sensor (if the service exists) only when the arm is
   still, the force reading steady and the flange above the chest's reference height (§7).
4. Stream: a monotonic clock ticks the loop (§3); each tick drains the subscriptions, ticks the pipeline and sends
   the checked joint command (§6), the first being the measured joint position (§7), and a heartbeat that the
   watchdog process listens to (§2). The watchdog's announcement of a take-over, or a silence of this runtime's own
   longer than the watchdog's timeout (a host stall it may have missed the announcement through), ends the stream
   with nothing more sent: the arm is the watchdog's.
5. A program stop latches: the measured position is streamed (the driver then replays nothing old); when the program
   runs again the runtime restarts from measurement — a retract in contact, a hold out of it — and waits for a
   re-arm: the one-time code it prints, from its console or its re-arm file (`auscult.deploy.rearm`; a dry run also
   takes `/auscult/rearm` while a code waits, or `--auto-rearm`). Reduced speed scaling retracts/holds likewise.
   A foreign publisher on the command or a trusted topic (docs/safety.md §14) is a fault too; one still publishing
   once the retract is at rest has the program stopped through the dashboard. When the hold budget is spent the
   supervisor's re-zero cycle lifts the head; once it asks, the F/T sensor is zeroed (asynchronously, the pose
   streamed meanwhile) and it re-approaches by itself (docs/safety.md §16); a failed zeroing latches SENSOR_ZERO.
6. Every way out (duration over, Ctrl-C, SIGTERM, an exception, the supervisor finishing) first lets the supervisor
   retract or hold to rest, so the last command sent is a safe one, then heartbeats FINISHED so the watchdog stands
   down. A second exception in that path, a SIGKILL, or a take-over leaves it to the watchdog. `--duration` also ends
   a run paused on a stopped program.

What it records goes to `auscult.deploy.summary`, which builds and prints the summary; this module is the loop and its
I/O only. It stays one module above 500 lines because it is one node: connecting, the checks before motion, zeroing
and streaming all read the same subscriptions, clock and heartbeat state, in the order above.
"""

from __future__ import annotations

import gc
import math
import os
import signal
import sys
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from auscult.deploy import cdr, ros_io
from auscult.deploy.controllers import DeployController
from auscult.deploy.exclusivity import Finding, GraphCheck, GraphWatch, RunMark, publishers
from auscult.deploy.joint_check import JointNameMap
from auscult.deploy.line import DeployLine
from auscult.deploy.pipeline import Cycle, DeployPipeline
from auscult.deploy.rearm import RearmGate
from auscult.deploy.recorder import RunLog
from auscult.deploy.summary import RunStats, status_line
from auscult.deploy.watchdog import DEFAULT_HEARTBEAT_TIMEOUT_S
from auscult.errors import ConfigError
from auscult.robots import RobotDescription
from auscult.safety.fault import Fault
from auscult.safety.limits import SafetyLimits
from auscult.safety.state import State

STILL_WINDOW_S = 1.0
"""Before zeroing, the arm must be still and the force steady for this long: long enough that a breathing chest in
contact would change the force (a quarter of a 4 s breath)."""
STILL_WINDOW_MAX_S = 5.0
"""The window starts with the preflight, whose discovery waits run inside it (1.5-2.5 s); a window that would be
longer than this starts afresh at the zeroing (over a long wait a slow drift reads as an unsteady force)."""
STILL_JOINT_SPEED_RAD_PER_S = 1e-3
STEADY_FORCE_STD_N = 1.0
"""Standard deviation of the raw force allowed over the window: a few times the sensor's noise, far below what a
breathing chest in contact does in a quarter breath (k·α·0.29 peak to peak: 11 N at 3800 N/m, ±1 cm)."""
ZERO_CLEARANCE_M = 0.005
"""The flange must be this far above the workspace reference (the head clear of the resting chest) to zero."""
TCP_TOLERANCE_M = 0.002
"""The driver's TCP pose must agree with FK of the measured joints (flange = TCP) this closely (§9)."""
PREFLIGHT_WARMUP_CYCLES = 50
PREFLIGHT_CYCLES = 300
COMPUTE_BUDGET_SHARE = 0.75
"""A bundle's rate is refused when the pipeline's p90 compute (after a warm-up) exceeds this share of the period
(the rest is ROS I/O); spikes are measured in the run, which reports the rate it achieved."""
STOP_TIMEOUT_S = 3.0
"""Longest the shutdown path waits for the retract or hold to come to rest (a 50 mm retract takes < 1 s)."""
REARM_STILL_M_PER_S = 0.002
"""A re-arm waits until the measured flange moves slower than this (2 mm/s; 0.2 kg × the retract's 8 m/s² is 1.6 N)."""
UNMARKED_RECENT_S = 3 * ros_io.UNMARKED_REPORT_PERIOD_S
"""A watchdog report of unmarked commands this recent means they are still coming (it repeats while they do)."""
SETTLE_S = 1.0
"""Tracking steps this long after a hand-over count as settled (for % within band)."""
STATUS_PERIOD_S = 0.5
ZERO_ANSWER_TIMEOUT_S = 1.0
"""A re-zero cycle's zero_ftsensor call must answer within this (the driver's zeroing is a script command)."""
ZEROED_READINGS_S = 0.05
"""After the driver's answer, readings this much later are zeroed ones (as after the start-up zeroing)."""


class Program(Protocol):
    """A session's own plan in place of the plain approach-and-track (`auscult calibrate`'s phases): it starts the
    pipeline and is shown every tick; the supervisor, the watchdog and every way out stay the runtime's."""

    def begin(self, pipe: DeployPipeline, now_s: float, zeroed_s: float | None) -> None:
        """Start the pipeline (from measurement) at the stream's first tick."""

    def step(self, pipe: DeployPipeline, cycle: Cycle, now_s: float, zeroed_s: float | None) -> str | None:
        """After each tick: None to go on, or why the session ends now (it then stops as at the end of its
        duration: retract in contact or within a breath's reach, else hold)."""

    def on_wrench(self, received_s: float, wrench: np.ndarray) -> None:
        """Every wrench sample as the driver sent it (the pipeline sees one control period's mean)."""


class Mode(StrEnum):
    """What the runtime is doing outside the supervisor's states; its heartbeat carries it (the supervisor's state
    name while streaming, PAUSED while a stopped program latches)."""

    CONNECTING = "CONNECTING"
    ZEROING = "ZEROING"
    RUNNING = "RUNNING"
    PAUSED = "PAUSED"


@dataclass
class RuntimeOptions:
    robot: RobotDescription
    limits: SafetyLimits
    controller: DeployController
    rate_hz: float
    duration_s: float
    command_topic: str
    connect_timeout_s: float = 10.0
    zero_sensor: bool = True
    watchdog_timeout_s: float | None = DEFAULT_HEARTBEAT_TIMEOUT_S
    """The heartbeat timeout of the watchdog process guarding this run (None: none, as in --shadow). Motion waits
    until it listens; once commands have been sent, a silence of this runtime's own longer than this hands it the
    arm."""
    auto_rearm: bool = False
    end_at_rest: bool = False
    """A fault's stop that has come to rest (and the arm with it) ends the run as its duration would: no re-arm
    (unattended runs, whose rest would otherwise wait out the duration for an operator)."""
    rearm_file: Path | None = None
    """The file the runtime watches for the one-time re-arm code (None: the console only)."""
    rearm_service: bool = False
    """Also accept the /auscult/rearm service while a code waits (dry runs only: it carries no code)."""
    mark: RunMark = field(default_factory=RunMark.new)
    """This run's identity on the domain (its node names, the label its commands carry: docs/safety.md §14)."""
    read_truth: bool = False
    record: Path | None = None
    """Stream an MCAP log of the run here."""
    status: Callable[[str], None] | None = None
    program: Program | None = None
    """The session's plan (None: approach and track, re-armed by the operator after a fault)."""
    desired_force_n: float | None = None
    """The force to track (None: the safety file's force.desired_n)."""


class Runtime:
    """One deployment session (see the module docstring)."""

    def __init__(self, rclpy: Any, options: RuntimeOptions, realtime: bool):
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Bool, Float64, Float64MultiArray, Header, String
        from std_srvs.srv import Trigger

        self.rclpy, self.opt, self.realtime = rclpy, options, realtime
        robot = options.robot
        topics = robot.ros2.topics
        mark = options.mark
        self.node = rclpy.create_node(mark.runtime_node)
        self.io_node = rclpy.create_node(f"{mark.runtime_node}_io")
        wrench_type = ros_io.message_type(topics.wrench.type)
        if wrench_type.__name__ != "WrenchStamped":
            raise ConfigError(f"{robot.name}: the wrench topic must carry geometry_msgs/msg/WrenchStamped, the "
                              f"description says {topics.wrench.type}")
        # The two 500 Hz streams are decoded from their bytes (auscult.deploy.cdr): rclpy's objects cost ~10 % of
        # the cycle.
        self.sub_joints = ros_io.poll_subscription(self.node, topics.joint_states.name, JointState,
                                                   ros_io.qos(topics.joint_states), cdr.JointStateDecoder())
        self.sub_wrench = ros_io.poll_subscription(self.node, topics.wrench.name, wrench_type,
                                                   ros_io.qos(topics.wrench), cdr.wrench_sample)
        self.sub_scaling = ros_io.poll_subscription(self.node, topics.speed_scaling.name, Float64,
                                                    ros_io.qos(topics.speed_scaling))
        self.sub_program = ros_io.poll_subscription(self.node, topics.robot_program_running.name, Bool,
                                                    ros_io.qos(topics.robot_program_running))
        self.sub_pose = ros_io.poll_subscription(self.node, topics.tcp_pose.name,
                                                 ros_io.message_type(topics.tcp_pose.type), ros_io.qos(topics.tcp_pose))
        self.sub_watchdog = ros_io.poll_subscription(self.node, ros_io.WATCHDOG_ACTIVE_TOPIC, Bool,
                                                     ros_io.qos(transient_local=True))
        self.sub_unmarked = ros_io.poll_subscription(self.node, ros_io.UNMARKED_COMMANDS_TOPIC, String, ros_io.qos())
        mount = robot.tool.spring_mount
        # With a spring mount its end-of-travel switch is a lying-sensor detector (docs/safety.md §8), read from the
        # controller's digital inputs every cycle; a silent stream makes the pipeline's sample stale.
        io = topics.io_states
        self.sub_io = (ros_io.poll_subscription(self.node, io.name, ros_io.message_type(io.type), ros_io.qos(io),
                                                cdr.digital_inputs) if mount.fitted else None)
        self.switch_closed: bool | None = None
        self.switch_missing = False
        self.sub_truth = (ros_io.poll_subscription(self.node, ros_io.TRUTH_TOPIC, Float64MultiArray, ros_io.qos())
                          if options.read_truth else None)
        self.pub_cmd = self.node.create_publisher(Float64MultiArray, options.command_topic,
                                                  ros_io.qos(topics.position_commands))
        self.pub_heartbeat = self.node.create_publisher(Header, ros_io.HEARTBEAT_TOPIC, ros_io.qos())
        self.io_node.create_service(Trigger, ros_io.REARM_SERVICE, self._srv_rearm)
        self._dashboard = self.io_node.create_client(Trigger, robot.ros2.services.stop.name)
        self._zero_client = self.io_node.create_client(Trigger, robot.ros2.services.zero_ftsensor.name)
        self._zero_call: Any = None  # a re-zero cycle's pending zero_ftsensor call
        self._zero_asked_s = self._zero_answered_s = math.nan
        self._zeroed_at_s: float | None = None  # clock time of the sensor's last zeroing (None: not zeroed)
        from rclpy.serialization import serialize_message

        self._serialize = serialize_message
        self._cmd_msg, self._hb_msg = Float64MultiArray(data=[0.0] * len(robot.joint_names)), Header()
        mark.stamp(self._cmd_msg)
        self._hb_sent: tuple[str, float] = ("", -math.inf)  # the last beat's state and clock time
        self._beat_due_s = ros_io.heartbeat_interval_s(options.rate_hz) - 0.5 / options.rate_hz
        self.names = JointNameMap(robot.joint_names)
        self.line = DeployLine(robot, options.limits)
        self.clock = ros_io.RosClock()
        command_topic = options.command_topic if options.command_topic == topics.position_commands.name else None
        self.graph = GraphCheck(self.node, mark, command_topic, [t.name for t in (
            topics.joint_states, topics.wrench, topics.robot_program_running, topics.speed_scaling)], self.clock.now())
        self.graph_watch: GraphWatch | None = None
        self._unmarked: tuple[str, float, float] | None = None  # the watchdog's latest report, when it came (loop
        # clock, system clock)
        self._foreign_latched = False
        self._dashboard_asked = False  # a contested retract's program stop was asked for (once per latch)
        self._dashboard_stop: Any = None  # its pending call
        self.log = RunLog(options.record) if options.record is not None else None
        self.stats = RunStats(options.limits, options.rate_hz)
        self.program_running: bool | None = None
        self.speed_scaling: float | None = None
        self.watchdog_active = False
        self.true_force_n = math.nan
        self.frame_id: str | None = None
        self.tcp_z_error_m: float | None = None
        self._joint_msg: tuple[cdr.JointSample, float] | None = None
        self._raw_force: list[tuple[float, float]] = []
        # One control period's worth of the driver's wrench samples (1 at 500 Hz, 2 at 250 Hz).
        self._wrench_window: deque[np.ndarray] = deque(
            maxlen=max(1, round(options.robot.control.rate_hz / options.rate_hz)))
        self.gate = RearmGate(options.rearm_file or Path(os.devnull), console=sys.stdin.isatty(),
                              service=options.rearm_service, event=self._event)
        self._stop_reason: str | None = None
        self._signals = 0
        self.pipeline: DeployPipeline | None = None
        self.mode = Mode.CONNECTING
        self.zeroed: bool | None = None
        self.preflight_p90_s = math.nan
        self.finished = False
        self._services: ros_io.ServiceThread | None = None

    # -- callbacks -----------------------------------------------------------------------------------------------------
    def _srv_rearm(self, _req, res):
        res.success, res.message = self.gate.service_request()
        return res

    def _on_signal(self, signum, _frame) -> None:
        self._signals += 1
        name = signal.Signals(signum).name
        if self._stop_reason is None:
            self._stop_reason = name
            self._event(f"{name}: stopping (retract in contact or within a breath's reach, else hold)")
        else:
            self._event(f"{name} again: ignored until the arm is at rest")

    def _event(self, text: str) -> None:
        self.stats.events.append(f"{self.clock.now():8.3f} s  {text}")
        if self.opt.status is not None:
            self.opt.status(text)

    # -- input ---------------------------------------------------------------------------------------------------------
    def _drain(self) -> None:
        """Read every waiting message and feed the pipeline (when built).

        The wrench reaches the pipeline once per cycle as the mean of the driver's latest control period of samples
        (a fixed count, so arrival jitter does not change the filter), as the training core senses a period: one
        sample at the driver's 500 Hz, and at a lower control rate no aliasing of the servo's ripple (a 250 Hz
        command staircase rings the 500 Hz F/T samples by ±3 N in the twin, which the lying-sensor check refuses).
        """
        clock, pipe = self.clock, self.pipeline
        latest_s: float | None = None
        for sample, rx in self.sub_wrench.take(clock):
            received = min(rx, clock.monotonic_of(sample.stamp_ns))  # as old as the older of stamp and arrival
            self.frame_id = sample.frame_id
            self._raw_force.append((received, -sample.wrench[2]))
            self._wrench_window.append(sample.wrench)
            latest_s = received
            if self.opt.program is not None:
                self.opt.program.on_wrench(received, sample.wrench)
            if self.log is not None:
                self.log.add(self.opt.robot.ros2.topics.wrench.name, self.opt.robot.ros2.topics.wrench.type,
                             _ns(received + clock.origin_s), sample.data)
        if pipe is not None and latest_s is not None:
            pipe.on_wrench(latest_s, sum(self._wrench_window) / len(self._wrench_window))
        joints_arrived = False
        for sample, rx in self.sub_joints.take(clock):
            self._joint_msg, joints_arrived = (sample, rx), True
            if self.log is not None:
                self.log.add(self.opt.robot.ros2.topics.joint_states.name, "sensor_msgs/msg/JointState",
                             _ns(rx + clock.origin_s), sample.data)
        if pipe is not None and joints_arrived:  # the cycle uses the newest joint state only (one FK per cycle)
            msg, rx = self._joint_msg
            pipe.on_joints(rx, self.names.to_controller(msg.name, msg.position),
                           self.names.to_controller(msg.name, msg.velocity))
        if self.sub_io is not None:
            self._drain_switch(clock, pipe)
        for msg, _rx in self.sub_scaling.take(clock):
            self.speed_scaling = float(msg.data)
        for msg, _rx in self.sub_program.take(clock):
            self.program_running = bool(msg.data)
        for msg, _rx in self.sub_pose.take(clock):
            self._check_tcp(msg)
        for msg, _rx in self.sub_watchdog.take(clock):
            self.watchdog_active = self.watchdog_active or bool(msg.data)
        for msg, rx in self.sub_unmarked.take(clock):
            self._unmarked = (msg.data, rx, time.time())
        if self.sub_truth is not None:
            for msg, rx in self.sub_truth.take(clock):
                self.true_force_n = float(msg.data[1])
                if self.log is not None:
                    self.log.add(ros_io.TRUTH_TOPIC, "std_msgs/msg/Float64MultiArray", _ns(rx + clock.origin_s), msg)
        if len(self._raw_force) > 4000:
            del self._raw_force[:2000]

    def _drain_switch(self, clock: ros_io.RosClock, pipe: DeployPipeline | None) -> None:
        """This cycle's I/O samples: the switch as `switch_reading` reads them, fed to the pipeline when built."""
        mount, topic = self.opt.robot.tool.spring_mount, self.opt.robot.ros2.topics.io_states
        taken = self.sub_io.take(clock)
        if not taken:
            return
        if self.log is not None:
            for sample, rx in taken:
                self.log.add(topic.name, topic.type, _ns(rx + clock.origin_s), sample.data)
        closed, missing = switch_reading([sample.levels for sample, _rx in taken], mount.switch_input_pin,
                                         mount.switch_input_at_end_of_travel)
        if missing and not self.switch_missing:
            self._event(f"{topic.name} has no digital input {mount.switch_input_pin}: the end-of-travel switch "
                        "counts as closed")
        self.switch_closed, self.switch_missing = closed, missing
        if pipe is not None:
            pipe.on_switch(taken[-1][1], closed)

    def _measured_q(self) -> np.ndarray | None:
        if self._joint_msg is None:
            return None
        msg = self._joint_msg[0]
        return self.names.to_controller(msg.name, msg.position)

    def _check_tcp(self, msg: Any) -> None:
        q = self._measured_q()
        if q is not None:
            fl = self.line.flange(q)
            p = msg.pose.position
            expected = np.array([*(fl.xy_offset_m + self.line.xy_m), fl.z_m])
            self.tcp_z_error_m = float(np.linalg.norm(np.array([p.x, p.y, p.z]) - expected))

    # -- output --------------------------------------------------------------------------------------------------------
    def _send(self, q: np.ndarray, now_s: float) -> None:
        msg = self._cmd_msg
        msg.data = [float(v) for v in q]
        if self._watchdog_owns_arm():  # checked last: a stall between check and publish is a stale command
            return
        self.pub_cmd.publish(msg)
        self.stats.commands_sent += 1
        if self.log is not None:  # serialized now: the message object is reused next cycle
            self.log.add(self.opt.command_topic, "std_msgs/msg/Float64MultiArray", _ns(now_s + self.clock.origin_s),
                         self._serialize(msg))

    def _heartbeat(self, state: str, always: bool = False) -> None:
        """Beat if the state changed or a beat interval passed (less half a cycle, so jitter skips none)."""
        if self._watchdog_owns_arm():
            return  # silent from here on: a watchdog that has not noticed yet takes over
        now = self.clock.now()
        last_state, last_s = self._hb_sent
        if not always and state == last_state and now - last_s < self._beat_due_s:
            return
        msg = self._hb_msg
        ros_io.stamp_now(msg.stamp)
        msg.frame_id = state
        self.pub_heartbeat.publish(msg)
        self._hb_sent = (state, now)

    def _watchdog_owns_arm(self) -> bool:
        """Whether the watchdog has taken over: it said so, or this runtime was silent for longer than its timeout.

        The second needs no message. A runtime frozen through the whole take-over (a host stall: the watchdog retracts,
        stops the program and exits before this process runs again) can miss the announcement, and one that then went
        on would stream from where it froze, pushing the retracted arm back down. Mirrors the watchdog's own rule:
        only once commands have been sent."""
        timeout = self.opt.watchdog_timeout_s
        if self.watchdog_active or timeout is None or not self.stats.commands_sent:
            return self.watchdog_active
        silent_s = self.clock.now() - self._hb_sent[1]
        if silent_s > timeout:
            self.watchdog_active = True
            self._event(f"this runtime was silent for {1000 * silent_s:.0f} ms, longer than the watchdog's "
                        f"{1000 * timeout:.0f} ms: the arm is the watchdog's")
        return self.watchdog_active

    # -- phases --------------------------------------------------------------------------------------------------------
    def _tick_until(self, done: Callable[[], bool], timeout_s: float, what: str, heartbeat: bool = True) -> None:
        """Tick at the control rate, draining input and heartbeating, until done() or timeout (ConfigError)."""
        dt = 1.0 / self.opt.rate_hz
        deadline = self.clock.now() + timeout_s
        next_tick = self.clock.now()
        while not done():
            if self._stop_reason is not None:
                raise ConfigError(f"stopped by {self._stop_reason} while {what} (no motion was commanded)")
            if self.clock.now() > deadline:
                raise ConfigError(f"{what}: nothing within {timeout_s:g} s")
            next_tick += dt
            ros_io.sleep_until(self.clock, next_tick)
            self._drain()
            if heartbeat:
                self._heartbeat(self.mode)

    def connect(self) -> None:
        topics = self.opt.robot.ros2.topics
        self.mode = Mode.CONNECTING

        def missing() -> list[str]:
            return [name for name, ok in ((topics.joint_states.name, self._joint_msg is not None),
                                          (topics.wrench.name, self.frame_id is not None),
                                          (topics.robot_program_running.name, self.program_running is not None),
                                          (topics.speed_scaling.name, self.speed_scaling is not None),
                                          (topics.io_states.name,
                                           self.sub_io is None or self.switch_closed is not None)) if not ok]

        try:
            self._tick_until(lambda: not missing(), self.opt.connect_timeout_s, "waiting for the driver",
                             heartbeat=False)
        except ConfigError as exc:
            if self._stop_reason is not None:
                raise
            raise ConfigError(f"no driver answering on ROS_DOMAIN_ID={_domain()} within "
                              f"{self.opt.connect_timeout_s:g} s: nothing on {', '.join(missing())}") from exc
        self._event("driver found")

    def preflight(self) -> None:
        """docs/safety.md §9 conventions and §7 preconditions, and whether the control rate can be held. The
        zeroing's still window starts here: the waits for discovery run inside it, not before it."""
        self._still_since = (self.clock.now(), self._measured_q())
        robot, lim = self.opt.robot, self.opt.limits
        problems = []
        if self.frame_id != robot.frames.ft_frame:
            problems.append(f"wrench frame_id is {self.frame_id!r}, the robot description says "
                            f"{robot.frames.ft_frame!r} (frames.ft_frame)")
        if self.tcp_z_error_m is not None and self.tcp_z_error_m > TCP_TOLERANCE_M:
            problems.append(f"the driver's TCP pose is {1000 * self.tcp_z_error_m:.1f} mm from the flange (tool0) "
                            "computed from the joints: set the robot's TCP to the flange")
        q = self._measured_q()
        fl = self.line.flange(q)
        drift = float(np.hypot(*fl.xy_offset_m))
        if drift > lim.joint_command.max_xy_drift_m or fl.orientation_error_rad > lim.joint_command.max_orientation_drift_rad:
            problems.append(f"the flange is {1000 * drift:.1f} mm / {math.degrees(fl.orientation_error_rad):.1f}° off the "
                            "auscultation line: move the arm to the home pose first")
        if not (self.line.floor_m <= fl.z_m <= self.line.top_m):
            problems.append(f"the flange height {fl.z_m:.4f} m is outside the workspace "
                            f"[{self.line.floor_m:.4f}, {self.line.top_m:.4f}] m")
        if self.switch_closed:
            mount = robot.tool.spring_mount
            how = ("is missing from the I/O states" if self.switch_missing
                   else f"= {str(mount.switch_input_at_end_of_travel).lower()}")
            problems.append(f"the spring mount's end-of-travel switch reads closed out of contact (input "
                            f"{mount.switch_input_pin} {how}): check the mount and its wiring")
        if problems:
            raise ConfigError(problems)
        # Measured first: its 350 cycles of compute overlap discovery's settling instead of following it.
        self.preflight_p90_s = self._pipeline_cost_p90_s()
        period = 1.0 / self.opt.rate_hz
        if self.preflight_p90_s > COMPUTE_BUDGET_SHARE * period:
            raise ConfigError(f"the pipeline takes {1000 * self.preflight_p90_s:.2f} ms per cycle (p90) here: it cannot "
                              f"hold {self.opt.rate_hz:g} Hz ({1000 * period:.1f} ms); "
                              "use a controller or bundle at a lower control rate")
        self._require_graph_clear("waiting for DDS discovery to name every publisher of the topics the run trusts")
        self._tick_until(self._may_move, self.opt.connect_timeout_s,
                         "waiting for robot_program_running = true and speed_scaling = 1")
        if self.opt.watchdog_timeout_s is not None:
            self._tick_until(self._watchdog_listening, self.opt.connect_timeout_s,
                             "waiting for the watchdog to subscribe to the heartbeat and the commands")
        # Anyone who joined meanwhile, named first: a publisher seen before its node's name (the watchdog's, once,
        # on a loaded host) read as foreign. Then the endpoints seen now are the run's.
        self._require_graph_clear("waiting for DDS discovery to name the publishers that joined since")
        self.graph_watch = GraphWatch(self.rclpy, f"{self.opt.mark.runtime_node}_graph", self.graph.topics,
                                      self.graph.allowed())

    def _watchdog_listening(self) -> bool:
        """docs/safety.md §2: a watchdog that has not yet discovered the command stream cannot retract from it, so no
        motion starts before it listens: the heartbeat matched, and the commands matched by the driver and it; and its
        command publisher is discovered, so that the endpoints the run allows (§14) include it."""
        dog = f"/{self.opt.mark.watchdog_node}"
        return (self.pub_heartbeat.get_subscription_count() >= 1 and self.pub_cmd.get_subscription_count() >= 2
                and any(e.node == dog for e in publishers(self.node, self.opt.command_topic)))

    def _may_move(self) -> bool:
        return bool(self.program_running) and self.speed_scaling is not None and self.speed_scaling >= 1.0 - 1e-6

    def _settling(self) -> bool:
        """The setpoint is at rest but the measured arm is not yet (the servo lags it): an approach started now
        would take the tool's deceleration for pressing (a soak saw 3.2 N of it read as contact, then
        LOST_CONTACT), so no code is issued and no re-arm taken until the arm is still."""
        flange = self.pipeline.flange if self.pipeline is not None else None
        return flange is None or abs(flange.vz_m_per_s) > REARM_STILL_M_PER_S

    def _not_ready(self, over: bool) -> str | None:
        """What keeps a re-armed arm from moving now, if anything (a mount's switch still closed would only retract
        again: the re-arm waits for it to open)."""
        found = self._foreign_now()
        for reason, holds in (("the run's duration is over", over), ("the program is not running at full speed",
                                                                       not self._may_move()),
                              ("the spring mount's end-of-travel switch is closed", bool(self.switch_closed)),
                              (f"a foreign publisher is there ({found.what if found else ''})", found is not None)):
            if holds:
                return reason
        return None

    def _foreign_now(self) -> Finding | None:
        """docs/safety.md §14: a foreign endpoint on a watched topic now, or unmarked commands reported lately."""
        watch = self.graph_watch
        if watch is not None and watch.present:
            found = watch.finding
            e = next(iter(watch.present.values()))
            return Finding(f"node {e.node} publishes {e.topic}",
                           found.at_unix_s if found is not None else time.time(), "graph")
        if self._unmarked is not None and self.clock.now() - self._unmarked[1] <= UNMARKED_RECENT_S:
            return Finding(self._unmarked[0], self._unmarked[2], "unmarked commands")
        return None

    def _check_foreign(self, pipe: DeployPipeline, state: str) -> None:
        """Latch FOREIGN_PUBLISHER once per episode of foreign publishing: the stop retracts (a foreign stream may
        have moved the arm, a foreign wrench may hide contact); a stopped program has nothing to stop."""
        if self._foreign_latched:
            return
        found = self._foreign_now()
        if found is None:
            return
        self._foreign_latched = True
        if self.mode is not Mode.PAUSED:
            pipe.request_stop(Fault.FOREIGN_PUBLISHER)
        self.stats.foreign.append({"what": found.what, "source": found.source, "seen_unix_s": found.at_unix_s,
                                   "latched_unix_s": time.time(), "state": state, "dashboard_stop": None})
        self._event(f"FOREIGN_PUBLISHER: {found.what} ({found.source}) → stopping")

    def _stop_contested(self) -> None:
        """At rest after a foreign publisher: one still there contests every command, so the program is stopped
        through the dashboard (asynchronously: the loop keeps streaming the rest position meanwhile)."""
        if self._dashboard_asked or self._foreign_now() is None:
            return
        self._dashboard_asked = True
        if not self._dashboard.service_is_ready():
            self.stats.foreign[-1]["dashboard_stop"] = "no dashboard service"
            self._event("a foreign publisher still publishes and there is no dashboard to stop the program: "
                        "holding the rest position")
            return
        from std_srvs.srv import Trigger

        self._dashboard_stop = self._dashboard.call_async(Trigger.Request())
        self._event("a foreign publisher still publishes: stopping the program through the dashboard")

    def _dashboard_answered(self) -> None:
        future = self._dashboard_stop
        if future is None or not future.done():
            return
        result = future.result()
        ok = result is not None and bool(result.success)
        self.stats.foreign[-1]["dashboard_stop"] = "program stopped" if ok else "refused"
        self._event("the dashboard stopped the program" if ok else "the dashboard refused to stop the program")
        self._dashboard_stop = None

    def _rezero(self, pipe: DeployPipeline, cycle: Cycle, now: float) -> None:
        """A re-zero cycle's zeroing (docs/safety.md §16): asked of the driver once the supervisor asks (the arm still
        at the pose, which this loop keeps streaming), then, readings ZEROED_READINGS_S after its answer, reported to
        the supervisor, which re-approaches. No service, a refusal or no answer in time latches SENSOR_ZERO."""
        if self._zero_call is None:
            if not cycle.zero_requested:
                return
            if not self._zero_client.service_is_ready():
                self._zero_failed(pipe, "there is no zero_ftsensor service")
                return
            from std_srvs.srv import Trigger

            self._zero_call, self._zero_asked_s, self._zero_answered_s = (
                self._zero_client.call_async(Trigger.Request()), now, math.nan)
            return
        future = self._zero_call
        if not future.done():
            if now - self._zero_asked_s > ZERO_ANSWER_TIMEOUT_S:
                self._zero_failed(pipe, f"zero_ftsensor did not answer within {ZERO_ANSWER_TIMEOUT_S:g} s")
            return
        if math.isnan(self._zero_answered_s):
            result = future.result()
            if result is None or not result.success:
                self._zero_failed(pipe, "zero_ftsensor refused")
                return
            self._zero_answered_s = now
        if now - self._zero_answered_s < ZEROED_READINGS_S:
            return
        self._zero_call = None
        if pipe.sensor_zeroed(now):
            self._zeroed_at_s = now
            self.stats.rezeros += 1
            self._event(f"re-zero cycle {self.stats.rezeros}: F/T sensor zeroed at the pose, re-approaching")

    def _zero_failed(self, pipe: DeployPipeline, why: str) -> None:
        self._zero_call = None
        pipe.request_stop(Fault.SENSOR_ZERO)
        self._event(f"SENSOR_ZERO: {why} → stopping")

    def _require_graph_clear(self, waiting_for: str) -> None:
        """Once discovery has settled (every publisher named, none new for a while): nobody else publishes what
        the run commands or trusts, else ConfigError naming them."""
        self._tick_until(lambda: self.graph.settled(self.clock.now()), self.opt.connect_timeout_s, waiting_for)
        others = self.graph.problems()
        if others:
            raise ConfigError(others)

    def _pipeline_cost_p90_s(self) -> float:
        """p90 compute of one cycle on this machine: a scratch pipeline ticked from the live measurement."""
        pipe = self._new_pipeline()
        msg, _rx = self._joint_msg
        pipe.on_joints(0.0, self.names.to_controller(msg.name, msg.position), None)
        pipe.on_wrench(0.0, np.zeros(6))
        pipe.start()
        obs = np.zeros((1, pipe.observations.size))
        times = []
        for k in range(PREFLIGHT_WARMUP_CYCLES + PREFLIGHT_CYCLES):
            now = (k + 1) / self.opt.rate_hz
            t0 = time.perf_counter()
            pipe.on_wrench(now, np.zeros(6))
            pipe.tick(now)
            self.opt.controller.controller.act(obs)
            times.append(time.perf_counter() - t0)
        self.opt.controller.controller.reset(np.array([True]))
        return float(np.percentile(times[PREFLIGHT_WARMUP_CYCLES:], 90))

    def zero_sensor(self) -> None:
        """Zero the F/T sensor when verified out of contact and still (docs/safety.md §7); skip if there is no service."""
        if not self.opt.zero_sensor:
            self.zeroed = None
            return
        self.mode = Mode.ZEROING
        since_s, start_q = self._still_since
        if self.clock.now() - since_s > STILL_WINDOW_MAX_S:  # the preflight waited long: a fresh window
            since_s, start_q = self.clock.now(), self._measured_q()
        t_end = max(self.clock.now(), since_s + STILL_WINDOW_S)
        self._tick_until(lambda: self.clock.now() >= t_end, STILL_WINDOW_S + 1.0, "checking the arm is still")
        window = [f for t, f in self._raw_force if t >= since_s]
        q = self._measured_q()
        # The displacement a 1 s window allows, over the whole window (1-5 s): never looser than the last second.
        moved_rad = float(np.max(np.abs(q - start_q)))
        fl = self.line.flange(q)
        problems = []
        if moved_rad > STILL_JOINT_SPEED_RAD_PER_S * STILL_WINDOW_S:
            problems.append(f"the arm moved ({moved_rad:.4f} rad in {self.clock.now() - since_s:.1f} s)")
        if not window or float(np.std(window)) > STEADY_FORCE_STD_N:
            problems.append("the force reading is not steady (in contact with a breathing chest?)")
        if fl.z_m < self.line.reference_z_m + ZERO_CLEARANCE_M:
            problems.append(f"the flange ({fl.z_m:.4f} m) is not above the chest reference "
                            f"{self.line.reference_z_m:.4f} m + {ZERO_CLEARANCE_M} m")
        if problems:
            raise ConfigError(f"refusing to zero the F/T sensor: {'; '.join(problems)}")
        service = self.opt.robot.ros2.services.zero_ftsensor.name
        result = ros_io.call_trigger(self.io_node, service, timeout_s=1.0)
        self.zeroed = result
        if result is None:
            self._event(f"no {service} service: the F/T sensor is not zeroed")
            return
        if not result:
            raise ConfigError(f"{service} refused to zero the F/T sensor")
        t_wait = self.clock.now() + ZEROED_READINGS_S
        self._tick_until(lambda: self.clock.now() >= t_wait, 1.0, "waiting for zeroed readings")
        self._zeroed_at_s = self.clock.now()
        self._event("F/T sensor zeroed")

    def _new_pipeline(self) -> DeployPipeline:
        return DeployPipeline(self.line, self.opt.limits, self.opt.controller, 1.0 / self.opt.rate_hz,
                              self.opt.desired_force_n)

    # -- the control loop ----------------------------------------------------------------------------------------------
    def run(self) -> RunStats:
        """Connect, check, zero, then stream until the run ends; see the module docstring."""
        self._services = ros_io.ServiceThread(self.rclpy, self.io_node)  # until destroy(): a safe_stop may follow
        previous = {sig: signal.signal(sig, self._on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            self.connect()
            self.preflight()
            self.pipeline = self._new_pipeline()
            ros_io.freeze_heap()
            gc.disable()  # no collector pause at all inside the 2 ms cycle (the loop allocates no reference cycles)
            self.zero_sensor()
            self._seed_pipeline()
            self._stream()
            self.finish()  # at once: the clean-up below may pause longer than the watchdog's timeout
        finally:
            gc.enable()
            gc.unfreeze()  # the loop is over: what it froze may be collected again (at exit, too)
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        return self.stats

    def _seed_pipeline(self) -> None:
        """Feed the pipeline until it holds fresh samples of every stream (the first tick must not see stale ones)."""
        pipe, timeout = self.pipeline, self.opt.limits.watchdog.sensor_timeout_s

        def fresh() -> bool:
            return self.clock.now() - pipe.sample_received_s <= 0.5 * timeout  # NaN (one never arrived): False

        self._tick_until(fresh, 1.0, "waiting for fresh sensor samples")

    def _stream(self) -> None:
        dt = 1.0 / self.opt.rate_hz
        pipe = self.pipeline
        clock = self.clock
        t_start = clock.now()
        end_at = t_start + self.opt.duration_s
        self.mode = Mode.RUNNING
        self._heartbeat(self.mode, always=True)  # silence is measured from a beat: there is one before any command
        program = self.opt.program
        if program is None:
            pipe.start(self._zeroed_at_s)
        else:
            program.begin(pipe, clock.now(), self._zeroed_at_s)
        self._event("motion started from the measured joints")
        next_tick, last_status, hand_over_t = clock.now(), -math.inf, math.nan
        latched: str | None = None
        stopping_since: float | None = None
        previous_state, previous_faults = State.IDLE, 0
        while True:
            next_tick += dt
            ros_io.sleep_until(clock, next_tick)
            if clock.now() - next_tick > dt:
                next_tick = clock.now()  # overrun: tick now and keep the clock, never a burst of catch-up ticks
            t0 = time.perf_counter()
            self._drain()
            now = clock.now()  # after the drain: no sample is newer than the tick that reads it
            if self._watchdog_owns_arm():
                self._event("the watchdog has taken over the command stream: ending")
                self._stop_reason = self._stop_reason or "watchdog"
                return
            self._check_foreign(pipe, pipe.state.name if self.mode is not Mode.PAUSED else str(Mode.PAUSED))
            self._dashboard_answered()
            if self.program_running is False and self.mode is not Mode.PAUSED:
                self.mode, latched = Mode.PAUSED, "program stopped"
                self._event("robot program stopped: streaming the measured position (fault latched)")
                self.stats.responses.append({"unix_s": time.time(), "t_s": now, "faults": ["program stopped"],
                                             "response": str(Mode.PAUSED)})
            if self.mode is Mode.PAUSED:
                if not self.program_running:  # running again, it resumes below and then stops: no ending here
                    if self._stop_reason is None and now >= end_at:
                        self._stop_reason = "duration"
                    if self._stop_reason is not None:
                        self._event(f"stopping ({self._stop_reason}) while the program is stopped: the measured "
                                    "position was the last command")
                        return
                q = self._measured_q()
                if q is not None:
                    self._send(q, now)
                self.stats.paused_s += dt
                if self.program_running:
                    self.mode = Mode.RUNNING
                    pipe.start(self._zeroed_at_s)  # from measurement: seeds smoother, IK and the first command
                    if not (self.opt.auto_rearm and self._stop_reason is None):
                        pipe.request_stop()
                        self._event("program running again: restarting from measurement with a stop "
                                    "(retract in contact or within a breath's reach, else hold); re-arm to track again")
                    else:
                        self._event("program running again: re-armed (--auto-rearm), approaching from measurement")
                self._heartbeat(Mode.PAUSED)
                self.stats.tick(now, time.perf_counter() - t0)
                continue
            if self.speed_scaling is not None and self.speed_scaling < 1.0 - 1e-6 and latched is None:
                latched = f"speed scaling {self.speed_scaling:g}"
                pipe.request_stop()
                self._event(f"{latched}: stopping (fault latched)")
            if self._stop_reason is not None and stopping_since is None:
                stopping_since = now
                pipe.request_stop()
            if now >= end_at and stopping_since is None:
                self._stop_reason = "duration"
                stopping_since = now
                pipe.request_stop()
                self._event(f"duration {self.opt.duration_s:g} s over: stopping")
            cycle = pipe.tick(now)
            self._rezero(pipe, cycle, now)
            if program is not None and stopping_since is None:
                ended = program.step(pipe, cycle, now, self._zeroed_at_s)
                if ended is not None:
                    self._stop_reason, stopping_since = ended, now
                    pipe.request_stop()
                    self._event(f"{ended}: stopping")
            if cycle.q_cmd is not None:
                self._send(cycle.q_cmd, now)
            elif cycle.gate_reasons:
                self.stats.gate_refusals += 1
                if self.stats.gate_refusals <= 3:
                    self._event(f"joint command refused: {'; '.join(cycle.gate_reasons)}")
            state = State(cycle.state)
            if state == State.TRACK and previous_state != State.TRACK:
                hand_over_t = now
                self._event(f"contact at {cycle.raw_force_n:.2f} N: the controller tracks")
            if cycle.faults and not previous_faults:  # a new latch (a re-arm clears them)
                names = [f.name for f in Fault if cycle.faults & f]
                self._event(f"fault: {', '.join(names)} → {state.name} (sample age {1000 * cycle.sample_age_s:.1f} "
                            f"ms, force {cycle.raw_force_n:.2f} N)")
                self.stats.responses.append({"unix_s": time.time(), "t_s": now, "faults": names,
                                             "response": state.name})
            self.stats.faults |= cycle.faults
            previous_state, previous_faults = state, cycle.faults
            self._heartbeat(state.name)
            self._record(cycle, now, hand_over_t, time.perf_counter() - t0)
            if self.opt.status is not None and now - last_status >= STATUS_PERIOD_S:
                last_status = now
                self.opt.status(status_line(cycle, self.opt.limits, self.true_force_n))
            if pipe.at_rest and state != State.IDLE:
                if stopping_since is not None:
                    return
                if self._foreign_latched:
                    self._stop_contested()
                if self._settling():
                    rearm = False
                elif self.opt.end_at_rest and self._dashboard_stop is None:  # a program stop asked is seen through
                    self._stop_reason, stopping_since, rearm = "at rest", now, False
                    pipe.request_stop()
                    self._event(f"{state.name} at rest: ending (--end-at-rest)")
                elif self.opt.auto_rearm:
                    rearm = self._not_ready(now >= end_at) is None
                else:
                    if not self.gate.waiting and now < end_at:
                        self.gate.open()
                    rearm = self.gate.waiting and self.gate.poll(self._not_ready(now >= end_at))
                if rearm:
                    latched = None
                    self._foreign_latched, self._dashboard_asked = False, False
                    self._event(f"re-armed after {state.name}: approaching from measurement")
                    pipe.start(self._zeroed_at_s)
            if stopping_since is not None and now - stopping_since > STOP_TIMEOUT_S:
                self._event("the stop did not come to rest in time: leaving it to the watchdog")
                raise RuntimeError("stop did not finish")

    def safe_stop(self) -> None:
        """After an exception in the loop: retract or hold to rest through the pipeline, if it still works."""
        pipe, dt = self.pipeline, 1.0 / self.opt.rate_hz
        if pipe is None or pipe.state == State.IDLE or self._watchdog_owns_arm():
            return
        pipe.request_stop()
        next_tick, deadline = self.clock.now(), self.clock.now() + STOP_TIMEOUT_S
        while not pipe.at_rest and not self._watchdog_owns_arm():
            if self.clock.now() > deadline:
                raise RuntimeError("stop did not finish")
            next_tick += dt
            ros_io.sleep_until(self.clock, next_tick)
            self._drain()
            cycle = pipe.tick(max(self.clock.now(), next_tick))
            if cycle.q_cmd is not None:
                self._send(cycle.q_cmd, cycle.now_s)
            self._heartbeat(State(cycle.state).name)

    def _record(self, cycle: Cycle, now: float, hand_over_t: float, compute_s: float) -> None:
        self.stats.tick(now, compute_s)
        self.stats.record(cycle.state, cycle.filtered_force_n, self.true_force_n,
                          cycle.state == State.TRACK and now - hand_over_t >= SETTLE_S, cycle.in_cycle)
        if self.log is not None:
            t_ns = _ns(now + self.clock.origin_s)
            for name, value in (("filtered_force_n", cycle.filtered_force_n), ("action_dz_m", cycle.dz_m),
                                ("setpoint_z_m", cycle.setpoint_z_m), ("measured_z_m", cycle.measured_z_m),
                                ("state", float(cycle.state)), ("faults", float(cycle.faults)),
                                ("sample_age_s", cycle.sample_age_s), ("in_rezero_cycle", float(cycle.in_cycle))):
                self.log.add(f"{ros_io.AUSCULT_NAMESPACE}/log/{name}", "std_msgs/msg/Float64", t_ns, float(value))

    @property
    def stop_reason(self) -> str | None:
        """What ended the run (a signal name, 'duration', 'watchdog'), None when the supervisor ended it."""
        return self._stop_reason

    def finish(self) -> None:
        """Tell the watchdog the run ended cleanly (only after the last command was a safe one). Never once it owns
        the arm: a runtime that was silent too long may hand over before the watchdog noticed, and FINISHED would then
        stand it down with the arm where this runtime froze."""
        if self.finished or self._watchdog_owns_arm():
            return
        self.finished = True
        for _ in range(3):
            self._heartbeat(ros_io.FINISHED, always=True)
            time.sleep(0.002)

    def destroy(self) -> None:
        if self.log is not None:
            self.log.close()
        if self.graph_watch is not None:
            self.graph_watch.stop()
            self.graph_watch = None
        if self._services is not None:
            self._services.stop()
            self._services = None
        self.node.destroy_node()
        self.io_node.destroy_node()


def switch_reading(samples: list[dict[int, bool]], pin: int, level_at_end_of_travel: bool) -> tuple[bool, bool]:
    """(closed, missing) from one cycle's digital-input samples (levels by pin, oldest first): closed if any sample
    reads the end-of-travel level (a closure between two ticks is not lost) or lacks the pin (fail-safe: missing)."""
    missing = any(pin not in levels for levels in samples)
    return missing or any(levels[pin] == level_at_end_of_travel for levels in samples), missing


def _ns(t_s: float) -> int:
    return int(t_s * 1e9)


def _domain() -> str:
    import os

    return os.environ.get("ROS_DOMAIN_ID", "0")

