"""`auscult calibrate`: one session over deploy's runtime, watchdog and command path (a dry run: against the twin),
then the fits, then the files — all of them or none.

The session is `auscult deploy` with the calibration's plan as its program (`CalibrationProgram`) and
`pi_feedforward` plus the probe as its controller; every way out retracts or holds exactly as deploy does. The
analysis runs only on a session that completed: a fault, a missing sensor, a fit that fails or an estimate the
recording cannot give is one line and no file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from auscult.calibration.estimates import EstimateError, estimate_patient, estimate_sensor
from auscult.calibration.outputs import (calibrated_description, command_member, output_paths, randomization_data,
                                         write_report, write_yaml)
from auscult.calibration.program import CalibrationPlan, CalibrationProgram, probed
from auscult.calibration.servo_fit import fit_servo, predict
from auscult.errors import ConfigError
from auscult.randomization import RandomizationConfig
from auscult.robots import load_robot
from auscult.safety.limits import load_safety_limits, shipped_limits_path

SESSION_MARGIN_S = 30.0
"""The runtime's duration beyond the plan's own length: the approach's time is the patient's, not known before."""


@dataclass
class CalibrateRequest:
    robot: str = "ur5e"
    out: Path = Path("calibrated.yaml")
    patient: bool = False
    dry_run: bool = False
    confirm_motion: bool = False
    safety: Path | None = None
    sensor_s: float = 10.0
    patient_s: float = 20.0
    force_n: float | None = None
    rate_hz: float | None = None
    base_randomize: str = "wide"
    record: Path | None = None
    twin_robot: Path | None = None
    twin_randomize: str = "paper"
    twin_seed: int = 0
    twin_report: Path | None = None
    domain_id: int | None = None
    log_dir: Path | None = None
    status: bool = True


def _check_outputs(req: CalibrateRequest) -> dict[str, Path]:
    if req.out.suffix not in (".yaml", ".yml"):
        raise ConfigError(f"--out {req.out}: the calibrated robot description is a .yaml file")
    if not req.out.parent.is_dir():
        raise ConfigError(f"--out {req.out}: folder {req.out.parent} does not exist")
    paths = output_paths(req.out)
    taken = [str(p) for p in paths.values() if p.exists()]
    if taken:
        raise ConfigError(f"--out {req.out}: {', '.join(taken)} exist(s); choose another name (nothing is "
                          "overwritten)")
    return paths


def _low_end_force_n() -> float:
    """The low end of the shipped policy's trained force range: the gentlest contact a policy will be asked for."""
    from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, MANIFEST_FILE, read_manifest

    return float(read_manifest(DEFAULT_BUNDLE_DIR / MANIFEST_FILE).desired_force.training_range_n[0])


def run_calibrate(req: CalibrateRequest) -> dict[str, Any]:
    from auscult.deploy.dry_run import DeployRequest, run_deploy

    paths = _check_outputs(req)
    robot = load_robot(req.robot)
    limits = load_safety_limits(req.safety if req.safety is not None else shipped_limits_path(robot.name))
    RandomizationConfig.model_validate(_base(req.base_randomize))
    if req.patient and req.patient_s + 10.0 > limits.drift.hold_s:
        raise ConfigError(f"--patient-seconds {req.patient_s:g}: the hold budget (drift.hold_s "
                          f"{limits.drift.hold_s:g} s) must cover it plus the ~10 s approach")
    plan = CalibrationPlan(sensor_s=req.sensor_s, patient=req.patient, patient_s=req.patient_s)
    rate = req.rate_hz or robot.control.rate_hz
    program = CalibrationProgram(plan, limits, rate)
    force = req.force_n if req.force_n is not None else _low_end_force_n()
    duration = 20.0 + plan.sensor_s + (plan.patient_s + SESSION_MARGIN_S if plan.patient else 0.0)
    summary = run_deploy(DeployRequest(
        robot=req.robot, dry_run=req.dry_run, confirm_motion=req.confirm_motion, controller="pi_feedforward",
        safety=req.safety, duration_s=duration, rate_hz=rate, record=req.record, domain_id=req.domain_id,
        twin_randomize=req.twin_randomize, twin_seed=req.twin_seed, twin_report=req.twin_report,
        twin_robot=req.twin_robot, log_dir=req.log_dir, status=req.status, program=program, desired_force_n=force,
        wrap_controller=lambda controller, rate_hz: probed(controller, plan, rate_hz)))
    if program.failure is not None:
        raise ConfigError(f"calibration failed, nothing written: {program.failure}")
    if summary.get("stop_reason") != "calibration complete":
        raise ConfigError(f"calibration did not complete ({summary.get('stop_reason')}), nothing written")
    report, series = analyse(program, robot, limits.patient.max_amplitude_m, plan)
    member = command_member(report["servo_fit"], robot.control.state_latency_s)
    report["servo"] = member
    fit = report.pop("servo_fit")
    report["servo_fit"] = fit.as_dict()
    description = calibrated_description(robot, Path(req.robot), fit, req.out)
    load_check = RandomizationConfig.model_validate(randomization_data(req.base_randomize, member, report["sensor"],
                                                                      report.get("patient")))
    report.update(session={"duration_s": summary.get("duration_s"), "rate_hz": rate, "desired_force_n": force,
                           "max_filtered_force_n": summary.get("max_filtered_force_n"),
                           "faults": summary.get("faults"), "log_dir": summary.get("log_dir")},
                  files={k: str(v) for k, v in paths.items()})
    write_yaml(paths["description"], description, f"{robot.name} as calibrated by auscult calibrate: "
               f"{paths['report_html'].name} says how")
    write_yaml(paths["randomization"], load_check.model_dump(mode="json"),
               f"centred on the arm, sensor and patient auscult calibrate identified ({paths['report_json'].name});\n"
               f"the other terms are {req.base_randomize}'s")
    write_report(paths, report, series)
    return report


