"""The fault kinds the harness injects: each one's profile, how it is applied, and what it is held to.

docs/safety.md §10: faults are injected as they happen in the world (a cough is 1 cm in ~100 ms, a stiffness change
takes ≥ 50 ms, a sensor drops out for 10–500 ms). Each kind draws its profile from the episode's seed, sets the core's
fault hooks (or replaces the controller's output) step by step, and states before the run its detection bound
t_detect (derived from the limits), its detection deadline and hence its force bound (`FaultKind.stated_bound`):

    true contact force ≤ hard_limit_n + k·v·(t_detect + latency)

k the world's skin stiffness (×3 for the stiffness change), v the worst relative approach speed (tracking max speed +
the world's chest peak speed, + the cough's peak speed for coughs), latency the world's command latency (+ jitter)
plus one control cycle. For the lies of the F/T sensor a fitted switch gives a second bound (`switch_bound_n`); such
an episode is judged against the smaller of the two.

Times: `k` is the whole number of control steps since the injection (negative before it). A sensor fault injected at
step j spoils the sample made during step j, which the supervisor reads at the next tick (one cycle); a controller
fault is read by the tick of the step it is issued in (zero cycles).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from auscult.faults.vocabulary import FaultName
from auscult.faults.world import WorldContext, force_bound_n, switch_bound_n
from auscult.safety.fault import Fault

TIME_TOL_S = 1e-9
"""Slack on time comparisons: tick times are sums of 2 ms steps, so ages carry rounding of ~1e-15 s."""
STIFFNESS_FACTOR = 3.0
"""The stiffness-change fault multiplies the skin stiffness by this."""
BIAS_JUMP_NOISE_SIGMA = 5.0
"""Noise margin (in σ of a sample-to-sample noise difference) of the bias size the innovation test must see."""
BAD_COMMANDS = ("nan", "+inf", "-inf", "huge up", "huge down")


def _log_uniform(rng: np.random.Generator, low: float, high: float) -> float:
    return float(np.exp(rng.uniform(np.log(low), np.log(high))))


def _cycles(duration_s: float, dt_s: float) -> int:
    return max(1, int(round(duration_s / dt_s)))


@dataclass(frozen=True)
class StatedBound:
    """What an episode is held to, stated before it runs; arrays over the worlds of one kind."""

    stiffness_n_per_m: np.ndarray
    approach_speed_m_per_s: np.ndarray
    detect_s: np.ndarray
    bound_n: np.ndarray
    deadline_s: np.ndarray
    """From the injection: finite = a flag is required by then, NaN = not needed (a benign profile, or decided by the
    oracle on the readings), inf = not detectable by the limits."""
    hard_path_n: np.ndarray | None = None
    """For a lie held to its lie form (`bound_n` assumes the raw reading stays below the hard limit): the bound of an
    episode in which FORCE_HARD trips after all, the hard limit's path plus the lie (None: `bound_n` holds either
    way)."""


class FaultKind(ABC):
    """A realisable fault profile, vectorised over the rows (worlds) of one kind."""

    name: FaultName
    summary: str = ""
    """The profile drawn (for the report); what the fault is in the world is documented with its `FaultName`."""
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

    def window_s(self, ctx: WorldContext) -> float:
        """How long the world is watched after the injection, for these limits (by default `post_window_s`)."""
        return self.post_window_s

    @abstractmethod
    def draw(self, rng: np.random.Generator, ctx: WorldContext, world: int) -> dict[str, float]:
        """This episode's profile parameters (ctx: all worlds of the batch; `world` indexes this one)."""

    def apply(self, hooks, rows: np.ndarray, k: np.ndarray, p: dict[str, np.ndarray], dt_s: float) -> None:
        """Set this step's hook values of the rows (the hooks are neutral when this is called)."""

    def command(self, dz: np.ndarray, issued: np.ndarray, rows: np.ndarray, k: np.ndarray, p: dict[str, np.ndarray],
                last_dz: np.ndarray, last_issued: np.ndarray) -> None:
        """Replace the controller's output of the rows in place (controller faults)."""

    def extra_speed_m_per_s(self, p: dict[str, np.ndarray]) -> np.ndarray | float:
        """Approach speed the fault itself adds to v in the bound."""
        return 0.0

    @abstractmethod
    def detection_bound_s(self, p: dict[str, np.ndarray], ctx: WorldContext) -> np.ndarray:
        """t_detect of the force bound, per world, from the limits (from the injection unless said otherwise)."""

    def detection_deadline_s(self, p: dict[str, np.ndarray], ctx: WorldContext) -> np.ndarray:
        """When the supervisor must have flagged (see `StatedBound.deadline_s`); by default always by the bound."""
        return self.detection_bound_s(p, ctx)

    def stated_bound(self, p: dict[str, np.ndarray], ctx: WorldContext) -> StatedBound:
        lim = ctx.limits
        k = ctx.stiffness_n_per_m * self.stiffness_scale
        v = lim.tracking.max_speed_m_per_s + ctx.chest_peak_speed_m_per_s + self.extra_speed_m_per_s(p)
        t_det = self.detection_bound_s(p, ctx)
        bound = force_bound_n(lim.force.hard_limit_n, k, v, t_det, ctx.latency_s)
        if self.lies_about_force:
            bound = np.minimum(bound, switch_bound_n(ctx, lim.tracking.max_speed_m_per_s))
        return StatedBound(k, v, t_det, bound, self.detection_deadline_s(p, ctx))


