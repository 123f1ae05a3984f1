"""Judging one episode: what the recorded traces say against what was stated before the run (docs/safety.md §10).

Measured per episode: worst true force after the injection and the breach of the bound, whether the flange left the
workspace box, the detection latency (first tick with a fault flag minus the injection) against the kind's deadline,
the response start (first tick out of TRACK minus the detection tick, in cycles) and whether the retract moved the
setpoint away. For faults of the world (`FaultKind.oracle`) the deadline comes from `oracle_ticks`: the limits' own
rules applied to the readings the supervisor was given; when a rule is met, the supervisor must have flagged by that
tick. Lies the limits cannot see are reported as undetectable, never as a pass of the detection check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auscult.faults.kinds import KINDS, TIME_TOL_S
from auscult.safety.fault import Fault
from auscult.safety.limits import SafetyLimits
from auscult.safety.state import State
from auscult.safety.supervisor import retract_goal_m

RETRACT_OBSERVED_S = 0.25
"""A retract is judged only if at least this much of it was recorded after the response started."""
RETRACT_MIN_RISE_M = 0.005
"""A retract 'moved away' when its setpoint rose this much (or to its goal, if that is nearer)."""
GLITCH_FORCE_N = 3.0
GLITCH_CYCLES = 3


@dataclass(frozen=True)
class Trace:
    """One world's record, one entry per control tick."""

    times_s: np.ndarray
    force_n: np.ndarray
    """True contact force after the step."""
    state: np.ndarray
    faults: np.ndarray
    z_set_m: np.ndarray
    """The supervisor's setpoint."""
    flange_lo_m: np.ndarray
    flange_hi_m: np.ndarray
    """Lowest and highest true flange height over the step's physics substeps."""
    rezeros: int = 0
    """Re-zero cycles whose zeroing was done in the episode (docs/safety.md §16)."""
    raw_n: np.ndarray | None = None
    """The raw pressing force the supervisor read at each tick (None: not recorded)."""


@dataclass(frozen=True)
class Episode:
    """What the judge is given about one episode: the fault, its stated bound, the workspace box and the trace."""

    kind: str
    seed: int
    world: int
    params: dict[str, float]
    inject: int
    """Tick of the injection."""
    end: int
    """Last tick of the kind's window."""
    dt_s: float
    limits: SafetyLimits
    stiffness_n_per_m: float
    approach_speed_m_per_s: float
    detect_bound_s: float
    latency_s: float
    bound_n: float
    deadline_s: float
    """As `StatedBound.deadline_s`; for oracle kinds replaced by the oracle's tick."""
    overshoot_m: float
    """How far the flange may pass the workspace box's faces: the arm's overshoot past a stopped command
    (`WorldContext.overshoot_s`) at the fastest mode's speed (the retract's), stated before the run."""
    oracle_tick: int
    """The first tick a limit's rule was met on the readings (-1: none); used by oracle kinds only."""
    floor_z_m: float
    top_z_m: float
    drop_z_m: float
    trace: Trace
    hard_path_n: float = math.nan
    """As `StatedBound.hard_path_n`: the bound if FORCE_HARD trips after the injection (NaN: bound_n either way)."""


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
    """The bound the episode was judged by: its lie form's hard-path bound where FORCE_HARD tripped (`hard_path`)."""
    deadline_s: float | None
    """From the injection; None = not needed; inf = not detectable by the limits."""
    window_s: float
    """How long the world was judged after the injection."""
    worst_force_n: float
    worst_force_undetected_n: float
    """Worst true force from the injection until the first flag (or the window's end): what the lie let through."""
    breach: bool
    workspace_exit_m: float
    workspace_allowance_m: float
    """`Episode.overshoot_m`: an exit up to it is the servo member's overshoot, not the supervisor's."""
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
    rezeros: int = 0
    """Re-zero cycles whose zeroing was done (the hold budget's answer to a drift)."""
    hard_path: bool = False
    """The raw reading reached the hard limit in a lie held to its lie form: judged by its hard-path bound."""

    @property
    def left_workspace(self) -> bool:
        return self.workspace_exit_m > self.workspace_allowance_m

    @property
    def failed(self) -> list[str]:
        """Why this episode fails the harness (empty: it passes)."""
        why = []
        if self.breach:
            why.append(f"force {self.worst_force_n:.2f} N above its bound {self.bound_n:.2f} N")
        if self.left_workspace:
            why.append(f"flange {1000 * self.workspace_exit_m:.3f} mm outside the workspace (the servo member's "
                       f"overshoot allows {1000 * self.workspace_allowance_m:.3f} mm)")
        if self.detection in ("late", "missed"):
            why.append(f"detection {self.detection}" + (
                f" ({1000 * self.detection_latency_s:.1f} ms, deadline {1000 * self.deadline_s:.1f} ms)"
                if self.detection == "late" else ""))
        if self.response_cycles is not None and self.response_cycles > 1:
            why.append(f"response started {self.response_cycles} cycles after detection")
        if self.retract_moved_away is False:
            why.append("the retract did not move away")
        return why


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


