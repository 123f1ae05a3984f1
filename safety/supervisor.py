"""The safety supervisor: one state machine per robot, vectorised over N robots, pure and deterministic.

States: IDLE → APPROACH (descend at the approach speed until the filtered force reaches the contact threshold) →
TRACK (the controller's Δz moves the target) → RETRACT or HOLD on a fault → DONE when the retract is over.
The same class runs in the batched training env (N = 1024), in evaluation and on the robot (N = 1). It is ticked by
its caller every control cycle with the clock's time, whether or not a sample arrived (docs/safety.md §3); it reads no
clock, draws no random numbers and does no I/O.

Faults (`Fault`) latch until `reset`. The response starts in the tick that detects the fault, from the current
setpoint state (docs/safety.md §5), so its first jerk-limited step is that tick's output:
- RETRACT: a jerk-limited rise with the retract limits to `retract.distance_m` above the setpoint at the fault
  (capped at the workspace top, which the limits check clears the chest). It runs on position alone; no sensor is
  read again until `reset` (docs/safety.md §1).
- HOLD: a jerk-limited stop with the tracking limits, only while the robot is approaching, the force sensor
  positively shows no contact (fresh, finite, believed, below the contact threshold) and the stop ends above the
  patient envelope's highest chest (2·`patient.max_amplitude_m` above the site), so that no breath reaches the held
  arm after the runtime has gone. A held robot that loses that proof (contact, or a sensor fault) retracts; below
  that height a fault out of contact retracts too. In TRACK every fault retracts.
The hold budget (docs/safety.md §16): a robot tracking for `drift.hold_s` since the sensor was last zeroed starts a
re-zero cycle, a planned sequence and not a fault: REZERO_RISE (a jerk-limited rise with the tracking limits to
`drift.clearance_m` above the chest's highest reach), REZERO_WAIT (the arm still for `drift.still_s`, then
`zero_requested` until the caller zeroes the sensor and calls `sensor_zeroed`), and a re-approach (APPROACH) that hands
over to the controller at contact as the first approach does. A fault inside the cycle latches and responds as it does
out of contact (hold or retract); only `reset`, the operator's re-arm, clears it.
The calibration's excitation (docs/safety.md §17): EXCITE, started from IDLE out of contact, moves the setpoint by
the caller's Δz (the controller checks apply to it) with tracking's jerk and `calibration`'s speed and
acceleration, its target clipped to [chest's highest reach + `drift.clearance_m`, workspace top]; a touch there (the
filtered force at the contact threshold for approach.contact_persist_s) is
EXCITATION_CONTACT, and any fault holds or retracts as out of contact (both end higher).
The soft limit is not a fault at first: while the filtered force is at or above it the target may not descend (the
controller may only lift); held for `force.soft_limit_persist_s` it becomes FORCE_SOFT and retracts.

Every mode moves the setpoint with a `BatchSetpointSmoother`, so the workspace is never left and speed, acceleration
and jerk stay within the mode's limits; the limits check makes retract ≥ tracking ≥ approach limits, so a switch of
mode starts within the new mode's limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .braking import brake_step, stopping_excursion_m
from .elementwise import per_element
from .fault import CONTACT_NOT_RULED_OUT, Fault
from .limits import SafetyLimits
from .smoother import AxisLimits, BatchSetpointSmoother, SmootherOutput
from .state import APPROACH, DONE, EXCITE, HOLD, IDLE, RETRACT, REZERO_RISE, REZERO_WAIT, TRACK
from .supervisor_checks import (CheckLimits, Command, Contact, GeometryMemory, Motion, Reading, Requests, SensorMemory,
                                at_rest, checks, geometry, kinematic, sense)

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

STILL_TOL_M = 0.0005
"""At the re-zero pose the measured flange must stay this close to the setpoint to count as still, and at the end
of a retract it must have come this close to the retract's goal for the retract to be over [m]."""


