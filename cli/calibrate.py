"""`auscult calibrate`: measure the arm's servo member, its F/T sensor and (with --patient) the patient, over deploy's
ROS 2 interfaces, runtime and watchdog."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from auscult.cli.app import app, require, user_errors


@app.command("calibrate")
@user_errors
def calibrate(
    out: Annotated[Path, typer.Option(help="The calibrated robot description to write (a .yaml); beside it "
                                      "NAME.randomization.yaml and NAME.report.{json,html}.")],
    robot: Annotated[str, typer.Option(help="Robot name or description YAML (its servoj settings and "
                                       "control.state_latency_s are taken as stated).")] = "ur5e",
    patient: Annotated[bool, typer.Option("--patient", help="Also measure the patient in contact (stiffness, "
                                          "breathing period and amplitude) under pi_feedforward.")] = False,
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Against the MuJoCo twin on an isolated ROS domain.")] = False,
    confirm_motion: Annotated[bool, typer.Option("--confirm-motion", help="Required to move a real robot.")] = False,
    safety: Annotated[Path | None, typer.Option(help="Safety-limit file (required for a real robot).")] = None,
    sensor_seconds: Annotated[float, typer.Option(help="The sensor's hold at rest \\[s] (thermal drift needs "
                                                  "minutes).")] = 10.0,
    patient_seconds: Annotated[float, typer.Option(help="Contact time with the patient \\[s].")] = 20.0,
    force: Annotated[float | None, typer.Option(help="Contact force for the patient phase \\[N] (default: the low end "
                                                "of the shipped policy's trained range).")] = None,
    rate_hz: Annotated[float | None, typer.Option(help="Control rate \\[Hz] (default: the robot's).")] = None,
    base_randomize: Annotated[str, typer.Option(help="The preset whose other terms the randomisation file "
                                                "keeps.")] = "wide",
    record: Annotated[Path | None, typer.Option(help="Also write the session's MCAP log here (for replay).")] = None,
    twin_robot: Annotated[Path | None, typer.Option(help="Dry run: the twin's own description (a hidden arm).")] = None,
    twin_randomize: Annotated[str, typer.Option(help="Dry run: the twin's patient (preset or YAML).")] = "paper",
    twin_seed: Annotated[int, typer.Option(help="Dry run: the twin's seed.")] = 0,
    twin_report: Annotated[Path | None, typer.Option(help="Dry run: where the twin writes its report.")] = None,
    domain_id: Annotated[int | None, typer.Option(help="Dry run: use the twin already serving this ROS domain.")] = None,
    log_dir: Annotated[Path | None, typer.Option(help="Keep the twin's and the watchdog's logs here.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No live status line.")] = False,
) -> None:
    """Identify this arm's servo member and sensor (and the patient), and write them for train, eval and deploy."""
    from auscult.calibration.session import CalibrateRequest, run_calibrate

    require("--sensor-seconds", sensor_seconds, above=1.0)
    require("--patient-seconds", patient_seconds, above=4.0)
    require("--force", force, above=0.0)
    require("--rate-hz", rate_hz, above=0.0)
    require("--twin-seed", twin_seed, at_least=0)
    report = run_calibrate(CalibrateRequest(
        robot=robot, out=out, patient=patient, dry_run=dry_run, confirm_motion=confirm_motion, safety=safety,
        sensor_s=sensor_seconds, patient_s=patient_seconds, force_n=force, rate_hz=rate_hz,
        base_randomize=base_randomize, record=record, twin_robot=twin_robot, twin_randomize=twin_randomize,
        twin_seed=twin_seed, twin_report=twin_report, domain_id=domain_id, log_dir=log_dir, status=not quiet))
    servo, fit = report["servo"], report["servo_fit"]
    typer.echo(f"servo: {servo['form']}, command latency {1e3 * servo['command_latency_s']:.1f} ms, dead time "
               f"{1e3 * servo['dead_time_s']:.1f} ms (round trip {1e3 * fit['round_trip_s']:.1f} ms, residual "
               f"{1e6 * fit['residual_rms_m']:.0f} µm RMS)")
    sensor = report["sensor"]
    typer.echo(f"sensor: Fz noise {sensor['noise_std']['fz']:.3f} N, drift {sensor['normal_drift_n_per_s']:+.4f} N/s "
               f"over {sensor['seconds']:.0f} s")
    if "patient" in report:
        p = report["patient"]
        typer.echo(f"patient: {p['stiffness_n_per_m']:.0f} N/m, period {p['period_s']:.2f} s, amplitude "
                   f"{1e3 * p['amplitude_m']:.1f} mm over {p['breaths']} breaths")
    for line in report.get("warnings", []):
        typer.echo(f"warning: {line}")
    typer.echo("wrote " + ", ".join(report["files"].values()))
