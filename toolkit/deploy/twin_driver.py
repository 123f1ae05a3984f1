"""`auscult sim-driver`: the Universal Robots ROS 2 driver's interface, served from the training scene.

The twin is one world of `AuscultationCore` (same MJCF, patient, servoj delay line and wrist-sensor model as training)
stepped in real time at the robot's control rate. Like the real driver (docs/reference.md §7) it
- publishes `/joint_states` (sensor_msgs/JointState) in its own, alphabetical joint order, and the wrench
  (geometry_msgs/WrenchStamped, frame `tool0_controller`, the sensor *not* zeroed: tool weight plus a bias until
  `zero_ftsensor` is called) at the control rate; `tcp_pose` (frame `base`) and `speed_scaling` at 100 Hz;
  `robot_program_running` (std_msgs/Bool, transient local) when it changes;
- executes `/forward_position_controller/commands` (std_msgs/Float64MultiArray, controller joint order) through the
  same delayed, smoothed servoj model as training, and holds the last command for ever;
- with the description's spring mount fitted, publishes the controller's I/O (ur_msgs/IOStates, 18 digital and 2
  analog inputs and outputs, as the driver's io_and_status_controller) every cycle, the mount's end-of-travel switch on
  its input;
- serves `zero_ftsensor` and the dashboard's `power_on`, `brake_release`, `play` and `stop` (std_srvs/Trigger).
Every name, type and frame comes from the robot description. It also publishes the simulation's ground truth on
`/auscult/sim/truth` at 100 Hz, which a real driver has not (the dry run's summary and the tests read it).

Faults (`--fault KIND@[c]START[:DURATION][=VALUE]`, START in seconds after the first command arrives, or after the
first contact with `c`), named as the fault harness names them (`auscult.faults.vocabulary`, which says what each is in
the world): `wrench_dropout` (no wrench published), `stale_wrench=S` (the wrench stream stalls, then runs S late),
`force_spike=N` (N newtons more pressing force read), `program_stop` (program stops; play again after the duration),
`speed_scaling=F`, `lost_contact=D` (the chest base sinks D metres over the duration, raised-cosine),
`runtime_kill` (SIGKILL to --runtime-pid), `bias_drift=R` (the sensor's reading drifts low at R newtons per second
for the duration, then keeps that offset: the lying sensor that only the spring mount's switch, or the geometric
limits, can catch), `foreign_command` and `foreign_wrench` (a separate process, `auscult.deploy.foreign_publisher`,
publishes on the command or the wrench topic for the duration: someone else at the controls, docs/safety.md §14).

One module above 500 lines: the plant without ROS (`TwinPlant`) and the node serving it share the driver's interface
from the description, and the fault schedule acts on both within one tick.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from collections import deque
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from auscult.sim.core import AuscultationCore
from auscult.deploy import ros_io
from auscult.deploy.joint_check import JointNameMap
from auscult.deploy.line import DeployLine
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.faults.vocabulary import FaultName
from auscult.robots import RobotDescription
from auscult.sim.wrench import gravity_in_frame

TWIN_FAULTS = (FaultName.WRENCH_DROPOUT, FaultName.STALE_WRENCH, FaultName.FORCE_SPIKE, FaultName.PROGRAM_STOP,
               FaultName.SPEED_SCALING, FaultName.LOST_CONTACT, FaultName.RUNTIME_KILL, FaultName.BIAS_DRIFT,
               FaultName.FOREIGN_COMMAND, FaultName.FOREIGN_WRENCH)
"""The faults the twin injects (the module docstring says what each one's VALUE is)."""
_NEEDS_VALUE = {FaultName.STALE_WRENCH, FaultName.FORCE_SPIKE, FaultName.SPEED_SCALING, FaultName.LOST_CONTACT,
                FaultName.BIAS_DRIFT}
IO_PINS = (18, 2)
"""Digital and analog pins of each direction in the driver's ur_msgs/IOStates (its io_and_status_controller)."""
SLOW_RATE_HZ = 100.0
"""tcp_pose, speed_scaling and ground-truth rate (the broadcasters' default state publish rate, an assumption)."""
DEFAULT_FT_BIAS_N = 1.5
"""Bias on the unzeroed normal force (assumption; the UR5e's sensor reads a few newtons off until zeroed)."""
CONTACT_TRUTH_N = 1.0
"""True force that marks 'first contact' for fault times given as `c…`."""
TRACE_RATE_HZ = 50.0
ZERO_AVERAGE_SAMPLES = 100
"""zero_ftsensor zeroes on the mean of this many latest samples (200 ms at 500 Hz)."""
FOREIGN_COMMAND_RATE_HZ = 125.0
"""A foreign command publisher's rate (a teleop's; the wrench one publishes at the control rate, as the driver)."""
MAX_CATCH_UP_STEPS = 5
"""A late tick steps the physics up to this many periods to keep simulated time on the wall clock."""


@dataclass(frozen=True)
class FaultSpec:
    """One scheduled fault."""

    kind: FaultName
    start_s: float
    duration_s: float
    value: float
    after_contact: bool

    @classmethod
    def parse(cls, text: str) -> FaultSpec:
        m = re.fullmatch(r"(\w+)@(c?)([0-9.]+)(?::([0-9.]+))?(?:=(-?[0-9.eE+-]+))?", text.strip())
        if not m or m.group(1) not in TWIN_FAULTS:
            raise ConfigError(f"--fault {text!r}: expected KIND@[c]START[:DURATION][=VALUE] with KIND one of "
                              f"{', '.join(TWIN_FAULTS)}")
        kind = FaultName(m.group(1))
        if (m.group(5) is None) == (kind in _NEEDS_VALUE):
            raise ConfigError(f"--fault {text!r}: {kind} {'needs' if kind in _NEEDS_VALUE else 'takes no'} =VALUE")
        value = float(m.group(5) or 0.0)
        if kind is FaultName.LOST_CONTACT and value <= 0:
            raise ConfigError(f"--fault {text!r}: lost_contact's VALUE is how far the chest sinks away [m], > 0")
        duration = float(m.group(4)) if m.group(4) else math.inf
        return cls(kind, float(m.group(3)), duration, value, m.group(2) == "c")


class TwinPlant:
    """The simulated arm, patient and sensor, without ROS: one control period per `step`."""

    def __init__(self, robot: RobotDescription, randomize: str = "paper", seed: int = 0,
                 start_z_m: float | None = None, ft_bias_n: float = DEFAULT_FT_BIAS_N):
        from auscult.envs.overrides import resolve_randomization

        self.robot = robot
        self.config = EnvConfig()
        # The arm is the description's: its latency and servo member, whatever the patient's preset says.
        randomization = resolve_randomization(randomize).pinned(**robot.control.servo_randomization())
        self.core = AuscultationCore(robot, randomization, self.config, 1, seed, num_threads=1)
        self.line = DeployLine(robot, self.core.limits)
        z0 = self.line.home_z_m if start_z_m is None else start_z_m
        ik = self.line.ik
        if not ik.z_min_m <= z0 <= ik.z_max_m:
            raise ConfigError(f"the twin's start height {z0:g} m is off the tool's line, which runs from {ik.z_min_m:.4f} to "
                              f"{ik.z_max_m:.4f} m (flange height in the base frame)")
        self.core.rest_arm_at(np.array([True]), self.line.joints_at(z0)[None])
        self._weight = np.zeros(6)
        # The flange keeps the home orientation along the line: its weight in the tool frame is constant.
        self._weight[:3] = gravity_in_frame(_matrix_to_quat(self.line.rotation)) * self.core.params["tool_mass_kg"][0]
        self._bias = np.zeros(6)
        self._bias[2] = -ft_bias_n
        self.zero_offset = np.zeros(6)
        self._recent = deque(maxlen=ZERO_AVERAGE_SAMPLES)
        self.q_target = self.core.joint_positions_rad[0]
        self.extra_wrench = np.zeros(6)

    @property
    def dt_s(self) -> float:
        return self.config.control_dt_s

    def step(self, q_cmd: np.ndarray) -> None:
        self.core.advance(np.asarray(q_cmd, dtype=float)[None])
        self._recent.append(self.unzeroed_wrench())

    def unzeroed_wrench(self) -> np.ndarray:
        """What the sensor reads before zeroing: the zeroed reading plus the tool's weight and a bias."""
        return self.core.measured_wrench[0] + self._weight + self._bias + self.extra_wrench

    def wrench(self) -> np.ndarray:
        """The published wrench (tool frame, external force on the tool; pressing gives Fz < 0)."""
        return self.unzeroed_wrench() - self.zero_offset

    def zero_sensor(self) -> None:
        """Zero on the mean of the latest readings (assumption: the controller averages; one noisy sample would
        leave an offset of the order of the noise)."""
        recent = list(self._recent) or [self.unzeroed_wrench()]
        self.zero_offset = np.mean(recent, axis=0)

    @property
    def contact_force_n(self) -> float:
        return float(self.core.contact_force_n[0])

    @property
    def chest_z_m(self) -> float:
        return float(self.core.layout.chest_base_pos_m[2] + self.core.breathing.displacement_m[0]
                     + self.core.hooks.base_offset_m[0])

    @property
    def flange_z_m(self) -> float:
        return float(self.core.flange_z_substeps_m[0, -1])

    def truth(self) -> dict[str, float]:
        """The hidden parameters of this twin's arm, sensor and patient (world 0 of the core)."""
        control, p = self.robot.control, self.core.params
        member = control.servo_model
        names = ("stiffness_n_per_m", "skin_damping_n_s_per_m", "period_s", "amplitude_m", "ft_force_noise_n",
                 "ft_torque_noise_nm", "ft_bias_n", "ft_drift_n_per_s", "obs_latency_s")
        return {"command_latency_s": control.command_latency_s, "servo_dead_time_s": member.dead_time_s,
                "servo_second_order": float(member.form == "second_order"),
                "servo_damping_ratio": member.damping_ratio, "state_latency_s": control.state_latency_s,
                **{name: float(p[name][0]) for name in names}}


def _matrix_to_quat(rot: np.ndarray) -> np.ndarray:
    import mujoco

    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rot).reshape(9))
    return quat


