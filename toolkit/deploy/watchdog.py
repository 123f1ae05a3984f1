"""The watchdog: a separate process that retracts the arm when the runtime's heartbeat stops (docs/safety.md §2).

The UR driver holds the last command for ever, so a crashed or stalled runtime leaves the arm pressing on a breathing
chest. The watchdog listens to the runtime's heartbeat and to the command stream; once it has seen commands, a
heartbeat silent for longer than its timeout, counted while the watchdog itself was awake to hear it, makes it take
over:
1. it announces the take-over (`/auscult/watchdog/active`, transient local, repeated while it retracts), so a
   runtime that wakes up stops (one frozen through all of it stops on its own silence, see the runtime);
2. it plans a jerk-limited retract with the *retract* limits from the last command's height and speed (a stop is a
   trajectory, §5) up by `retract.distance_m` (plus a spring mount's drop), capped at the workspace top, and
   streams it along the line;
3. keeps streaming the retract's end until /joint_states shows the arm there: stopping the program earlier would
   freeze the arm wherever the delayed servo had got to, on the chest if the retract had barely begun;
4. then stops the robot program through the dashboard where that service exists, and exits. If the arm does not
   arrive in time the program is left running, holding the retract's end. Either way the last command it sent is
   the retract's end, clear of the chest.
A heartbeat saying FINISHED (the runtime ended cleanly) makes it exit without acting.

Only commands carrying the run's mark (`auscult.deploy.exclusivity`) are the runtime's: the retract is planned from
them alone, and any other command on the topic is reported to the runtime as a foreign publisher (docs/safety.md §14).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from auscult.deploy import ros_io
from auscult.deploy.exclusivity import RunMark
from auscult.deploy.joint_check import JointNameMap
from auscult.deploy.line import DeployLine
from auscult.robots import RobotDescription
from auscult.safety.limits import SafetyLimits
from auscult.safety.smoother import SetpointSmoother
from auscult.safety.supervisor import retract_goal_m

DEFAULT_HEARTBEAT_TIMEOUT_S = 0.03
"""15 cycles at 500 Hz: long enough that scheduling jitter on a loaded machine is not a crash, short enough that a
frozen arm on the fastest chest (8 kN/m × 0.084 m/s) adds < 20 N before the retract starts moving."""
ARRIVAL_TOL_M = 1e-3
"""The measured flange height within this of the retract's end counts as arrived."""
ARRIVAL_TIMEOUT_S = 2.0
"""How long the watchdog waits for the measured arm to reach the retract's end (the servo's delay is ~35 ms)."""
ANNOUNCE_PERIOD_S = 0.02
"""While it retracts, the take-over is announced again this often: a runtime whose reader missed the first sample (a
stall overflowing its buffers) reads a later one instead of waiting on the reliable protocol's repair."""
POLL_HZ = 1.0 / ros_io.HEARTBEAT_PERIOD_S
"""The watchdog's polling rate while the runtime is alive, the runtime's heartbeat rate (it streams at the control
rate once it takes over)."""
AWAKE_POLL_GAP_S = 2.0 / POLL_HZ
"""A poll later than this adds only this much to the runtime's silence: a stall of the watchdog's own (its middleware
threads stalled with it, the beats sent meanwhile not yet read when it wakes) is no proof that the runtime was silent
(a 0.1 s stall of the watchdog alone took over a healthy run in 2 of 4 tries)."""


@dataclass
class WatchdogResult:
    took_over: bool
    reason: str
    retract_from_z_m: float | None = None
    retract_to_z_m: float | None = None
    arrived: bool | None = None
    """Whether /joint_states showed the arm at the retract's end before the program was stopped."""
    first_command_s: float | None = None
    last_heartbeat_s: float | None = None
    ended_s: float | None = None
    max_poll_gap_s: float = 0.0
    unmarked_commands: int = 0
    """Commands without the run's mark it saw on the topic (docs/safety.md §14)."""
    """Its own timeline (seconds from its start) and longest gap between two polls: was it late or starved?"""
    realtime: bool = False