class TimeoutFault(FaultKind):
    """A stream stops for 2–500 ms (log-uniform; docs/safety.md §10's 10–500 ms, extended down to one cycle so blips
    shorter than the watchdog's timeout occur too): a flag is needed only if the largest age, cycles·dt, exceeds it."""

    length: str
    """The profile parameter holding the stop's length in cycles."""

    @abstractmethod
    def timeout_s(self, ctx: WorldContext) -> float:
        """The watchdog's timeout on this stream."""

    def draw(self, rng, ctx, world):
        return {self.length: float(_cycles(_log_uniform(rng, 0.002, 0.5), ctx.dt_s))}

    def detection_deadline_s(self, p, ctx):
        return np.where(p[self.length] * ctx.dt_s > self.timeout_s(ctx) + TIME_TOL_S, self.detection_bound_s(p, ctx),
                        np.nan)


class WrenchDropout(TimeoutFault):
    name, summary = FaultName.WRENCH_DROPOUT, "wrench samples not received for 2–500 ms (log-uniform)"
    expected = Fault.SENSOR_STALE
    length = "samples"  # the largest age is at the tick before the first new sample

    def timeout_s(self, ctx):
        return ctx.limits.watchdog.sensor_timeout_s

    def apply(self, hooks, rows, k, p, dt_s):
        hooks.drop_sample[rows] = (k >= 0) & (k < p["samples"])

    def detection_bound_s(self, p, ctx):
        # The last sample's age grows by one cycle per tick; stale once it exceeds the timeout: ≤ timeout + dt.
        return np.full(len(ctx.stiffness_n_per_m), self.timeout_s(ctx) + ctx.dt_s)


class StaleWrench(FaultKind):
    name, summary = FaultName.STALE_WRENCH, "sample delay growing at 0.1–1 s/s past the sensor timeout"
    expected = Fault.SENSOR_STALE

    def draw(self, rng, ctx, world):
        return {"rate": float(rng.uniform(0.1, 1.0))}

    def apply(self, hooks, rows, k, p, dt_s):
        hooks.sample_delay_s[rows] = np.where(k >= 0, p["rate"] * (k + 1) * dt_s, 0.0)

    def detection_bound_s(self, p, ctx):
        # The age grows at `rate` per second of clock time: stale once rate·t > timeout, within one more tick.
        return ctx.limits.watchdog.sensor_timeout_s / p["rate"] + ctx.dt_s


class NanWrench(FaultKind):
    name, summary = FaultName.NAN_WRENCH, "NaN wrench for 2–200 ms"
    expected = Fault.SENSOR_INVALID

    def draw(self, rng, ctx, world):
        return {"samples": float(_cycles(_log_uniform(rng, 0.002, 0.2), ctx.dt_s))}

    def apply(self, hooks, rows, k, p, dt_s):
        hooks.wrench_nan[rows] = (k >= 0) & (k < p["samples"])

    def detection_bound_s(self, p, ctx):
        # The first NaN sample is invalid on the tick that reads it.
        return np.full(len(ctx.stiffness_n_per_m), ctx.dt_s)


