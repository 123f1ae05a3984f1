"""PI force control plus a predictive feed-forward of the breathing surface over the command latency.

The strongest classical competitor (docs/architecture.md's 1-D study: it holds the band at 35 ms where feedback alone
cannot). Each step the undeformed surface height is estimated from what the robot measures,

    ŝ = P_z + F / k̂_s     (tool height relative to contact onset + indentation at an assumed stiffness
                           k̂_s = stiffness_scale · k̂, k̂ the nominal stiffness),

passed through a first-order low-pass of time constant `lowpass_s`, then a polynomial of degree `fit_degree` is
fitted by least squares to it over the last `fit_window_s` and extrapolated H = latency + lowpass_s +
horizon_extra_s ahead — the time a command now takes to reach the skin plus the low-pass's lag. The setpoint is

    z_cmd = g·ŝ(t + H) − f_d / k̂_s + c,   c_k = c_{k−1} + K_p·(e_k − e_{k−1}) + K_i·dt·e_k   (e = F − f_d)

with the PI correction c designed like auscult.controllers.pi (it removes the bias a wrong k̂ leaves) and Δz the
step from the controller's own last setpoint to z_cmd, clipped to the action bound. A short window fails on noisy
force (a quadratic over 40 ms held ~50 % of steps in band in the 1-D study, over 150–400 ms ~100 %), so the window is
tuned within 150–400 ms. The fit is a fixed linear filter: its weights are computed once per world.

Why the low-pass and the stiffness scale: ŝ is the surface only when k̂_s equals the patient's stiffness and the force
is in step with the position. Otherwise ŝ still contains (1 − k/k̂_s)·P_z and the skin damping's lead, so the
extrapolator — whose gain peaks at 2–3 between 1 and 10 Hz — closes a loop on the controller's own motion. On a soft
patient (k = 1500 N/m against k̂ = 3800 N/m) or through the arm–contact mode near 40 Hz that loop can ring; the
low-pass and a k̂_s below k̂ trade prediction accuracy for its stability, and the tuning chooses the trade.

The stiffness adaptation (`stiffness_adaptation_s` > 0, off by default) removes the cause instead: a ring is its
own excitation. In a band above the breath (1.5–8 Hz, both the flange height and the force) the chest is all but
still, so there F ≈ −k·P_z, and an exponentially forgotten least-squares fit of the two gives k. It is
fitted from the contact onset and believed only while the band-passed motion exceeds `adaptation_motion_m` RMS (the
breath's motion entering the band as the band-pass starts at the onset moves the flange with no force change and
biases k towards 0: believed, it turned quiet mostly-dead-time members into rings) and only while that motion swings
from one side to the other twice within a period of the band's lower edge (a fast deep breath leaks through the edge
as a slow swing, with the force all but still), and held otherwise; k̂_s follows
it within [¼, 2½] × k̂. While the loop tracks quietly nothing changes; a ring on a soft patient drives k̂_s to the patient's k,
where the extrapolator no longer sees its own motion.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field

from auscult.compiled import kernel
from auscult.controllers.config import BaselineConfig, TuneRange
from auscult.controllers.context import ControllerContext, ForceReading
from auscult.controllers.latency_fit import LatencyFit


class PIFeedforwardConfig(BaselineConfig):
    """Surface predictor and PI correction."""

    fit_window_s: Annotated[float, Field(gt=0, description=(
        "length of the surface-height history fitted [s]; designed 0.25, inside the 150–400 ms that worked in "
        "the 1-D study")), TuneRange(0.15, 0.4, log=False)] = 0.25
    fit_degree: Annotated[int, Field(ge=0, le=3, description=(
        "degree of the fitted polynomial [-]; designed 2 (a quadratic follows the breath's curvature)")),
        TuneRange(1, 2, log=False)] = 2
    lowpass_s: Annotated[float, Field(ge=0, description=(
        "time constant of the low-pass on ŝ before the fit [s]; designed 0.02: −12 dB at the ≈ 40 Hz arm–contact "
        "mode, 0.03 rad of lag at a 4 s breath (added to the horizon)")), TuneRange(0.0, 0.04, log=False)] = 0.02
    stiffness_scale: Annotated[float, Field(gt=0, description=(
        "k̂_s / k̂, the stiffness assumed for the indentation [-]; designed 1")),
        TuneRange(0.5, 1.2, log=False)] = 1.0
    horizon_extra_s: Annotated[float, Field(ge=0, description=(
        "prediction horizon beyond the command latency [s]; designed 0.008: the sensor delay (2 ms) and the force "
        "filter's lag, plus the 4 ms lookahead the servo model once added on top of the latency (it is inside the "
        "latency now, and retuning on this model kept 0.008)")), TuneRange(0.0, 0.03, log=False)] = 0.008
    feedforward_gain: Annotated[float, Field(gt=0, description=(
        "g, share of the predicted surface motion fed forward [-]; designed 1")),
        TuneRange(0.4, 1.2, log=False)] = 1.0
    force_pole_rad_per_s: Annotated[float, Field(gt=0, description=(
        "closed-loop pole of the PI correction [rad/s]; designed 5: slow, the feed-forward does the tracking")),
        TuneRange(0.5, 30.0)] = 5.0
    kp_stiffness_ratio: Annotated[float, Field(ge=0, description=(
        "k̂·K_p of the PI correction [-]; designed 0.01")), TuneRange(0.001, 0.1)] = 0.01
    stiffness_adaptation_s: Annotated[float, Field(ge=0, description=(
        "forgetting time constant of the stiffness fit above the breath [s]; 0: off (k̂_s fixed), as designed and "
        "tuned"))] = 0.0
    adaptation_motion_m: Annotated[float, Field(gt=0, description=(
        "band-passed flange motion (RMS) above which the stiffness fit is believed [m]; designed 0.00035: above "
        "the 0.2–0.25 mm a breath's motion puts into the band at the contact onset (k read 40 % low from it)"))
    ] = 0.00035
    latency_identification_s: Annotated[float, Field(ge=0, description=(
        "window of tracking over which the command latency is identified from the setpoints and the measured "
        "flange (auscult.controllers.latency_fit) [s]; 0: off (the latency told is used), as designed and tuned"))
    ] = 0.0
    identification_offset_s: Annotated[float, Field(ge=0, description=(
        "taken off the identified round trip to give the latency the horizon is built on [s]; designed 0.004: "
        "the simulator's flange reading has no delay of its own, so 0 is its unbiased latency, but on the `servo` "
        "grid 4 ms shorter held the worst cell at 98.3 % where 0 held 95.5 % (the designed horizon_extra_s was "
        "tuned at a told latency); on an arm the joint state's own delay is in the round trip too"))] = 0.004
    curvature_share: Annotated[float, Field(ge=0, le=1, description=(
        "share of the fitted polynomial's terms above the line that the extrapolation keeps [-]; 1: all of them, as "
        "designed and tuned. The quadratic follows the breath's curvature on the paper patient, and the same curvature "
        "extrapolated 40–70 ms ahead amplifies noise and rings on soft, noisy chests: 0.7 held `wide` at 19.1 % where "
        "1 held 14.5 % (the identifying file), with every `servo` cell ≥ 99.2 % and the paper grid unchanged (99.7 %)"))
    ] = 1.0
    prediction_ramp_s: Annotated[float, Field(ge=0, description=(
        "time after the hand-over over which the feed-forward's extrapolation grows from none to all of it [s]; 0: "
        "all of it from the first step, as designed and tuned. At the hand-over the fit window holds one estimate "
        "copied, so the first real samples read as a kink that the quadratic extrapolates steeply: at 60 ms, 90 % "
        "dead time the designed step pressed to 13.3 N for a 5 N target and swung down to 1.5 N, 1.0 s peaked at "
        "6.7 N and stayed above 4 N"))] = 0.0


IDENTIFICATION_EVERY_STEPS = 50
"""Control steps between latency estimates (0.1 s at 500 Hz): each one aligns a whole window."""
IDENTIFICATION_MAX_LAG_S = 0.1
"""Longest round trip the identification considers [s]: above the family's 60 ms plus its observation delays."""
IDENTIFICATION_SLEW_S_PER_S = 0.02
"""The latency used moves toward the identified one at most this fast [s/s]: a horizon that jumps jumps the
target by the surface's speed × the change (0.2 mm for 15 ms of a 15 mm/s breath)."""
IDENTIFICATION_MIN_MOTION_M = 0.001
"""RMS of the measured height over the window below which nothing is identified [m] (a ±1 cm breath: 7 mm)."""


