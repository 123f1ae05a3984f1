"""The supervisor's tick in elementwise stages, one compiled kernel each for N robots or one (`elementwise`): what a
sample says (sense), which faults it raises (checks), the joint command's checks (kinematic) and whether a stop has
arrived (at_rest). The state machine that runs them is `auscult.safety.supervisor`."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .elementwise import kernel, maximum
from .fault import Fault
from .limits import GEOMETRY_BLOCKS, SafetyLimits
from .state import APPROACH, EXCITE, HOLD, REZERO_RISE, REZERO_WAIT, TRACK

# A smoother that has arrived reports its goal exactly; this only absorbs rounding [m, m/s, m/s²].
AT_REST_TOL = 1e-9

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

# Comparisons are written so that NaN compares as failing: a NaN age is stale, a NaN reading invalid.


class CheckLimits(NamedTuple):
    """The numbers of `SafetyLimits` the checks read (a kernel takes numbers, not the limits' model)."""

    sensor_timeout_s: float
    controller_timeout_s: float
    contact_detect_n: float
    hard_limit_n: float
    torque_limit_n_m: float
    hard_limit_debounce_samples: int
    max_stiffness_n_per_m: float
    peak_speed_m_per_s: float
    max_force_step_n: float
    soft_limit_n: float
    soft_limit_persist_s: float
    lost_force_n: float
    lost_duration_s: float
    max_contact_s: float
    max_depth_m: float
    max_step_m: float
    max_tracking_error_rad: float
    max_joint_step_rad: float
    min_manipulability: float
    max_xy_drift_m: float
    max_orientation_drift_rad: float
    half_width_x_m: float
    half_width_y_m: float
    contact_persist_s: float
    geometry_settle_s: float
    geometry_block_s: float
    geometry_tolerance_n: float
    min_stiffness_n_per_m: float

    @classmethod
    def of(cls, lim: SafetyLimits) -> CheckLimits:
        force, contact, patient, joint = lim.force, lim.contact, lim.patient, lim.joint_command
        return cls(
            lim.watchdog.sensor_timeout_s, lim.watchdog.controller_timeout_s, lim.approach.contact_detect_n,
            force.hard_limit_n, force.torque_limit_n_m, int(force.hard_limit_debounce_samples),
            patient.max_stiffness_n_per_m, patient.peak_speed_m_per_s, lim.sensor_check.max_force_step_n,
            force.soft_limit_n, force.soft_limit_persist_s, contact.lost_force_n, contact.lost_duration_s,
            contact.max_duration_s, lim.indentation.max_depth_m, lim.tracking.max_step_m,
            joint.max_tracking_error_rad, joint.max_step_rad, joint.min_manipulability, joint.max_xy_drift_m,
            joint.max_orientation_drift_rad, lim.workspace.half_width_x_m, lim.workspace.half_width_y_m,
            lim.approach.contact_persist_s, lim.sensor_check.geometry_settle_s, lim.sensor_check.geometry_block_s,
            lim.sensor_check.geometry_tolerance_n, patient.min_stiffness_n_per_m,
        )


class Reading(NamedTuple):
    """The tick's `SensorSample`, as (N,) arrays."""

    received_s: Array
    force_raw_n: Array
    force_filtered_n: Array
    torque_n_m: Array
    z_m: Array
    end_of_travel: BoolArray


class Sensed(NamedTuple):
    """What the reading is worth, and who commands: (N,) masks from `sense`."""

    fresh: BoolArray
    finite: BoolArray
    trusted: BoolArray
    arrived: BoolArray
    """Received after the last reading that arrived."""
    controlled: BoolArray
    """Tracking at the tick's start: the controller's command is read."""


class SensorMemory(NamedTuple):
    """What the checks carry from tick to tick per robot; `checks` updates it in place."""

    hard_count: NDArray[np.int64]
    torque_count: NDArray[np.int64]
    last_received_s: Array
    prev_force_n: Array
    """The last finite sample, the baseline of the force-step test (docs/safety.md §8)."""
    prev_z_m: Array
    prev_s: Array
    prev_ok: BoolArray
    """Whether the last sample that arrived was finite."""
    soft_since_s: Array
    lost_since_s: Array

    @classmethod
    def zeros(cls, n: int) -> SensorMemory:
        return cls(np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64), np.full(n, -np.inf), np.zeros(n),
                   np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool), np.full(n, np.nan), np.full(n, np.nan))