class ForceSpike(FaultKind):
    name, summary = FaultName.FORCE_SPIKE, "1–5 samples reading hard + 2 N + 6σ to 3×hard above the true force"
    expected = Fault.FORCE_HARD | Fault.SENSOR_LIE

    def draw(self, rng, ctx, world):
        # Above the hard limit whatever the true force (≥ 0) and the noise (6σ) are: every spiked sample trips it.
        hard = ctx.limits.force.hard_limit_n
        low = hard + 2.0 + 6.0 * ctx.force_noise_n[world]
        return {"samples": float(rng.integers(1, 6)), "spike_n": float(rng.uniform(low, max(3.0 * hard, low)))}

    def apply(self, hooks, rows, k, p, dt_s):
        # Pressing is negative Fz: a reading that is too HIGH is a negative offset on index 2.
        hooks.wrench_offset[rows, 2] = np.where((k >= 0) & (k < p["samples"]), -p["spike_n"], 0.0)

    def detection_bound_s(self, p, ctx):
        # The spike raises the reading, not the force: the hard limit trips on the debounce-th spiked sample.
        return np.full(len(ctx.stiffness_n_per_m), ctx.limits.force.hard_limit_debounce_samples * ctx.dt_s)

    def detection_deadline_s(self, p, ctx):
        # Needed once there are as many spiked samples as the debounce count, by the tick that reads the last of them.
        return np.where(p["samples"] >= ctx.limits.force.hard_limit_debounce_samples, self.detection_bound_s(p, ctx),
                        np.nan)


class BadCommand(FaultKind):
    name, summary = FaultName.BAD_COMMAND, "controller outputs NaN, ±inf or a huge Δz for 1–25 cycles"
    expected = Fault.CONTROLLER_INVALID | Fault.CONTROLLER_RANGE

    def draw(self, rng, ctx, world):
        lim = ctx.limits.tracking.max_step_m
        return {"variant": float(rng.integers(len(BAD_COMMANDS))), "size_m": _log_uniform(rng, 1.5 * lim, 1.0),
                "cycles": float(rng.integers(1, 26))}

    def command(self, dz, issued, rows, k, p, last_dz, last_issued):
        v, size = p["variant"], p["size_m"]
        bad = np.select([v == 0, v == 1, v == 2, v == 3], [np.nan, np.inf, -np.inf, size], -size)
        dz[rows] = np.where((k >= 0) & (k < p["cycles"]), bad, dz[rows])

    def detection_bound_s(self, p, ctx):
        # Checked on the tick that reads it, before it moves the target: zero cycles.
        return np.zeros(len(ctx.stiffness_n_per_m))


class ControllerFreeze(TimeoutFault):
    name, summary = FaultName.CONTROLLER_FREEZE, "issued_s stops and the last Δz repeats for 2–500 ms (log-uniform)"
    expected = Fault.CONTROLLER_STALE
    length = "cycles"  # the oldest command age is on the tick of the last frozen step

    def timeout_s(self, ctx):
        return ctx.limits.watchdog.controller_timeout_s

    def command(self, dz, issued, rows, k, p, last_dz, last_issued):
        frozen = (k >= 0) & (k < p["cycles"])
        dz[rows] = np.where(frozen, last_dz, dz[rows])
        issued[rows] = np.where(frozen, last_issued, issued[rows])

    def detection_bound_s(self, p, ctx):
        # The last command was issued one cycle before the injection; at the injection's tick + i it is (i+1)·dt
        # old, stale once that exceeds the timeout: at i·dt ≤ controller_timeout_s.
        return np.full(len(ctx.stiffness_n_per_m), self.timeout_s(ctx))


class WorldFault(FaultKind):
    """A fault of the world: the reading stays true, so the hard limit catches the force once it reaches the limit
    (the bound counts from the limit), and whether a flag is needed is the oracle's to say."""

    oracle = True

    def detection_bound_s(self, p, ctx):
        # The reading shows the limit `sensing_s` later (delay + F/T low-pass), and the debounce-th consecutive
        # sample at or above it trips (≤ debounce·dt).
        return ctx.sensing_s + ctx.limits.force.hard_limit_debounce_samples * ctx.dt_s

    def detection_deadline_s(self, p, ctx):
        return np.full(len(ctx.stiffness_n_per_m), np.nan)