def extrapolation_weights(window_steps: int, dt_s: float, degree: int, horizon_s: np.ndarray) -> np.ndarray:
    """(N, window_steps) weights w such that w·samples (newest first) is the least-squares polynomial of `degree`
    through the samples, evaluated `horizon_s` (N,) after the newest one."""
    t = -dt_s * np.arange(window_steps)
    scale = max(dt_s * window_steps, 1e-9)  # fit in units of the window: well conditioned
    fit = np.linalg.pinv(np.vander(t / scale, degree + 1, increasing=True))  # (degree+1, window)
    powers = np.vander(np.asarray(horizon_s, dtype=float) / scale, degree + 1, increasing=True)  # (N, degree+1)
    return powers @ fit


ADAPTATION_BAND_HZ = (1.5, 8.0)
"""The band the stiffness is fitted in [Hz], each edge three cascaded first-order stages: the ring a fixed k̂ starts
on a 1500 N/m patient is ~2 Hz (passed at 0.5); a 4 s ±1 cm breath leaks 0.05 mm (a 2 Hz second-order high-pass
let 0.16 mm through and k came out 9 % low); above the band, the tool's inertia (m·ω² passes k near 10 Hz) and a
mostly-dead-time servo's shaking (tens of Hz) would read as a stiffness (a high-pass alone ended 8 of 24 episodes of
the `servo` grid's 90 %-dead-time cells)."""
ADAPTATION_STAGES = 3
ADAPTED_STIFFNESS_RATIO = (0.25, 2.5)
"""k̂_s / k̂ the adaptation may reach [-]: a fit on a noisy window never leaves the plausible patients."""