@dataclass(frozen=True)
class SensorSample:
    """The latest sensor reading of each robot; every field broadcasts to (N,).

    received_s: when it was received, on the clock that ticks the supervisor (NaN: nothing received yet). With the
        wrench and the joint state on separate topics, pass the older of the two receive times.
    force_raw_n: normal contact force as read, positive when pressing (`auscult.sim.wrench.normal_force_n`).
    force_filtered_n: the Kalman-filtered normal force (`auscult.safety.force_filter`).
    torque_n_m: magnitude of the raw torque at the F/T sensor.
    z_m: measured flange height in the base frame.
    end_of_travel: the spring mount's end-of-travel switch reads closed (always False without one). It is read
        whatever the sample's age: it measures the force independently of the F/T sensor (docs/safety.md §8).
    """

    received_s: ArrayLike
    force_raw_n: ArrayLike
    force_filtered_n: ArrayLike
    torque_n_m: ArrayLike
    z_m: ArrayLike
    end_of_travel: ArrayLike = False


@dataclass(frozen=True)
class ControllerCommand:
    """The controller's latest output; fields broadcast to (N,). Read only for robots tracking at the tick's start.

    dz_m: increment of the z target for this cycle [m]; issued_s: when it was computed, on the supervisor's clock.
    """

    dz_m: ArrayLike
    issued_s: ArrayLike


@dataclass(frozen=True)
class KinematicSample:
    """What the IK stage reports about the joint command it sent last (docs/safety.md §6).

    q_cmd_rad, q_prev_cmd_rad, q_meas_rad: (N, 6) latest joint command, the one before it, measured joints.
    manipulability: (N,) Yoshikawa √det(J Jᵀ) at q_cmd [m³]; NaN when this cycle's command was refused (not sent).
    xy_offset_m: (N, 2) measured flange x, y minus the commanded line's (the site's) x, y, base frame.
    orientation_error_rad: (N,) angle between measured and commanded tool orientation.
    sent_z_m: (N,) the setpoint height q_cmd was made from. A retract whose command was refused restarts from it at
        rest, since the driver holds that command: the setpoint may not run ahead of what the arm was told
        (docs/safety.md §5). None (or NaN): unknown, and the retract goes on from its setpoint.
    """

    q_cmd_rad: ArrayLike
    q_prev_cmd_rad: ArrayLike
    q_meas_rad: ArrayLike
    manipulability: ArrayLike
    xy_offset_m: ArrayLike
    orientation_error_rad: ArrayLike
    sent_z_m: ArrayLike | None = None


@dataclass(frozen=True)
class SupervisorOutput:
    """One tick's result, (N,) arrays.

    z_m, speed_m_per_s, accel_m_per_s2: the jerk-limited setpoint to send (through IK) this cycle.
    state: `State` values; faults: latched `Fault` bits; controller_in_charge: state == TRACK.
    interventions: per robot since reset, the cycles in which the supervisor overrode the controller (soft-limit
        restriction or smoother clamping while tracking) plus the responses to faults it started.
    zero_requested: the arm is still at the re-zero pose: zero the sensor now and call `Supervisor.sensor_zeroed`.
    in_cycle: in a re-zero cycle (its rise, its wait or its re-approach): off the chest by plan, not by a fault.
    rezeros: per robot since reset, the re-zero cycles whose zeroing was done.
    """

    z_m: Array
    speed_m_per_s: Array
    accel_m_per_s2: Array
    state: NDArray[np.int8]
    faults: NDArray[np.int64]
    controller_in_charge: BoolArray
    interventions: NDArray[np.int64]
    zero_requested: BoolArray
    in_cycle: BoolArray
    rezeros: NDArray[np.int64]


