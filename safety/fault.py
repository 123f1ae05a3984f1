"""What the supervisor can find wrong, as bits of one mask per robot, each with a one-line description for logs."""

from __future__ import annotations

import enum
from collections.abc import Mapping
from types import MappingProxyType


class Fault(enum.IntFlag):
    """A latched reason to stop; `SupervisorOutput.faults` holds them OR-ed per robot."""

    SENSOR_STALE = enum.auto()
    SENSOR_INVALID = enum.auto()
    SENSOR_LIE = enum.auto()
    FORCE_HARD = enum.auto()
    TORQUE = enum.auto()
    FORCE_SOFT = enum.auto()
    CONTROLLER_STALE = enum.auto()
    CONTROLLER_INVALID = enum.auto()
    CONTROLLER_RANGE = enum.auto()
    WORKSPACE = enum.auto()
    INDENTATION = enum.auto()
    LOST_CONTACT = enum.auto()
    CONTACT_TIMEOUT = enum.auto()
    NO_CONTACT_FOUND = enum.auto()
    JOINT_COMMAND = enum.auto()
    PLANNER = enum.auto()
    STOP_REQUESTED = enum.auto()
    END_OF_TRAVEL = enum.auto()
    FOREIGN_PUBLISHER = enum.auto()
    SENSOR_ZERO = enum.auto()
    EXCITATION_CONTACT = enum.auto()


DESCRIPTIONS: Mapping[Fault, str] = MappingProxyType(
    {
        Fault.SENSOR_STALE: "no sensor sample within watchdog.sensor_timeout_s of the clock (or one from the future)",
        Fault.SENSOR_INVALID: "a NaN or infinite force, torque or flange height in the sensor sample",
        Fault.SENSOR_LIE: "a raw force step that the flange's motion and the chest's speed cannot explain",
        Fault.FORCE_HARD: "raw force at or above force.hard_limit_n on the debounce count of consecutive samples",
        Fault.TORQUE: "raw torque at or above force.torque_limit_n_m on the debounce count of consecutive samples",
        Fault.FORCE_SOFT: "filtered force at or above force.soft_limit_n for force.soft_limit_persist_s",
        Fault.CONTROLLER_STALE: "the controller's command is older than watchdog.controller_timeout_s",
        Fault.CONTROLLER_INVALID: "the controller's Δz is NaN or infinite",
        Fault.CONTROLLER_RANGE: "the controller's |Δz| exceeds tracking.max_step_m",
        Fault.WORKSPACE: "the controller's target left the workspace box, or the flange left its x/y extent",
        Fault.INDENTATION: "target, setpoint or flange deeper than indentation.max_depth_m below contact onset",
        Fault.LOST_CONTACT: "filtered force below contact.lost_force_n, and not back at approach.contact_detect_n, for "
                             "contact.lost_duration_s",
        Fault.CONTACT_TIMEOUT: "in contact longer than contact.max_duration_s",
        Fault.NO_CONTACT_FOUND: "the approach reached the workspace floor without detecting contact",
        Fault.JOINT_COMMAND: "the joint command failed a joint_command check (error, step, manipulability, drift)",
        Fault.PLANNER: "the setpoint smoother could not plan and followed its jerk-limited stop",
        Fault.STOP_REQUESTED: "an external stop was requested",
        Fault.END_OF_TRAVEL: "the spring mount's end-of-travel switch closed: the head presses at least the switch "
                             "force, whatever the F/T sensor reads",
        Fault.FOREIGN_PUBLISHER: "a node other than this run's publishes the joint commands (or a command without "
                                 "this run's mark reached the topic), or a second node publishes a topic the "
                                 "supervisor trusts (docs/safety.md §14)",
        Fault.SENSOR_ZERO: "a re-zero cycle's zeroing failed: no zero_ftsensor service, a refusal, or no answer in "
                           "time (docs/safety.md §16)",
        Fault.EXCITATION_CONTACT: "the filtered force reached approach.contact_detect_n during a calibration's "
                                  "excitation, which runs out of every breath's reach (docs/safety.md §17)",
    }
)
"""One line per fault, for logs and reports."""

CONTACT_NOT_RULED_OUT = (
    Fault.SENSOR_STALE
    | Fault.SENSOR_INVALID
    | Fault.SENSOR_LIE
    | Fault.FORCE_HARD
    | Fault.TORQUE
    | Fault.FORCE_SOFT
    | Fault.INDENTATION
    | Fault.NO_CONTACT_FOUND
    | Fault.END_OF_TRAVEL
    | Fault.FOREIGN_PUBLISHER
    | Fault.EXCITATION_CONTACT
)
"""Faults after which the force reading cannot show the head is off the skin: out of contact they retract too. A
foreign publisher is one: a second wrench stream mixes another force into the reading, and a foreign command stream
may have moved the arm where the supervisor did not send it."""


def describe(faults: int) -> list[str]:
    """`NAME: description` for each fault set in the mask, in bit order."""
    return [f"{fault.name}: {DESCRIPTIONS[fault]}" for fault in Fault if faults & fault]
