"""One control cycle of one robot, with no I/O: the pipeline of docs/architecture.md as the runtime runs it.

    wrench samples → Kalman filter (per sample)       joint state → flange height, speed, drift (line)
    (with a spring mount: its end-of-travel switch, from the controller's digital inputs)
        → actor observation (auscult.observations, the policy's own layout)
        → controller (policy bundle or baseline; only while tracking)
        → supervisor (state machine, limits, Ruckig) ticked at the clock's time
        → IK along the line → joint-command gate (docs/safety.md §6) → the command to send, or none

The runtime feeds samples as they arrive (`on_wrench`, `on_joints`) and calls `tick(now)` once per clock tick whether
or not anything arrived (docs/safety.md §3). `start()` seeds everything from the measurement and makes the measured joint
position the first command (docs/safety.md §7). The filter and the supervisor are the per-robot forms (filterpy, N = 1);
the observation is built by the same `ObservationBuilder` as in training, pushed once per cycle as there.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from auscult.deploy.controllers import DeployController
from auscult.deploy.joint_check import JointCommandGate, kinematic_sample
from auscult.deploy.line import DeployLine, FlangeState
from auscult.env_config import PipelineConfig
from auscult.observations import ObservationBuilder
from auscult.safety.fault import Fault
from auscult.safety.force_filter import ForceKalmanFilter, KalmanNoise
from auscult.safety.limits import SafetyLimits
from auscult.safety.state import State
from auscult.safety.supervisor import ControllerCommand, SensorSample, Supervisor

INITIAL_RATE_STD_N_PER_S = 50.0
"""Force-rate uncertainty when the filter (re)starts: the value the training core uses."""


@dataclass
class Cycle:
    """What one tick produced (for the command stream, the log, the status line and the summary)."""

    now_s: float
    state: int
    faults: int
    raw_force_n: float
    filtered_force_n: float
    dz_m: float
    setpoint_z_m: float
    measured_z_m: float
    sample_age_s: float
    """Age of the oldest of the latest wrench, joint and (with a spring mount) switch samples at this tick (NaN
    before all arrived)."""
    q_cmd: np.ndarray | None
    """The command to send this cycle; None when the gate refused it (nothing is sent; the driver holds the last)."""
    gate_reasons: tuple[str, ...] = field(default=())
    in_cycle: bool = False
    """In a re-zero cycle (docs/safety.md §16): off the chest by plan."""
    zero_requested: bool = False
    """The supervisor asks for the sensor's zeroing (the arm is still at the re-zero pose): `sensor_zeroed` after."""


