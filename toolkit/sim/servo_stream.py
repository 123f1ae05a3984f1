"""The UR controller's joint streaming (servoj) as seen from the command side: a dead time and servoj's smoothing.

Measured command-to-motion delay through servoj is ~34-35 ms (docs/reference.md §7), far longer than the 2 ms control
period, so it dominates force control on a moving chest. It was measured by cross-correlation with servoj's minimum
lookahead (0.03 s) in place, and was 4-6 ms with the servo call removed; how servoj splits the rest (and how that
moves with lookahead_time and gain) is not published. So the model is a family: a pure dead time (a share of the
latency, `servo_dead_time_fraction`, never below one control period, because the stream is interpolated toward the
newest command) followed by a smoothing stage that takes the rest of the latency, in one of two forms:

- first order, time constant τ = latency − dead time: a slow motion lags by dead time + τ = the latency, as
  cross-correlation measures it; a step starts moving after the dead time and is half-way at
  dead time + τ·ln 2 − period/2. Its nominal member (5 ms + 30 ms) is the only one earlier releases had.
- second order, a position loop x'' = ω²(u − x) − 2ζω·x' with ω = 2ζ/τ, so a ramp again lags by the latency; a step
  overshoots by exp(−πζ/√(1−ζ²)) for ζ < 1. Discretised exactly (zero-order hold per physics substep).

Latencies below one period become one period of dead time and no smoothing. The stiff joint servo that follows
(robots/ur5e/ur5e.xml) is fed both the smoothed angle and its rate, so it adds almost no lag of its own.
"""

from __future__ import annotations

import math

import numpy as np

from auscult.compiled import kernel


