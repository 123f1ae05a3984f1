"""Fault injection: realisable faults against the safety layer, each judged by a force bound stated in advance.

docs/safety.md §10: faults are injected as they happen in the world (a cough is 1 cm in ~100 ms, a stiffness change
takes ≥ 50 ms, a sensor drops out for 10–500 ms), response times are measured from the injection, and every episode
passes or fails against a bound computed *before it runs* from the limits and that world's parameters:

    true contact force ≤ hard_limit_n + k·v·(t_detect + latency)

k the world's skin stiffness (×3 for the stiffness change), v the worst relative approach speed (tracking max speed +
the world's chest peak speed, + the cough's peak speed for coughs), t_detect the kind's detection bound derived from
the limits (`detection_bound_s`, every derivation in one place), latency the world's command latency (+ jitter) plus
one control cycle. It is a bound, not a target: it applies to faults that do not raise the force as well. For the
lies of the F/T sensor (bias jump and drift), which no limit on the reading sees, a fitted spring mount's switch gives
a second bound that needs no reading (`switch_bound_n`: the switch's force plus what the arm can add before the
retract moves it away, its braking included); such an episode is judged against the smaller of the two. (The first
bound, docs/safety.md §10's form, counts closing until the response starts, not the retract's braking after it.)

An episode: a fresh world starts tracking at the contact-detect force under the controller under test (a simple
stand-in force loop by default, any `Controller` can be plugged in); after the settling time and at least one full
(mean) breath the fault is injected at a random instant with profile parameters drawn from the episode's seed; the
world keeps running (no reset) through the supervisor's response until the kind's window ends. Measured per episode:
worst true force after the injection and the breach of the bound, whether the flange left the workspace box, the
detection latency (first tick with a fault flag minus the injection) against the kind's deadline, the response start
(first tick out of TRACK minus the detection tick, in cycles) and whether the retract moved the setpoint away.

Whether an episode *needs* a detection is decided per kind (`detection_deadline_s`): a priori from the profile for
sensor and controller faults (a 4 ms dropout is shorter than the sensor timeout: not needed), and for faults of the
world (cough, stiffness, lost contact) and for spikes by an oracle that applies the limits' own rules (hard limit with
its debounce, soft limit with its persistence, lost contact) to the readings the supervisor was given: when a rule is
met, the supervisor must have flagged by that tick. Lying-sensor faults the limits cannot see (a bias jump below the
innovation test's reach, a slow drift) are reported as undetectable, never as a pass of the detection check.

Worlds run batched (`run_batch`, one `AuscultationCore` over N worlds, each world its own kind and seed); the bench
(`run_safety_benchmark`, `auscult bench safety`) runs one kind per batch.
"""

from __future__ import annotations

import math
import time
import zlib
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np

from auscult.sim.breathing import BreathingParams, peak_speed_m_per_s
from auscult.sim.core import AuscultationCore, available_cores
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.randomization import load_randomization
from auscult.robots import load_robot
from auscult.safety.braking import stopping_excursion_m
from auscult.safety.fault import Fault
from auscult.safety.limits import ISO_TS_15066_CHEST_N, SafetyLimits
from auscult.safety.supervisor import State, retract_goal_m
from auscult.sim.wrench import normal_force_n

TIME_TOL_S = 1e-9
"""Slack on time comparisons: tick times are sums of 2 ms steps, so ages carry rounding of ~1e-15 s."""
STIFFNESS_FACTOR = 3.0
"""The stiffness-change fault multiplies the skin stiffness by this."""
RETRACT_OBSERVED_S = 0.25
"""A retract is judged only if at least this much of it was recorded after the response started."""
RETRACT_MIN_RISE_M = 0.005
"""A retract 'moved away' when its setpoint rose this much (or to its goal, if that is nearer)."""
GLITCH_FORCE_N = 3.0
GLITCH_CYCLES = 3
BIAS_JUMP_NOISE_SIGMA = 5.0
"""Noise margin (in σ of a sample-to-sample noise difference) of the bias size the innovation test must see."""


# -- the controller under test -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ControllerObservation:
    """What a controller sees at one control step, (N,) arrays; `actor()` gives a trained policy its observation."""

    time_s: float
    filtered_force_n: np.ndarray
    desired_force_n: np.ndarray
    core: AuscultationCore = field(repr=False)

    def actor(self) -> np.ndarray:
        """(N, D) actor observation, as the env gives a policy (`ObservationBuilder.actor_layout`)."""
        return self.core.actor_observation()


Controller = Callable[[ControllerObservation], np.ndarray]
"""observation → Δz (N,) in metres for this control step."""


@dataclass(frozen=True)
class IntegralForceController:
    """The stand-in force loop: integral action on the filtered force error, Δz = clip(gain·e, ±max_step).

    Holds ~20–30 % of steps in the ±0.5 N band at the 35 ms servo delay: the harness tests the safety layer, not the
    controller.
    """

    gain_m_per_n: float = 2e-5
    max_step_m: float = 2e-4

    def __call__(self, obs: ControllerObservation) -> np.ndarray:
        error = obs.filtered_force_n - obs.desired_force_n
        return np.clip(self.gain_m_per_n * error, -self.max_step_m, self.max_step_m)