class _BandPass:
    """ADAPTATION_STAGES first-order high-passes, then as many low-passes, per world, over ADAPTATION_BAND_HZ: the
    state the fit's kernel (`_fit_step`) advances."""

    def __init__(self, n: int, dt_s: float):
        low_hz, high_hz = ADAPTATION_BAND_HZ
        tau_high_s, tau_low_s = 1.0 / (2 * np.pi * low_hz), 1.0 / (2 * np.pi * high_hz)
        self.keep_high = tau_high_s / (tau_high_s + dt_s)
        self.keep_low = float(np.exp(-dt_s / tau_low_s))
        self.x = np.full((ADAPTATION_STAGES, n), np.nan)
        self.high = np.zeros((ADAPTATION_STAGES, n))
        self.low = np.zeros((ADAPTATION_STAGES, n))


ADAPTATION_ONSET_SHARE = 0.5
"""The fit starts at contact: the first reading above this share of the desired force [-] (before it the approach's
motion, with no force, would read as k = 0)."""


class StiffnessFit:
    """k from F ≈ −k·P_z above the breath, from contact onset, exponentially forgotten; NaN until the motion there is
    large enough.

    One step is one compiled call (`_fit_step`): on numpy it was ~60 calls on (N,) arrays, ~0.15 ms of the robot's
    2 ms cycle in dispatch alone for one arm, and the same arithmetic, elementwise, in the same order."""

    def __init__(self, n: int, dt_s: float, forget_s: float, motion_m: float):
        self._keep = float(np.exp(-dt_s / forget_s))
        self._motion_sq = motion_m**2
        self._height, self._force = _BandPass(n, dt_s), _BandPass(n, dt_s)
        self._sxx, self._sxy = np.zeros(n), np.zeros(n)
        self._touched = np.zeros(n, dtype=bool)  # the contact onset was seen
        self._dt_s, self._hysteresis_m = dt_s, 0.5 * motion_m
        self._since_onset_s = np.zeros(n)
        self._side = np.zeros(n)  # +1 / −1: which side of ± the hysteresis the band-passed motion was last on
        self._turns_s = np.full((2, n), -np.inf)  # when it last changed side, and the time before

    def reset(self, mask: np.ndarray) -> None:
        mask = np.ascontiguousarray(mask, dtype=bool)
        if mask.shape != self._sxx.shape:  # the kernel indexes the state by the mask's worlds
            raise ValueError(f"the fit holds {self._sxx.shape} worlds, got a mask of shape {mask.shape}")
        h, f = self._height, self._force
        _restart(mask, h.x, h.high, h.low, f.x, f.high, f.low, self._since_onset_s, self._side, self._turns_s)
        self._sxx[mask] = self._sxy[mask] = 0.0
        self._touched[mask] = False

    def __call__(self, height_m: np.ndarray, force_n: np.ndarray, desired_n: np.ndarray) -> np.ndarray:
        inputs = [np.ascontiguousarray(x, dtype=float) for x in (height_m, force_n, desired_n)]
        if any(x.shape != self._sxx.shape for x in inputs):  # the kernel indexes the state by the inputs' worlds
            raise ValueError(f"the fit holds {self._sxx.shape} worlds, got inputs of shapes "
                             f"{[x.shape for x in inputs]}")
        k = np.empty(self._sxx.shape)
        h, f = self._height, self._force
        _fit_step(*inputs, h.keep_high, h.keep_low, h.x, h.high, h.low, f.x, f.high, f.low, self._keep,
                  self._motion_sq, self._hysteresis_m, self._dt_s, self._touched, self._sxx, self._sxy,
                  self._since_onset_s, self._side, self._turns_s, k)
        return k