class GeometryMemory(NamedTuple):
    """The geometric check's running means per robot since its hand-over (docs/safety.md §8b); `geometry` updates it
    in place."""

    block_start_s: Array
    """When the current block began (NaN: not accumulating yet)."""
    sum_z_m: Array
    sum_force_n: Array
    count: NDArray[np.int64]
    blocks: NDArray[np.int64]
    """Blocks completed since the hand-over."""
    ring_z_m: Array
    ring_force_n: Array
    """(N, GEOMETRY_BLOCKS) the latest blocks' means of the measured flange height and the raw force."""
    reference_z_m: Array
    reference_force_n: Array
    """The first full window's means (NaN until it is complete)."""
    gap_n: Array
    """The latest comparison's implied-minus-sensed rise (NaN before the first)."""

    @classmethod
    def zeros(cls, n: int) -> GeometryMemory:
        nan = np.full(n, np.nan)
        return cls(nan.copy(), np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64),
                   np.zeros((n, GEOMETRY_BLOCKS)), np.zeros((n, GEOMETRY_BLOCKS)), nan.copy(), nan.copy(), nan.copy())

    def restart(self, mask: BoolArray) -> None:
        """Forget the masked robots' means: a new contact has a new reference."""
        self.block_start_s[mask] = self.reference_z_m[mask] = self.reference_force_n[mask] = np.nan
        self.gap_n[mask] = np.nan
        self.sum_z_m[mask] = self.sum_force_n[mask] = 0.0
        self.count[mask] = self.blocks[mask] = 0


class Motion(NamedTuple):
    """The setpoint (z, speed, accel) and the workspace box it keeps, (N,) each."""

    z_m: Array
    speed_m_per_s: Array
    accel_m_per_s2: Array
    floor_m: Array
    top_m: Array


class Contact(NamedTuple):
    """Since when each robot is in contact, the height of its onset and its target, (N,) each."""

    since_s: Array
    onset_z_m: Array
    target_m: Array


class Command(NamedTuple):
    """The tick's `ControllerCommand`, as (N,) arrays."""

    dz_m: Array
    issued_s: Array


class Requests(NamedTuple):
    """Faults reported from outside the tick's sample and command, (N,) masks."""

    external: NDArray[np.int64]
    """Fault bits requested by the caller (`Supervisor.request_stop`)."""
    joint_bad: BoolArray
    outside_xy: BoolArray


class Verdict(NamedTuple):
    """What `checks` found, (N,) each."""

    faults: NDArray[np.int64]
    """The fault bits raised this tick."""
    soft: BoolArray
    """At the soft limit: the target may not descend."""
    dz_m: Array
    """The controller's usable Δz (0 where it is not in charge or its Δz is not finite)."""
    shows_no_contact: BoolArray
    """The sensor positively shows no contact (what a HOLD needs)."""


@kernel
def sense(lim, now, state, reading, last_received, z_measured, detect_since):
    """What the sample is worth, which robots the controller commands this tick, and which approaching (or
    exciting) robots touched the chest (the filtered force at the contact threshold for contact_persist_s, timed in detect_since);
    the last finite height is kept in z_measured."""
    n = state.size
    fresh, finite, trusted = np.empty(n, np.bool_), np.empty(n, np.bool_), np.empty(n, np.bool_)
    arrived, controlled, contact = np.empty(n, np.bool_), np.empty(n, np.bool_), np.empty(n, np.bool_)
    for i in range(n):
        received, filtered, z_meas = reading.received_s[i], reading.force_filtered_n[i], reading.z_m[i]
        fresh[i] = (received <= now) & (now - received <= lim.sensor_timeout_s)
        finite[i] = (math.isfinite(reading.force_raw_n[i]) & math.isfinite(filtered)
                     & math.isfinite(reading.torque_n_m[i]) & math.isfinite(z_meas))
        trusted[i] = fresh[i] & finite[i]
        arrived[i] = received > last_received[i]
        if math.isfinite(z_meas):
            z_measured[i] = z_meas
        controlled[i] = (state[i] == TRACK) | (state[i] == EXCITE)
        # An excitation's touch persists the same way before it counts (as EXCITATION_CONTACT, a fault).
        touching = ((state[i] == APPROACH) | (state[i] == EXCITE)) & trusted[i] & (filtered >= lim.contact_detect_n)
        detect_since[i] = since(touching, now, detect_since[i])
        contact[i] = touching & (now - detect_since[i] >= lim.contact_persist_s)
    return Sensed(fresh, finite, trusted, arrived, controlled), contact