class Watchdog:
    def __init__(self, rclpy, robot: RobotDescription, limits: SafetyLimits, rate_hz: float,
                 timeout_s: float, arm_timeout_s: float, mark: RunMark):
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Bool, Float64MultiArray, Header, String

        self.rclpy, self.robot, self.limits, self.mark = rclpy, robot, limits, mark
        self.rate_hz, self.timeout_s, self.arm_timeout_s = rate_hz, timeout_s, arm_timeout_s
        self.node = rclpy.create_node(mark.watchdog_node)
        topics = robot.ros2.topics
        self.sub_hb = ros_io.poll_subscription(self.node, ros_io.HEARTBEAT_TOPIC, Header, ros_io.qos())
        self.sub_cmd = ros_io.poll_subscription(self.node, topics.position_commands.name, Float64MultiArray,
                                                ros_io.qos(topics.position_commands))
        self.sub_joints = ros_io.poll_subscription(self.node, topics.joint_states.name, JointState,
                                                   ros_io.qos(topics.joint_states))
        self.names = JointNameMap(robot.joint_names)
        self.q_measured: np.ndarray | None = None
        self.pub_cmd = self.node.create_publisher(Float64MultiArray, topics.position_commands.name,
                                                  ros_io.qos(topics.position_commands))
        self.pub_active = self.node.create_publisher(Bool, ros_io.WATCHDOG_ACTIVE_TOPIC,
                                                     ros_io.qos(transient_local=True))
        self.pub_unmarked = self.node.create_publisher(String, ros_io.UNMARKED_COMMANDS_TOPIC, ros_io.qos())
        self._unmarked_msg, self._unmarked_sent_s, self.unmarked_commands = String(), -math.inf, 0
        self.line = DeployLine(robot, limits)
        self.clock = ros_io.RosClock()
        self._retract_msg = Float64MultiArray(data=[0.0] * len(robot.joint_names))
        mark.stamp(self._retract_msg)
        self._active, self._announced_s = Bool(), -math.inf

    def run(self) -> WatchdogResult:
        """Watch until the runtime finishes (exit quietly) or its heartbeat stops (retract)."""
        ros_io.freeze_heap()  # before the first poll: a collection's pause is no gap in the watch
        clock = self.clock
        last_hb = math.nan
        commands: list[np.ndarray] = []
        started = clock.now()
        next_tick = previous = started
        first_command_s: float | None = None
        max_gap_s = silent_s = 0.0  # silent_s: heartbeat silence while this watchdog was awake to hear it

        def stamped(outcome: WatchdogResult) -> WatchdogResult:
            return replace(outcome, first_command_s=first_command_s, ended_s=clock.now() - started,
                           unmarked_commands=self.unmarked_commands,
                           last_heartbeat_s=None if math.isnan(last_hb) else last_hb - started, max_poll_gap_s=max_gap_s)

        while True:
            next_tick += 1.0 / POLL_HZ
            ros_io.sleep_until(clock, next_tick)
            now = clock.now()
            gap_s, previous = now - previous, now
            max_gap_s, silent_s = max(max_gap_s, gap_s), silent_s + min(gap_s, AWAKE_POLL_GAP_S)
            for msg, _rx in self.sub_hb.take(clock):
                if msg.frame_id == ros_io.FINISHED:
                    return stamped(WatchdogResult(False, "the runtime finished"))
                last_hb, silent_s = now, 0.0
            for msg, _rx in self.sub_cmd.take(clock):
                if not self.mark.marks(msg):  # someone else's: never a basis for the retract (§14)
                    self._report_unmarked(now)
                    continue
                commands = (commands + [np.asarray(msg.data, dtype=float)])[-2:]
                if first_command_s is None:
                    first_command_s = now - started
            self._take_joints()
            if math.isnan(last_hb):
                if now - started > self.arm_timeout_s:
                    return stamped(WatchdogResult(False, f"no heartbeat within {self.arm_timeout_s:g} s"))
                continue
            if silent_s > self.timeout_s:
                if commands:
                    return stamped(self._take_over(commands, now - last_hb))
                if now - last_hb > self.arm_timeout_s:
                    return stamped(WatchdogResult(False, "the heartbeat stopped before any command was sent"))

    def _report_unmarked(self, now: float) -> None:
        """Tell the runtime that commands without the run's mark reach the topic (docs/safety.md §14)."""
        self.unmarked_commands += 1
        if now - self._unmarked_sent_s >= ros_io.UNMARKED_REPORT_PERIOD_S:
            self._unmarked_msg.data = (f"{self.unmarked_commands} commands without this run's mark on "
                                       f"{self.robot.ros2.topics.position_commands.name}")
            self.pub_unmarked.publish(self._unmarked_msg)
            self._unmarked_sent_s = now

    def _take_over(self, commands: list[np.ndarray], silent_s: float) -> WatchdogResult:
        self._active.data = True
        self.pub_active.publish(self._active)
        self._announced_s = self.clock.now()
        line, lim, dt = self.line, self.limits, 1.0 / self.rate_hz
        z_last = line.flange(commands[-1]).z_m
        speed = (z_last - line.flange(commands[0]).z_m) / dt if len(commands) == 2 else 0.0
        z0 = float(np.clip(z_last, line.floor_m, line.top_m))
        goal = float(retract_goal_m(z0, lim.retract.distance_m, line.mount_drop_m, line.top_m))
        smoother = SetpointSmoother(dt, lim.retract.axis_limits(), line.floor_m, line.top_m)
        smoother.reset(z0, speed, 0.0)
        msg = self._retract_msg
        next_tick = self.clock.now()
        z = z0
        for _ in range(int(10.0 / dt)):  # a 50 mm retract takes < 1 s; this bound only stops a runaway loop
            out = smoother.step(goal, 0.0)
            z = float(out.z_m)
            msg.data = [float(v) for v in line.joints_at(z)]
            next_tick += dt
            ros_io.sleep_until(self.clock, next_tick)
            self._command(msg)
            if abs(z - goal) < 1e-9 and abs(float(out.speed_m_per_s)) < 1e-9:
                break
        arrived = self._hold_until_arrived(msg, z, next_tick)
        what = f"heartbeat silent for {1000 * silent_s:.0f} ms: retracted"
        if not arrived:
            return WatchdogResult(True, f"{what}; the arm was not measured at the retract's end within "
                                  f"{ARRIVAL_TIMEOUT_S:g} s, so the program was left running, holding it", z0, z, False)
        stop = self.robot.ros2.services.stop.name
        stopped = ros_io.call_trigger(self.node, stop, timeout_s=0.5, spin=self._spin)
        note = {True: "program stopped", False: "dashboard refused to stop", None: "no dashboard"}[stopped]
        return WatchdogResult(True, f"{what}; {note}", z0, z, True)

    def _take_joints(self) -> None:
        """Drain /joint_states, keeping the newest (mapped once, not per message)."""
        taken = self.sub_joints.take(self.clock)
        if taken:
            newest = taken[-1][0]
            self.q_measured = self.names.to_controller(newest.name, newest.position)

    def _hold_until_arrived(self, msg, goal_z_m: float, next_tick: float) -> bool:
        """Re-send the retract's end each cycle until the measured flange is there (True) or the time is up."""
        dt = 1.0 / self.rate_hz
        deadline = next_tick + ARRIVAL_TIMEOUT_S
        while next_tick < deadline:
            self._take_joints()
            if self.q_measured is not None and np.all(np.isfinite(self.q_measured)) and \
                    abs(self.line.flange(self.q_measured).z_m - goal_z_m) <= ARRIVAL_TOL_M:
                return True
            next_tick += dt
            ros_io.sleep_until(self.clock, next_tick)
            self._command(msg)
        return False

    def _command(self, msg) -> None:
        self.pub_cmd.publish(msg)
        now = self.clock.now()
        if now - self._announced_s >= ANNOUNCE_PERIOD_S:
            self.pub_active.publish(self._active)
            self._announced_s = now

    def _spin(self, timeout_s: float) -> None:
        self.rclpy.spin_once(self.node, timeout_sec=timeout_s)


def run_watchdog(robot: RobotDescription, limits: SafetyLimits, rate_hz: float, timeout_s: float, mark: RunMark,
                 arm_timeout_s: float = 60.0) -> WatchdogResult:
    realtime = ros_io.set_realtime("watchdog")
    rclpy = ros_io.require_ros()
    rclpy.init()
    dog = Watchdog(rclpy, robot, limits, rate_hz, timeout_s, arm_timeout_s, mark)
    try:
        result = dog.run()
    finally:
        dog.node.destroy_node()
        rclpy.try_shutdown()
    result.realtime = realtime
    return result
