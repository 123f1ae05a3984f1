"""A test bench for the supervisor: its clock, a perfect arm, and the per-mode limits its setpoint must respect."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from auscult.safety.limits import SafetyLimits, load_safety_limits, shipped_limits_path
from auscult.safety.state import State
from auscult.safety.supervisor import ControllerCommand, SensorSample, Supervisor, SupervisorOutput

DT_S = 2.0**-9
"""≈ 1.95 ms (≈ 500 Hz): a binary fraction, so k·DT_S and the ages compared with timeouts are exact."""
SITE_Z_M = 0.25
LIMITS = load_safety_limits(shipped_limits_path())
FLOOR_M = SITE_Z_M + LIMITS.workspace.z_min_m
TOP_M = SITE_Z_M + LIMITS.workspace.z_max_m


def limits_with(**changes: Any) -> SafetyLimits:
    """The shipped limits with `group__field=value` changes, validated."""
    data = copy.deepcopy(LIMITS.model_dump())
    for key, value in changes.items():
        group, field = key.split("__")
        data[group][field] = value
    return SafetyLimits.model_validate(data)


def step_limits(limits: SafetyLimits, prev_state: int, state: int) -> tuple[float, float, float]:
    """(speed, accel, jerk) bounds of the step from an output in prev_state to one in state.

    The transition rule: a step obeys the mode it ends in (the limits check makes retract ≥ tracking ≥ approach, so
    a new mode can take over any state of the old one), except the retract's last step, which ends in DONE.
    """
    if state == State.DONE and prev_state == State.RETRACT:
        state = State.RETRACT
    if state == State.REZERO_WAIT and prev_state == State.REZERO_RISE:
        state = State.REZERO_RISE
    tracking, retract = limits.tracking, limits.retract
    if state == State.APPROACH:
        return limits.approach.speed_m_per_s, limits.approach.max_accel_m_per_s2, tracking.max_jerk_m_per_s3
    if state == State.EXCITE:
        return (limits.calibration.max_speed_m_per_s, limits.calibration.max_accel_m_per_s2,
                tracking.max_jerk_m_per_s3)
    if state in (State.TRACK, State.HOLD, State.REZERO_RISE):
        return tracking.max_speed_m_per_s, tracking.max_accel_m_per_s2, tracking.max_jerk_m_per_s3
    if state == State.RETRACT:
        return retract.max_speed_m_per_s, retract.max_accel_m_per_s2, retract.max_jerk_m_per_s3
    return 0.0, 0.0, 0.0  # IDLE, DONE and REZERO_WAIT: at rest


class Bench:
    """A supervisor on a clock at k·DT_S, fed by a perfect arm (measured z = last setpoint) unless told otherwise.

    Each `tick` takes per-robot overrides; by default a fresh sample arrives with `force_n` raw and filtered.
    """

    def __init__(self, n: int = 1, limits: SafetyLimits = LIMITS, mount_drop_m: float = 0.0):
        self.n, self.limits = n, limits
        self.sup = Supervisor(n, limits, DT_S, SITE_Z_M, mount_drop_m)
        self.k = 0
        self.z_m = np.full(n, np.nan)
        self.out: SupervisorOutput | None = None

    @property
    def now_s(self) -> float:
        return self.k * DT_S

    def approach(self, z_m: float = SITE_Z_M + 0.01) -> Bench:
        self.sup.start(True, z_m)
        self.z_m[:] = z_m
        return self

    def tracking(self, z_m: float = SITE_Z_M - 0.001, force_n: float = 5.0) -> Bench:
        self.sup.start_tracking(True, self.now_s, z_m, force_n)
        self.z_m[:] = z_m
        return self

    def tick(
        self,
        force_n: Any = 5.0,
        filtered_n: Any = None,
        torque_n_m: Any = 0.0,
        z_m: Any = None,
        received_s: Any = None,
        dz_m: Any = 0.0,
        issued_s: Any = None,
        kinematics: Any = None,
        end_of_travel: Any = False,
    ) -> SupervisorOutput:
        self.k += 1
        now = self.now_s
        sample = SensorSample(
            received_s=now if received_s is None else received_s,
            force_raw_n=force_n,
            force_filtered_n=force_n if filtered_n is None else filtered_n,
            torque_n_m=torque_n_m,
            z_m=self.z_m if z_m is None else z_m,
            end_of_travel=end_of_travel,
        )
        command = ControllerCommand(dz_m=dz_m, issued_s=now if issued_s is None else issued_s)
        self.out = self.sup.tick(now, sample, command, kinematics)
        self.z_m = self.out.z_m.copy()
        return self.out

    def run(self, ticks: int, **kwargs: Any) -> list[SupervisorOutput]:
        return [self.tick(**kwargs) for _ in range(ticks)]


def stack(outs: list[SupervisorOutput], field: str) -> np.ndarray:
    """(T, N) history of one output field."""
    return np.array([getattr(out, field) for out in outs])