@kernel
def _restart_world(i, hx, hhigh, hlow, fx, fhigh, flow, since_onset, side, turns):
    """World i's band-passes at rest and its ring test's clock started afresh (a reset, and the contact onset)."""
    for stage in range(hx.shape[0]):
        hx[stage, i] = fx[stage, i] = math.nan
        hhigh[stage, i] = hlow[stage, i] = fhigh[stage, i] = flow[stage, i] = 0.0
    since_onset[i], side[i] = 0.0, 0.0
    turns[0, i] = turns[1, i] = -math.inf


@kernel
def _restart(mask, hx, hhigh, hlow, fx, fhigh, flow, since_onset, side, turns):
    for i in range(mask.size):
        if mask[i]:
            _restart_world(i, hx, hhigh, hlow, fx, fhigh, flow, since_onset, side, turns)


@kernel
def _band_pass(value, i, keep_high, keep_low, x, high, low):
    """One step of world i's `_BandPass` on value: the output."""
    for stage in range(x.shape[0]):
        prev = value if math.isnan(x[stage, i]) else x[stage, i]  # a new episode starts at rest
        high[stage, i] = keep_high * (high[stage, i] + value - prev)
        x[stage, i] = value
        value = high[stage, i]
    for stage in range(low.shape[0]):
        low[stage, i] = value + keep_low * (low[stage, i] - value)
        value = low[stage, i]
    return value