@kernel
def checks(lim, now, state, reading, sensed, memory, motion, contact, command, requests):
    """Every fault check of one tick, after the contact hand-over (a `Verdict`); the sensor memory and clocks carried
    to the next tick are updated in `memory`."""
    n = state.size
    faults, soft = np.zeros(n, np.int64), np.empty(n, np.bool_)
    dz, shows_no_contact = np.empty(n), np.empty(n, np.bool_)
    m = memory
    for i in range(n):
        tracking = state[i] == TRACK
        watched = ((state[i] == APPROACH) | tracking | (state[i] == HOLD) | (state[i] == REZERO_RISE)
                   | (state[i] == REZERO_WAIT) | (state[i] == EXCITE))
        received, raw, filtered = reading.received_s[i], reading.force_raw_n[i], reading.force_filtered_n[i]
        z_meas, end_of_travel = reading.z_m[i], reading.end_of_travel[i]
        trusted, arrived, controlled = sensed.trusted[i], sensed.arrived[i], sensed.controlled[i]
        new = arrived & sensed.finite[i]
        bits = 0
        if watched and not sensed.fresh[i]:
            bits |= Fault.SENSOR_STALE.value
        if watched and not sensed.finite[i]:
            bits |= Fault.SENSOR_INVALID.value
        if new:
            m.hard_count[i] = m.hard_count[i] + 1 if raw >= lim.hard_limit_n else 0
            m.torque_count[i] = m.torque_count[i] + 1 if reading.torque_n_m[i] >= lim.torque_limit_n_m else 0
        if watched & (m.hard_count[i] >= lim.hard_limit_debounce_samples):
            bits |= Fault.FORCE_HARD.value
        if watched & (m.torque_count[i] >= lim.hard_limit_debounce_samples):
            bits |= Fault.TORQUE.value
        # The innovation test: a raw force step beyond what the stiffest chest could produce from the flange's
        # measured motion plus the chest's peak speed over the time between the samples.
        explained_n = lim.max_stiffness_n_per_m * (
            abs(z_meas - m.prev_z_m[i]) + lim.peak_speed_m_per_s * maximum(received - m.prev_s[i], 0.0))
        lying = abs(raw - m.prev_force_n[i]) - explained_n >= lim.max_force_step_n
        if watched & new & m.prev_ok[i] & lying:
            bits |= Fault.SENSOR_LIE.value
        # The last finite sample is the baseline of the next force-step test (docs/safety.md §8).
        if arrived:
            m.last_received_s[i], m.prev_ok[i] = received, new
        if new:
            m.prev_force_n[i], m.prev_z_m[i], m.prev_s[i] = raw, z_meas, received
        if watched:
            bits |= requests.external[i]
        if watched & end_of_travel:
            bits |= Fault.END_OF_TRAVEL.value
        if watched & requests.joint_bad[i]:
            bits |= Fault.JOINT_COMMAND.value
        if watched & requests.outside_xy[i]:
            bits |= Fault.WORKSPACE.value
        z, floor, top = motion.z_m[i], motion.floor_m[i], motion.top_m[i]
        if (state[i] == APPROACH) & at_rest_form(z, motion.speed_m_per_s[i], motion.accel_m_per_s2[i], floor):
            bits |= Fault.NO_CONTACT_FOUND.value

        soft[i] = tracking & trusted & (filtered >= lim.soft_limit_n)
        m.soft_since_s[i] = since(soft[i], now, m.soft_since_s[i])
        if soft[i] & (now - m.soft_since_s[i] >= lim.soft_limit_persist_s):
            bits |= Fault.FORCE_SOFT.value
        # Hysteresis: the lost-contact clock starts below lost_force_n and only a force back at the contact-detect
        # level stops it, so filtered noise (~0.25 N at 0.3 N raw) crossing lost_force_n cannot keep it at zero.
        regained = not (tracking and trusted) or filtered >= lim.contact_detect_n
        lost = not regained and (filtered < lim.lost_force_n or not math.isnan(m.lost_since_s[i]))
        m.lost_since_s[i] = since(lost, now, m.lost_since_s[i])
        if lost & (now - m.lost_since_s[i] >= lim.lost_duration_s):
            bits |= Fault.LOST_CONTACT.value
        if tracking & (now - contact.since_s[i] > lim.max_contact_s):
            bits |= Fault.CONTACT_TIMEOUT.value
        onset_z, too_deep = contact.onset_z_m[i], lim.max_depth_m
        if tracking & ((onset_z - z > too_deep) | (trusted & (onset_z - z_meas > too_deep))):
            bits |= Fault.INDENTATION.value

        dz_i, issued = command.dz_m[i], command.issued_s[i]
        dz_finite = math.isfinite(dz_i)
        fresh_command = (issued <= now) & (now - issued <= lim.controller_timeout_s)
        if controlled and not fresh_command:
            bits |= Fault.CONTROLLER_STALE.value
        if controlled and not dz_finite:
            bits |= Fault.CONTROLLER_INVALID.value
        if controlled & dz_finite & (abs(dz_i) > lim.max_step_m):
            bits |= Fault.CONTROLLER_RANGE.value
        # Robots handed over this tick take their first command next tick.
        dz[i] = dz_i if controlled & dz_finite else 0.0
        wanted = contact.target_m[i] + dz[i]
        if controlled & dz_finite & ((wanted < floor) | (wanted > top)):
            bits |= Fault.WORKSPACE.value
        if controlled & dz_finite & (onset_z - wanted > too_deep):
            bits |= Fault.INDENTATION.value
        faults[i] = bits
        shows_no_contact[i] = (trusted and not end_of_travel and raw < lim.contact_detect_n
                               and filtered < lim.contact_detect_n)
    return Verdict(faults, soft, dz, shows_no_contact)