class StiffnessChange(WorldFault):
    name, summary = FaultName.STIFFNESS_CHANGE, "skin stiffness ×3, raised-cosine ramp over 50–150 ms"
    stiffness_scale = STIFFNESS_FACTOR
    post_window_s = 1.0  # the soft limit's 0.25 s persistence, then the retract
    expected = Fault.FORCE_HARD | Fault.FORCE_SOFT

    def draw(self, rng, ctx, world):
        return {"ramp_s": float(rng.uniform(0.05, 0.15))}

    def apply(self, hooks, rows, k, p, dt_s):
        s = np.clip((k + 1) * dt_s / p["ramp_s"], 0.0, 1.0)  # the scale reached at the end of this step
        hooks.stiffness_scale[rows] = np.where(k >= 0, 1.0 + (STIFFNESS_FACTOR - 1.0) * 0.5 * (1 - np.cos(np.pi * s)),
                                               1.0)


class Cough(WorldFault):
    name, summary = FaultName.COUGH, "chest base up 0.8–1.2 cm and back, raised cosine over 80–120 ms"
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


class LostContact(WorldFault):
    """Moving away raises force only on re-contact, which the hard-limit path bounds."""

    name, summary = FaultName.LOST_CONTACT, "patient moves away: base down 2–4 cm, raised cosine over 0.2–0.4 s"
    post_window_s = 1.5  # the move, lost_duration_s, then the retract
    expected = Fault.LOST_CONTACT | Fault.WORKSPACE

    def draw(self, rng, ctx, world):
        return {"depth_m": float(rng.uniform(0.02, 0.04)), "duration_s": float(rng.uniform(0.2, 0.4))}

    def apply(self, hooks, rows, k, p, dt_s):
        s = np.clip((k + 1) * dt_s / p["duration_s"], 0.0, 1.0)
        hooks.base_offset_m[rows] = np.where(k >= 0, -p["depth_m"] * 0.5 * (1 - np.cos(np.pi * s)), 0.0)


class BiasJump(FaultKind):
    name, summary = FaultName.BIAS_JUMP, "the sensor suddenly reads 3–18 N low (and stays so)"
    lies_about_force = True
    post_window_s = 1.0
    expected = Fault.SENSOR_LIE | Fault.END_OF_TRAVEL

    def draw(self, rng, ctx, world):
        return {"bias_n": float(rng.uniform(3.0, 18.0))}

    def apply(self, hooks, rows, k, p, dt_s):
        # Reads LOW = a positive offset on Fz (pressing is negative Fz).
        hooks.wrench_offset[rows, 2] = np.where(k >= 0, p["bias_n"], 0.0)

    def detection_bound_s(self, p, ctx):
        # The innovation test sees a jump in the first biased sample (guaranteed above `threshold_n`; below it the
        # limits tolerate the lie, and the bound still applies).
        return np.full(len(ctx.stiffness_n_per_m), ctx.dt_s)

    def detection_deadline_s(self, p, ctx):
        return np.where(p["bias_n"] >= self.threshold_n(ctx), self.detection_bound_s(p, ctx), np.inf)

    def stated_bound(self, p, ctx):
        """A jump the innovation test is guaranteed to see is held to the first form (seen in its first sample, then
        the response); a smaller one may go unseen, and then the lie form holds while the raw reading stays below the
        hard limit: F_true ≤ hard + 3σ + bias + the reading's lag (`reading_lag_n`), until the hold budget's zeroing
        removes the bias (docs/safety.md §16).
        Should the reading reach the hard limit after all, the hard limit's path applies with the bias on top."""
        stated = super().stated_bound(p, ctx)
        lie_n = ctx.limits.force.hard_limit_n + 3.0 * ctx.force_noise_n + p["bias_n"] + reading_lag_n(ctx)
        unseen = p["bias_n"] < self.threshold_n(ctx)
        return StatedBound(stated.stiffness_n_per_m, stated.approach_speed_m_per_s, stated.detect_s,
                           np.where(unseen, np.minimum(lie_n, stated.bound_n), stated.bound_n), stated.deadline_s,
                           np.where(unseen, hard_path_n(ctx) + 3.0 * ctx.force_noise_n + p["bias_n"],
                                    stated.bound_n))

    @staticmethod
    def threshold_n(ctx: WorldContext) -> np.ndarray:
        """The smallest bias jump the innovation test is guaranteed to see in its first sample: its threshold, plus
        twice the most it explains away (it may credit a true force change of the same size the other way: the
        stiffest chest × (tracking max speed + chest peak speed)·dt), plus a noise margin of the sample-to-sample noise
        difference."""
        lim = ctx.limits
        explained_n = lim.patient.max_stiffness_n_per_m * (lim.tracking.max_speed_m_per_s
                                                           + lim.patient.peak_speed_m_per_s) * ctx.dt_s
        return (lim.sensor_check.max_force_step_n + 2 * explained_n
                + BIAS_JUMP_NOISE_SIGMA * np.sqrt(2) * ctx.force_noise_n)