@kernel
def _fit_step(height, force, desired, keep_high, keep_low, hx, hhigh, hlow, fx, fhigh, flow, keep, motion_sq,
              hysteresis, dt, touched, sxx, sxy, since_onset, side, turns, k):
    """`StiffnessFit.__call__` for every world, k[i] its result. The ring test: whether the band's motion swung from
    one side of ± hysteresis to the other twice within one period of the band's lower edge (a ring does, a fast deep
    breath leaking through the edge does not: a 2 s ±15 mm breath leaks 0.5–0.9 mm, and a fit believed on it read a
    3800 N/m chest as 600 N/m)."""
    for i in range(height.size):
        if not touched[i] and force[i] > ADAPTATION_ONSET_SHARE * desired[i]:  # the onset: the fit starts at rest
            _restart_world(i, hx, hhigh, hlow, fx, fhigh, flow, since_onset, side, turns)
            touched[i] = True
        x = _band_pass(height[i], i, keep_high, keep_low, hx, hhigh, hlow)
        y = _band_pass(force[i], i, keep_high, keep_low, fx, fhigh, flow)
        # From the onset on, at once: the band-pass starts there at rest, and the ring a fixed k̂ starts on a soft
        # patient grows within 0.5 s (a fit that waited 0.5 s for the band-pass to settle came too late).
        if touched[i]:
            sxx[i] = keep * sxx[i] + (1 - keep) * x * x
            sxy[i] = keep * sxy[i] + (1 - keep) * x * y
        since_onset[i] = since_onset[i] + dt
        now_side = 1.0 if x > hysteresis else (-1.0 if x < -hysteresis else side[i])
        if now_side != side[i] and side[i] != 0:
            turns[0, i] = turns[1, i]
            turns[1, i] = since_onset[i]
        side[i] = now_side
        ringing = since_onset[i] - turns[0, i] < 1.0 / ADAPTATION_BAND_HZ[0]
        k[i] = -sxy[i] / sxx[i] if (sxx[i] > motion_sq and ringing) else math.nan


