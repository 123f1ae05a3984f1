"""The per-world facts every bound is computed from, and the two force bounds (docs/safety.md §10).

The first bound is the docs' form, hard_limit + k·v·(t_detect + latency): it counts closing until the response starts,
not the retract's braking after it. The second (`switch_bound_n`) holds for the F/T sensor's lies, which no limit on
the reading sees: a fitted spring mount's end-of-travel switch needs no reading.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auscult.safety.braking import stopping_excursion_m
from auscult.safety.limits import SafetyLimits
from auscult.sim.breathing import BreathingParams, peak_speed_m_per_s
from auscult.sim.core import AuscultationCore


JOINT_SERVO_OVERSHOOT_S = 0.0015
"""The stiff joint servo (robots/ur5e/ur5e.xml) passes a command that stops dead by up to this × the speed [s] when
less than `JOINT_SERVO_SMOOTHED_S` of smoothing comes before it: behind none (a member that is all dead time) the
stream's rate steps every period and the flange passes a 0.1 m/s stop by 0.134 mm (1.34 ms), behind 0.5-2 ms by
0.02-0.03 mm, behind 3 ms not at all (`tests/test_fault_injection.py`). Uncounted, `auscult bench safety --servo
dead_time_fraction=1.0` judged three lost_contact flanges 4-9 µm below the workspace floor as exits."""
JOINT_SERVO_SMOOTHED_S = 0.003
"""Smoothing from which the joint servo's own overshoot is gone [s]."""


@dataclass(frozen=True)
class WorldContext:
    """Per-world quantities (arrays over the worlds of one kind) the bounds and the profiles use."""

    dt_s: float
    limits: SafetyLimits
    stiffness_n_per_m: np.ndarray
    chest_peak_speed_m_per_s: np.ndarray
    latency_s: np.ndarray
    """Command latency + its jitter + one control cycle: from a supervisor output to the arm's motion; plus the
    arm's overshoot past a stopped command (`overshoot_s`), as time at the closing speed: the bounds assume the arm
    stops closing a latency after its command does, which an overshooting member does not."""
    overshoot_s: np.ndarray
    """How far past a command that stops the arm carries the flange, per unit of the speed it stopped from [s]: the
    second-order member's (`ServoStream.overshoot_s`) plus, behind short smoothing, the joint servo's own
    (`JOINT_SERVO_OVERSHOOT_S`)."""
    sensing_s: np.ndarray
    """Sensor delay (rounded up to whole cycles) + the F/T low-pass time constant: true force → reading."""
    period_s: np.ndarray
    force_noise_n: np.ndarray
    desired_force_n: np.ndarray
    switch_force_n: np.ndarray
    """Contact force at which the mount's end-of-travel switch closes (inf without a fitted mount and switch)."""
    mount_stiffness_n_per_m: np.ndarray
    """The mount's spring (inf without a fitted mount)."""
    mount_stop_margin_m: np.ndarray
    """Spring compression from the switch to the end stop (0 without a fitted mount and switch)."""

    @classmethod
    def of(cls, core: AuscultationCore) -> WorldContext:
        p, dt = core.params, core.config.control_dt_s
        overshoot_s = core.servo.overshoot_s + np.where(core.servo.smoothing_s < JOINT_SERVO_SMOOTHED_S,
                                                        JOINT_SERVO_OVERSHOOT_S, 0.0)
        delay_s = np.ceil(p["obs_latency_s"] / dt - 1e-9) * dt
        lag_s = np.where(np.isfinite(p["ft_bandwidth_hz"]), 1.0 / (2 * np.pi * p["ft_bandwidth_hz"]), 0.0)
        n, mount = core.num_worlds, core.robot.tool.spring_mount
        switch = core.switch_at_m is not None
        return cls(dt_s=dt, limits=core.limits, stiffness_n_per_m=p["stiffness_n_per_m"].copy(),
                   chest_peak_speed_m_per_s=peak_speed_m_per_s(BreathingParams.of_world_params(p)),
                   latency_s=p["command_latency_s"] + p["command_latency_jitter_s"] + dt + overshoot_s,
                   overshoot_s=overshoot_s,
                   sensing_s=delay_s + lag_s, period_s=p["period_s"].copy(), force_noise_n=p["ft_force_noise_n"].copy(),
                   desired_force_n=p["desired_force_n"].copy(), switch_force_n=core.switch_force_n,
                   mount_stiffness_n_per_m=p["mount_stiffness_n_per_m"].copy() if switch else np.full(n, np.inf),
                   mount_stop_margin_m=np.full(n, mount.travel_m - core.switch_at_m if switch else 0.0))

    def take(self, rows: np.ndarray) -> WorldContext:
        return WorldContext(self.dt_s, self.limits, *(getattr(self, name)[rows] for name in (
            "stiffness_n_per_m", "chest_peak_speed_m_per_s", "latency_s", "overshoot_s", "sensing_s", "period_s",
            "force_noise_n",
            "desired_force_n", "switch_force_n", "mount_stiffness_n_per_m", "mount_stop_margin_m")))


def force_bound_n(hard_limit_n: float, stiffness_n_per_m: np.ndarray | float,
                  approach_speed_m_per_s: np.ndarray | float, detect_s: np.ndarray | float,
                  latency_s: np.ndarray | float) -> np.ndarray:
    """The pass bound of docs/safety.md §10: hard_limit + k·v·(t_detect + latency) [N]."""
    return hard_limit_n + np.asarray(stiffness_n_per_m) * np.asarray(approach_speed_m_per_s) * (
        np.asarray(detect_s) + np.asarray(latency_s))


def switch_bound_n(ctx: WorldContext, arm_speed_m_per_s: float | np.ndarray) -> np.ndarray:
    """The true force a lying F/T sensor can hide behind a fitted mount's end-of-travel switch [N] (inf without one).

    The switch closes at its force and is read on the next tick; the arm, descending at up to arm_speed, replays the
    setpoint a command latency late, and the retract's setpoint first has to brake that descent (its jerk-limited
    stop, `braking`) while the chest keeps rising at its peak speed. The closing distance until the arm moves away
    goes through the spring in series with the skin until the spring reaches its end stop (the switch sits
    `mount_stop_margin_m` before it), and on the skin alone after.
    """
    arm, chest = np.asarray(arm_speed_m_per_s, dtype=float), ctx.chest_peak_speed_m_per_s
    retract = ctx.limits.retract
    arm_stop_m = -stopping_excursion_m(-arm, 0.0, retract.max_accel_m_per_s2, retract.max_jerk_m_per_s3)[0]
    # The stop lasts at most v/a + a/j (the trapezoid's time; a shorter stop's 2·sqrt(v/j) is below it).
    stop_s = arm / retract.max_accel_m_per_s2 + retract.max_accel_m_per_s2 / retract.max_jerk_m_per_s3
    push_m = (arm + chest) * (ctx.dt_s + ctx.latency_s) + arm_stop_m + chest * stop_s
    k = ctx.stiffness_n_per_m
    fitted = np.isfinite(ctx.switch_force_n)
    k_mount = np.where(fitted, ctx.mount_stiffness_n_per_m, 1.0)  # 1.0: any finite value; those worlds get inf
    k_series = k * k_mount / (k + k_mount)
    to_stop_n = k_mount * ctx.mount_stop_margin_m
    to_stop_m = to_stop_n / k_series
    rise_n = np.where(push_m <= to_stop_m, k_series * push_m, to_stop_n + k * (push_m - to_stop_m))
    return np.where(fitted, ctx.switch_force_n + rise_n, np.inf)