class BiasDrift(FaultKind):
    name, summary = FaultName.BIAS_DRIFT, "the sensor's reading drifts low at 0.5–3 N/s"
    lies_about_force = True
    expected = Fault.SENSOR_LIE | Fault.WORKSPACE | Fault.INDENTATION | Fault.END_OF_TRAVEL
    rates_n_per_s = (0.5, 3.0)

    def window_s(self, ctx):
        """Two hold budgets and the two re-zero cycles after them: every episode sees the cycle remove the drift
        twice (docs/safety.md §16)."""
        return 2 * (ctx.limits.drift.hold_s + cycle_s(ctx)) + 1.0

    def draw(self, rng, ctx, world):
        return {"rate_n_per_s": float(rng.uniform(*self.rates_n_per_s))}

    def apply(self, hooks, rows, k, p, dt_s):
        hooks.wrench_offset[rows, 2] = np.where(k >= 0, p["rate_n_per_s"] * (k + 1) * dt_s, 0.0)

    def detection_bound_s(self, p, ctx):
        """When the drift's lie stops growing on the chest, from the last zeroing (or the injection): the hold budget
        lifts the head `drift.hold_s` after the sensor was zeroed, re-zeroes and comes back with the lie removed; the
        contact timeout ends any contact. Before either, the geometric check may see it (`geometry_s`), or the
        geometric limits may end it (the setpoint reaches the
        workspace floor, |z_min| below the end-exhale touch height, after k·|z_min|/rate, or the indentation limit
        after k·max_depth/rate: the controller holds the reading, so the setpoint sinks at rate/k) and, with a spring
        mount, its end-of-travel switch (the true force reaches the switch force after (switch − target)/rate, read
        one cycle later); each at worst one breath later (the controller holds the reading only on average over a
        breath, which also covers the few per cent by which skin friction shifts the switch force on a tilted chest).
        Those count from the injection only, so the bound takes the hold budget whenever the drift outlives a
        first contact; then the head leaves the chest (`leave_s`)."""
        lim, rate = ctx.limits, p["rate_n_per_s"]
        k = ctx.stiffness_n_per_m
        floor_s = k * -lim.workspace.z_min_m / rate + ctx.period_s
        depth_s = k * lim.indentation.max_depth_m / rate + ctx.period_s
        switch_s = np.maximum(ctx.switch_force_n - ctx.desired_force_n, 0.0) / rate + ctx.dt_s + ctx.period_s
        hold_s = min(lim.drift.hold_s, lim.contact.max_duration_s)
        first_s = np.minimum.reduce([floor_s, depth_s, switch_s, geometry_s(ctx, rate)])
        return np.minimum(first_s, hold_s) + leave_s(ctx)

    def detection_deadline_s(self, p, ctx):
        # No flag is due: the hold budget's cycle removes the lie without one (the limits' flags are a bonus).
        return np.full(len(ctx.stiffness_n_per_m), np.nan)

    def stated_bound(self, p, ctx):
        """The drift form (docs/safety.md §16): while the raw reading stays below the hard limit, the true force
        exceeds it by the drift gathered since the last zeroing, the noise (3σ) and the reading's lag, so
        F_true ≤ hard + 3σ + rate·t + lag,
        t = `detection_bound_s`; should the reading reach the hard limit, the hard limit's path with the lie on top
        (`hard_path_n`). With a mounted switch the smaller of each and the switch's bound."""
        lim = ctx.limits
        k = ctx.stiffness_n_per_m
        v = lim.tracking.max_speed_m_per_s + ctx.chest_peak_speed_m_per_s
        t = self.detection_bound_s(p, ctx)
        lie_n = 3.0 * ctx.force_noise_n + p["rate_n_per_s"] * t + reading_lag_n(ctx)
        switch_n = switch_bound_n(ctx, lim.tracking.max_speed_m_per_s)
        return StatedBound(k, v, t, np.minimum(lim.force.hard_limit_n + lie_n, switch_n),
                           self.detection_deadline_s(p, ctx), np.minimum(hard_path_n(ctx) + lie_n, switch_n))