class ServoStream:
    """Delay line + smoothing for N arms, producing per-physics-substep joint targets and rates.

    Commands are pushed once per control step. Jitter delays packets, in order: a packet not arrived by its tick is
    missed there (the receiver holds the newest packet it has) and caught up at the next, as ros2_control's
    latest-command read does. The received stream then passes the fixed pure delay and the interpolation, so jitter
    changes the playback's speed for a period, never moves it back (jittering the playback clock instead fed the
    servo rate kicks 8x the punctual stream's; this model ~2x). The lookahead smoothing then spreads each
    catch-up over its time constant: earlier versions put 4 ms of smoothing after 31 ms of dead time, and on the
    `wide` grid that short smoothing turned 0-4 ms command jitter into tool shaking the wrist sensor read as 6-16 N
    force steps (the lying-sensor check ended 49 of 156 policy episodes); with 30 ms none.
    """

    def __init__(self, num_worlds: int, num_joints: int, substeps: int, substep_dt_s: float, max_latency_s: float):
        self.num_worlds = num_worlds
        self.substeps = substeps
        self.substep_dt_s = substep_dt_s
        self._capacity = int(np.ceil(max_latency_s / (substeps * substep_dt_s))) + 3
        self._history = np.zeros((self._capacity, num_worlds, num_joints))
        self._received = np.zeros((self._capacity, num_worlds, num_joints))
        self._arrival_step = np.full((self._capacity, num_worlds), -np.inf)
        self._newest = np.zeros(num_worlds, dtype=np.int64)
        self._step = 0
        self._delay_sub = np.zeros(num_worlds, dtype=np.int64)
        self._jitter_sub = np.zeros(num_worlds, dtype=np.int64)
        self._alpha = np.ones(num_worlds)
        self._inv_tau = np.zeros(num_worlds)
        self._smoothed = np.zeros(num_worlds, dtype=bool)
        self._second_order = np.zeros(num_worlds, dtype=bool)
        self._phi = np.zeros((num_worlds, 2, 2))
        self._gamma = np.zeros((num_worlds, 2))
        self._y = np.zeros((num_worlds, num_joints))
        self._v = np.zeros((num_worlds, num_joints))
        self._max_latency_s = max_latency_s
        self._overshoot_s = np.zeros(num_worlds)

    def configure(self, mask: np.ndarray, latency_s: np.ndarray, jitter_s: np.ndarray,
                  dead_time_fraction: np.ndarray, second_order: np.ndarray, damping_ratio: np.ndarray) -> None:
        """Set each masked world's member: total latency, the share of it that is dead time, the smoothing's form
        (second_order: bool) and, for the second-order form, its damping ratio; and its peak per-packet jitter."""
        latency = np.asarray(latency_s, dtype=float)[mask]
        jitter = np.asarray(jitter_s, dtype=float)[mask]
        fraction = np.asarray(dead_time_fraction, dtype=float)[mask]
        second = np.asarray(second_order, dtype=bool)[mask]
        zeta = np.asarray(damping_ratio, dtype=float)[mask]
        if np.any(latency + jitter > self._max_latency_s):
            raise ValueError(f"latency + jitter up to {np.max(latency + jitter):.3f} s exceeds the servo stream's "
                             f"max_latency_s={self._max_latency_s:.3f} s")
        if np.any((fraction < 0) | (fraction > 1)) or np.any(second & ~(zeta > 0)):
            raise ValueError("servo member: dead_time_fraction must lie in [0, 1] and a second-order damping ratio "
                             "be > 0")
        period_s = self.substeps * self.substep_dt_s
        # Interpolating toward the newest command needs it to be one control period old: that is the floor of the
        # dead time, and the smoothing gets what is left of the latency above it.
        delay_sub = np.round(np.maximum(fraction * latency, period_s) / self.substep_dt_s).astype(np.int64)
        # The smoothing takes the latency left after the dead time as the substeps play it, so a slow motion lags by
        # the latency exactly, as UR measured it. Rounded to 1 ps: latency − dead time leaves a 1-ulp remainder
        # (0.035 − 0.005 = 0.030000000000000002), and in the closed loop such a difference grows into visibly
        # different episodes (0.2 points in band); rounded, the nominal member is bit for bit the 0.03 s of the
        # releases before the family.
        tau = np.round(np.maximum(latency - delay_sub * self.substep_dt_s, 0.0), 12)
        self._delay_sub[mask] = delay_sub
        self._jitter_sub[mask] = np.round(jitter / self.substep_dt_s).astype(np.int64)
        self._inv_tau[mask] = np.where(tau > 0, 1.0 / np.maximum(tau, 1e-12), 0.0)
        self._alpha[mask] = np.where(tau > 0, -np.expm1(-self.substep_dt_s / np.maximum(tau, 1e-12)), 1.0)
        self._smoothed[mask] = tau > 0
        self._second_order[mask] = second & (tau > 0)
        self._overshoot_s[mask] = np.where(self._second_order[mask], tau * ramp_stop_overshoot(zeta), 0.0)
        rows = np.flatnonzero(mask)
        for r, i in enumerate(rows):
            if self._second_order[i]:
                self._phi[i], self._gamma[i] = _zoh_position_loop(2.0 * zeta[r] / tau[r], zeta[r], self.substep_dt_s)

    @property
    def smoothing_s(self) -> np.ndarray:
        """(N,) the smoothing stage's time constant (first order) or ramp lag (second order) [s]; 0: none."""
        return np.where(self._smoothed, 1.0 / np.maximum(self._inv_tau, 1e-300), 0.0)

    @property
    def overshoot_s(self) -> np.ndarray:
        """(N,) how far past a command that stops the smoothing carries the arm, beyond the latency's lag, per unit
        of the speed it stopped from [s]: 0 for the first-order form (its lag only decays), τ·ramp_stop_overshoot(ζ)
        for the second-order one. A bound on the closing during a response adds speed × this to the latency's."""
        return self._overshoot_s.copy()

    def reset(self, mask: np.ndarray, q: np.ndarray) -> None:
        """Fill the masked worlds' whole history with `q` (the measured pose), so nothing old is ever replayed."""
        self._history[:, mask] = q[mask]
        self._received[:, mask] = q[mask]
        self._arrival_step[:, mask] = -np.inf
        self._newest[mask] = self._step - 1
        self._y[mask] = q[mask]
        self._v[mask] = 0.0

    def push(self, q_cmd: np.ndarray, jitter_uniform: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Queue this control step's command; return targets and rates for each substep, shape (N, substeps, J).

        jitter_uniform (N,) in [0, 1) draws each packet's lateness, up to the world's peak jitter. Like the UR
        controller, which interpolates between received setpoints, the delayed command stream is interpolated
        linearly (a command issued at step m is reached m·dt + delay later), so the smoothed target and its rate are
        continuous: a staircase would hand the stiff servo a sawtooth velocity and make it ring.
        """
        shape = self._y.shape
        if np.shape(q_cmd) != shape or not (jitter_uniform is None or np.shape(jitter_uniform) == shape[:1]):
            raise ValueError(f"push: q_cmd must have shape {shape} and jitter_uniform ({shape[0]},), got "
                             f"{np.shape(q_cmd)} and {np.shape(jitter_uniform)}")
        q_des = np.empty((self.num_worlds, self.substeps, shape[1]))
        qdot_des = np.empty_like(q_des)
        jitter = _NO_JITTER if jitter_uniform is None else np.ascontiguousarray(jitter_uniform, dtype=float)
        _push(self._step, self.substeps, self.substeps * self.substep_dt_s, np.ascontiguousarray(q_cmd, dtype=float),
              jitter, self._history, self._received, self._arrival_step, self._newest, self._delay_sub,
              self._jitter_sub, self._alpha, self._inv_tau, self._smoothed, self._second_order, self._phi, self._gamma,
              self._y, self._v, q_des, qdot_des)
        self._step += 1
        return q_des, qdot_des


_NO_JITTER = np.zeros(0)


def ramp_stop_overshoot(damping_ratio: np.ndarray | float) -> np.ndarray:
    """The second-order loop's overshoot past a command ramp that stops dead, as a fraction of its ramp lag v·τ [-].

    From the ramp's steady state (lag v·τ, the arm at the ramp's speed), the error e = u − x obeys
    e'' = −ω²e − 2ζω·e' with ω = 2ζ/τ; in units of v·τ and τ its roots are −σ ± iω_d, σ = 2ζ², ω_d = 2ζ√(1 − ζ²),
    and its first minimum, at ω_d·t = π − atan(ω_d/σ), is the overshoot: 0.30 at ζ = 0.5, 0.16 at 0.6, 0.07 at 0.7,
    none from ζ = 1 (the motion is then monotone, as the first-order form's)."""
    zeta = np.asarray(damping_ratio, dtype=float)
    under = zeta < 1.0
    z = np.where(under, zeta, 0.5)  # any ζ < 1: the ζ ≥ 1 worlds get 0
    sigma, wd = 2 * z**2, 2 * z * np.sqrt(1 - z**2)
    t = (np.pi - np.arctan(wd / sigma)) / wd
    e = np.exp(-sigma * t) * (np.cos(wd * t) + (sigma - 1) / wd * np.sin(wd * t))
    return np.where(under, np.maximum(-e, 0.0), 0.0)


def _zoh_position_loop(omega: float, zeta: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact one-substep transition of x'' = ω²(u − x) − 2ζω·x' with u held: (Φ 2×2, Γ 2) on the state (x, x')."""
    m = np.array([[0.0, 1.0, 0.0], [-omega**2, -2.0 * zeta * omega, omega**2], [0.0, 0.0, 0.0]]) * dt_s
    squarings = max(0, math.ceil(math.log2(max(np.abs(m).sum(axis=1).max(), 1e-300) / 0.25)))
    m /= 2.0**squarings
    e, term = np.eye(3), np.eye(3)
    for k in range(1, 14):  # Taylor series of exp(m), ‖m‖ ≤ 0.25: the last term is below 1e-16
        term = term @ m / k
        e += term
    for _ in range(squarings):
        e = e @ e
    return e[:2, :2], e[:2, 2]


@kernel
def _push(step, substeps, period_s, q_cmd, jitter_uniform, history, received, arrival_step, newest, delay_sub,
          jitter_sub, alpha, inv_tau, smoothed, second_order, phi, gamma, y, v, q_des, qdot_des):
    """`ServoStream.push` for every world: queue, receive, interpolate the delayed stream, smooth."""
    capacity = history.shape[0]
    worlds, joints = q_cmd.shape
    slot = step % capacity
    # The receiver holds the newest packet arrived by now, never an older one than before; packets older than the
    # largest jitter's window have all arrived.
    peak_jitter_sub = 0
    for i in range(worlds):
        peak_jitter_sub = max(peak_jitter_sub, jitter_sub[i])
    window = peak_jitter_sub // substeps + 1
    for i in range(worlds):
        history[slot, i, :] = q_cmd[i]
        late_sub = 0.0 if jitter_uniform.size == 0 else math.floor(jitter_uniform[i] * (jitter_sub[i] + 1))
        arrival_step[slot, i] = step + late_sub / substeps
        if peak_jitter_sub > 0:
            held = newest[i]
            for back in range(window, -1, -1):
                m = step - back
                if arrival_step[m % capacity, i] <= step and m > held:
                    held = m
            newest[i] = held
        else:  # every packet is on time: the receiver holds this one
            newest[i] = step
        received[slot, i, :] = history[newest[i] % capacity, i]
    for i in range(worlds):
        for j in range(substeps):
            # The segment (older, newer] that contains `reached`, so a command is reached at the END of its segment.
            reached = (step * substeps + j + 1 - delay_sub[i]) / substeps
            older = min(max(math.ceil(reached) - 1, step - capacity + 2), step)
            newer = min(older + 1, step)
            frac = min(max(reached - older, 0.0), 1.0)
            q_old, q_new = received[older % capacity, i], received[newer % capacity, i]
            for k in range(joints):
                x = q_old[k] + frac * (q_new[k] - q_old[k])
                if second_order[i]:  # the position loop, exactly over the substep with x held
                    y_k, v_k = y[i, k], v[i, k]
                    y[i, k] = phi[i, 0, 0] * y_k + phi[i, 0, 1] * v_k + gamma[i, 0] * x
                    v[i, k] = phi[i, 1, 0] * y_k + phi[i, 1, 1] * v_k + gamma[i, 1] * x
                    q_des[i, j, k] = y[i, k]
                    qdot_des[i, j, k] = v[i, k]
                    continue
                y[i, k] += alpha[i] * (x - y[i, k])  # the first-order smoothing: a recursion over substeps
                q_des[i, j, k] = y[i, k]
                qdot_des[i, j, k] = (x - y[i, k]) * inv_tau[i] if smoothed[i] else (q_new[k] - q_old[k]) / period_s