class Supervisor:
    """N independent safety state machines; see the module docstring for the states, faults and responses."""

    def __init__(self, n: int, limits: SafetyLimits, dt_s: float, site_z_m: ArrayLike, mount_drop_m: ArrayLike = 0.0):
        """site_z_m: flange height (base frame) at which the head touches the resting chest at the site, (N,) or
        scalar: the workspace and the approach are relative to it. mount_drop_m: how far a fitted spring mount's
        compression may lower the flange (`auscult.robots.description.mount_workspace_drop_m`): it lowers the
        workspace floor and the indentation limit (the compression lowers the flange without pressing harder) and
        lengthens a retract (off the chest the spring extends again); the top and the breath's reach stay."""
        if n < 1 or not (math.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"need n >= 1 and a positive finite dt_s, got n={n}, dt_s={dt_s}")
        watchdog = limits.watchdog
        if min(watchdog.sensor_timeout_s, watchdog.controller_timeout_s) < dt_s:
            raise ValueError(f"watchdog timeouts {watchdog} must be at least one control cycle ({dt_s} s)")
        self._n, self._dt_s, self._lim = n, dt_s, limits
        self._check_limits = CheckLimits.of(limits)
        self._floor_m, self._top_m, self._hold_above_m = np.zeros(n), np.zeros(n), np.zeros(n)
        self._mount_drop_m = np.zeros(n)
        self._site_to_box(np.ones(n, dtype=bool), site_z_m, mount_drop_m)
        tracking = limits.tracking
        approach = limits.approach
        self._approach = BatchSetpointSmoother(
            n, dt_s, AxisLimits(approach.speed_m_per_s, approach.max_accel_m_per_s2, tracking.max_jerk_m_per_s3),
            self._floor_m, self._top_m
        )
        self._track = BatchSetpointSmoother(n, dt_s, tracking.axis_limits(), self._floor_m, self._top_m)
        self._retract = BatchSetpointSmoother(n, dt_s, limits.retract.axis_limits(), self._floor_m, self._top_m)
        self._rezero = BatchSetpointSmoother(n, dt_s, tracking.axis_limits(), self._floor_m, self._top_m)
        self._excite = BatchSetpointSmoother(
            n, dt_s, AxisLimits(limits.calibration.max_speed_m_per_s, limits.calibration.max_accel_m_per_s2,
                                tracking.max_jerk_m_per_s3), self._floor_m, self._top_m)
        self._last_now_s = -math.inf
        self._z, self._speed, self._accel = np.full(n, np.nan), np.zeros(n), np.zeros(n)
        self._state = np.zeros(n, dtype=np.int8)
        self._faults = np.zeros(n, dtype=np.int64)
        self._requested = np.zeros(n, dtype=np.int64)
        self._interventions = np.zeros(n, dtype=np.int64)
        self._z_measured = np.full(n, np.nan)
        self._target_m, self._onset_z_m, self._contact_since_s = np.zeros(n), np.zeros(n), np.zeros(n)
        self._retract_goal_m = np.zeros(n)
        self._zeroed_s, self._still_since_s = np.full(n, np.nan), np.full(n, np.nan)
        self._detect_since_s = np.full(n, np.nan)
        self._in_cycle = np.zeros(n, dtype=bool)
        self._rezeros = np.zeros(n, dtype=np.int64)
        self._memory = SensorMemory.zeros(n)
        self._geometry = GeometryMemory.zeros(n)
        # Compile (or load from numba's cache) the kernels that only a hold or a retract calls, so that a robot's first
        # fault response does not stall its control cycle on them; the others run from the first tick (a deploy's
        # preflight ticks a scratch pipeline before any motion).
        at_rest(self._z, self._speed, self._accel, self._retract_goal_m)
        brake_step(self._speed, self._accel, dt_s, tracking.max_accel_m_per_s2, tracking.max_jerk_m_per_s3)

    # -- commands from the caller ------------------------------------------------------------------------------------
    def reset(
        self, mask: ArrayLike, site_z_m: ArrayLike | None = None, mount_drop_m: ArrayLike | None = None
    ) -> None:
        """Clear the masked robots' faults and return them to IDLE, optionally at a new site (a new episode) and
        mount drop (None: each robot keeps its own).

        This is the operator's re-arm: it ends any motion the supervisor was planning for them.
        """
        mask = self._mask(mask)
        if site_z_m is not None:
            self._site_to_box(mask, site_z_m, self._mount_drop_m if mount_drop_m is None else mount_drop_m)
            for smoother in (self._approach, self._retract, self._rezero):
                smoother.set_bounds(mask, self._floor_m, self._top_m)
        self._state[mask] = IDLE
        self._faults[mask] = 0
        self._requested[mask] = 0
        self._interventions[mask] = 0
        self._rezeros[mask] = 0
        self._in_cycle[mask] = False
        self._zeroed_s[mask] = np.nan
        self._speed[mask] = self._accel[mask] = 0.0
        self._z[mask] = self._z_measured[mask]
        self._clear_sensor_memory(mask)

    def start(self, mask: ArrayLike, z_m: ArrayLike, zeroed_s: float | None = None) -> None:
        """Begin the approach of the masked IDLE robots from their measured flange height (docs/safety.md §7).

        zeroed_s: when the F/T sensor was last zeroed, on the tick's clock: the hold budget counts from it (None: the
        caller zeroed it just before, and the next tick's time is taken)."""
        mask = self._mask(mask)
        z = self._start_height(mask, z_m)
        self._seed(mask, z)
        self._approach.reset(mask, z)
        self._state[mask] = APPROACH
        self._zeroed_s[mask] = np.nan if zeroed_s is None else float(zeroed_s)

    def start_excitation(self, mask: ArrayLike, z_m: ArrayLike, zeroed_s: float | None = None) -> None:
        """Begin the masked IDLE robots' excitation (docs/safety.md §17) at rest at their measured flange height; from
        below `excitation_floor_m` its first motion is the rise to it (the target never lies lower). zeroed_s as in
        `start`."""
        mask = self._mask(mask)
        z = self._start_height(mask, z_m)
        floor = self.excitation_floor_m
        self._seed(mask, z)
        self._state[mask] = EXCITE
        self._target_m[mask] = np.maximum(z, floor)[mask]
        self._onset_z_m[mask] = floor[mask]  # the indentation check measures a target below the floor from it
        self._contact_since_s[mask] = math.inf
        self._excite.set_bounds(mask, np.minimum(np.minimum(floor, z), np.nextafter(self._top_m, -np.inf)),
                                self._top_m)
        self._excite.reset(mask, z)
        self._zeroed_s[mask] = np.nan if zeroed_s is None else float(zeroed_s)

    @property
    def excitation_floor_m(self) -> Array:
        """The lowest setpoint of an excitation: the patient envelope's highest chest plus drift.clearance_m (the
        re-zero pose's margin), at most the workspace top."""
        return np.minimum(self._hold_above_m + self._lim.drift.clearance_m, self._top_m)

    def start_tracking(self, mask: ArrayLike, now_s: float, z_m: ArrayLike, force_n: ArrayLike) -> None:
        """Put masked IDLE robots straight into TRACK at rest at their measured height and raw force: the hand-over
        state of envs whose episodes begin in contact. The height becomes the contact-onset height."""
        mask = self._mask(mask)
        z = self._start_height(mask, z_m)
        force = np.broadcast_to(np.asarray(force_n, dtype=float), (self._n,))
        if not (math.isfinite(now_s) and np.all(np.isfinite(force[mask]))):
            raise ValueError(f"start_tracking() needs a finite time and measured force, got {now_s!r}, {force[mask]}")
        self._seed(mask, z)
        self._begin_contact(mask, float(now_s), z)
        self._zeroed_s[mask] = float(now_s)
        memory = self._memory
        memory.prev_force_n[mask], memory.prev_z_m[mask], memory.prev_s[mask] = force[mask], z[mask], now_s
        memory.prev_ok[mask] = True

    def request_stop(self, mask: ArrayLike, fault: Fault = Fault.STOP_REQUESTED) -> None:
        """Ask the masked robots to stop for a reason found outside the tick's sample and command (an operator's
        stop, or the deploy runtime's own findings such as FOREIGN_PUBLISHER); the next tick latches `fault` and
        responds (even after a start)."""
        self._requested[self._mask(mask)] |= int(fault)

    def sensor_zeroed(self, mask: ArrayLike, now_s: float) -> BoolArray:
        """The caller zeroed the sensor of the masked robots at now_s: those still waiting for it (a fault may have
        ended the cycle meanwhile) re-approach, and their hold budget counts from now_s. Returns which did."""
        mask = self._mask(mask)
        if not math.isfinite(now_s):
            raise ValueError(f"sensor_zeroed() needs a finite time, got {now_s!r}")
        zeroed = mask & (self._state == REZERO_WAIT) & self._still(now_s)
        self._zeroed_s[zeroed] = now_s
        self._rezeros += zeroed
        # A zeroing steps the reading by the offset it removes: the force-step test starts afresh after it.
        self._memory.prev_ok[zeroed] = False
        self._approach.reset(zeroed, self._z)
        self._state[zeroed] = APPROACH
        return zeroed

    # -- the control cycle -------------------------------------------------------------------------------------------
    def tick(
        self,
        now_s: float,
        sample: SensorSample,
        command: ControllerCommand,
        kinematics: KinematicSample | None = None,
    ) -> SupervisorOutput:
        """One control cycle at clock time now_s (strictly increasing): detect, respond, move the setpoint.

        kinematics: the IK stage's report; the robot runtime must pass it, a 1-D env without joints may not.
        """
        now = float(now_s)
        if not (math.isfinite(now) and now > self._last_now_s):
            raise ValueError(
                f"tick() needs a finite, strictly increasing now_s; got {now_s!r} after {self._last_now_s!r}"
            )
        self._last_now_s = now
        n = self._n
        reading = Reading(*(per_element(getattr(sample, name), n)
                             for name in ("received_s", "force_raw_n", "force_filtered_n", "torque_n_m", "z_m")),
                           per_element(sample.end_of_travel, n, dtype=bool))
        sensed, contact = sense(self._check_limits, now, self._state, reading, self._memory.last_received_s,
                                 self._z_measured, self._detect_since_s)
        # A touch during an excitation is a fault, not a hand-over (it runs out of every breath's reach).
        touched = contact & (self._state == EXCITE)
        self._begin_contact(contact & ~touched, now, reading.z_m)
        if kinematics is None:
            joint_bad = outside_xy = np.zeros(n, dtype=bool)
            restart_z = np.full(n, np.nan)
        else:
            joint_bad, outside_xy = self._kinematic_faults(kinematics)
            refused = ~np.isfinite(per_element(kinematics.manipulability, n))
            sent = (np.full(n, np.nan) if kinematics.sent_z_m is None
                    else np.asarray(per_element(kinematics.sent_z_m, n), dtype=float))
            restart_z = np.where(refused, sent, np.nan)
        verdict = checks(
            self._check_limits, now, self._state, reading, sensed, self._memory,
            Motion(self._z, self._speed, self._accel, self._floor_m, self._top_m),
            Contact(self._contact_since_s, self._onset_z_m, self._target_m),
            Command(per_element(command.dz_m, n), per_element(command.issued_s, n)),
            Requests(self._requested, joint_bad, outside_xy))
        lie = geometry(self._check_limits, now, reading, sensed, self._contact_since_s, self._geometry)
        self._faults |= (verdict.faults | np.where(lie, int(Fault.SENSOR_LIE), 0)
                         | np.where(touched, int(Fault.EXCITATION_CONTACT), 0))
        self._respond(verdict.shows_no_contact)
        self._start_cycles(now)
        self._move(verdict.soft, verdict.dz_m, now, reading.z_m, restart_z)
        return SupervisorOutput(
            self._z.copy(),
            self._speed.copy(),
            self._accel.copy(),
            self._state.copy(),
            self._faults.copy(),
            self._state == TRACK,
            self._interventions.copy(),
            (self._state == REZERO_WAIT) & self._still(now),
            self._in_cycle.copy(),
            self._rezeros.copy(),
        )

    @property
    def geometry_gap_n(self) -> Array:
        """Per robot, the geometric check's latest implied-minus-sensed force rise [N] (NaN before its first
        comparison in the current contact; docs/safety.md §8b)."""
        return self._geometry.gap_n.copy()

    # -- detection helpers -------------------------------------------------------------------------------------------
    def _kinematic_faults(self, kin: KinematicSample) -> tuple[BoolArray, BoolArray]:
        """(joint-command check failed, flange outside the workspace's x/y extent) per robot; NaN fails both."""
        n = self._n
        q_cmd, q_prev, q_meas = (per_element(q, n, 6) for q in (kin.q_cmd_rad, kin.q_prev_cmd_rad, kin.q_meas_rad))
        xy = per_element(kin.xy_offset_m, n, 2)
        # The joints' worst errors per robot (a NaN joint makes its maximum NaN, which fails the checks below).
        tracking_error, step = np.abs(q_cmd - q_meas).max(axis=1), np.abs(q_cmd - q_prev).max(axis=1)
        return kinematic(self._check_limits, tracking_error, step, per_element(kin.manipulability, n),
                          np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1]),
                          per_element(kin.orientation_error_rad, n))

    # -- responses and motion ----------------------------------------------------------------------------------------
    def _respond(self, shows_no_contact: BoolArray) -> None:
        """Start the response of every faulted robot still approaching, tracking or holding."""
        state, faulted = self._state, self._faults != 0
        if not faulted.any():
            return
        self._in_cycle &= ~faulted
        # Off the chest by plan: a fault in a re-zero cycle or an excitation is answered as one in an approach.
        off_chest = (state == APPROACH) | (state == REZERO_RISE) | (state == REZERO_WAIT) | (state == EXCITE)
        approaching, holding = faulted & off_chest, faulted & (state == HOLD)
        # Only robots approaching or held may hold; in the batched env they are rare, so the test is skipped there.
        hold_ok = (self._hold_allowed(shows_no_contact) if (approaching | holding).any()
                   else np.zeros(self._n, dtype=bool))
        to_hold = approaching & hold_ok
        to_retract = faulted & ((state == TRACK) | (approaching & ~hold_ok) | (holding & ~hold_ok))
        self._interventions += to_hold | to_retract
        self._state[to_hold] = HOLD
        if to_retract.any():
            self._state[to_retract] = RETRACT
            goal = retract_goal_m(self._z, self._lim.retract.distance_m, self._mount_drop_m, self._top_m)
            self._retract_goal_m = np.where(to_retract, goal, self._retract_goal_m)
            self._retract.reset(to_retract, self._z, self._speed, self._accel)

    def _hold_allowed(self, shows_no_contact: BoolArray) -> BoolArray:
        """Where a hold may respond to the latched faults: the sensor proves no contact, no latched fault leaves
        contact possible, and the stop ends out of every breath's reach (a hold is a frozen setpoint, docs/safety.md §1)."""
        tracking = self._lim.tracking
        stop_low, _ = stopping_excursion_m(self._speed, self._accel, tracking.max_accel_m_per_s2,
                                           tracking.max_jerk_m_per_s3)
        out_of_reach = self._z + stop_low >= self._hold_above_m
        return shows_no_contact & out_of_reach & ((self._faults & int(CONTACT_NOT_RULED_OUT)) == 0)

    def _start_cycles(self, now_s: float) -> None:
        """Start the re-zero cycle of every robot tracking, unfaulted, whose hold budget is spent; take the zeroing
        time of robots started without one."""
        self._zeroed_s = np.where(np.isnan(self._zeroed_s) & (self._state == APPROACH), now_s, self._zeroed_s)
        due = (self._state == TRACK) & (self._faults == 0) & (now_s - self._zeroed_s >= self._lim.drift.hold_s)
        if not due.any():
            return
        self._state[due] = REZERO_RISE
        self._in_cycle |= due
        self._rezero.reset(due, self._z, self._speed, self._accel)

    def _still(self, now_s: float) -> BoolArray:
        return ~np.isnan(self._still_since_s) & (now_s - self._still_since_s >= self._lim.drift.still_s)

    def _move(self, soft: BoolArray, dz: Array, now_s: float, z_measured: Array, restart_z: Array) -> None:
        """Advance every robot's setpoint one cycle in its mode; `restart_z`: where a retract whose last command was
        refused starts again from rest (NaN: nowhere)."""
        state = self._state
        approach = state == APPROACH
        if approach.any():
            self._apply(approach, self._run(self._approach, approach, self._floor_m, 0.0))

        rising = state == REZERO_RISE
        if rising.any():
            pose = np.minimum(self._hold_above_m + self._lim.drift.clearance_m, self._top_m)
            self._apply(rising, self._run(self._rezero, rising, pose, 0.0))
            arrived = rising & at_rest(self._z, self._speed, self._accel, pose)
            self._state[arrived] = REZERO_WAIT
            self._z = np.where(arrived, pose, self._z)
            self._speed[arrived] = self._accel[arrived] = 0.0
        excite = state == EXCITE
        if excite.any():
            wanted = self._target_m + dz
            target = _clip(wanted, self.excitation_floor_m, self._top_m)
            self._target_m = np.where(excite, target, self._target_m)
            # A clipped target is a bound, not a passing point: the setpoint arrives there at rest.
            speed = np.where(target == wanted, dz / self._dt_s, 0.0)
            self._apply(excite, self._run(self._excite, excite, self._target_m, speed))
        # Still: the setpoint at rest (it is, in the wait) and the measured flange within STILL_TOL_M of it.
        still = (self._state == REZERO_WAIT) & (np.abs(z_measured - self._z) <= STILL_TOL_M)
        self._still_since_s = np.where(still, np.where(np.isnan(self._still_since_s), now_s, self._still_since_s),
                                       np.nan)

        track = state == TRACK
        if track.any():
            # Stop pushing at the soft limit: only lifting commands pass, and the target may not sit below the
            # setpoint, so the smoother stops descending instead of chasing an older, lower target.
            dz_used = np.where(soft, np.maximum(dz, 0.0), dz)
            target = self._target_m + dz_used
            self._target_m = np.where(track, np.where(soft, np.maximum(target, self._z), target), self._target_m)
            out = self._run(self._track, track, self._target_m, dz_used / self._dt_s)
            self._interventions += track & (soft | out.clamped)
            self._apply(track, out)

        hold = state == HOLD
        if hold.any():
            tracking = self._lim.tracking
            dz_stop, speed, accel = brake_step(
                self._speed, self._accel, self._dt_s, tracking.max_accel_m_per_s2, tracking.max_jerk_m_per_s3
            )
            self._z = np.where(hold, self._z + dz_stop, self._z)
            self._speed, self._accel = np.where(hold, speed, self._speed), np.where(hold, accel, self._accel)

        retract = state == RETRACT
        if retract.any():
            restart = retract & np.isfinite(restart_z)
            if restart.any():
                self._z = np.where(restart, restart_z, self._z)
                self._speed[restart] = self._accel[restart] = 0.0
                self._retract.reset(restart, self._z, self._speed, self._accel)
            self._apply(retract, self._run(self._retract, retract, self._retract_goal_m, 0.0))
            # Over when the arm is there, not when its setpoint is: a setpoint the arm did not follow (commands
            # refused, a stalled driver) is not a retract done. One that never arrives is the stop timeout's.
            arrived = np.abs(z_measured - self._retract_goal_m) <= STILL_TOL_M
            done = retract & ~restart & arrived & at_rest(self._z, self._speed, self._accel, self._retract_goal_m)
            self._state[done] = DONE
            self._z = np.where(done, self._retract_goal_m, self._z)
            self._speed[done] = self._accel[done] = 0.0

        # The last line: the smoother's stop-distance caps keep the box, but its arithmetic can round an ulp past a
        # bound (tests/test_smoother.py finds 3e-18 m); the commanded setpoint never leaves the box.
        inside = _clip(self._z, self._floor_m, self._top_m)
        self._z = np.where(state == IDLE, self._z_measured, inside)

    def _run(
        self, smoother: BatchSetpointSmoother, active: BoolArray, target_z: Array, target_speed: Array | float
    ) -> SmootherOutput:
        """One step of `smoother` for the active robots, whose smoother state is theirs since they entered the mode.
        The others are parked at rest inside its bounds each call, so their (discarded) plans are trivial."""
        if active.all():
            return smoother.step(target_z, target_speed)
        parked = _clip(np.where(np.isfinite(self._z), self._z, self._top_m), smoother.z_min_m, smoother.z_max_m)
        smoother.reset(~active, parked)
        return smoother.step(np.where(active, target_z, parked), np.where(active, target_speed, 0.0))

    def _apply(self, active: BoolArray, out: SmootherOutput) -> None:
        self._z = np.where(active, out.z_m, self._z)
        self._speed = np.where(active, out.speed_m_per_s, self._speed)
        self._accel = np.where(active, out.accel_m_per_s2, self._accel)
        # The smoother already took its jerk-limited stop this cycle; the retract follows from the next tick.
        self._faults[active & out.fault] |= int(Fault.PLANNER)

    # -- state set-up ------------------------------------------------------------------------------------------------
    def _begin_contact(self, mask: BoolArray, now_s: float, z_measured: ArrayLike) -> None:
        """Hand the masked robots to the controller: onset height, contact clock, target at the setpoint, and the
        tracking smoother's floor raised to the indentation limit.

        The onset is the higher of the measured height and the setpoint: the measurement in a normal descent (the
        arm lags above its setpoint), and never a height below where the arm was sent. The depth is measured from it
        less a mount's drop: behind a spring the flange also sinks by the spring's compression, up to the drop.
        """
        if not mask.any():
            return
        onset = np.maximum(np.broadcast_to(np.asarray(z_measured, dtype=float), (self._n,)), self._z)
        self._state[mask] = TRACK
        self._in_cycle[mask] = False
        self._geometry.restart(mask)
        self._onset_z_m[mask] = onset[mask] - self._mount_drop_m[mask]
        self._contact_since_s[mask] = now_s
        self._target_m[mask] = self._z[mask]
        depth_floor = _clip(self._onset_z_m - self._lim.indentation.max_depth_m, self._floor_m, self._top_m)
        # Never above the setpoint, so the seed lies inside (a setpoint that deep trips INDENTATION at once), and
        # strictly below the top, as the smoother requires.
        floor = np.minimum(np.minimum(depth_floor, self._z), np.nextafter(self._top_m, -np.inf))
        self._track.set_bounds(mask, floor, self._top_m)
        self._track.reset(mask, self._z, self._speed, self._accel)

    def _start_height(self, mask: BoolArray, z_m: ArrayLike) -> Array:
        if np.any(self._state[mask] != IDLE):
            raise RuntimeError("start a robot only from IDLE: reset() it first, which clears its latched faults")
        z = np.broadcast_to(np.asarray(z_m, dtype=float), (self._n,))
        inside = (z >= self._floor_m) & (z <= self._top_m)
        if not np.all(inside[mask]):
            raise ValueError(f"the measured start height must be finite and inside the workspace, got {z[mask]}")
        return z

    def _seed(self, mask: BoolArray, z: Array) -> None:
        self._z[mask], self._speed[mask], self._accel[mask] = z[mask], 0.0, 0.0
        self._clear_sensor_memory(mask)

    def _clear_sensor_memory(self, mask: BoolArray) -> None:
        memory = self._memory
        memory.hard_count[mask] = memory.torque_count[mask] = 0
        memory.soft_since_s[mask] = memory.lost_since_s[mask] = np.nan
        memory.last_received_s[mask] = -np.inf
        memory.prev_ok[mask] = False

    def _site_to_box(self, mask: BoolArray, site_z_m: ArrayLike, mount_drop_m: ArrayLike) -> None:
        site = np.broadcast_to(np.asarray(site_z_m, dtype=float), (self._n,))
        drop = np.broadcast_to(np.asarray(mount_drop_m, dtype=float), (self._n,))
        if not (np.all(np.isfinite(site[mask])) and np.all(np.isfinite(drop[mask]) & (drop[mask] >= 0))):
            raise ValueError("site_z_m must be finite and mount_drop_m finite and >= 0")
        self._mount_drop_m[mask] = drop[mask]
        self._floor_m[mask], self._top_m[mask] = self._lim.workspace.z_box_m(site[mask], drop[mask])
        # The highest chest of the patient envelope: 2·α_max above the resting chest's contact height.
        self._hold_above_m[mask] = site[mask] + 2 * self._lim.patient.max_amplitude_m

    def _mask(self, mask: ArrayLike) -> BoolArray:
        return np.broadcast_to(np.asarray(mask, dtype=bool), (self._n,)).copy()


def retract_goal_m(z_m: ArrayLike, distance_m: float, mount_drop_m: ArrayLike, top_m: ArrayLike) -> Array:
    """Where a retract from z_m ends: distance_m higher, plus a spring mount's drop (off the chest the spring extends
    again, so the head clears by distance_m only if the flange rises that much more), at most the workspace top."""
    return np.minimum(np.asarray(z_m, dtype=float) + distance_m + mount_drop_m, top_m)


def _clip(x: Array, low: Array, high: Array) -> Array:
    """np.clip without its Python dispatch (it costs ~6 µs at N = 1; the tick clips every cycle)."""
    return np.minimum(np.maximum(x, low), high)