class PIFeedforwardController:
    """PI with a predictive feed-forward of the surface (see the module docstring)."""

    name = "pi_feedforward"
    still_surface_rmse_n = 0.25
    """Documented error with the designed values on a still 3800 N/m surface, 0.3 N noise, 35 ms (measured ≈ 0.12 N).
    Known limit: on a patient much softer than k̂ (1500 against 3800 N/m) the loop rings even on a still surface and
    the supervisor ends the episode, unless the stiffness adaptation is on."""

    def __init__(self, config: PIFeedforwardConfig, context: ControllerContext):
        self.config = config
        self.context = context
        self._view = context.view
        n, dt = context.num_worlds, context.control_dt_s
        self.window_steps = max(config.fit_degree + 1, round(config.fit_window_s / dt))
        self.latency_s = np.array(context.latency_s, dtype=float)
        """The latency the horizon is built on: the one told, then the identified one (if identification is on)."""
        self.horizon_s = self.latency_s + config.lowpass_s + config.horizon_extra_s
        self._weights = self._extrapolation(self.horizon_s)
        self._latency_fit = (LatencyFit(n, dt, config.latency_identification_s, IDENTIFICATION_MAX_LAG_S,
                                        config.identification_offset_s, IDENTIFICATION_MIN_MOTION_M)
                             if config.latency_identification_s > 0 else None)
        self._steps = 0
        self._lowpass_keep = float(np.exp(-dt / config.lowpass_s)) if config.lowpass_s > 0 else 0.0
        k = context.nominal_stiffness_n_per_m
        self._k_designed = k * config.stiffness_scale
        self._k_surface = self._k_designed.copy()
        self._fit = (StiffnessFit(n, dt, config.stiffness_adaptation_s, config.adaptation_motion_m)
                     if config.stiffness_adaptation_s > 0 else None)
        self.kp_m_per_n = config.kp_stiffness_ratio / k
        self.ki_m_per_n_s = config.force_pole_rad_per_s * (1.0 + config.kp_stiffness_ratio) / k
        self._surface_m = np.zeros((n, self.window_steps))  # ring buffer of the low-passed ŝ
        self._lowpassed_m = np.zeros(n)
        self._head = 0
        self._fresh = np.ones(n, dtype=bool)
        self._setpoint_m = np.zeros(n)
        self._sent_m = np.zeros(n)
        """The sum of the Δz the arm was sent (this controller's own, unless `observe_sent` says otherwise)."""
        self._last_dz_m = np.zeros(n)
        self._correction_m = np.zeros(n)
        self._last_error_n = np.zeros(n)
        self._since_handover_s = np.zeros(n)

    def reset(self, mask: np.ndarray) -> None:
        """Also re-reads the masked worlds' latency from the context: in training each episode is a new arm, and
        its owner updates `context.latency_s` before the reset."""
        mask = np.asarray(mask, dtype=bool)
        self.latency_s = np.where(mask, self.context.latency_s, self.latency_s)
        self._set_horizon(mask)
        if self._latency_fit is not None:
            self._latency_fit.reset(mask)
        self._fresh[mask] = True
        self._setpoint_m[mask] = 0.0
        self._sent_m[mask] = 0.0
        self._correction_m[mask] = 0.0
        self._since_handover_s[mask] = 0.0
        self._k_surface[mask] = self._k_designed[mask]
        if self._fit is not None:
            self._fit.reset(mask)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """One step for every world; its arithmetic is two compiled calls around the extrapolation (`_estimate_step`,
        `_command_step`): on numpy it was ~40 calls on (N,) arrays, ~0.05 ms of one arm's 2 ms cycle in dispatch."""
        reading = ForceReading(self._view, obs)
        height = np.ascontiguousarray(self._view(obs, "pz_m"), dtype=float)
        force, desired = (np.ascontiguousarray(x, dtype=float) for x in (reading.force_n, reading.desired_n))
        if height.shape != self._setpoint_m.shape:  # the kernels index the state by the observation's worlds
            raise ValueError(f"this controller holds {self._setpoint_m.shape[0]} worlds, got observations of "
                             f"{height.shape[0]}")
        fitted = _NOT_FITTED if self._fit is None else self._fit(height, force, desired)
        self._head = (self._head + 1) % self.window_steps
        _estimate_step(height, force, desired, fitted, *ADAPTED_STIFFNESS_RATIO, self._k_designed, self._k_surface,
                       self._fresh, self._surface_m, self._lowpassed_m, self._last_error_n, self._lowpass_keep,
                       self._head)
        newest_first = (self._head - np.arange(self.window_steps)) % self.window_steps
        predicted = np.einsum("nw,nw->n", self._weights, self._surface_m[:, newest_first])
        dz = np.empty(height.shape)
        cfg = self.config
        _command_step(predicted, force, desired, self._lowpassed_m, self._since_handover_s, cfg.prediction_ramp_s,
                      self.kp_m_per_n, self.ki_m_per_n_s, self.context.control_dt_s, self._last_error_n,
                      self._correction_m, cfg.feedforward_gain, self._k_surface, self._setpoint_m, self._sent_m,
                      self._last_dz_m, self.context.action_bound_m, dz)
        if self._latency_fit is not None:
            self._identify(height)
        return dz

    def observe_sent(self, dz_m: np.ndarray) -> None:
        """The Δz the arm was actually sent this step, when something added to this controller's (a residual
        policy): the latency fit aligns the measured flange with what the arm was sent, not with what this
        controller alone would have sent. Its own control law keeps its own setpoint."""
        sent = np.where(np.isnan(dz_m), 0.0, dz_m)
        self._sent_m = self._sent_m + sent - self._last_dz_m
        self._last_dz_m = sent
        if self._latency_fit is not None:
            self._latency_fit.amend_newest(self._sent_m)

    def online_estimates(self) -> dict[str, np.ndarray]:
        """What this controller has learned of the arm and the patient while it ran, (N,) each: a deployment reports
        them, so that a latency identified on an arm nobody measured can be written into its description."""
        out: dict[str, np.ndarray] = {}
        if self._latency_fit is not None:
            out["latency_told_s"] = np.broadcast_to(np.asarray(self.context.latency_s, dtype=float),
                                                    self.latency_s.shape).copy()
            out["latency_used_s"] = self.latency_s.copy()
        if self._fit is not None:
            out["surface_stiffness_n_per_m"] = self._k_surface.copy()
        return out

    def _set_horizon(self, mask: np.ndarray) -> None:
        self.horizon_s = self.latency_s + self.config.lowpass_s + self.config.horizon_extra_s
        self._weights[mask] = self._extrapolation(self.horizon_s[mask])

    def _extrapolation(self, horizon_s: np.ndarray) -> np.ndarray:
        """The fit's weights, its terms above the line scaled by `curvature_share` (a blend of the two fits' weights,
        which is the same linear filter)."""
        dt, cfg = self.context.control_dt_s, self.config
        full = extrapolation_weights(self.window_steps, dt, cfg.fit_degree, horizon_s)
        if cfg.curvature_share == 1.0 or cfg.fit_degree <= 1:
            return full
        line = extrapolation_weights(self.window_steps, dt, 1, horizon_s)
        return line + cfg.curvature_share * (full - line)

    def _identify(self, height_m: np.ndarray) -> None:
        """Feed the latency fit this step's setpoint and height; every IDENTIFICATION_EVERY_STEPS, move the latency
        used toward what it identifies (slew-limited) and rebuild the horizons that moved."""
        self._latency_fit.push(self._sent_m, height_m)
        self._steps += 1
        if self._steps % IDENTIFICATION_EVERY_STEPS:
            return
        identified = self._latency_fit.estimate_s()
        found = np.isfinite(identified)
        if not found.any():
            return
        step = IDENTIFICATION_SLEW_S_PER_S * IDENTIFICATION_EVERY_STEPS * self.context.control_dt_s
        wanted = np.clip(np.where(found, identified, self.latency_s), 0.0, IDENTIFICATION_MAX_LAG_S)
        self.latency_s = self.latency_s + np.clip(wanted - self.latency_s, -step, step)
        self._set_horizon(found)