def _base(name: str) -> dict:
    from auscult.randomization import load_randomization

    return load_randomization(name).model_dump(mode="json")


def analyse(program: CalibrationProgram, robot, max_amplitude_m: float, plan: CalibrationPlan):
    """The fits and estimates of a completed session: (report, plot series); ConfigError if any cannot be made."""
    rec, marks = program.recording.arrays(), program.recording.marks
    t_cmd, z_cmd, t_joint, z_joint = rec["t_cmd_s"], rec["z_cmd_m"], rec["t_joint_s"], rec["z_joint_m"]
    begin, end = marks["servo_from_s"], marks["servo_to_s"]
    cmd = (t_cmd >= begin - 0.5) & (t_cmd <= end)
    meas = (t_joint >= begin) & (t_joint <= end)
    if meas.sum() < 100:
        raise ConfigError(f"calibration failed, nothing written: {meas.sum()} joint states in the servo's "
                          "excitation (the driver's /joint_states stream stalled?)")
    damping = RandomizationConfig.model_validate(_base("wide")).servo_damping_ratio
    fit = fit_servo(t_cmd[cmd], z_cmd[cmd], t_joint[meas], z_joint[meas], (damping.min, damping.max))
    if not fit.fits:
        raise ConfigError(f"cannot fit, nothing written: {fit.reason}")
    wrench_t, wrench = rec["t_wrench_s"], rec["wrench"].reshape(-1, 6)
    hold = (wrench_t >= marks["sensor_from_s"]) & (wrench_t <= marks["sensor_to_s"])
    try:
        sensor = estimate_sensor(wrench_t[hold], wrench[hold])
        patient = None
        if plan.patient:
            patient = estimate_patient(t_joint, z_joint, wrench_t, -wrench[:, 2],
                                       (marks["patient_from_s"], marks["patient_to_s"]),
                                       robot.control.state_latency_s, plan.probe_frequency_hz)
    except EstimateError as exc:
        raise ConfigError(f"calibration failed, nothing written: {exc}") from None
    zeta = fit.damping_ratio if fit.form == "second_order" else 1.0
    series = {"cmd_t_s": t_cmd[cmd], "cmd_z_m": z_cmd[cmd], "servo_t_s": t_joint[meas], "servo_z_m": z_joint[meas],
              "fit_z_m": predict(t_joint[meas], t_cmd[cmd], z_cmd[cmd], fit.form or "first_order",
                                 fit.round_trip_dead_time_s, fit.smoothing_s, zeta, fit.offset_m),
              "sensor_t_s": wrench_t[hold], "sensor_fz_n": -wrench[hold, 2]}
    report: dict[str, Any] = {
        "note": ("Only the round trip from a command to /joint_states is observable: the command latency and dead "
                 f"time here are the round trip less control.state_latency_s "
                 f"({1e3 * robot.control.state_latency_s:g} ms), which the description states and this session did "
                 "not measure. No sensor bias is claimed (it needs a reference load)."),
        "robot": robot.name, "servo_fit": fit, "sensor": sensor.as_dict()}
    if patient is not None:
        report["patient"] = patient.as_dict()
        if patient.amplitude_m > max_amplitude_m:
            report["warnings"] = [f"the breathing amplitude {1e3 * patient.amplitude_m:.1f} mm exceeds the safety "
                                  f"file's patient.max_amplitude_m {1e3 * max_amplitude_m:.1f} mm"]
        window = (t_joint >= marks["patient_from_s"]) & (t_joint <= marks["patient_to_s"])
        series.update(patient_t_s=wrench_t[(wrench_t >= marks["patient_from_s"])],
                      patient_force_n=-wrench[wrench_t >= marks["patient_from_s"], 2])
        report["patient"]["joint_states"] = int(window.sum())
    if not math.isfinite(fit.round_trip_s):
        raise ConfigError("cannot fit, nothing written: the fit did not converge")
    return report, {k: np.asarray(v) for k, v in series.items()}
