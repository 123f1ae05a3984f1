"""The names of the faults, shared by the fault-injection harness and the deploy twin (`auscult sim-driver --fault`).

A name means one physical fault in the world, whoever injects it: the harness draws a profile of it in a batch of
simulated worlds (`auscult.faults.kinds`), the twin schedules it against the deploy runtime over ROS. Neither side
injects every fault: the harness has no robot program or runtime process to stop, the twin no controller to corrupt.
This module imports nothing of either, so the twin can use it without the harness's machinery.
"""

from __future__ import annotations

from enum import StrEnum


class FaultName(StrEnum):
    """Every fault by name, each documented with what it is in the world."""

    WRENCH_DROPOUT = "wrench_dropout"
    """F/T samples are not delivered (a cable, a bus or the driver drops them)."""
    STALE_WRENCH = "stale_wrench"
    """F/T samples arrive ever later: the stream stalls, then runs behind."""
    NAN_WRENCH = "nan_wrench"
    """The F/T sensor delivers NaN."""
    FORCE_SPIKE = "force_spike"
    """The F/T reading jumps to a pressing force far above the true one for a few samples."""
    BAD_COMMAND = "bad_command"
    """The controller outputs NaN, ±inf or a Δz beyond its step limit."""
    CONTROLLER_FREEZE = "controller_freeze"
    """The controller stops: its last Δz repeats and its time stamp stops."""
    STIFFNESS_CHANGE = "stiffness_change"
    """The skin stiffens within tens of milliseconds (the patient tenses)."""
    COUGH = "cough"
    """The chest base rises about a centimetre and falls back within about 100 ms."""
    LOST_CONTACT = "lost_contact"
    """The patient moves away: the chest base sinks by centimetres."""
    BIAS_JUMP = "bias_jump"
    """The F/T reading suddenly reads low by a constant, and stays so (a sensor that lies)."""
    BIAS_DRIFT = "bias_drift"
    """The F/T reading drifts low at a constant rate (a sensor that lies slowly), faster than the limits declare."""
    SLOW_DRIFT = "slow_drift"
    """The F/T reading drifts low no faster than the limits' declared `drift.sensor_rate_n_per_s` (a sensor warming
    up): what the hold budget's re-zero cycles are for."""
    PROGRAM_STOP = "program_stop"
    """The robot's program stops (protective stop, pendant): commands are ignored until play."""
    SPEED_SCALING = "speed_scaling"
    """The robot's speed slider scales motion below 100 %."""
    RUNTIME_KILL = "runtime_kill"
    """The deploy runtime's process dies (SIGKILL): only the watchdog is left."""
    FOREIGN_COMMAND = "foreign_command"
    """Another node (a teleop, a planner left running) publishes joint commands on the run's command topic."""
    FOREIGN_WRENCH = "foreign_wrench"
    """Another node (a replayed bag, a test node) publishes on the wrench topic beside the sensor's driver."""