_NOT_FITTED = np.zeros(0)
"""The fitted stiffness of a controller without the adaptation: none."""


@kernel
def _estimate_step(height, force, desired, fitted, low_ratio, high_ratio, k_designed, k_surface, fresh, surface,
                   lowpassed, last_error, keep, head):
    """The stiffness k̂_s (the fit's, within its ratio of the design, where it has one), the surface estimate ŝ
    low-passed into the ring buffer at `head`; a new episode's history is its first estimate, held still."""
    for i in range(height.size):
        if fitted.size and math.isfinite(fitted[i]):
            k_surface[i] = min(max(fitted[i], low_ratio * k_designed[i]), high_ratio * k_designed[i])
        s = height[i] + force[i] / k_surface[i]
        if fresh[i]:
            surface[i, :] = s
            lowpassed[i] = s
            last_error[i] = force[i] - desired[i]
            fresh[i] = False
        lowpassed[i] = s + keep * (lowpassed[i] - s)
        surface[i, head] = lowpassed[i]


@kernel
def _command_step(predicted, force, desired, lowpassed, since_handover, ramp_s, kp, ki, dt, last_error, correction,
                  gain, k_surface, setpoint, sent, last_dz, bound, dz):
    """The extrapolation ramped in over ramp_s from the hand-over, the PI correction, the setpoint and the bounded
    Δz (NaN stays in dz; what the setpoint and the sum sent take of it is 0)."""
    for i in range(predicted.size):
        p = predicted[i]
        if ramp_s > 0:  # the extrapolation's lead over the newest estimate, ramped in
            p = lowpassed[i] + min(since_handover[i] / ramp_s, 1.0) * (p - lowpassed[i])
        e = force[i] - desired[i]
        correction[i] = correction[i] + (kp[i] * (e - last_error[i]) + ki[i] * dt * e)
        last_error[i] = e
        since_handover[i] = since_handover[i] + dt
        step = gain * p - desired[i] / k_surface[i] + correction[i] - setpoint[i]
        dz[i] = step if step != step else min(max(step, -bound), bound)
        last_dz[i] = 0.0 if dz[i] != dz[i] else dz[i]
        setpoint[i] = setpoint[i] + last_dz[i]
        sent[i] = sent[i] + last_dz[i]
