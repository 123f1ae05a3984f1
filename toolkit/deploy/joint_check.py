"""Joint names and joint commands at the driver boundary (docs/safety.md §6).

`JointNameMap`: /joint_states lists joints in its own order (alphabetical on the UR driver, docs/reference.md §7), the
command topic takes the controller order of the robot description; every message is mapped by name, never by index.

`JointCommandGate`: the last check before a joint command leaves the runtime. A command is sent only if it is finite,
inside the description's joint limits, within `joint_command.max_step_rad` of the previous command (and within the
joint speed limits over one cycle) and within `joint_command.max_tracking_error_rad` of the measured joints. Bounds
are closed: a value on the bound passes, one beyond it fails. A refused command is not sent; the supervisor learns of
it through `kinematic_sample` (NaN manipulability fails its check) and retracts. Manipulability and drift of the
measured flange are the supervisor's checks, fed by the same sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from auscult.errors import ConfigError
from auscult.robots import RobotDescription
from auscult.safety.limits import SafetyLimits
from auscult.safety.supervisor import KinematicSample


class JointNameMap:
    """Maps joint vectors between a message's name order and the controller order, by name."""

    def __init__(self, controller_order: Sequence[str]):
        self.controller_order = list(controller_order)
        self._cache: tuple[tuple[str, ...], np.ndarray] | None = None

    def indices(self, message_names: Sequence[str]) -> np.ndarray:
        """Index into the message's arrays of each controller-order joint; ConfigError if one is missing."""
        names = tuple(message_names)
        if self._cache is not None and self._cache[0] == names:
            return self._cache[1]
        where = {name: i for i, name in enumerate(names)}
        missing = [n for n in self.controller_order if n not in where]
        if missing:
            raise ConfigError(f"joint_states: joints {missing} of the robot description are missing from the "
                              f"message (it names {list(names)})")
        index = np.array([where[n] for n in self.controller_order], dtype=np.int64)
        self._cache = (names, index)
        return index

    def to_controller(self, message_names: Sequence[str], values: Sequence[float]) -> np.ndarray:
        """Values (in the message's order) → (6,) in controller order; empty values give NaN."""
        if len(values) == 0:
            return np.full(len(self.controller_order), np.nan)
        return np.asarray(values, dtype=float)[self.indices(message_names)]

    def from_controller(self, message_names: Sequence[str], values: np.ndarray) -> np.ndarray:
        """(6,) controller-order values → the message's order (for publishers, such as the twin)."""
        out = np.empty(len(message_names))
        out[self.indices(message_names)] = values
        return out


@dataclass(frozen=True)
class GateResult:
    """Whether a command may be sent, and why not (one reason per failed check, empty when it passes)."""

    ok: bool
    reasons: tuple[str, ...]


_PASSED = GateResult(True, ())


class JointCommandGate:
    """The joint-command checks of docs/safety.md §6 for one robot (see the module docstring)."""

    def __init__(self, robot: RobotDescription, limits: SafetyLimits, dt_s: float):
        lim = limits.joint_command
        self.max_step_rad = np.minimum(lim.max_step_rad,
                                       np.array([j.velocity_limit_rad_per_s for j in robot.joints]) * dt_s)
        self.max_error_rad = lim.max_tracking_error_rad
        self.lower_rad = np.array([j.position_limits_rad[0] for j in robot.joints])
        self.upper_rad = np.array([j.position_limits_rad[1] for j in robot.joints])
        self.names = robot.joint_names

    def check(self, q_cmd: np.ndarray, q_prev: np.ndarray | None, q_meas: np.ndarray) -> GateResult:
        """Check a command against the previous one sent (None: the first) and the measured joints."""
        if not np.isfinite(q_cmd).all():
            return GateResult(False, ("command is not finite",))
        outside = (q_cmd < self.lower_rad) | (q_cmd > self.upper_rad)
        step = np.abs(q_cmd - (q_cmd if q_prev is None else q_prev))
        error = np.abs(q_cmd - q_meas)
        too_far, too_fast = ~(error <= self.max_error_rad), ~(step <= self.max_step_rad)  # NaN fails
        if not (outside | too_far | too_fast).any():
            return _PASSED  # every 2 ms: the reasons are only formatted for a refusal
        reasons = [f"{self.names[i]} = {q_cmd[i]:.4f} rad outside its limits "
                   f"[{self.lower_rad[i]:.4f}, {self.upper_rad[i]:.4f}]" for i in np.flatnonzero(outside)]
        reasons += [f"{self.names[i]} steps {step[i]:.5f} rad in one cycle (allowed {self.max_step_rad[i]:.5f})"
                    for i in np.flatnonzero(too_fast)]
        reasons += [f"{self.names[i]} is {error[i]:.4f} rad from its measured angle (allowed {self.max_error_rad})"
                    for i in np.flatnonzero(too_far)]
        return GateResult(False, tuple(reasons))


def kinematic_sample(q_cmd: np.ndarray, q_prev: np.ndarray, q_meas: np.ndarray, manipulability: float,
                     xy_offset_m: np.ndarray, orientation_error_rad: float, gate_ok: bool,
                     sent_z_m: float) -> KinematicSample:
    """The supervisor's view of the last command sent (made from the setpoint `sent_z_m`); a refused command
    reports NaN manipulability, which fails."""
    return KinematicSample(q_cmd_rad=q_cmd[None], q_prev_cmd_rad=q_prev[None], q_meas_rad=q_meas[None],
                           manipulability=manipulability if gate_ok else np.nan, xy_offset_m=xy_offset_m[None],
                           orientation_error_rad=orientation_error_rad, sent_z_m=sent_z_m)
