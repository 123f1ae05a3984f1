"""Which member of the servo family (auscult.sim.servo_stream) explains an arm's commanded vs measured flange motion.

Only the round trip is observable: a command leaves at its send time, the arm moves after the command path's dead
time and smoothing, and /joint_states reports the motion state_latency_s later. The model fitted is that chain with
one dead time d (command dead time + reporting delay + transport), the smoothing (first order, time constant τ; or
the second-order position loop of damping ratio ζ, ramp lag τ) and a constant offset (a static servo error), fitted by
least squares to the measured heights at their receive times. The commands are held from their send time (the
driver executes the newest), on a 0.25 ms grid. A response no member explains within `max_relative_residual` of the
motion is "cannot fit": the numbers would be confident and wrong.

The standard errors come from the Jacobian at the optimum, scaled by the residual; the residual is not white (the
grid, DDS jitter), so they understate the true uncertainty: treat them as a floor.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import optimize, signal

GRID_S = 0.00025
"""The simulation grid of the fit [s]: fine against the 2 ms cycle, so a fitted dead time is not quantised by it."""
MAX_RELATIVE_RESIDUAL = 0.05
"""A fit is accepted when its residual RMS is at most this share of the measured motion's RMS (the excitation's)."""
SECOND_ORDER_GAIN = 0.8
"""The second-order form is chosen only when its residual cost is below this share of the first order's (it has one
parameter more, and fits a first-order response with ζ near 1)."""
MAX_EVALUATIONS = 40
"""Least-squares evaluations per refined start (each simulates the whole excitation): a few seconds in all."""
REFINED_STARTS = 4
"""Starts of the grid refined by least squares (the best by cost of the grid's points)."""
_DEAD_STARTS_S = tuple(np.arange(0.0, 0.1, 0.005))
_TAU_STARTS_S = (0.001, 0.005, 0.015, 0.03, 0.06)


@dataclass(frozen=True)
class ServoFit:
    """The fitted member, in the round trip's terms (see the module docstring); every time in seconds."""

    fits: bool
    reason: str
    """Why it does not fit ("" when it does)."""
    form: str
    round_trip_dead_time_s: float
    smoothing_s: float
    damping_ratio: float
    offset_m: float
    dead_time_std_s: float
    smoothing_std_s: float
    damping_std: float
    residual_rms_m: float
    motion_rms_m: float
    first_order_residual_rms_m: float
    second_order_residual_rms_m: float
    samples: int

    @property
    def round_trip_s(self) -> float:
        """Dead time plus the smoothing's ramp lag: the lag a slow motion shows from command to /joint_states."""
        return self.round_trip_dead_time_s + self.smoothing_s

    def as_dict(self) -> dict:
        return asdict(self) | {"round_trip_s": self.round_trip_s}


def held_commands(t_cmd_s: np.ndarray, z_cmd_m: np.ndarray, grid_s: np.ndarray) -> np.ndarray:
    """The newest command at each grid time (the first before the first was sent)."""
    index = np.searchsorted(t_cmd_s, grid_s, side="right") - 1
    return z_cmd_m[np.clip(index, 0, len(z_cmd_m) - 1)]


def smoothed(u_m: np.ndarray, form: str, tau_s: float, zeta: float, dt_s: float = GRID_S) -> np.ndarray:
    """The smoothing stage's output for input u on a uniform grid, starting at rest at u[0]."""
    u0 = u_m[0]
    if tau_s <= 1e-6:
        return u_m.copy()
    if form == "first_order":
        alpha = -math.expm1(-dt_s / tau_s)
        return u0 + signal.lfilter([alpha], [1.0, alpha - 1.0], u_m - u0)
    omega = 2.0 * zeta / tau_s
    a = np.array([[0.0, 1.0], [-omega**2, -2.0 * zeta * omega]])
    b = np.array([[0.0], [omega**2]])
    num, den = signal.ss2tf(*signal.cont2discrete((a, b, np.array([[1.0, 0.0]]), np.zeros((1, 1))), dt_s,
                                                  method="zoh")[:4])
    return u0 + signal.lfilter(num[0], den, u_m - u0)


def predict(t_meas_s: np.ndarray, t_cmd_s: np.ndarray, z_cmd_m: np.ndarray, form: str, dead_s: float, tau_s: float,
            zeta: float, offset_m: float = 0.0) -> np.ndarray:
    """The member's predicted measured height at each receive time."""
    grid = np.arange(t_cmd_s[0] - 0.01, t_meas_s[-1] + GRID_S, GRID_S)
    y = smoothed(held_commands(t_cmd_s, z_cmd_m, grid), form, tau_s, zeta)
    return np.interp(t_meas_s - dead_s, grid, y) + offset_m


def _fit_form(t_meas, z_meas, t_cmd, z_cmd, form, damping_range):
    def residual(p):
        zeta = p[2] if form == "second_order" else 1.0
        return predict(t_meas, t_cmd, z_cmd, form, p[0], p[1], zeta, p[-1]) - z_meas

    offset0 = float(np.mean(z_meas) - np.mean(z_cmd))
    low = [0.0, 0.0] + ([damping_range[0]] if form == "second_order" else []) + [-0.01]
    high = [0.2, 0.2] + ([damping_range[1]] if form == "second_order" else []) + [0.01]
    zetas = (np.linspace(*damping_range, 3) if form == "second_order" else [None])
    starts = [[d, tau] + ([z] if z is not None else []) + [offset0]
              for d in _DEAD_STARTS_S for tau in _TAU_STARTS_S for z in zetas]
    # The cost has narrow valleys (a dead time traded against smoothing): refine the few best starts, keep the best.
    ranked = sorted(starts, key=lambda p: float(np.sum(residual(p) ** 2)))[:REFINED_STARTS]
    scale = [0.01, 0.01] + ([0.1] if form == "second_order" else []) + [1e-3]
    result = min((optimize.least_squares(residual, p, bounds=(low, high), x_scale=scale, diff_step=1e-4,
                                         max_nfev=MAX_EVALUATIONS)
                  for p in ranked), key=lambda r: r.cost)
    dof = max(len(z_meas) - len(result.x), 1)
    scale = 2.0 * result.cost / dof
    try:
        std = np.sqrt(np.diag(np.linalg.inv(result.jac.T @ result.jac)) * scale)
    except np.linalg.LinAlgError:
        std = np.full(len(result.x), math.inf)
    return result.x, std, math.sqrt(2.0 * result.cost / len(z_meas))


def fit_servo(t_cmd_s: np.ndarray, z_cmd_m: np.ndarray, t_meas_s: np.ndarray, z_meas_m: np.ndarray,
              damping_range: tuple[float, float] = (0.5, 1.0),
              max_relative_residual: float = MAX_RELATIVE_RESIDUAL) -> ServoFit:
    """Fit both forms to one excitation (commands at their send times, measurements at their receive times, one
    clock) and keep the better one (see SECOND_ORDER_GAIN); damping_range is the family's ζ range."""
    t_cmd_s, z_cmd_m, t_meas_s, z_meas_m = (np.asarray(a, dtype=float) for a in (t_cmd_s, z_cmd_m, t_meas_s, z_meas_m))
    motion_rms = float(np.std(z_meas_m))
    if len(t_meas_s) < 100 or len(t_cmd_s) < 100 or motion_rms < 1e-4:
        return _cannot(f"no motion seen (measured RMS {1e3 * motion_rms:.3f} mm over {len(t_meas_s)} samples)",
                       motion_rms, len(t_meas_s))
    first, first_std, first_rms = _fit_form(t_meas_s, z_meas_m, t_cmd_s, z_cmd_m, "first_order", damping_range)
    second, second_std, second_rms = _fit_form(t_meas_s, z_meas_m, t_cmd_s, z_cmd_m, "second_order", damping_range)
    if second_rms**2 < SECOND_ORDER_GAIN * first_rms**2:
        form, p, std, rms, zeta, zeta_std = "second_order", second, second_std, second_rms, second[2], second_std[2]
    else:
        form, p, std, rms, zeta, zeta_std = "first_order", first, first_std, first_rms, math.nan, math.nan
    fits = rms <= max_relative_residual * motion_rms
    reason = "" if fits else (f"no member of the servo family explains the motion: the best ({form}) leaves "
                              f"{1e3 * rms:.3f} mm RMS of {1e3 * motion_rms:.3f} mm ({100 * rms / motion_rms:.1f} %, "
                              f"the bound is {100 * max_relative_residual:g} %)")
    return ServoFit(fits, reason, form, float(p[0]), float(p[1]), float(zeta), float(p[-1]), float(std[0]),
                    float(std[1]), float(zeta_std), rms, motion_rms, first_rms, second_rms, len(t_meas_s))


def _cannot(reason: str, motion_rms: float, samples: int) -> ServoFit:
    nan = math.nan
    return ServoFit(False, reason, "", nan, nan, nan, nan, nan, nan, nan, nan, motion_rms, nan, nan, samples)
