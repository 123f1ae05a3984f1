"""The names of the faults, shared by the fault-injection harness and the deploy twin (`auscult sim-driver --fault`).

A name means one physical fault in the world, whoever injects it: the harness draws a profile of it in a batch of
simulated worlds (`auscult.faults.kinds`), the twin schedules it against the deploy runtime over ROS. Neither side
injects every fault: the harness has no robot program or runtime process to stop, the twin no controller to corrupt.
This module imports nothing of either, so the twin can use it without the harness's machinery.
"""

from __future__ import annotations

from enum import StrEnum


class FaultName(StrEnum):
    """Every fault by name; `MEANING` says what each one is in the world."""

    WRENCH_DROPOUT = "wrench_dropout"
    STALE_WRENCH = "stale_wrench"
    NAN_WRENCH = "nan_wrench"
    FORCE_SPIKE = "force_spike"
    BAD_COMMAND = "bad_command"
    CONTROLLER_FREEZE = "controller_freeze"
    STIFFNESS_CHANGE = "stiffness_change"
    COUGH = "cough"
    LOST_CONTACT = "lost_contact"
    BIAS_JUMP = "bias_jump"
    BIAS_DRIFT = "bias_drift"
    PROGRAM_STOP = "program_stop"
    SPEED_SCALING = "speed_scaling"
    RUNTIME_KILL = "runtime_kill"


MEANING: dict[FaultName, str] = {
    FaultName.WRENCH_DROPOUT: "F/T samples are not delivered (a cable, a bus or the driver drops them)",
    FaultName.STALE_WRENCH: "F/T samples arrive ever later: the stream stalls, then runs behind",
    FaultName.NAN_WRENCH: "the F/T sensor delivers NaN",
    FaultName.FORCE_SPIKE: "the F/T reading jumps to a pressing force far above the true one for a few samples",
    FaultName.BAD_COMMAND: "the controller outputs NaN, ±inf or a Δz beyond its step limit",
    FaultName.CONTROLLER_FREEZE: "the controller stops: its last Δz repeats and its time stamp stops",
    FaultName.STIFFNESS_CHANGE: "the skin stiffens within tens of milliseconds (the patient tenses)",
    FaultName.COUGH: "the chest base rises about a centimetre and falls back within about 100 ms",
    FaultName.LOST_CONTACT: "the patient moves away: the chest base sinks by centimetres",
    FaultName.BIAS_JUMP: "the F/T reading suddenly reads low by a constant, and stays so (a sensor that lies)",
    FaultName.BIAS_DRIFT: "the F/T reading drifts low at a constant rate (a sensor that lies slowly)",
    FaultName.PROGRAM_STOP: "the robot's program stops (protective stop, pendant): commands are ignored until play",
    FaultName.SPEED_SCALING: "the robot's speed slider scales motion below 100 %",
    FaultName.RUNTIME_KILL: "the deploy runtime's process dies (SIGKILL): only the watchdog is left",
}
"""The world-side meaning of each fault, stated once for both injectors."""
