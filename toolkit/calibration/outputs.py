"""What a calibration writes: a copy of the robot description with the identified servo member and latency, a
randomisation file centred on the identified patient and sensor, and a report (JSON, and HTML with the measured vs
fitted response plotted). Never a safety limit: those stay the user's file."""

from __future__ import annotations

import base64
import datetime
import html
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auscult.calibration.servo_fit import ServoFit
from auscult.randomization import load_randomization
from auscult.robots import RobotDescription

LATENCY_SPREAD_S = 0.003
"""± around the identified latency and dead time in the randomisation file: the calibration's stated accuracy."""
STIFFNESS_SPREAD = 0.15
PERIOD_SPREAD = 0.05
"""At least these relative spreads around the identified stiffness and period (its accuracy); more if the breaths'
spread is wider."""
NOISE_SPREAD = 0.2


def output_paths(description_out: Path) -> dict[str, Path]:
    stem = description_out.with_suffix("")
    return {"description": description_out, "randomization": Path(f"{stem}.randomization.yaml"),
            "report_json": Path(f"{stem}.report.json"), "report_html": Path(f"{stem}.report.html")}


def command_member(fit: ServoFit, state_latency_s: float) -> dict[str, float | str]:
    """The member in the description's terms: the round trip less the joint states' reporting delay."""
    dead = max(fit.round_trip_dead_time_s - state_latency_s, 0.0)
    return {"command_latency_s": round(dead + fit.smoothing_s, 4), "dead_time_s": round(dead, 4),
            "form": fit.form, "damping_ratio": round(fit.damping_ratio, 3) if fit.form == "second_order" else None}


def calibrated_description(robot: RobotDescription, fit: ServoFit) -> dict[str, Any]:
    """The description's data with the identified member; the MJCF path made to resolve from the new file."""
    data = robot.model_dump(mode="json")
    member = command_member(fit, robot.control.state_latency_s)
    today = datetime.date.today().isoformat()
    control = data["control"]
    control["command_latency_s"] = member["command_latency_s"]
    control["command_latency_source"] = (
        f"auscult calibrate {today}: round trip command → /joint_states {1e3 * fit.round_trip_s:.1f} ms measured, "
        f"less control.state_latency_s {1e3 * robot.control.state_latency_s:.1f} ms (stated, not measured)")
    control["servo_model"].update(
        dead_time_s=member["dead_time_s"], form=member["form"],
        damping_ratio=member["damping_ratio"] or control["servo_model"]["damping_ratio"],
        source=(f"auscult calibrate {today} with servoj gain {robot.control.servoj.gain:g}, lookahead_time "
                f"{robot.control.servoj.lookahead_time_s:g} s: fitted dead time {1e3 * fit.round_trip_dead_time_s:.1f}"
                f" ± {1e3 * fit.dead_time_std_s:.2f} ms (round trip), smoothing {1e3 * fit.smoothing_s:.1f} ± "
                f"{1e3 * fit.smoothing_std_s:.2f} ms, residual {1e6 * fit.residual_rms_m:.0f} µm RMS"))
    data["mjcf_file"] = str(robot.mjcf_path)
    return data


