"""`auscult calibrate`: sessions over deploy's runtime, watchdog and command path (a dry run: against the twin), then
the fits, then the files — all of them or none.

Each session is `auscult deploy` with a calibration plan as its program (`CalibrationProgram`): first the arm (the
servo's excitation, then the sensor at rest), fitted at once; then, with --patient, the patient under
`pi_feedforward` plus the probe, the controller told the arm's identified member. Every way out retracts or holds
exactly as deploy does. A fault, a missing sensor, a fit that fails or an estimate the recording cannot give is one
line and no file. With --record and --twin-report, the patient session's files carry a `-patient` suffix.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auscult.calibration.estimates import EstimateError, estimate_patient, estimate_sensor
from auscult.calibration.outputs import (calibrated_description, command_member, output_paths, randomization_data,
                                         write_report, write_yaml)
from auscult.calibration.program import CalibrationPlan, CalibrationProgram, probed
from auscult.calibration.servo_fit import fit_servo, predict
from auscult.deploy.line import DeployLine
from auscult.errors import ConfigError
from auscult.randomization import RandomizationConfig, load_randomization
from auscult.robots import load_robot
from auscult.safety.limits import load_safety_limits, shipped_limits_path

SESSION_MARGIN_S = 30.0
"""A session's cap beyond its planned length: the approach's length is the patient's, not known before, and the
deploy runtime's own start (zeroing, preflight) comes first."""
APPROACH_ALLOWANCE_S = 10.0
"""The approach's share of the hold budget (from the home pose at approach.speed_m_per_s)."""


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
    paths = _check_outputs(req)
    robot = load_robot(req.robot)
    limits = load_safety_limits(req.safety if req.safety is not None else shipped_limits_path(robot.name))
    load_randomization(req.base_randomize)  # a bad base fails before anything moves
    if req.patient and req.patient_s + APPROACH_ALLOWANCE_S > limits.drift.hold_s:
        raise ConfigError(f"--patient-seconds {req.patient_s:g}: the hold budget (drift.hold_s "
                          f"{limits.drift.hold_s:g} s) must cover it plus the ~{APPROACH_ALLOWANCE_S:g} s approach")
    rate = req.rate_hz or robot.control.rate_hz
    workdir = req.log_dir or Path(tempfile.mkdtemp(prefix="auscult-calibrate-"))
    line = DeployLine(robot, limits)
    arm = CalibrationProgram(CalibrationPlan("arm", sensor_s=req.sensor_s), limits, rate)
    arm_summary = _session(req, req.robot, arm, arm.longest_s(line.floor_m, line.top_m) + SESSION_MARGIN_S, rate,
                           workdir / "arm", "")
    fit, sensor, series = analyse_arm(arm)
    member = command_member(fit, robot.control.state_latency_s)
    description = calibrated_description(robot, fit)
    report: dict[str, Any] = {
        "note": ("Only the round trip from a command to /joint_states is observable: the command latency and dead "
                 "time here are the round trip less control.state_latency_s "
                 f"({1e3 * robot.control.state_latency_s:g} ms), which the description states and this session did "
                 "not measure. No sensor bias is claimed (it needs a reference load)."),
        "robot": robot.name, "servo": member, "servo_fit": fit.as_dict(), "sensor": sensor.as_dict(),
        "sessions": {"arm": _session_facts(arm_summary)}}
    report["warnings"] = _servo_warnings(fit, rate) + _sensor_warnings(sensor, limits)
    if req.patient:
        told = workdir / "arm-calibrated.yaml"
        write_yaml(told, description, "the arm as this calibration's first session identified it: the patient "
                   "session's controller is told it")
        patient_program = CalibrationProgram(CalibrationPlan("patient", patient_s=req.patient_s), limits, rate)
        force = req.force_n if req.force_n is not None else _low_end_force_n()
        try:
            summary = _session(req, str(told), patient_program, patient_program.longest_s(line.floor_m, line.top_m)
                               + SESSION_MARGIN_S, rate, workdir / "patient", "-patient", force)
        except ConfigError as failed:
            # What the arm session found may be why the patient's failed: one line still, with that said.
            raise ConfigError("; ".join([*failed.problems, *_servo_warnings(fit, rate)])) from None
        patient, patient_series = analyse_patient(patient_program, robot)
        series.update(patient_series)
        report["patient"] = patient.as_dict()
        report["sessions"]["patient"] = _session_facts(summary) | {"desired_force_n": force}
        if patient.amplitude_m > limits.patient.max_amplitude_m:
            report["warnings"] += [f"the breathing amplitude {1e3 * patient.amplitude_m:.1f} mm exceeds the safety "
                                  f"file's patient.max_amplitude_m {1e3 * limits.patient.max_amplitude_m:.1f} mm"]
    randomization = RandomizationConfig.model_validate(
        randomization_data(req.base_randomize, member, report["sensor"], report.get("patient")))
    report["files"] = {k: str(v) for k, v in paths.items()}
    write_yaml(paths["description"], description, f"{robot.name} as calibrated by auscult calibrate: "
               f"{paths['report_html'].name} says how")
    write_yaml(paths["randomization"], randomization.model_dump(mode="json"),
               f"centred on the arm, sensor and patient auscult calibrate identified ({paths['report_json'].name});\n"
               f"the other terms are {req.base_randomize}'s")
    write_report(paths, report, series)
    return report


def _servo_warnings(fit, rate_hz: float) -> list[str]:
    """A servo that smooths less than a command period follows the stream's steps: say what that does to the tool
    (docs/deployment.md, "Calibrate, deploy, replay")."""
    if fit.smoothing_s >= 1.0 / rate_hz:
        return []
    return [f"the servo smooths over only {1e3 * fit.smoothing_s:.1f} ms, less than a command period at "
            f"{rate_hz:g} Hz: the arm follows each command as a step and the tool shakes (on the twin, tracking on "
            "such a member at 250 Hz swung the true contact force by ±2 N); send at the driver's rate from a "
            "real-time host, or lengthen servoj lookahead_time"]