class DeployPipeline:
    """The single-robot control cycle (see the module docstring)."""

    def __init__(self, line: DeployLine, limits: SafetyLimits, controller: DeployController, dt_s: float,
                 desired_force_n: float | None = None, noise: PipelineConfig | None = None):
        noise = noise or PipelineConfig()
        self.line, self.limits, self.dt_s = line, limits, dt_s
        self.controller = controller
        self.desired_force_n = limits.force.desired_n if desired_force_n is None else float(desired_force_n)
        self.filter = ForceKalmanFilter(dt_s, KalmanNoise(noise.filter_measurement_noise_n,
                                                          noise.filter_force_rate_noise_n_per_s2,
                                                          INITIAL_RATE_STD_N_PER_S))
        latency_s = controller.command_latency_s
        self.observations = ObservationBuilder(1, controller.history_len, controller.history_stride,
                                               command_latency=latency_s is not None,
                                               pz_history_len=controller.pz_history_len,
                                               pz_history_stride=controller.pz_history_stride)
        self._latency_obs = None if latency_s is None else np.array([latency_s])
        self.supervisor = Supervisor(1, limits, dt_s, site_z_m=line.reference_z_m,
                                     mount_drop_m=line.mount_drop_m)
        self.gate = JointCommandGate(line.robot, limits, dt_s)
        self.wrench = np.full(6, np.nan)
        self.wrench_received_s = math.nan
        self.filtered_force_n = math.nan
        self.force_rate_n_per_s = 0.0
        self.q_meas = np.full(6, np.nan)
        self.joints_received_s = math.nan
        self.watch_switch = line.robot.tool.spring_mount.fitted
        """With a mount, its switch is a sensor like the others: a silent input stream makes the sample stale."""
        self.switch_received_s = math.nan
        self.switch_closed = False
        self.flange: FlangeState | None = None
        self.last_sent: np.ndarray | None = None
        self._prev_sent: np.ndarray | None = None
        self._gate_ok = True
        self._state = State.IDLE
        self._onset_z_m = math.nan
        self._pending_first = False
        self._sent_z_m = math.nan
        self._speed_m_per_s = 0.0
        self._excitation: Callable[[float], float] | None = None

    # -- inputs --------------------------------------------------------------------------------------------------------
    def on_wrench(self, received_s: float, wrench: np.ndarray) -> None:
        """One wrench sample (Fx, Fy, Fz, Tx, Ty, Tz) in the tool frame; pressing gives Fz < 0."""
        self.wrench = np.asarray(wrench, dtype=float)
        self.wrench_received_s = received_s
        estimate = self.filter.update(-float(self.wrench[2]))
        self.filtered_force_n = estimate.force_n if estimate.valid else math.nan
        self.force_rate_n_per_s = estimate.rate_n_per_s if estimate.valid else 0.0

    def on_joints(self, received_s: float, q_rad: np.ndarray, qdot_rad_per_s: np.ndarray | None) -> None:
        """One joint state in controller order (map it by name first: `JointNameMap`)."""
        self.q_meas = np.asarray(q_rad, dtype=float)
        self.joints_received_s = received_s
        qdot = qdot_rad_per_s if qdot_rad_per_s is not None and np.all(np.isfinite(qdot_rad_per_s)) else None
        self.flange = self.line.flange(self.q_meas, qdot) if np.all(np.isfinite(self.q_meas)) else None

    def on_switch(self, received_s: float, closed: bool) -> None:
        """The spring mount's end-of-travel switch as the controller's input reads it (closed: end of travel)."""
        self.switch_received_s = received_s
        self.switch_closed = bool(closed)

    @property
    def sample_received_s(self) -> float:
        """When the oldest of the latest samples of the watched streams (wrench, joints and, with a mount, the
        switch) arrived; NaN until each has one."""
        stamps = ((self.wrench_received_s, self.joints_received_s, self.switch_received_s) if self.watch_switch
                  else (self.wrench_received_s, self.joints_received_s))
        return math.nan if any(math.isnan(t) for t in stamps) else min(stamps)

    # -- commands ------------------------------------------------------------------------------------------------------
    @property
    def state(self) -> State:
        return State(self._state)

    def start(self, zeroed_s: float | None = None) -> None:
        """Re-arm and begin the approach from the measured height; the next tick sends the measured joints.

        zeroed_s: when the F/T sensor was last zeroed, on the tick clock (the hold budget counts from it; None: just
        now)."""
        if self.flange is None:
            raise RuntimeError("start() needs a finite joint measurement")
        self.supervisor.reset([True])
        self.supervisor.start([True], self.flange.z_m, zeroed_s)
        self._state = State.APPROACH
        self.last_sent = self._prev_sent = None
        self._gate_ok = True
        self._pending_first = True

    def start_excitation(self, excitation: Callable[[float], float], zeroed_s: float | None = None) -> None:
        """Begin a calibration's excitation out of contact (docs/safety.md §17) from the measured height, the measured
        joints the first command; `excitation(now_s)` gives each tick's Δz of the target [m] (the controller checks
        apply to it). zeroed_s as in `start`."""
        if self.flange is None:
            raise RuntimeError("start_excitation() needs a finite joint measurement")
        self.supervisor.reset([True])
        self.supervisor.start_excitation([True], self.flange.z_m, zeroed_s)
        self._excitation = excitation
        self._state = State.EXCITE
        self.last_sent = self._prev_sent = None
        self._gate_ok = True
        self._pending_first = True

    @property
    def excitation_floor_m(self) -> float:
        """The lowest height an excitation's target may take (the chest's highest reach + drift.clearance_m) [m]."""
        return float(self.supervisor.excitation_floor_m[0])

    def sensor_zeroed(self, now_s: float) -> bool:
        """The sensor was zeroed on the supervisor's request and its readings are zeroed: the re-zero cycle goes on
        (False: a fault ended it meanwhile). The filter restarts at the zeroed reading, as after any zeroing."""
        if not bool(self.supervisor.sensor_zeroed([True], now_s)[0]):
            return False
        if np.all(np.isfinite(self.wrench)):
            self.filter.reset(-float(self.wrench[2]))
            self.filtered_force_n, self.force_rate_n_per_s = -float(self.wrench[2]), 0.0
        return True

    def request_stop(self, fault: Fault = Fault.STOP_REQUESTED) -> None:
        """Stop for `fault`: retract in contact or within a breath's reach, else hold (the supervisor decides next
        tick; a fault that leaves contact possible always retracts)."""
        self.supervisor.request_stop([True], fault)

    # -- the cycle -----------------------------------------------------------------------------------------------------
    def tick(self, now_s: float) -> Cycle:
        """One control cycle at clock time now_s (strictly increasing)."""
        flange = self.flange
        z_meas = flange.z_m if flange is not None else math.nan
        raw = -float(self.wrench[2])
        received = self.sample_received_s
        sample = SensorSample(received_s=received, force_raw_n=raw, force_filtered_n=self.filtered_force_n,
                              torque_n_m=math.hypot(*self.wrench[3:].tolist()), z_m=z_meas,
                              end_of_travel=self.switch_closed)
        dz = 0.0
        if self._state == State.TRACK and flange is not None:
            obs = self.observations.actor(
                pz_m=np.array([z_meas - self._onset_z_m]), vz_m_per_s=np.array([flange.vz_m_per_s]),
                wrench=self.wrench[None], filtered_force_n=np.array([self.filtered_force_n]),
                filtered_rate_n_per_s=np.array([self.force_rate_n_per_s]),
                desired_force_n=np.array([self.desired_force_n]), command_latency_s=self._latency_obs)
            dz = float(np.asarray(self.controller.controller.act(obs), dtype=float).reshape(-1)[0])
        elif self._state == State.EXCITE and self._excitation is not None:
            dz = float(self._excitation(now_s))
        kinematics = None
        if self.last_sent is not None and flange is not None:
            prev = self._prev_sent if self._prev_sent is not None else self.last_sent
            kinematics = kinematic_sample(self.last_sent, prev, self.q_meas, self.line.manipulability_at(
                self._sent_z_m), flange.xy_offset_m, flange.orientation_error_rad, self._gate_ok, self._sent_z_m)
        out = self.supervisor.tick(now_s, sample, ControllerCommand(dz_m=dz, issued_s=now_s), kinematics)
        state = int(out.state[0])
        if state == State.TRACK and self._state != State.TRACK:
            self._hand_over(z_meas, float(out.z_m[0]))
        if state == State.TRACK:
            self.observations.push(np.array([self.filtered_force_n - self.desired_force_n]),
                                   np.array([dz if math.isfinite(dz) else 0.0]), np.array([z_meas - self._onset_z_m]))
        self._state = state
        self._speed_m_per_s = float(out.speed_m_per_s[0])
        setpoint = float(out.z_m[0])
        q_cmd, reasons = self._command(setpoint)
        return Cycle(now_s, state, int(out.faults[0]), raw, self.filtered_force_n, dz, setpoint, z_meas,
                     now_s - received, q_cmd, reasons, bool(out.in_cycle[0]), bool(out.zero_requested[0]))

    def _command(self, setpoint_z_m: float) -> tuple[np.ndarray | None, tuple[str, ...]]:
        if self._state == State.IDLE or not np.all(np.isfinite(self.q_meas)):
            return None, ()
        if self._pending_first:  # docs/safety.md §7: the first command is the measured joint position
            self._pending_first = False
            q = self.q_meas.copy()
            self._sent_z_m = self.flange.z_m if self.flange is not None else setpoint_z_m
        else:
            if not (self.line.ik.z_min_m <= setpoint_z_m <= self.line.ik.z_max_m):
                self._gate_ok = False
                return None, (f"setpoint {setpoint_z_m} m outside the line's IK table",)
            q = self.line.joints_at(setpoint_z_m)
            result = self.gate.check(q, self.last_sent, self.q_meas)
            self._gate_ok = result.ok
            if not result.ok:
                return None, result.reasons
            self._sent_z_m = setpoint_z_m
        self._prev_sent, self.last_sent = self.last_sent, q
        return q, ()

    def _hand_over(self, z_meas: float, setpoint_z_m: float) -> None:
        """Contact: the controller takes over from a fresh history, as a training episode starts."""
        self._onset_z_m = max(z_meas, setpoint_z_m)
        self.observations.reset(np.array([True]), np.array([self.filtered_force_n - self.desired_force_n]))
        self.controller.controller.reset(np.array([True]))

    @property
    def at_rest(self) -> bool:
        """The supervisor has nothing left to do: DONE, or HOLD stopped (or never started)."""
        if self._state in (State.DONE, State.IDLE):
            return True
        if self._state != State.HOLD:
            return False
        return abs(self._speed_m_per_s) < 1e-9