@dataclass
class TwinReport:
    """Written at exit (`--report`): what the tests and the dry run's summary read."""

    commands_received: int = 0
    first_command_s: float | None = None
    first_contact_s: float | None = None
    last_command_s: float | None = None
    last_command_rad: list[float] | None = None
    last_command_flange_z_m: float | None = None
    final_flange_z_m: float | None = None
    final_contact_force_n: float | None = None
    max_contact_force_n: float = 0.0
    faults_injected: list[dict] = field(default_factory=list)
    max_contact_force_after_fault_n: dict[str, float] = field(default_factory=dict)
    resume_jump_rad: list[float] = field(default_factory=list)
    """At each program resume: max over joints of |latest command − measured joints| (a snap if large)."""
    program_events: list[dict] = field(default_factory=list)
    """Each start or stop of the robot program: {"running", "at_s"} (sim time; a dashboard call lands between ticks)."""
    max_command_step_rad: float = 0.0
    """Largest max-over-joints step between consecutive commands the twin saw arrive while the program ran (docs/safety.md
    §6; a stopped program executes none)."""
    max_command_step_at_s: float | None = None
    unobserved_command_gaps: int = 0
    """Command pairs not compared: the second is not the next one its publisher sent (its publication sequence
    number skips), because commands were lost on the way while the host stalled the twin or its middleware threads,
    or because another publisher (the watchdog) took over. The runtime's own gate bounds every step it sends."""
    zeroed: int = 0
    sim_stalls: int = 0
    realtime: bool = False
    truth: dict[str, float] = field(default_factory=dict)
    """The twin's hidden arm, sensor and patient (what `auscult calibrate` is tested against): its servo member,
    the joint states' reporting delay and the drawn patient and sensor parameters."""
    trace: dict[str, list[float]] = field(default_factory=lambda: {"t_s": [], "contact_force_n": [],
                                                                   "flange_z_m": [], "command_z_m": []})