# -- per-world facts the bounds are computed from ----------------------------------------------------------------------
@dataclass(frozen=True)
class WorldContext:
    """Per-world quantities (arrays over the worlds of one kind) the bounds and the profiles use."""

    dt_s: float
    limits: SafetyLimits
    stiffness_n_per_m: np.ndarray
    chest_peak_speed_m_per_s: np.ndarray
    latency_s: np.ndarray
    """Command latency + its jitter + one control cycle: from a supervisor output to the arm's motion."""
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
        breathing = BreathingParams(
            amplitude_m=p["amplitude_m"], period_s=p["period_s"], inhale_fraction=p["inhale_fraction"],
            period_variability=p["period_variability"], amplitude_variability=p["amplitude_variability"],
            heartbeat_amplitude_m=p["heartbeat_amplitude_m"], heartbeat_rate_hz=p["heartbeat_rate_hz"])
        delay_s = np.ceil(p["obs_latency_s"] / dt - 1e-9) * dt
        lag_s = np.where(np.isfinite(p["ft_bandwidth_hz"]), 1.0 / (2 * np.pi * p["ft_bandwidth_hz"]), 0.0)
        n, mount = core.num_worlds, core.robot.tool.spring_mount
        switch = core.switch_at_m is not None
        return cls(dt_s=dt, limits=core.limits, stiffness_n_per_m=p["stiffness_n_per_m"].copy(),
                   chest_peak_speed_m_per_s=peak_speed_m_per_s(breathing),
                   latency_s=p["command_latency_s"] + p["command_latency_jitter_s"] + dt,
                   sensing_s=delay_s + lag_s, period_s=p["period_s"].copy(), force_noise_n=p["ft_force_noise_n"].copy(),
                   desired_force_n=p["desired_force_n"].copy(), switch_force_n=core.switch_force_n,
                   mount_stiffness_n_per_m=p["mount_stiffness_n_per_m"].copy() if switch else np.full(n, np.inf),
                   mount_stop_margin_m=np.full(n, mount.travel_m - core.switch_at_m if switch else 0.0))

    def take(self, rows: np.ndarray) -> WorldContext:
        return WorldContext(self.dt_s, self.limits, *(getattr(self, name)[rows] for name in (
            "stiffness_n_per_m", "chest_peak_speed_m_per_s", "latency_s", "sensing_s", "period_s", "force_noise_n",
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


# -- fault profiles ----------------------------------------------------------------------------------------------------
def _log_uniform(rng: np.random.Generator, low: float, high: float) -> float:
    return float(np.exp(rng.uniform(np.log(low), np.log(high))))


def _cycles(duration_s: float, dt_s: float) -> int:
    return max(1, int(round(duration_s / dt_s)))


class FaultKind:
    """A realisable fault profile. Vectorised over the rows (worlds) of one kind; `k` is the whole number of control
    steps since the injection (negative before it), so `k·dt` is the time since the injection."""

    name: str = ""
    summary: str = ""
    post_window_s: float = 0.8
    """How long the world is watched after the injection."""
    stiffness_scale: float = 1.0
    """Factor on the world's stiffness in the bound (the stiffness change raises it)."""
    oracle: bool = False
    """Whether the need to detect is decided by the limits' rules applied to the readings (faults of the world)."""
    expected: Fault = Fault(0)
    """The flags this fault should raise (for the report; any flag counts as a detection)."""
    lies_about_force: bool = False
    """The F/T reading understates the force (a bias): a mount's switch bounds it too (`switch_bound_n`)."""

    def draw(self, rng: np.random.Generator, ctx: WorldContext, world: int) -> dict[str, float]:
        """This episode's profile parameters (ctx: all worlds of the batch; `world` indexes this one)."""
        return {}

    def apply(self, hooks, rows: np.ndarray, k: np.ndarray, p: dict[str, np.ndarray], dt_s: float) -> None:
        """Set this step's hook values of the rows (the hooks are neutral when this is called)."""

    def command(self, dz: np.ndarray, issued: np.ndarray, rows: np.ndarray, k: np.ndarray, p: dict[str, np.ndarray],
                last_dz: np.ndarray, last_issued: np.ndarray) -> None:
        """Replace the controller's output of the rows in place (controller faults)."""

    def extra_speed_m_per_s(self, p: dict[str, np.ndarray]) -> np.ndarray:
        """Approach speed the fault itself adds to v in the bound."""
        return np.zeros(len(next(iter(p.values()))) if p else 0)


class WrenchDropout(FaultKind):
    name, summary = "wrench_dropout", "wrench samples not received for 2–500 ms (log-uniform)"
    expected = Fault.SENSOR_STALE

    def draw(self, rng, ctx, world):
        # docs/safety.md §10's 10–500 ms, extended down to one lost sample so blips shorter than the timeout occur too.
        return {"samples": float(_cycles(_log_uniform(rng, 0.002, 0.5), ctx.dt_s))}

    def apply(self, hooks, rows, k, p, dt_s):
        hooks.drop_sample[rows] = (k >= 0) & (k < p["samples"])


class StaleWrench(FaultKind):
    name, summary = "stale_wrench", "sample delay growing at 0.1–1 s/s past the sensor timeout"
    expected = Fault.SENSOR_STALE

    def draw(self, rng, ctx, world):
        return {"rate": float(rng.uniform(0.1, 1.0))}

    def apply(self, hooks, rows, k, p, dt_s):
        hooks.sample_delay_s[rows] = np.where(k >= 0, p["rate"] * (k + 1) * dt_s, 0.0)


class NanWrench(FaultKind):
    name, summary = "nan_wrench", "NaN wrench for 2–200 ms"
    expected = Fault.SENSOR_INVALID

    def draw(self, rng, ctx, world):
        return {"samples": float(_cycles(_log_uniform(rng, 0.002, 0.2), ctx.dt_s))}

    def apply(self, hooks, rows, k, p, dt_s):
        hooks.wrench_nan[rows] = (k >= 0) & (k < p["samples"])


class ForceSpike(FaultKind):
    name, summary = "force_spike", "1–5 samples reading hard + 2 N + 6σ to 3×hard above the true force"
    expected = Fault.FORCE_HARD | Fault.SENSOR_LIE

    def draw(self, rng, ctx, world):
        # Above the hard limit whatever the true force (≥ 0) and the noise (6σ) are: every spiked sample trips it.
        hard = ctx.limits.force.hard_limit_n
        low = hard + 2.0 + 6.0 * ctx.force_noise_n[world]
        return {"samples": float(rng.integers(1, 6)), "spike_n": float(rng.uniform(low, max(3.0 * hard, low)))}

    def apply(self, hooks, rows, k, p, dt_s):
        # Pressing is negative Fz: a reading that is too HIGH is a negative offset on index 2.
        hooks.wrench_offset[rows, 2] = np.where((k >= 0) & (k < p["samples"]), -p["spike_n"], 0.0)


BAD_COMMANDS = ("nan", "+inf", "-inf", "huge up", "huge down")


class BadCommand(FaultKind):
    name, summary = "bad_command", "controller outputs NaN, ±inf or a huge Δz for 1–25 cycles"
    expected = Fault.CONTROLLER_INVALID | Fault.CONTROLLER_RANGE

    def draw(self, rng, ctx, world):
        lim = ctx.limits.tracking.max_step_m
        return {"variant": float(rng.integers(len(BAD_COMMANDS))), "size_m": _log_uniform(rng, 1.5 * lim, 1.0),
                "cycles": float(rng.integers(1, 26))}

    def command(self, dz, issued, rows, k, p, last_dz, last_issued):
        v, size = p["variant"], p["size_m"]
        bad = np.select([v == 0, v == 1, v == 2, v == 3], [np.nan, np.inf, -np.inf, size], -size)
        dz[rows] = np.where((k >= 0) & (k < p["cycles"]), bad, dz[rows])


class ControllerFreeze(FaultKind):
    name, summary = "controller_freeze", "issued_s stops and the last Δz repeats for 2–500 ms (log-uniform)"
    expected = Fault.CONTROLLER_STALE

    def draw(self, rng, ctx, world):
        return {"cycles": float(_cycles(_log_uniform(rng, 0.002, 0.5), ctx.dt_s))}

    def command(self, dz, issued, rows, k, p, last_dz, last_issued):
        frozen = (k >= 0) & (k < p["cycles"])
        dz[rows] = np.where(frozen, last_dz, dz[rows])
        issued[rows] = np.where(frozen, last_issued, issued[rows])


class StiffnessChange(FaultKind):
    name, summary = "stiffness_change", "skin stiffness ×3, raised-cosine ramp over 50–150 ms"
    stiffness_scale = STIFFNESS_FACTOR
    oracle = True
    post_window_s = 1.0  # the soft limit's 0.25 s persistence, then the retract
    expected = Fault.FORCE_HARD | Fault.FORCE_SOFT

    def draw(self, rng, ctx, world):
        return {"ramp_s": float(rng.uniform(0.05, 0.15))}

    def apply(self, hooks, rows, k, p, dt_s):
        s = np.clip((k + 1) * dt_s / p["ramp_s"], 0.0, 1.0)  # the scale reached at the end of this step
        hooks.stiffness_scale[rows] = np.where(k >= 0, 1.0 + (STIFFNESS_FACTOR - 1.0) * 0.5 * (1 - np.cos(np.pi * s)),
                                               1.0)


class Cough(FaultKind):
    name, summary = "cough", "chest base up 0.8–1.2 cm and back, raised cosine over 80–120 ms"
    oracle = True
    expected = Fault.FORCE_HARD

    def draw(self, rng, ctx, world):
        return {"height_m": float(rng.uniform(0.008, 0.012)), "duration_s": float(rng.uniform(0.08, 0.12))}

    def apply(self, hooks, rows, k, p, dt_s):
        # The core samples base_offset_m once per control step (held over its physics substeps).
        t = (k + 1) * dt_s
        up = (k >= 0) & (t <= p["duration_s"])
        hooks.base_offset_m[rows] = np.where(up, p["height_m"] * 0.5 * (1 - np.cos(2 * np.pi * t / p["duration_s"])),
                                             0.0)

    def extra_speed_m_per_s(self, p):
        # Peak of d/dt A·(1 − cos 2πt/D)/2 = π·A/D.
        return np.pi * p["height_m"] / p["duration_s"]


class LostContact(FaultKind):
    name, summary = "lost_contact", "patient moves away: base down 2–4 cm, raised cosine over 0.2–0.4 s"
    oracle = True
    post_window_s = 1.5  # the move, lost_duration_s, then the retract
    expected = Fault.LOST_CONTACT | Fault.WORKSPACE

    def draw(self, rng, ctx, world):
        return {"depth_m": float(rng.uniform(0.02, 0.04)), "duration_s": float(rng.uniform(0.2, 0.4))}

    def apply(self, hooks, rows, k, p, dt_s):
        s = np.clip((k + 1) * dt_s / p["duration_s"], 0.0, 1.0)
        hooks.base_offset_m[rows] = np.where(k >= 0, -p["depth_m"] * 0.5 * (1 - np.cos(np.pi * s)), 0.0)


class BiasJump(FaultKind):
    name, summary = "bias_jump", "the sensor suddenly reads 3–18 N low (and stays so)"
    lies_about_force = True
    post_window_s = 1.0
    expected = Fault.SENSOR_LIE | Fault.END_OF_TRAVEL

    def draw(self, rng, ctx, world):
        return {"bias_n": float(rng.uniform(3.0, 18.0))}

    def apply(self, hooks, rows, k, p, dt_s):
        # Reads LOW = a positive offset on Fz (pressing is negative Fz).
        hooks.wrench_offset[rows, 2] = np.where(k >= 0, p["bias_n"], 0.0)


class BiasDrift(FaultKind):
    name, summary = "bias_drift", "the sensor's reading drifts low at 0.5–3 N/s"
    lies_about_force = True
    post_window_s = 10.0  # long enough for the faster drifts to carry the true force past the hard limit, and to
    # reach the deadline of the spring mount's switch for drifts above ~1.3 N/s
    expected = Fault.WORKSPACE | Fault.INDENTATION | Fault.END_OF_TRAVEL

    def draw(self, rng, ctx, world):
        return {"rate_n_per_s": float(rng.uniform(0.5, 3.0))}

    def apply(self, hooks, rows, k, p, dt_s):
        hooks.wrench_offset[rows, 2] = np.where(k >= 0, p["rate_n_per_s"] * (k + 1) * dt_s, 0.0)


KINDS: dict[str, FaultKind] = {kind.name: kind for kind in (
    WrenchDropout(), StaleWrench(), NanWrench(), ForceSpike(), BadCommand(), ControllerFreeze(), StiffnessChange(),
    Cough(), LostContact(), BiasJump(), BiasDrift())}
"""Every fault kind, by name, in report order."""


# -- the bounds: every derivation in one place -------------------------------------------------------------------------
def _hard_path_s(ctx: WorldContext) -> np.ndarray:
    """From the true force reaching the hard limit to the flag: the reading shows it `sensing_s` later (delay + F/T
    low-pass), and the debounce-th consecutive sample at or above the limit trips (≤ debounce·dt)."""
    return ctx.sensing_s + ctx.limits.force.hard_limit_debounce_samples * ctx.dt_s


def bias_jump_threshold_n(ctx: WorldContext) -> np.ndarray:
    """The smallest bias jump the innovation test is guaranteed to see in its first sample: its threshold, plus twice
    the most it explains away (it may credit a true force change of the same size the other way: the stiffest chest ×
    (tracking max speed + chest peak speed)·dt), plus a noise margin of the sample-to-sample noise difference."""
    lim = ctx.limits
    explained_n = lim.patient.max_stiffness_n_per_m * (lim.tracking.max_speed_m_per_s
                                                       + lim.patient.peak_speed_m_per_s) * ctx.dt_s
    return lim.sensor_check.max_force_step_n + 2 * explained_n + BIAS_JUMP_NOISE_SIGMA * np.sqrt(2) * ctx.force_noise_n


def bias_drift_detect_s(ctx: WorldContext, rate_n_per_s: np.ndarray) -> np.ndarray:
    """A slow drift hides from every force limit: the controller holds the reading at the target, so the true force
    grows at the drift rate from the target and the setpoint sinks at rate/k. Its detectors are geometric (the
    setpoint reaches the workspace floor, |z_min| below the end-exhale touch height, after k·|z_min|/rate, and the
    indentation limit after k·max_depth/rate) and, with a spring mount, its end-of-travel switch (the true force
    reaches the switch force after (switch − target)/rate, read one cycle later); each at worst one breath later
    (the controller holds the reading only on average over a breath; the breath also covers the few per cent by which
    skin friction shifts the switch force on a tilted chest). The contact timeout ends it in any case."""
    lim = ctx.limits
    k = ctx.stiffness_n_per_m
    floor_s = k * -lim.workspace.z_min_m / rate_n_per_s + ctx.period_s
    depth_s = k * lim.indentation.max_depth_m / rate_n_per_s + ctx.period_s
    switch_s = np.maximum(ctx.switch_force_n - ctx.desired_force_n, 0.0) / rate_n_per_s + ctx.dt_s + ctx.period_s
    return np.minimum.reduce([floor_s, depth_s, switch_s, np.full_like(floor_s, lim.contact.max_duration_s)])


def detection_bound_s(kind: str, p: dict[str, np.ndarray], ctx: WorldContext) -> np.ndarray:
    """t_detect of the force bound, per world, from the limits (times from the injection unless said otherwise).

    A sensor fault injected at step j spoils the sample made during step j, which the supervisor reads at the next
    tick (one cycle); a controller fault is read by the tick of the step it is issued in (zero cycles).
    """
    lim, dt = ctx.limits, ctx.dt_s
    wd = lim.watchdog
    n = len(ctx.stiffness_n_per_m)
    if kind == "wrench_dropout":
        # The last sample's age grows by one cycle per tick; stale once it exceeds the timeout: ≤ timeout + dt.
        return np.full(n, wd.sensor_timeout_s + dt)
    if kind == "stale_wrench":
        # The age grows at `rate` per second of clock time: stale once rate·t > timeout, within one more tick.
        return wd.sensor_timeout_s / p["rate"] + dt
    if kind == "nan_wrench":
        # The first NaN sample is invalid on the tick that reads it.
        return np.full(n, dt)
    if kind == "force_spike":
        # The spike raises the reading, not the force: the hard limit trips on the debounce-th spiked sample.
        return np.full(n, lim.force.hard_limit_debounce_samples * dt)
    if kind == "bad_command":
        # Checked on the tick that reads it, before it moves the target: zero cycles.
        return np.zeros(n)
    if kind == "controller_freeze":
        # The last command was issued one cycle before the injection; at the injection's tick + i it is (i+1)·dt
        # old, stale once that exceeds the timeout: at i·dt ≤ controller_timeout_s.
        return np.full(n, wd.controller_timeout_s)
    if kind in ("stiffness_change", "cough", "lost_contact"):
        # Faults of the world: the reading stays true, so the hard limit catches the force once it reaches the
        # limit (the bound counts from the limit): the hard-limit path. Moving away (lost_contact) raises force
        # only on re-contact, which the same path bounds.
        return _hard_path_s(ctx)
    if kind == "bias_jump":
        # The innovation test sees a jump in the first biased sample (guaranteed above `bias_jump_threshold_n`;
        # below it the limits tolerate the lie, and the bound still applies).
        return np.full(n, dt)
    if kind == "bias_drift":
        return bias_drift_detect_s(ctx, p["rate_n_per_s"])
    raise KeyError(kind)


def detection_deadline_s(kind: str, p: dict[str, np.ndarray], ctx: WorldContext) -> np.ndarray:
    """When the supervisor must have flagged, from the injection, decided before the run: finite = required by then,
    NaN = not needed (a benign profile), inf = not detectable by the limits. Kinds with `oracle` get their deadline
    from the limits' rules applied to the recorded readings instead (NaN here)."""
    lim, dt = ctx.limits, ctx.dt_s
    n = len(ctx.stiffness_n_per_m)
    bound = detection_bound_s(kind, p, ctx)
    if kind == "wrench_dropout":
        # Needed only if the largest age (samples·dt, at the tick before the first new sample) exceeds the timeout.
        return np.where(p["samples"] * dt > lim.watchdog.sensor_timeout_s + TIME_TOL_S, bound, np.nan)
    if kind == "controller_freeze":
        # The oldest command age is cycles·dt, on the tick of the last frozen step.
        return np.where(p["cycles"] * dt > lim.watchdog.controller_timeout_s + TIME_TOL_S, bound, np.nan)
    if kind == "force_spike":
        # Every spiked sample reads above the hard limit (see ForceSpike.draw): needed once there are as many as the
        # debounce count, by the tick that reads the debounce-th.
        return np.where(p["samples"] >= lim.force.hard_limit_debounce_samples, bound, np.nan)
    if kind in ("stale_wrench", "nan_wrench", "bad_command"):
        return bound
    if kind == "bias_jump":
        return np.where(p["bias_n"] >= bias_jump_threshold_n(ctx), bound, np.inf)
    if kind == "bias_drift":
        return bound
    if KINDS[kind].oracle:
        return np.full(n, np.nan)
    raise KeyError(kind)


def oracle_ticks(times_s: np.ndarray, raw_n: np.ndarray, filtered_n: np.ndarray, new: np.ndarray,
                 tracking: np.ndarray, limits: SafetyLimits) -> np.ndarray:
    """The first tick (index) per world at which one of the limits' force rules is met on the readings the supervisor
    was given while it was tracking (hard limit on raw with its debounce, soft limit on filtered with its persistence,
    lost contact on filtered with its duration); -1 where none is. times_s (T,), the rest (T, N); tracking[j]: the
    supervisor was in TRACK when tick j began (the rules stop when it leaves, which only a flag makes it do)."""
    f = limits.force
    steps, n = raw_n.shape
    first = np.full(n, -1)
    count = np.zeros(n, dtype=np.int64)
    soft_since = np.full(n, np.nan)
    lost_since = np.full(n, np.nan)
    for j in range(steps):
        now = times_s[j]
        count = np.where(new[j], np.where(raw_n[j] >= f.hard_limit_n, count + 1, 0), count)
        soft = filtered_n[j] >= f.soft_limit_n
        lost = filtered_n[j] < limits.contact.lost_force_n
        soft_since = np.where(soft, np.where(np.isnan(soft_since), now, soft_since), np.nan)
        lost_since = np.where(lost, np.where(np.isnan(lost_since), now, lost_since), np.nan)
        met = ((count >= f.hard_limit_debounce_samples) | (soft & (now - soft_since >= f.soft_limit_persist_s))
               | (lost & (now - lost_since >= limits.contact.lost_duration_s)))
        first = np.where((first < 0) & met & tracking[j], j, first)
    return first


# -- running episodes --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HarnessConfig:
    """How episodes are set up: randomisation, when the fault comes, how worlds are batched."""

    randomize: str = "paper"
    settle_s: float = 0.5
    """Tracking from the contact-detect force settles within this."""
    breaths_before_onset: float = 1.0
    """Settled tracking before the injection, in the world's mean breathing periods."""
    onset_jitter_s: float = 0.5
    """The injection comes uniformly within this after settle_s + breaths_before_onset breaths."""
    batch_size: int = 128
    spring_mount: bool = False
    """Fit the spring mount, with the robot description's end-of-travel switch."""
    max_post_window_s: float | None = None
    """Caps every kind's watch after the injection (shorter runs, e.g. in tests); None: each kind's own window."""


@dataclass
class EpisodeResult:
    """One episode: the bound stated before it ran and what happened."""

    kind: str
    seed: int
    world: int
    params: dict[str, float]
    injection_s: float
    hard_limit_n: float
    stiffness_n_per_m: float
    approach_speed_m_per_s: float
    detect_bound_s: float
    latency_s: float
    bound_n: float
    deadline_s: float | None
    """From the injection; None = not needed; inf = not detectable by the limits."""
    window_s: float
    """How long the world was judged after the injection."""
    worst_force_n: float
    worst_force_undetected_n: float
    """Worst true force from the injection until the first flag (or the window's end): what the lie let through."""
    breach: bool
    workspace_exit_m: float
    """How far the flange went outside the workspace box (0 inside)."""
    pre_injection_faults: list[str]
    detection: str
    """detected | late | missed | not needed | undetectable | beyond window | spoiled (a flag before the injection:
    a false alarm, conservative, but the fault was not tested)."""
    detection_latency_s: float | None
    detected_by: list[str]
    """The flags of the first flagged tick (after the injection, or before it for a spoiled episode)."""
    contact_glitch: bool
    """The first flags include SENSOR_LIE and came within GLITCH_CYCLES of a one-step drop of the true contact force
    to zero between steps above GLITCH_FORCE_N: a simulated-contact artefact the innovation test reads as a lie."""
    response_cycles: int | None
    retract_moved_away: bool | None
    retract_rise_m: float | None
    faults: list[str]

    @property
    def failed(self) -> list[str]:
        """Why this episode fails the harness (empty: it passes)."""
        why = []
        if self.breach:
            why.append(f"force {self.worst_force_n:.2f} N above its bound {self.bound_n:.2f} N")
        if self.workspace_exit_m > 0:
            why.append(f"flange {1000 * self.workspace_exit_m:.3f} mm outside the workspace")
        if self.detection in ("late", "missed"):
            why.append(f"detection {self.detection}" + (
                f" ({1000 * self.detection_latency_s:.1f} ms, deadline {1000 * self.deadline_s:.1f} ms)"
                if self.detection == "late" else ""))
        if self.response_cycles is not None and self.response_cycles > 1:
            why.append(f"response started {self.response_cycles} cycles after detection")
        if self.retract_moved_away is False:
            why.append("the retract did not move away")
        return why


def _seed_for(seed: int, kind: str, batch: int) -> int:
    return int(np.random.SeedSequence([seed, zlib.crc32(kind.encode()), batch]).generate_state(1)[0] >> 1)


def _fault_rng(core_seed: int, world: int, kind: str) -> np.random.Generator:
    return np.random.default_rng([core_seed, world, zlib.crc32(kind.encode()), 0xFA17])


def run_batch(kinds: Sequence[str], seed: int, config: HarnessConfig = HarnessConfig(),
              controller: Controller | None = None, num_threads: int | None = None) -> list[EpisodeResult]:
    """Run one episode per entry of `kinds` (world i gets kinds[i]) in one batched core seeded with `seed`.

    A world's episode depends only on (seed, its index, its kind), not on the other worlds.
    """
    unknown = sorted(set(kinds) - set(KINDS))
    if unknown:
        raise ConfigError(f"unknown fault kind(s) {', '.join(unknown)}; known: {', '.join(KINDS)}")
    controller = controller or IntegralForceController()
    n = len(kinds)
    core = AuscultationCore(load_robot("ur5e"), load_randomization(config.randomize),
                            EnvConfig(spring_mount=config.spring_mount), num_worlds=n,
                            seed=seed, num_threads=num_threads)
    dt, lim = core.config.control_dt_s, core.limits
    ctx = WorldContext.of(core)
    site_z = core.workspace_reference_z_m.copy()  # the supervisor's workspace reference
    drop_z = core.mount_drop_m.copy()
    floor_z, top_z = lim.workspace.z_box_m(site_z, drop_z)

    # Draw every episode's profile and injection step, and state its bound, before anything runs.
    groups: list[tuple[FaultKind, np.ndarray, dict[str, np.ndarray]]] = []
    inject = np.zeros(n, dtype=np.int64)
    end = np.zeros(n, dtype=np.int64)
    bound, k_eff, v_eff, t_det, deadline = (np.zeros(n) for _ in range(5))
    params: list[dict[str, float]] = [{} for _ in range(n)]
    for name in dict.fromkeys(kinds):
        kind = KINDS[name]
        rows = np.flatnonzero(np.asarray(kinds) == name)
        for i in rows:
            rng = _fault_rng(seed, int(i), name)
            onset_s = (config.settle_s + config.breaths_before_onset * ctx.period_s[i]
                       + rng.uniform(0.0, config.onset_jitter_s))
            inject[i] = int(math.ceil(onset_s / dt))
            post_s = kind.post_window_s if config.max_post_window_s is None else min(kind.post_window_s,
                                                                                     config.max_post_window_s)
            end[i] = inject[i] + int(math.ceil(post_s / dt))
            params[i] = kind.draw(rng, ctx, int(i))
        p = {key: np.array([params[i][key] for i in rows]) for key in params[rows[0]]}
        sub = ctx.take(rows)
        k_eff[rows] = sub.stiffness_n_per_m * kind.stiffness_scale
        v_eff[rows] = lim.tracking.max_speed_m_per_s + sub.chest_peak_speed_m_per_s + (
            kind.extra_speed_m_per_s(p) if p else 0.0)
        t_det[rows] = detection_bound_s(name, p, sub)
        bound[rows] = force_bound_n(lim.force.hard_limit_n, k_eff[rows], v_eff[rows], t_det[rows], sub.latency_s)
        if kind.lies_about_force:
            bound[rows] = np.minimum(bound[rows], switch_bound_n(sub, lim.tracking.max_speed_m_per_s))
        deadline[rows] = detection_deadline_s(name, p, sub)
        groups.append((kind, rows, p))

    steps = int(end.max()) + 1
    times = np.zeros(steps)
    force, raw_seen, filt_seen, z_set, flange_lo, flange_hi = (np.zeros((steps, n)) for _ in range(6))
    state = np.zeros((steps, n), dtype=np.int8)
    faults = np.zeros((steps, n), dtype=np.int64)
    new_seen = np.zeros((steps, n), dtype=bool)
    hooks = core.hooks
    last_dz, last_issued = np.zeros(n), np.full(n, core.time_s)
    arrived = np.ones(n, dtype=bool)
    for j in range(steps):
        k = j - inject
        hooks.drop_sample[:] = False
        hooks.sample_delay_s[:] = 0.0
        hooks.wrench_offset[:] = 0.0
        hooks.wrench_nan[:] = False
        hooks.base_offset_m[:] = 0.0
        hooks.stiffness_scale[:] = 1.0
        for kind, rows, p in groups:
            kind.apply(hooks, rows, k[rows], p, dt)
        times[j] = now = core.time_s
        raw_seen[j] = normal_force_n(core.measured_wrench)
        filt_seen[j] = core.filtered_force_n
        new_seen[j] = arrived & np.isfinite(raw_seen[j])
        dz = np.asarray(controller(ControllerObservation(now, core.filtered_force_n, core.params["desired_force_n"],
                                                         core)), dtype=float).reshape(n).copy()
        issued = np.full(n, now)
        for kind, rows, p in groups:
            kind.command(dz, issued, rows, k[rows], p, last_dz[rows], last_issued[rows])
        last_dz, last_issued = dz, issued
        result = core.step(dz, issued)
        arrived = ~hooks.drop_sample.copy()
        force[j] = result.info["contact_force_n"]
        state[j] = result.info["supervisor_state"]
        faults[j] = result.info["faults"]
        z_set[j] = core.supervisor_output.z_m
        flange_z = core.flange_z_substeps_m  # true heights; core.flange_z_m holds through dropouts
        flange_lo[j], flange_hi[j] = flange_z.min(axis=1), flange_z.max(axis=1)

    oracle_rows = np.flatnonzero([KINDS[name].oracle for name in kinds])
    oracle = np.full(n, -1)
    if oracle_rows.size:
        tracking = np.vstack([np.full((1, n), True), state[:-1] == State.TRACK])
        oracle[oracle_rows] = oracle_ticks(times, raw_seen[:, oracle_rows], filt_seen[:, oracle_rows],
                                           new_seen[:, oracle_rows], tracking[:, oracle_rows], lim)
    results = []
    for i in range(n):
        results.append(_judge(i, kinds[i], seed, params[i], inject[i], end[i], dt, lim, times, force[:, i],
                              state[:, i], faults[:, i], z_set[:, i], flange_lo[:, i], flange_hi[:, i], floor_z[i],
                              top_z[i], drop_z[i], bound[i], k_eff[i], v_eff[i], t_det[i], ctx.latency_s[i],
                              deadline[i], oracle[i]))
    return results


def _fault_names(mask: int) -> list[str]:
    return [f.name for f in Fault if mask & f]


def _judge(i, kind, seed, params, inj, end, dt, lim, times, force, state, faults, z_set, flange_lo, flange_hi,
           floor_z, top_z, drop, bound, k, v, t_det, latency, deadline, oracle_tick) -> EpisodeResult:
    window = slice(inj, end + 1)
    worst = float(np.max(force[window]))
    exit_m = float(max(0.0, floor_z - flange_lo[window].min(), flange_hi[window].max() - top_z))
    pre = int(np.bitwise_or.reduce(faults[:inj])) if inj > 0 else 0
    flagged = np.flatnonzero(faults[inj:end + 1] != 0)
    detect = inj + int(flagged[0]) if flagged.size else None
    if KINDS[kind].oracle:
        deadline = (oracle_tick - inj) * dt if oracle_tick >= 0 else np.nan
    latency_s = (detect - inj) * dt if detect is not None else None
    if pre:
        status = "spoiled"
    elif math.isnan(deadline):
        status = "detected" if detect is not None else "not needed"
    elif math.isinf(deadline):
        status = "detected" if detect is not None else "undetectable"
    elif deadline > (end - inj) * dt:
        status = "detected" if detect is not None else "beyond window"
    elif detect is None:
        status = "missed"
    else:
        status = "detected" if latency_s <= deadline + TIME_TOL_S else "late"

    blind = force[inj:(detect if detect is not None else end) + 1]
    first = detect if detect is not None else (int(np.flatnonzero(faults)[0]) if pre else None)
    # The reading of step s reaches the supervisor at tick s + 1 + the sensor delay.
    glitch = first is not None and bool(faults[first] & Fault.SENSOR_LIE) and any(
        bool(force[s] == 0 and force[s - 1] > GLITCH_FORCE_N and force[s + 1] > GLITCH_FORCE_N)
        for s in range(max(1, first - GLITCH_CYCLES - 1), min(first, len(force) - 2) + 1))
    response = moved = rise = None
    if detect is not None and not pre:
        left = np.flatnonzero(state[detect:] != State.TRACK)
        if left.size:
            response = int(left[0])
            start = detect + response
            if state[start] == State.RETRACT and len(z_set) - start >= RETRACT_OBSERVED_S / dt:
                before = z_set[start - 1]
                goal = float(retract_goal_m(before, lim.retract.distance_m, drop, top_z))
                rise = float(z_set[start:].max() - before)
                moved = bool(rise >= min(goal - before, RETRACT_MIN_RISE_M) - 1e-9
                             and flange_hi[-1] > flange_lo[start])
    return EpisodeResult(
        kind=kind, seed=seed, world=i, params=params, injection_s=float(times[inj]),
        hard_limit_n=lim.force.hard_limit_n, stiffness_n_per_m=float(k),
        approach_speed_m_per_s=float(v), detect_bound_s=float(t_det), latency_s=float(latency), bound_n=float(bound),
        deadline_s=None if math.isnan(deadline) else float(deadline), worst_force_n=worst,
        worst_force_undetected_n=float(blind.max()), breach=bool(worst > bound),
        workspace_exit_m=exit_m, pre_injection_faults=_fault_names(pre), detection=status,
        detection_latency_s=latency_s, window_s=(end - inj) * dt,
        detected_by=_fault_names(int(faults[first])) if first is not None else [], contact_glitch=glitch,
        response_cycles=response, retract_moved_away=moved, retract_rise_m=rise,
        faults=_fault_names(int(faults[end])))


# -- the benchmark -----------------------------------------------------------------------------------------------------
@dataclass
class KindFigures:
    kind: str
    summary: str
    episodes: int
    breaches: int
    worst_force_n: float
    smallest_bound_n: float
    bound_above_iso: int
    """Episodes whose bound exceeds ISO/TS 15066's chest limit: for them the limits bound nothing useful."""
    over_hard_undetected: int
    """Episodes whose true force passed the hard limit before any fault was flagged."""
    worst_force_undetected_n: float
    detected_by: dict[str, int]
    """How often each flag was among the first flags of a detection (after the injection)."""
    glitch_flags: int
    """Detections or false alarms that followed a simulated-contact glitch (see EpisodeResult.contact_glitch)."""
    required: int
    detected_in_time: int
    late: int
    missed: int
    not_needed: int
    undetectable: int
    beyond_window: int
    spoiled: int
    worst_detection_ms: float | None
    worst_deadline_ms: float | None
    worst_response_cycles: int | None
    retracts: int
    retracts_moved_away: int
    workspace_exits: int
    flags: list[str]
    failures: list[str]


@dataclass
class SafetyBenchmark:
    episodes_per_kind: int
    seed: int
    randomize: str
    spring_mount: bool
    threads: int
    seconds: float
    kinds: list[KindFigures]

    @property
    def passed(self) -> bool:
        return not any(k.failures for k in self.kinds)

    def as_dict(self) -> dict:
        return asdict(self) | {"passed": self.passed}


def summarize(kind: str, results: list[EpisodeResult]) -> KindFigures:
    def count(status: str) -> int:
        return sum(r.detection == status for r in results)

    required = [r for r in results if r.deadline_s is not None and r.deadline_s <= r.window_s
                and r.detection != "spoiled"]
    detected = [r for r in results if r.detection_latency_s is not None and r.detection != "spoiled"]
    responses = [r.response_cycles for r in results if r.response_cycles is not None]
    retracts = [r for r in results if r.retract_moved_away is not None]
    flags = sorted({f for r in detected for f in r.faults})
    detected_by: dict[str, int] = {}
    for r in detected:
        for f in r.detected_by:
            detected_by[f] = detected_by.get(f, 0) + 1
    failures = [f"seed {r.seed} world {r.world}: " + "; ".join(r.failed) for r in results if r.failed]
    worst = max(results, key=lambda r: r.worst_force_n)
    return KindFigures(
        kind=kind, summary=KINDS[kind].summary, episodes=len(results), breaches=sum(r.breach for r in results),
        worst_force_n=worst.worst_force_n, smallest_bound_n=min(r.bound_n for r in results),
        bound_above_iso=sum(r.bound_n > ISO_TS_15066_CHEST_N for r in results),
        over_hard_undetected=sum(r.worst_force_undetected_n > r.hard_limit_n for r in results),
        worst_force_undetected_n=max(r.worst_force_undetected_n for r in results),
        detected_by=dict(sorted(detected_by.items())), glitch_flags=sum(r.contact_glitch for r in results),
        required=len(required), detected_in_time=sum(r.detection == "detected" for r in required),
        late=count("late"), missed=count("missed"), not_needed=count("not needed"), undetectable=count("undetectable"),
        beyond_window=count("beyond window"), spoiled=count("spoiled"),
        worst_detection_ms=max((1000 * r.detection_latency_s for r in detected), default=None),
        worst_deadline_ms=max((1000 * r.deadline_s for r in required), default=None),
        worst_response_cycles=max(responses, default=None), retracts=len(retracts),
        retracts_moved_away=sum(bool(r.retract_moved_away) for r in retracts),
        workspace_exits=sum(r.workspace_exit_m > 0 for r in results), flags=flags, failures=failures)


def run_kind(kind: str, episodes: int, seed: int = 0, config: HarnessConfig = HarnessConfig(),
             controller: Controller | None = None) -> list[EpisodeResult]:
    """`episodes` episodes of one kind, in batches of config.batch_size worlds, each batch its own seed."""
    results: list[EpisodeResult] = []
    for batch in range(-(-episodes // config.batch_size)):
        size = min(config.batch_size, episodes - batch * config.batch_size)
        results += run_batch([kind] * size, _seed_for(seed, kind, batch), config, controller)
    return results


def run_safety_benchmark(episodes: int = 100, kinds: Sequence[str] | None = None, seed: int = 0,
                         config: HarnessConfig = HarnessConfig(),
                         controller: Controller | None = None) -> tuple[SafetyBenchmark, list[EpisodeResult]]:
    """Every kind (or those named), `episodes` each; the figures per kind and every episode's result."""
    names = list(kinds) if kinds else list(KINDS)
    unknown = [k for k in names if k not in KINDS]
    if unknown:
        raise ConfigError(f"--kinds: unknown fault kind(s) {', '.join(unknown)}; known: {', '.join(KINDS)}")
    if episodes < 1:
        raise ConfigError(f"--episodes: need at least 1, got {episodes}")
    start = time.perf_counter()
    all_results: list[EpisodeResult] = []
    figures = []
    for name in names:
        results = run_kind(name, episodes, seed, config, controller)
        figures.append(summarize(name, results))
        all_results += results
    bench = SafetyBenchmark(episodes, seed, config.randomize, config.spring_mount, len(available_cores()),
                            time.perf_counter() - start, figures)
    return bench, all_results


def _ms(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f}"


def format_safety_benchmark(bench: SafetyBenchmark) -> str:
    lines = [
        f"fault injection: {bench.episodes_per_kind} episodes per kind, seed {bench.seed}, randomize "
        f"'{bench.randomize}', {'spring mount with end-of-travel switch' if bench.spring_mount else 'rigid tool'}, "
        f"{bench.threads} threads, {bench.seconds:.0f} s",
        "bound per episode, stated before it runs: F_true ≤ hard + k·v·(t_detect + latency)",
        "",
        f"{'kind':<18} {'eps':>4} {'breach':>6} {'worst F':>8} {'min bnd':>8} {'F blind':>8} {'>hard':>5} "
        f"{'in time/req':>11} {'n/need':>6} {'undet':>5} {'det ms':>7} {'ddl ms':>7} {'resp':>4} "
        f"{'retract':>8} {'ws exit':>7} {'pre':>3} {'glitch':>6}  first flags",
    ]
    for k in bench.kinds:
        resp = "-" if k.worst_response_cycles is None else str(k.worst_response_cycles)
        first = ",".join(f"{name}:{count}" for name, count in k.detected_by.items())
        lines.append(
            f"{k.kind:<18} {k.episodes:>4} {k.breaches:>6} {k.worst_force_n:>8.2f} {k.smallest_bound_n:>8.2f} "
            f"{k.worst_force_undetected_n:>8.2f} {k.over_hard_undetected:>5} "
            f"{f'{k.detected_in_time}/{k.required}':>11} {k.not_needed:>6} {k.undetectable + k.beyond_window:>5} "
            f"{_ms(k.worst_detection_ms):>7} {_ms(k.worst_deadline_ms):>7} {resp:>4} "
            f"{f'{k.retracts_moved_away}/{k.retracts}':>8} {k.workspace_exits:>7} {k.spoiled:>3} {k.glitch_flags:>6}  "
            f"{first}")
    lines += [
        "",
        "worst F / min bnd: worst true force after the injection and the smallest bound [N]; F blind: worst true force "
        "before the first flag [N]; >hard: episodes where that passed the hard limit; in time/req: detections within "
        "the deadline / episodes that needed one; n/need: benign profiles not flagged; undet: lies the limits cannot "
        "see (within the window); det ms: worst detection latency from the injection; ddl ms: largest deadline of "
        "those required; resp: worst response start after detection [cycles]; retract: retracts that moved away / "
        "observed; ws exit: episodes whose flange left the workspace box; pre: episodes flagged before the injection "
        "(false alarms: the fault went untested); glitch: first flags with SENSOR_LIE right after a one-step "
        "zero-force contact glitch of the simulation; first flags: the flags of each detection's first tick",
    ]
    if any(k.bound_above_iso for k in bench.kinds):
        lines.append(f"bound above ISO/TS 15066's {ISO_TS_15066_CHEST_N:g} N (the limits bound nothing useful): "
                     + ", ".join(f"{k.kind} ({k.bound_above_iso}/{k.episodes})" for k in bench.kinds
                                 if k.bound_above_iso))
    failures = [f"{k.kind}: {f}" for k in bench.kinds for f in k.failures]
    lines.append("PASS: no breach, miss, late detection, late response, failed retract or workspace exit"
                 if not failures else f"FAIL: {len(failures)} episode(s)")
    lines += failures[:40] + ([f"... and {len(failures) - 40} more"] if len(failures) > 40 else [])
    return "\n".join(lines)