@kernel
def geometry(lim, now, reading, sensed, contact_since, g):
    """docs/safety.md §8b, the geometric second opinion: per robot tracking since the tick's start, the raw force and
    the measured flange height enter block means (blocks of geometry_block_s, from geometry_settle_s after the
    hand-over); the first full window of blocks is the reference; at every later block's end, a window-mean force
    rise below what the window-mean sinking of the flange implies at the softest chest, by geometry_tolerance_n or
    more, is a lie (True)."""
    n = reading.z_m.size
    lie = np.zeros(n, np.bool_)
    blocks = g.ring_z_m.shape[1]
    for i in range(n):
        if not (sensed.controlled[i] and sensed.arrived[i] and sensed.finite[i]):
            continue
        if now - contact_since[i] < lim.geometry_settle_s:
            continue
        if math.isnan(g.block_start_s[i]):
            g.block_start_s[i] = now
        g.sum_z_m[i] += reading.z_m[i]
        g.sum_force_n[i] += reading.force_raw_n[i]
        g.count[i] += 1
        if now - g.block_start_s[i] < lim.geometry_block_s:
            continue
        slot = g.blocks[i] % blocks
        g.ring_z_m[i, slot] = g.sum_z_m[i] / g.count[i]
        g.ring_force_n[i, slot] = g.sum_force_n[i] / g.count[i]
        g.blocks[i] += 1
        g.sum_z_m[i] = g.sum_force_n[i] = 0.0
        g.count[i] = 0
        g.block_start_s[i] = now
        if g.blocks[i] < blocks:
            continue
        z_mean, force_mean = 0.0, 0.0
        for b in range(blocks):
            z_mean += g.ring_z_m[i, b] / blocks
            force_mean += g.ring_force_n[i, b] / blocks
        if g.blocks[i] == blocks:
            g.reference_z_m[i], g.reference_force_n[i] = z_mean, force_mean
            continue
        g.gap_n[i] = (lim.min_stiffness_n_per_m * (g.reference_z_m[i] - z_mean)
                      - (force_mean - g.reference_force_n[i]))
        lie[i] = g.gap_n[i] >= lim.geometry_tolerance_n
    return lie


@kernel
def kinematic(lim, tracking_error, step, manipulability, x_offset, y_offset, orientation):
    """docs/safety.md §6 on the last command's report (the joints' worst tracking error and step): whether it failed,
    and whether the flange is outside the workspace's x/y extent."""
    n = step.size
    joint_bad, outside_xy = np.empty(n, np.bool_), np.empty(n, np.bool_)
    for i in range(n):
        x, y = x_offset[i], y_offset[i]
        drift = math.sqrt(x * x + y * y)
        joint_bad[i] = not (tracking_error[i] <= lim.max_tracking_error_rad and step[i] <= lim.max_joint_step_rad
                            and manipulability[i] >= lim.min_manipulability and drift <= lim.max_xy_drift_m
                            and orientation[i] <= lim.max_orientation_drift_rad)
        outside_xy[i] = not (abs(x) <= lim.half_width_x_m and abs(y) <= lim.half_width_y_m)
    return joint_bad, outside_xy


@kernel
def at_rest_form(z, speed, accel, goal_z):
    return (abs(z - goal_z) <= AT_REST_TOL) & (abs(speed) <= AT_REST_TOL) & (abs(accel) <= AT_REST_TOL)


@kernel
def at_rest(z, speed, accel, goal_z):
    rest = np.empty(z.size, np.bool_)
    for i in range(z.size):
        rest[i] = at_rest_form(z[i], speed[i], accel[i], goal_z[i])
    return rest


@kernel
def since(active, now_s, since_s):
    """When a condition that is active began (kept while it lasts, NaN while it is not active)."""
    if not active:
        return math.nan
    return now_s if math.isnan(since_s) else since_s