def _sensor_warnings(sensor, limits) -> list[str]:
    """The safety file's declared drift may only be raised by a measurement (docs/safety.md §16): say when this one
    does; the file stays the user's to edit."""
    drift = abs(sensor.normal_drift_n_per_s) + 2 * sensor.normal_drift_std_n_per_s
    declared = limits.drift.sensor_rate_n_per_s
    if drift <= declared:
        return []
    return [f"the sensor drifted {sensor.normal_drift_n_per_s:+.3f} N/s (± {sensor.normal_drift_std_n_per_s:.3f}) over "
            f"{sensor.seconds:.0f} s, faster than the safety file's drift.sensor_rate_n_per_s {declared:g} N/s: raise "
            "it (the hold budget shortens with it) before deploying"]


def _session(req: CalibrateRequest, robot: str, program: CalibrationProgram, duration_s: float, rate_hz: float,
             log_dir: Path, suffix: str, force_n: float | None = None) -> dict[str, Any]:
    """One deploy session with `program`; ConfigError unless it completed."""
    from auscult.deploy.dry_run import DeployRequest, run_deploy

    def renamed(path: Path | None) -> Path | None:
        return None if path is None else path.with_name(f"{path.stem}{suffix}{path.suffix}")

    summary = run_deploy(DeployRequest(
        robot=robot, dry_run=req.dry_run, confirm_motion=req.confirm_motion, controller="pi_feedforward",
        safety=req.safety, duration_s=duration_s, rate_hz=rate_hz, record=renamed(req.record),
        domain_id=req.domain_id, twin_randomize=req.twin_randomize, twin_seed=req.twin_seed,
        twin_report=renamed(req.twin_report), twin_robot=req.twin_robot, log_dir=log_dir, status=req.status,
        program=program, desired_force_n=force_n,
        wrap_controller=((lambda controller, rate: probed(controller, program.plan, rate))
                         if program.plan.session == "patient" else None)))
    if program.failure is not None:
        raise ConfigError(f"calibration failed, nothing written: {program.failure}")
    if summary.get("stop_reason") != "calibration complete":
        raise ConfigError(f"calibration did not complete ({summary.get('stop_reason')}), nothing written")
    return summary


def _session_facts(summary: dict[str, Any]) -> dict[str, Any]:
    return {key: summary.get(key) for key in ("duration_s", "rate_hz", "max_filtered_force_n", "faults", "log_dir",
                                              "realtime")}


def analyse_arm(program: CalibrationProgram):
    """The servo fit and the sensor estimate of a completed arm session, and the series to plot; ConfigError if
    either cannot be made."""
    rec, marks = program.recording.arrays(), program.recording.marks
    t_cmd, z_cmd, t_joint, z_joint = rec["t_cmd_s"], rec["z_cmd_m"], rec["t_joint_s"], rec["z_joint_m"]
    begin, end = marks["servo_from_s"], marks["servo_to_s"]
    cmd = (t_cmd >= begin - 0.5) & (t_cmd <= end)
    meas = (t_joint >= begin) & (t_joint <= end)
    if meas.sum() < 100:
        raise ConfigError(f"calibration failed, nothing written: {meas.sum()} joint states in the servo's "
                          "excitation (the driver's /joint_states stream stalled?)")
    damping = load_randomization("wide").servo_damping_ratio
    fit = fit_servo(t_cmd[cmd], z_cmd[cmd], t_joint[meas], z_joint[meas], (damping.min, damping.max))
    if not fit.fits:
        raise ConfigError(f"cannot fit, nothing written: {fit.reason}")
    wrench_t, wrench = rec["t_wrench_s"], rec["wrench"].reshape(-1, 6)
    hold = (wrench_t >= marks["sensor_from_s"]) & (wrench_t <= marks["sensor_to_s"])
    try:
        sensor = estimate_sensor(wrench_t[hold], wrench[hold])
    except EstimateError as exc:
        raise ConfigError(f"calibration failed, nothing written: {exc}") from None
    zeta = fit.damping_ratio if fit.form == "second_order" else 1.0
    series = {"cmd_t_s": t_cmd[cmd], "cmd_z_m": z_cmd[cmd], "servo_t_s": t_joint[meas], "servo_z_m": z_joint[meas],
              "fit_z_m": predict(t_joint[meas], t_cmd[cmd], z_cmd[cmd], fit.form, fit.round_trip_dead_time_s,
                                 fit.smoothing_s, zeta, fit.offset_m),
              "sensor_t_s": wrench_t[hold], "sensor_fz_n": -wrench[hold, 2]}
    return fit, sensor, series


def analyse_patient(program: CalibrationProgram, robot):
    """The patient estimate of a completed patient session, and the series to plot; ConfigError if it cannot be
    made."""
    rec, marks = program.recording.arrays(), program.recording.marks
    wrench_t, wrench = rec["t_wrench_s"], rec["wrench"].reshape(-1, 6)
    try:
        patient = estimate_patient(rec["t_joint_s"], rec["z_joint_m"], wrench_t, -wrench[:, 2],
                                   (marks["patient_from_s"], marks["patient_to_s"]), robot.control.state_latency_s,
                                   program.plan.probe_frequency_hz)
    except EstimateError as exc:
        raise ConfigError(f"calibration failed, nothing written: {exc}") from None
    window = (wrench_t >= marks["patient_from_s"]) & (wrench_t <= marks["patient_to_s"])
    return patient, {"patient_t_s": wrench_t[window], "patient_force_n": -wrench[window, 2]}