def randomization_data(base: str, member: dict[str, Any], sensor: dict[str, Any],
                       patient: dict[str, Any] | None) -> dict[str, Any]:
    """The base preset with the identified terms in their place: the servo member within the stated accuracy, the
    sensor's noise and drift, and (with a patient) the stiffness, period and amplitude over their measured spread."""
    cfg = load_randomization(base).model_dump(mode="json")
    latency, dead = member["command_latency_s"], member["dead_time_s"]

    def around(value: float, spread: float, low: float = 0.0) -> dict[str, float]:
        return {"min": round(max(value - spread, low), 6), "max": round(value + spread, 6)}

    fraction = dead / latency if latency > 0 else 1.0
    drift = abs(sensor["normal_drift_n_per_s"]) + 2 * sensor["normal_drift_std_n_per_s"]
    ranges = {"command_latency_s": around(latency, LATENCY_SPREAD_S, 0.002),
              "servo_dead_time_fraction": {"min": round(max(fraction - LATENCY_SPREAD_S / latency, 0.0), 4),
                                           "max": round(min(fraction + LATENCY_SPREAD_S / latency, 1.0), 4)},
              "servo_second_order_share": 1.0 if member["form"] == "second_order" else 0.0,
              "ft_force_noise_n": around(sensor["noise_std"]["fz"], NOISE_SPREAD * sensor["noise_std"]["fz"]),
              "ft_drift_n_per_s": {"min": -round(drift, 6), "max": round(drift, 6)}}
    if member["form"] == "second_order":
        ranges["servo_damping_ratio"] = around(member["damping_ratio"], 0.1, 0.05)
    if patient is not None:
        k, period, amplitude = patient["stiffness_n_per_m"], patient["period_s"], patient["amplitude_m"]
        ranges.update(
            stiffness_n_per_m=around(k, max(STIFFNESS_SPREAD * k, 2 * patient["stiffness_std_n_per_m"])),
            period_s=around(period, max(PERIOD_SPREAD * period, 2 * patient["period_spread_s"])),
            amplitude_m=around(amplitude, max(0.2 * amplitude, 2 * patient["amplitude_spread_m"])))
    for name, value in ranges.items():
        cfg[name] = value
    return cfg


def write_yaml(path: Path, data: dict[str, Any], header: str) -> None:
    text = "".join(f"# {line}\n" for line in header.splitlines()) + yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=120)
    path.write_text(text, encoding="utf-8")


def write_report(paths: dict[str, Path], report: dict[str, Any], series: dict[str, np.ndarray]) -> None:
    paths["report_json"].write_text(json.dumps(report, indent=2, default=float) + "\n", encoding="utf-8")
    paths["report_html"].write_text(_html(report, _figure(series)), encoding="utf-8")


def _figure(series: dict[str, np.ndarray]) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = 3 if "patient_t_s" in series else 2
    fig, axes = plt.subplots(rows, 1, figsize=(10, 3.2 * rows))
    t0 = series["servo_t_s"][0]
    ax = axes[0]
    ax.plot(series["cmd_t_s"] - t0, 1e3 * series["cmd_z_m"], lw=0.8, label="commanded")
    ax.plot(series["servo_t_s"] - t0, 1e3 * series["servo_z_m"], lw=0.8, label="measured (/joint_states)")
    ax.plot(series["servo_t_s"] - t0, 1e3 * series["fit_z_m"], lw=0.8, ls="--", label="fitted member")
    ax.set(xlabel="time [s]", ylabel="flange z [mm]", title="servo: commanded, measured and fitted response")
    ax.legend(loc="upper right")
    ax = axes[1]
    ax.plot(series["sensor_t_s"] - series["sensor_t_s"][0], series["sensor_fz_n"], lw=0.5)
    ax.set(xlabel="time [s]", ylabel="pressing force −Fz [N]", title="sensor at rest, out of contact")
    if rows == 3:
        ax = axes[2]
        ax.plot(series["patient_t_s"] - series["patient_t_s"][0], series["patient_force_n"], lw=0.5, label="force")
        ax.set(xlabel="time [s]", ylabel="force [N]", title="patient: tracking with the probe")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=90)
    plt.close(fig)
    return base64.b64encode(buffer.getvalue()).decode()


def _html(report: dict[str, Any], png_b64: str) -> str:
    rows = "".join(f"<tr><th>{html.escape(k)}</th><td><pre>{html.escape(json.dumps(v, indent=1, default=float))}"
                   f"</pre></td></tr>" for k, v in report.items())
    return (f"<!doctype html><meta charset='utf-8'><title>auscult calibration</title><h1>auscult calibration</h1>"
            f"<p>{html.escape(report['note'])}</p><img src='data:image/png;base64,{png_b64}'>"
            f"<table>{rows}</table>\n")
