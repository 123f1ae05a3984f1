"""A calibration session's plan inside the deploy runtime (`auscult.deploy.runtime_node.Program`), and what it records.

Two kinds of session (any fault ends one; the supervisor's response and the runtime's ways out are deploy's):
- *arm*: the excitation (`ExcitationPath`) in the supervisor's EXCITE state, out of every breath's reach (the
  servo's phase), then its still end, `sensor_s` long (the sensor's phase: the wrench at rest, out of contact);
- *patient*: deploy's own approach, then `pi_feedforward` tracking with a small probing sinusoid added to its Δz
  for `patient_s`. It runs as a session of its own, after the arm's fit, so that the controller is told the arm's
  identified member, as the servo grid's calibrated mode (told the nominal one, it rings on a mostly-dead-time arm).
The runtime's ticks are recorded as they are (send time and height of each command, receive time and height of each
joint state the tick used) and every wrench sample as it arrived, so the fits see what the runtime saw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from auscult.calibration.excitation import ExcitationPath
from auscult.deploy.controllers import DeployController
from auscult.deploy.pipeline import Cycle, DeployPipeline
from auscult.safety.fault import Fault
from auscult.safety.limits import SafetyLimits
from auscult.safety.state import State

STEP_SHARE = 0.9
"""The excitation's Δz per tick is held to this share of tracking.max_step_m."""
PROBE_RAMP_S = 1.0
"""The probing sinusoid's amplitude ramps in over this long (no kick at contact)."""


@dataclass(frozen=True)
class CalibrationPlan:
    """What a session measures, and for how long."""

    session: str = "arm"
    """arm (servo and sensor) or patient."""
    sensor_s: float = 10.0
    """The sensor's hold at rest [s]."""
    patient_s: float = 20.0
    """Tracking time after contact [s] (four to ten breaths)."""
    probe_amplitude_m: float = 0.00025
    """The probing sinusoid's amplitude [m]: 1 N at 4000 N/m."""
    probe_frequency_hz: float = 3.1
    """Its frequency [Hz]: well above breathing, between its harmonics, above the force loop's bandwidth."""


@dataclass
class Recording:
    """The session's raw series, on the runtime's clock [s], heights [m], wrench [N, N·m]."""

    t_cmd_s: list[float] = field(default_factory=list)
    z_cmd_m: list[float] = field(default_factory=list)
    t_joint_s: list[float] = field(default_factory=list)
    z_joint_m: list[float] = field(default_factory=list)
    t_wrench_s: list[float] = field(default_factory=list)
    wrench: list[np.ndarray] = field(default_factory=list)
    marks: dict[str, float] = field(default_factory=dict)
    """When each phase began and ended."""

    def arrays(self) -> dict[str, np.ndarray]:
        return {name: np.asarray(getattr(self, name), dtype=float) for name in
                ("t_cmd_s", "z_cmd_m", "t_joint_s", "z_joint_m", "t_wrench_s", "wrench")}


class ProbedController:
    """The tracking controller with the probing sinusoid added to its Δz (the stiffness shows in the force's answer),
    the sum held to the controller's own Δz bound (past it the supervisor would stop it: CONTROLLER_RANGE)."""

    def __init__(self, inner, amplitude_m: float, frequency_hz: float, dt_s: float, bound_m: float):
        self.inner, self.name, self._bound_m = inner, f"{inner.name}+probe", bound_m
        self._amplitude_m, self._omega, self._dt_s = amplitude_m, 2 * math.pi * frequency_hz, dt_s
        self._k = 0

    def reset(self, mask: np.ndarray) -> None:
        self.inner.reset(mask)
        self._k = 0

    def _probe_m(self, k: int) -> float:
        t = k * self._dt_s
        return self._amplitude_m * min(t / PROBE_RAMP_S, 1.0) * math.sin(self._omega * t)

    def act(self, obs: np.ndarray) -> np.ndarray:
        self._k += 1
        dz = np.asarray(self.inner.act(obs), dtype=float) + self._probe_m(self._k) - self._probe_m(self._k - 1)
        return np.clip(dz, -self._bound_m, self._bound_m)


def probed(controller: DeployController, plan: CalibrationPlan, rate_hz: float) -> DeployController:
    return replace(controller, controller=ProbedController(controller.controller, plan.probe_amplitude_m,
                                                           plan.probe_frequency_hz, 1.0 / rate_hz,
                                                           controller.action_bound_m),
                   label=f"{controller.label} + {1e3 * plan.probe_amplitude_m:g} mm probe at "
                         f"{plan.probe_frequency_hz:g} Hz")