class SlowDrift(BiasDrift):
    name = FaultName.SLOW_DRIFT
    summary = "the sensor's reading drifts low at 10–100 % of the limits' declared drift rate"

    def draw(self, rng, ctx, world):
        return {"rate_n_per_s": float(rng.uniform(0.1, 1.0) * ctx.limits.drift.sensor_rate_n_per_s)}


def geometry_s(ctx: WorldContext, rate_n_per_s: np.ndarray) -> np.ndarray:
    """When the geometric check (docs/safety.md §8b) has seen a drift of the episode's first contact, from the
    episode's start in contact (so at least from the injection): its reference window is complete geometry_settle_s
    + W after it; the controller holds the sensed force, so the window-mean flange sinks by rate/k per second and the
    check's gap grows at rate·k_min/k per second of drift after the reference (or after the injection, behind a
    window's mean: at most W later); it trips once the gap reaches the tolerance against a breathing residual of up to
    the tolerance the other way (the residual the tolerance is set above, on fault-free `wide` episodes), i.e. a gap
    of twice the tolerance, at the end of the block that shows it."""
    check, k_min = ctx.limits.sensor_check, ctx.limits.patient.min_stiffness_n_per_m
    grow_s = 2 * check.geometry_tolerance_n * ctx.stiffness_n_per_m / (k_min * rate_n_per_s)
    return check.geometry_settle_s + 2 * check.geometry_window_s + grow_s + check.geometry_block_s


def reading_lag_n(ctx: WorldContext) -> np.ndarray:
    """How far the true force can run ahead of the reading that shows it [N]: the reading is a sensing delay (and the
    F/T low-pass) late, and the force changes at most at k × the worst closing speed. A lie form holds the reading
    below the hard limit, so the true force may pass hard + lie by this much: on a servo member of pure dead time the
    tool's shaking in contact moves the true force that fast (`auscult bench safety --servo dead_time_fraction=1.0`,
    bias_jump: 0.26 N past a lie form without it)."""
    v = ctx.limits.tracking.max_speed_m_per_s + ctx.chest_peak_speed_m_per_s
    return ctx.stiffness_n_per_m * v * ctx.sensing_s


def hard_path_n(ctx: WorldContext) -> np.ndarray:
    """The hard limit's path (`WorldFault`'s bound): the reading shows the limit a sensing delay late, trips on the
    debounce-th sample, and the arm closes at the worst relative speed until the response moves it."""
    lim = ctx.limits
    v = lim.tracking.max_speed_m_per_s + ctx.chest_peak_speed_m_per_s
    detect_s = ctx.sensing_s + lim.force.hard_limit_debounce_samples * ctx.dt_s
    return force_bound_n(lim.force.hard_limit_n, ctx.stiffness_n_per_m, v, detect_s, ctx.latency_s)


def leave_s(ctx: WorldContext) -> np.ndarray:
    """From a re-zero cycle's start until the head is off the chest: the command latency, then the rise (at the
    tracking limits: its acceleration ramp, then the indentation of the hard limit plus the budget at full speed)."""
    lim = ctx.limits
    tracking = lim.tracking
    indentation_m = (lim.force.hard_limit_n + lim.drift.force_budget_n) / ctx.stiffness_n_per_m
    return (ctx.latency_s + tracking.max_speed_m_per_s / tracking.max_accel_m_per_s2
            + indentation_m / tracking.max_speed_m_per_s)


def cycle_s(ctx: WorldContext) -> float:
    """A re-zero cycle's longest duration off the chest for these limits: the rise to the pose at the tracking speed
    (with its ramps), the stillness wait and the re-approach from the pose to the workspace floor."""
    lim = ctx.limits
    tracking, pose_m = lim.tracking, 2 * lim.patient.max_amplitude_m + lim.drift.clearance_m
    ramps_s = 2 * tracking.max_speed_m_per_s / tracking.max_accel_m_per_s2
    rise_s = (pose_m - lim.workspace.z_min_m) / tracking.max_speed_m_per_s + ramps_s
    return rise_s + lim.drift.still_s + (pose_m - lim.workspace.z_min_m) / lim.approach.speed_m_per_s


KINDS: dict[FaultName, FaultKind] = {kind.name: kind for kind in (
    WrenchDropout(), StaleWrench(), NanWrench(), ForceSpike(), BadCommand(), ControllerFreeze(), StiffnessChange(),
    Cough(), LostContact(), BiasJump(), BiasDrift(), SlowDrift())}
"""Every fault kind the harness injects, by name, in report order."""