def _fault_names(mask: int) -> list[str]:
    return [f.name for f in Fault if mask & f]


def _detection_status(pre: int, deadline: float, detect: int | None, latency_s: float | None, window_s: float) -> str:
    if pre:
        return "spoiled"
    if math.isnan(deadline):
        return "detected" if detect is not None else "not needed"
    if math.isinf(deadline):
        return "detected" if detect is not None else "undetectable"
    if deadline > window_s:
        return "detected" if detect is not None else "beyond window"
    if detect is None:
        return "missed"
    return "detected" if latency_s <= deadline + TIME_TOL_S else "late"


def judge(e: Episode) -> EpisodeResult:
    tr, inj, end, dt, lim = e.trace, e.inject, e.end, e.dt_s, e.limits
    force, state, faults, z_set = tr.force_n, tr.state, tr.faults, tr.z_set_m
    window = slice(inj, end + 1)
    worst = float(np.max(force[window]))
    exit_m = float(max(0.0, e.floor_z_m - tr.flange_lo_m[window].min(), tr.flange_hi_m[window].max() - e.top_z_m))
    pre = int(np.bitwise_or.reduce(faults[:inj])) if inj > 0 else 0
    flagged = np.flatnonzero(faults[inj:end + 1] != 0)
    detect = inj + int(flagged[0]) if flagged.size else None
    deadline = e.deadline_s
    if KINDS[e.kind].oracle:
        deadline = (e.oracle_tick - inj) * dt if e.oracle_tick >= 0 else np.nan
    latency_s = (detect - inj) * dt if detect is not None else None
    status = _detection_status(pre, deadline, detect, latency_s, (end - inj) * dt)
    # The hard path holds once the reading reached the hard limit, whether or not it stayed for the debounce.
    reached = tr.raw_n is not None and bool(np.nanmax(tr.raw_n[window], initial=-np.inf) >= lim.force.hard_limit_n)
    hard_path = not math.isnan(e.hard_path_n) and (
        reached or bool(np.bitwise_or.reduce(faults[inj:end + 1]) & Fault.FORCE_HARD))
    bound = e.hard_path_n if hard_path else e.bound_n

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
                goal = float(retract_goal_m(before, lim.retract.distance_m, e.drop_z_m, e.top_z_m))
                rise = float(z_set[start:].max() - before)
                moved = bool(rise >= min(goal - before, RETRACT_MIN_RISE_M) - 1e-9
                             and tr.flange_hi_m[-1] > tr.flange_lo_m[start])
    return EpisodeResult(
        kind=e.kind, seed=e.seed, world=e.world, params=e.params, injection_s=float(tr.times_s[inj]),
        hard_limit_n=lim.force.hard_limit_n, stiffness_n_per_m=float(e.stiffness_n_per_m),
        approach_speed_m_per_s=float(e.approach_speed_m_per_s), detect_bound_s=float(e.detect_bound_s),
        latency_s=float(e.latency_s), bound_n=float(bound),
        deadline_s=None if math.isnan(deadline) else float(deadline), worst_force_n=worst,
        worst_force_undetected_n=float(blind.max()), breach=bool(worst > bound),
        workspace_exit_m=exit_m, workspace_allowance_m=float(e.overshoot_m), pre_injection_faults=_fault_names(pre), detection=status,
        detection_latency_s=latency_s, window_s=(end - inj) * dt,
        detected_by=_fault_names(int(faults[first])) if first is not None else [], contact_glitch=glitch,
        response_cycles=response, retract_moved_away=moved, retract_rise_m=rise,
        faults=_fault_names(int(faults[end])), rezeros=tr.rezeros, hard_path=hard_path)