class CalibrationProgram:
    """The runtime's `Program` for `auscult calibrate` (see the module docstring)."""

    def __init__(self, plan: CalibrationPlan, limits: SafetyLimits, rate_hz: float):
        self.plan, self.limits, self.rate_hz = plan, limits, rate_hz
        self.recording = Recording()
        self.path: ExcitationPath | None = None
        self.phase = "servo" if plan.session == "arm" else "approach"
        self.failure: str | None = None
        self._t0 = self._contact_s = math.nan
        self._z_prev = math.nan
        self._last_joint_s = -math.inf

    def longest_s(self, floor_m: float, top_m: float) -> float:
        """An upper bound on the session's length in a workspace [floor_m, top_m], its approach aside (a cap for the
        session, not its duration: the program ends it)."""
        if self.plan.session == "patient":
            return self.plan.patient_s
        calibration = self.limits.calibration
        return self.plan.sensor_s + ExcitationPath.longest_s(
            floor_m, top_m, calibration.max_speed_m_per_s, calibration.max_accel_m_per_s2,
            self.limits.tracking.max_step_m, self.rate_hz)

    def begin(self, pipe: DeployPipeline, now_s: float, zeroed_s: float | None) -> None:
        self._t0 = now_s
        self.recording.marks["start_s"] = now_s
        if self.plan.session == "patient":
            pipe.start(zeroed_s)
            return
        calibration = self.limits.calibration
        self.path = ExcitationPath.plan(pipe.flange.z_m, pipe.excitation_floor_m, pipe.line.top_m,
                                        calibration.max_speed_m_per_s, calibration.max_accel_m_per_s2,
                                        self.limits.tracking.max_step_m, self.rate_hz)
        self._z_prev = self.path.z_m(0.0)
        pipe.start_excitation(self._dz, zeroed_s)

    def _dz(self, now_s: float) -> float:
        """The path's step since the last tick, at most STEP_SHARE of the largest Δz: a late tick (the loop ticks
        now, never a burst) would otherwise double it past the supervisor's bound; the rest follows next tick."""
        bound = STEP_SHARE * self.limits.tracking.max_step_m
        dz = min(max(self.path.z_m(now_s - self._t0) - self._z_prev, -bound), bound)
        self._z_prev += dz
        return dz

    def step(self, pipe: DeployPipeline, cycle: Cycle, now_s: float, zeroed_s: float | None) -> str | None:
        self._record(pipe, cycle, now_s)
        if cycle.faults:
            names = ", ".join(f.name for f in Fault if cycle.faults & f)
            self.failure = (f"the supervisor stopped the calibration in its {self.phase} phase ({names}; "
                            f"{now_s - self._t0:.2f} s in, filtered force {cycle.filtered_force_n:.2f} N, flange "
                            f"{cycle.measured_z_m:.4f} m)" + _hint(self.phase, cycle.faults))
            return "calibration stopped by a fault"
        t = now_s - self._t0
        marks = self.recording.marks
        if self.phase == "servo" and t >= self.path.still_from_s:
            begin, end = self.path.servo_window_s
            marks.update(servo_from_s=self._t0 + begin, servo_to_s=self._t0 + end, sensor_from_s=now_s)
            self.phase = "sensor"
        elif self.phase == "sensor" and now_s - marks["sensor_from_s"] >= self.plan.sensor_s:
            marks["sensor_to_s"] = now_s
            return "calibration complete"
        elif self.phase == "approach" and cycle.state == State.TRACK:
            self._contact_s, self.phase = now_s, "patient"
            marks["patient_from_s"] = now_s
        elif self.phase == "patient":
            if cycle.in_cycle:
                self.failure = "the hold budget ran out during the patient phase: shorten --patient-seconds"
                return "calibration stopped by the hold budget"
            if now_s - self._contact_s >= self.plan.patient_s:
                marks["patient_to_s"] = now_s
                return "calibration complete"
        return None

    def on_wrench(self, received_s: float, wrench: np.ndarray) -> None:
        self.recording.t_wrench_s.append(received_s)
        self.recording.wrench.append(np.array(wrench, dtype=float))

    def _record(self, pipe: DeployPipeline, cycle: Cycle, now_s: float) -> None:
        rec = self.recording
        if cycle.q_cmd is not None:
            rec.t_cmd_s.append(now_s)
            # The first command is the measured joints (docs/safety.md §7), not the setpoint.
            rec.z_cmd_m.append(cycle.setpoint_z_m if len(rec.t_cmd_s) > 1 else pipe.line.flange(cycle.q_cmd).z_m)
        if pipe.flange is not None and pipe.joints_received_s > self._last_joint_s:
            self._last_joint_s = pipe.joints_received_s
            rec.t_joint_s.append(pipe.joints_received_s)
            rec.z_joint_m.append(pipe.flange.z_m)


def _hint(phase: str, faults: int) -> str:
    """What a lying-sensor stop out of contact most likely means: measured on the twin, a servo with almost no
    smoothing (a 22 ms dead time before 1.5 ms) turns the command stream's timing jitter into tool shaking that the
    wrist reads as ±10 N steps (docs/deployment.md, "Calibrate, deploy, replay")."""
    if phase != "servo" or not faults & Fault.SENSOR_LIE:
        return ""
    return (": out of contact, a force step the motion cannot explain is the sensor or a servo with almost no "
            "smoothing shaking the tool under the commands' timing jitter (a longer servoj lookahead_time adds "
            "smoothing; a real-time host sends with less jitter)")
