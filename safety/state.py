"""The supervisor's states, as names for people and as plain ints for the tick's arrays."""

from __future__ import annotations

import enum


class State(enum.IntEnum):
    """Where each robot's state machine is."""

    IDLE = 0
    """Not started: nothing is planned and the output echoes the last finite measured height."""
    APPROACH = 1
    """Descending at approach.speed_m_per_s toward the workspace floor until contact is detected."""
    TRACK = 2
    """In contact with the controller in charge."""
    RETRACT = 3
    """Rising away from the chest after a fault."""
    HOLD = 4
    """Stopping (then stopped) out of contact after a fault."""
    DONE = 5
    """The retract is over; at rest until reset."""
    REZERO_RISE = 6
    """A re-zero cycle's planned rise from the chest to the re-zero pose (the hold budget is spent; not a fault)."""
    REZERO_WAIT = 7
    """At the re-zero pose: waiting for the arm to be still, then for the caller to zero the sensor; the cycle's
    re-approach is an APPROACH (`SupervisorOutput.in_cycle` tells it from the first one)."""
    EXCITE = 8
    """Calibration out of contact: the setpoint follows the caller's excitation (its Δz) within the calibration limits,
    never below the chest's highest reach plus drift.clearance_m; any fault holds (or retracts: both rise)."""


# The tick compares and writes state arrays with these plain ints: numpy takes an IntEnum operand through a slow
# generic path (~5 µs per comparison at N = 1, measured), a tenth of the 2 ms control cycle over one tick.
IDLE, APPROACH, TRACK, RETRACT, HOLD, DONE, REZERO_RISE, REZERO_WAIT, EXCITE = (int(s) for s in State)