class TwinDriver:
    """The ROS side of the twin (see the module docstring)."""

    def __init__(self, rclpy, plant: TwinPlant, faults: list[FaultSpec], runtime_pid: int | None,
                 parent_pid: int | None, duration_s: float | None, realtime: bool, work_dir: Path):
        from geometry_msgs.msg import PoseStamped, WrenchStamped
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Bool, Float64, Float64MultiArray
        from std_srvs.srv import Trigger

        self.rclpy, self.plant, self.faults = rclpy, plant, faults
        self.runtime_pid, self.parent_pid, self.duration_s = runtime_pid, parent_pid, duration_s
        robot = plant.robot
        topics, services = robot.ros2.topics, robot.ros2.services
        self.node = rclpy.create_node(ros_io.TWIN_NODE)
        self.io_node = rclpy.create_node(f"{ros_io.TWIN_NODE}_io")
        q = ros_io.qos
        self.pub_joints = self.node.create_publisher(JointState, topics.joint_states.name, q(topics.joint_states))
        self.pub_wrench = self.node.create_publisher(WrenchStamped, topics.wrench.name, q(topics.wrench))
        self.pub_pose = self.node.create_publisher(PoseStamped, topics.tcp_pose.name, q(topics.tcp_pose))
        self.pub_scaling = self.node.create_publisher(Float64, topics.speed_scaling.name, q(topics.speed_scaling))
        self.pub_truth = self.node.create_publisher(Float64MultiArray, ros_io.TRUTH_TOPIC, q())
        self.pub_program = self.io_node.create_publisher(Bool, topics.robot_program_running.name,
                                                         q(topics.robot_program_running))
        # The switch's two possible samples, serialized once: the only input that changes is the switch's.
        self.pub_io, self._io_samples = (self._io_publisher(robot) if robot.tool.spring_mount.fitted
                                         else (None, {}))
        self.sub_cmd = ros_io.poll_subscription(self.node, topics.position_commands.name, Float64MultiArray,
                                                q(topics.position_commands))
        for service, handler in ((services.zero_ftsensor, self._srv_zero), (services.play, self._srv_play),
                                 (services.stop, self._srv_stop), (services.power_on, self._srv_ok),
                                 (services.brake_release, self._srv_ok)):
            self.io_node.create_service(Trigger, service.name, handler)
        self._msgs = (JointState(), WrenchStamped(), PoseStamped(), Float64(), Float64MultiArray(), Bool())
        self._names = sorted(robot.joint_names)  # the driver's own order, not the controller's
        self._map = JointNameMap(robot.joint_names)
        self._msgs[0].name = self._names
        self._msgs[1].header.frame_id = robot.frames.ft_frame
        self._msgs[2].header.frame_id = robot.frames.base_frame
        self.program_running = True
        self.speed_scaling = 1.0
        self.report = TwinReport(realtime=realtime)
        self._q_cmd: np.ndarray | None = None
        """The command the servo is executing (the driver holds the last one for ever)."""
        self._received: list[tuple[float, np.ndarray]] = []  # (arrival on the loop clock [s], q)
        """Commands taken this tick, not yet executed: a catch-up tick replays them across its physics steps."""
        self._last_received: np.ndarray | None = None
        self._last_seq: int | None = None
        self._pending_zero = False
        self._delayed: deque = deque()
        self._active: dict[FaultName, FaultSpec] = {}
        self._started: set[int] = set()
        self._resumed: set[int] = set()
        self._foreign: dict[int, tuple] = {}  # fault index → (process, its report file)
        self.work_dir = work_dir
        for i, spec in enumerate(faults):
            if spec.kind in (FaultName.FOREIGN_COMMAND, FaultName.FOREIGN_WRENCH):
                self._start_foreign(i, spec)
        self._clock = ros_io.RosClock()
        self._stop = False
        self._sim_t = 0.0
        # A real driver reports the joints late (docs/deployment.md, calibration): the twin publishes the joint state
        # (and the TCP pose computed from it) of control.state_latency_s ago, interpolated between the two periods
        # that bracket it (rounded to whole periods, 2.9 ms was reported as 2 ms: calibrate's error budget).
        delay_steps = math.ceil(robot.control.state_latency_s / plant.dt_s - 1e-9)
        self._older_weight = robot.control.state_latency_s / plant.dt_s - (delay_steps - 1) if delay_steps else 1.0
        self._joint_history: deque = deque([(plant.core.joint_positions_rad[0].copy(),
                                             plant.core.joint_velocities_rad_per_s[0].copy())] * (delay_steps + 1),
                                           maxlen=delay_steps + 1)
        self.report.truth = plant.truth()
        self._publish_program()

    def _io_publisher(self, robot: RobotDescription):
        from rclpy.serialization import serialize_message

        topic = robot.ros2.topics.io_states
        io_type = ros_io.message_type(topic.type)
        package = topic.type.split("/")[0]
        digital_type, analog_type = (ros_io.message_type(f"{package}/msg/{name}") for name in ("Digital", "Analog"))
        mount = robot.tool.spring_mount
        digital, analog = IO_PINS
        samples = {}
        for closed in (False, True):
            level = mount.switch_input_at_end_of_travel if closed else not mount.switch_input_at_end_of_travel
            msg = io_type()
            msg.digital_in_states = [digital_type(pin=i, state=level if i == mount.switch_input_pin else False)
                                     for i in range(digital)]
            msg.digital_out_states = [digital_type(pin=i, state=False) for i in range(digital)]
            msg.analog_in_states = [analog_type(pin=i, domain=analog_type.VOLTAGE) for i in range(analog)]
            msg.analog_out_states = [analog_type(pin=i, domain=analog_type.VOLTAGE) for i in range(analog)]
            samples[closed] = serialize_message(msg)
        return self.node.create_publisher(io_type, topic.name, ros_io.qos(topic)), samples

    # -- services (background thread: only flags and the latched topic here) ----------------------------------------
    def _srv_zero(self, _req, res):
        self._pending_zero = True
        res.success, res.message = True, "zeroed"
        return res

    def _srv_play(self, _req, res):
        self._set_program(True)
        res.success, res.message = True, "playing"
        return res

    def _srv_stop(self, _req, res):
        self._set_program(False)
        res.success, res.message = True, "stopped"
        return res

    @staticmethod
    def _srv_ok(_req, res):
        res.success, res.message = True, "ok"
        return res

    def _set_program(self, running: bool) -> None:
        if running != self.program_running:
            self.program_running = running
            self.report.program_events.append({"running": running, "at_s": self._sim_t})
            if running and self._q_cmd is not None:
                jump = float(np.max(np.abs(self._q_cmd - self.plant.core.joint_positions_rad[0])))
                self.report.resume_jump_rad.append(jump)
            if not running:
                self.plant.q_target = self.plant.core.joint_positions_rad[0]
            self._publish_program()

    def _publish_program(self) -> None:
        msg = self._msgs[5]
        msg.data = bool(self.program_running)
        self.pub_program.publish(msg)

    # -- the loop ----------------------------------------------------------------------------------------------------
    def run(self) -> TwinReport:
        ros_io.freeze_heap()  # a robot does not fall silent for a garbage collection (before its clock starts)
        service_thread = ros_io.ServiceThread(self.rclpy, self.io_node)
        clock = self._clock = ros_io.RosClock()  # one origin for the ticks and the commands' arrival times
        dt = self.plant.dt_s
        slow_every = max(1, round(1.0 / (SLOW_RATE_HZ * dt)))
        trace_every = max(1, round(1.0 / (TRACE_RATE_HZ * dt)))
        k, sim_t = 0, 0.0
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_signal)
        try:
            while not self._stop:
                k += 1
                ros_io.sleep_until(clock, k * dt)
                late = clock.now() - k * dt
                steps = 1
                if late > dt:
                    steps = min(int(late / dt) + 1, MAX_CATCH_UP_STEPS)
                    self.report.sim_stalls += int(late / dt) + 1 > MAX_CATCH_UP_STEPS
                    k = int(clock.now() / dt)
                self._take_commands(sim_t)
                for step in range(steps):  # a late tick catches up, publishing every sample as the robot would
                    self._next_command((k - steps + step) * dt)
                    sim_t += dt
                    self._sim_t = sim_t
                    self._apply_faults(sim_t)
                    self.plant.step(self._executed_command())
                    self._observe(sim_t)
                    self._publish(sim_t, k % slow_every == 0)
                if k % trace_every == 0:
                    self._trace(sim_t)
                self._check_exit(sim_t)
        finally:
            service_thread.stop()
        core = self.plant.core
        self.report.final_flange_z_m = self.plant.flange_z_m
        self.report.final_contact_force_n = float(core.contact_force_n[0])
        return self.report

    def _on_signal(self, *_args) -> None:
        self._stop = True

    def _check_exit(self, sim_t: float) -> None:
        if self.duration_s is not None and sim_t >= self.duration_s:
            self._stop = True
        if self.parent_pid is not None and not _alive(self.parent_pid):
            # The parent (the dry run) died: give the watchdog time to retract, then end.
            self.parent_pid, self.duration_s = None, sim_t + 3.0

    def _take_commands(self, sim_t: float) -> None:
        for msg, rx, seq in self.sub_cmd.take_numbered(self._clock):
            q = np.asarray(msg.data, dtype=float)
            consecutive = seq is not None and self._last_seq is not None and seq == self._last_seq + 1
            self._last_seq = seq
            if q.shape != (6,) or not np.all(np.isfinite(q)):
                continue  # the real controller refuses a wrong-sized or non-finite command
            # A stopped program ignores commands: none is compared (its resume is `resume_jump_rad`'s).
            if self.program_running and self._last_received is not None:
                if not consecutive:
                    self.report.unobserved_command_gaps += 1
                else:
                    step = float(np.max(np.abs(q - self._last_received)))
                    if step > self.report.max_command_step_rad:
                        self.report.max_command_step_rad, self.report.max_command_step_at_s = step, sim_t
            self._last_received = q if self.program_running else None
            self._received.append((rx, q))
            self.report.commands_received += 1
            self.report.last_command_s = sim_t
            if self.report.first_command_s is None:
                self.report.first_command_s = sim_t

    def _next_command(self, period_start_s: float) -> None:
        """The period starting at period_start_s (on the loop's clock) executes the newest command received by then,
        as a controller's cycle sends what came before it: a command acts 0-2 ms after it arrived, and after a stall
        of the twin its catch-up replays the stream it missed in the order and at the times it came. (Executing a
        tick's commands from the period before it let each act before it arrived: the command path 1 ms shorter
        than its member on average, which calibrate read as a shorter latency.)"""
        arrived = 0
        while arrived < len(self._received) and self._received[arrived][0] <= period_start_s:
            arrived += 1
        if arrived:
            self._q_cmd = self._received[arrived - 1][1]
            del self._received[:arrived]

    def _executed_command(self) -> np.ndarray:
        plant = self.plant
        if self._q_cmd is not None and self.program_running:
            # Reduced speed scaling slows the tracking of the streamed command (a first-order stand-in for UR's
            # slowed trajectory time).
            plant.q_target = plant.q_target + self.speed_scaling * (self._q_cmd - plant.q_target)
        return plant.q_target

    def _observe(self, sim_t: float) -> None:
        force = self.plant.contact_force_n
        rep = self.report
        rep.max_contact_force_n = max(rep.max_contact_force_n, force)
        if rep.first_contact_s is None and force >= CONTACT_TRUTH_N:
            rep.first_contact_s = sim_t
        for i in self._started:
            key = f"{i}:{self.faults[i].kind}"
            rep.max_contact_force_after_fault_n[key] = max(rep.max_contact_force_after_fault_n.get(key, 0.0), force)

    # -- faults ------------------------------------------------------------------------------------------------------
    def _fault_time(self, spec: FaultSpec) -> float | None:
        base = self.report.first_contact_s if spec.after_contact else self.report.first_command_s
        return None if base is None else base + spec.start_s

    def _apply_faults(self, sim_t: float) -> None:
        plant, hooks = self.plant, self.plant.core.hooks
        plant.extra_wrench[:] = 0.0
        scaling = 1.0
        self._active.clear()
        for i, spec in enumerate(self.faults):
            start = self._fault_time(spec)
            if start is None or sim_t < start:
                continue
            if i not in self._started:
                self._started.add(i)
                self.report.faults_injected.append({**asdict(spec), "at_s": sim_t, "at_unix_s": time.time(),
                                                    "index": i})
                if spec.kind is FaultName.RUNTIME_KILL and self.runtime_pid:
                    try:
                        os.kill(self.runtime_pid, signal.SIGKILL)
                    except ProcessLookupError:
                        pass
                if spec.kind is FaultName.PROGRAM_STOP:
                    self._set_program(False)
                if i in self._foreign:
                    self._foreign[i][0].send_signal(signal.SIGUSR1)
            elapsed = sim_t - start
            active = elapsed < spec.duration_s
            if spec.kind is FaultName.PROGRAM_STOP and not active and i not in self._resumed:
                self._resumed.add(i)  # "play" pressed once the stop's duration is over
                self._set_program(True)
            if spec.kind is FaultName.BIAS_DRIFT:  # the lie grows for the duration, then stays (a drift that stops)
                plant.extra_wrench[2] += spec.value * min(elapsed, spec.duration_s)  # reads low: pressing is -Fz
            if spec.kind is FaultName.LOST_CONTACT:
                s = min(elapsed / spec.duration_s, 1.0) if spec.duration_s > 0 else 1.0
                hooks.base_offset_m[0] = -spec.value * 0.5 * (1.0 - math.cos(math.pi * s))
            if not active:
                continue
            self._active[spec.kind] = spec
            if spec.kind is FaultName.FORCE_SPIKE:
                plant.extra_wrench[2] -= spec.value
            elif spec.kind is FaultName.SPEED_SCALING:
                scaling = spec.value
        self.speed_scaling = scaling

    def _start_foreign(self, i: int, spec: FaultSpec) -> None:
        """The foreign publisher in a process of its own (a separate participant, as a real one would be), started
        with the twin and told to publish at the fault's time: its start-up, a Python importing rclpy, then loads
        no one's control loop."""
        robot, command = self.plant.robot, spec.kind is FaultName.FOREIGN_COMMAND
        topics = robot.ros2.topics
        report = self.work_dir / f"foreign-{i}.json"
        args = [sys.executable, "-m", "auscult.cli.main", "foreign-publisher", "--kind",
                "command" if command else "wrench", "--topic",
                (topics.position_commands if command else topics.wrench).name,
                "--rate-hz", str(FOREIGN_COMMAND_RATE_HZ if command else robot.control.rate_hz),
                "--seconds", str(spec.duration_s if math.isfinite(spec.duration_s) else 1e6),
                "--joint-names", ",".join(robot.joint_names), "--joint-states-topic", topics.joint_states.name,
                "--frame-id", robot.frames.ft_frame, "--report", str(report)]
        # At normal priority: a child of the twin would otherwise be in its real-time class.
        self._foreign[i] = (subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                             stderr=subprocess.DEVNULL, start_new_session=True,
                                             preexec_fn=ros_io.normal_priority), report)

    def stop_foreign(self) -> None:
        """End every foreign publisher still running and add what each reported to the injections."""
        for i, (proc, report) in self._foreign.items():
            if proc.poll() is None:
                proc.terminate()
            try:
                proc.wait(timeout=5.0)
            except subprocess.TimeoutExpired:  # a child that does not end is killed; its report is then missing
                proc.kill()
            entry = next((e for e in self.report.faults_injected if e.get("index") == i), None)
            if entry is not None and report.is_file():
                entry.update(json.loads(report.read_text(encoding="utf-8")))
        self._foreign.clear()

    # -- publishing ----------------------------------------------------------------------------------------------
    def _publish(self, sim_t: float, slow: bool) -> None:
        joints, wrench_msg, pose, scaling, truth, _ = self._msgs
        plant = self.plant
        if self._pending_zero:
            self._pending_zero = False
            plant.zero_sensor()
            self.report.zeroed += 1
        ros_io.stamp_now(joints.header.stamp)
        self._joint_history.append((plant.core.joint_positions_rad[0].copy(),
                                    plant.core.joint_velocities_rad_per_s[0].copy()))
        history, w = self._joint_history, self._older_weight
        (q_old, qd_old), (q_new, qd_new) = history[0], history[min(1, len(history) - 1)]
        q, qd = w * q_old + (1 - w) * q_new, w * qd_old + (1 - w) * qd_new
        joints.position = self._map.from_controller(self._names, q).tolist()
        joints.velocity = self._map.from_controller(self._names, qd).tolist()
        joints.effort = [0.0] * 6
        self.pub_joints.publish(joints)
        self._publish_wrench(wrench_msg, plant.wrench())
        if self.pub_io is not None:
            self.pub_io.publish(self._io_samples[bool(plant.core.end_of_travel[0])])
        if slow:
            truth.data = [sim_t, plant.contact_force_n, plant.chest_z_m, plant.flange_z_m]
            self.pub_truth.publish(truth)
            scaling.data = float(self.speed_scaling)
            self.pub_scaling.publish(scaling)
            pose_w = plant.line.flange(q)
            ros_io.stamp_now(pose.header.stamp)
            p = pose.pose.position
            p.x, p.y, p.z = (float(v) for v in (*(pose_w.xy_offset_m + plant.line.xy_m), pose_w.z_m))
            o = pose.pose.orientation
            w, x, y, z = (float(v) for v in _matrix_to_quat(plant.line.rotation))
            o.w, o.x, o.y, o.z = w, x, y, z
            self.pub_pose.publish(pose)

    def _publish_wrench(self, msg, wrench: np.ndarray) -> None:
        delay = self._active.get(FaultName.STALE_WRENCH)
        if FaultName.WRENCH_DROPOUT in self._active:
            return
        now = time.time_ns()
        self._delayed.append((now, wrench.copy()))
        hold_ns = int(delay.value * 1e9) if delay is not None else 0
        while self._delayed and self._delayed[0][0] <= now - hold_ns:
            stamp_ns, w = self._delayed.popleft()
            msg.header.stamp.sec, msg.header.stamp.nanosec = stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000
            f, t = msg.wrench.force, msg.wrench.torque
            f.x, f.y, f.z, t.x, t.y, t.z = (float(v) for v in w)
            self.pub_wrench.publish(msg)

    def _trace(self, sim_t: float) -> None:
        tr = self.report.trace
        tr["t_s"].append(round(sim_t, 4))
        tr["contact_force_n"].append(round(self.plant.contact_force_n, 4))
        tr["flange_z_m"].append(round(self.plant.flange_z_m, 6))
        cmd_z = self.plant.line.flange(self._q_cmd).z_m if self._q_cmd is not None else math.nan
        tr["command_z_m"].append(round(cmd_z, 6))

    def finish_report(self) -> TwinReport:
        if self._q_cmd is not None:
            self.report.last_command_rad = self._q_cmd.tolist()
            self.report.last_command_flange_z_m = self.plant.line.flange(self._q_cmd).z_m
        return self.report


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def run_sim_driver(robot: RobotDescription, randomize: str, seed: int, faults: list[str], runtime_pid: int | None,
                   parent_pid: int | None, duration_s: float | None, report_path: Path | None,
                   start_z_m: float | None, ft_bias_n: float) -> TwinReport:
    """Build the twin and serve it until a signal, the duration, or the parent's death (plus 3 s)."""
    specs = [FaultSpec.parse(f) for f in faults]
    if any(s.kind is FaultName.RUNTIME_KILL for s in specs) and not runtime_pid:
        raise ConfigError("--fault runtime_kill needs --runtime-pid")
    realtime = ros_io.set_realtime("twin")
    rclpy = ros_io.require_ros()
    plant = TwinPlant(robot, randomize, seed, start_z_m, ft_bias_n)
    rclpy.init()
    work_dir = report_path.parent if report_path is not None else Path(tempfile.mkdtemp(prefix="auscult-twin-"))
    driver = TwinDriver(rclpy, plant, specs, runtime_pid, parent_pid, duration_s, realtime, work_dir)
    try:
        driver.run()
    finally:
        driver.stop_foreign()
        report = driver.finish_report()
        if report_path is not None:
            report_path.write_text(json.dumps(asdict(report)) + "\n", encoding="utf-8")
        driver.node.destroy_node()
        driver.io_node.destroy_node()
        rclpy.try_shutdown()
    return report
