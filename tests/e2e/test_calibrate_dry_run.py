"""End to end over real DDS: `auscult calibrate --dry-run` against a twin whose arm, sensor and patient are hidden
(drawn from the servo family and a patient range; the twin reports its joints late, as a driver does), then the
recovered numbers against the twin's truth, within bounds stated before the run; then `auscult replay` of the
sessions' MCAPs through the twin's own description, a 15 ms-off one and the calibrated one (a member outside the
family is "cannot fit": tests/test_calibration.py, on the twin's own plant). Runs share the deploy tests' lock file (one loop on the 2 cores at a time).

CI draws member 0; `AUSCULT_CALIBRATE_SEEDS=0,1,2,3,4,5` draws more (docs/deployment.md has the figures)."""

from __future__ import annotations

import fcntl
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("rclpy")

from auscult.deploy.line import DeployLine
from auscult.randomization import preset_path
from auscult.robots import KNOWN_ROBOTS, load_robot
from auscult.safety.limits import load_safety_limits, shipped_limits_path
from auscult.sim.servo_stream import ramp_stop_overshoot

LIMITS = load_safety_limits(shipped_limits_path("ur5e"))
LINE = DeployLine(load_robot("ur5e"), LIMITS)
BOUNDS = {"dead_time_s": 0.003, "command_latency_s": 0.003, "smoothing_rel": 0.25, "smoothing_s": 0.002,
          "noise_rel": 0.20, "stiffness_rel": 0.15, "period_rel": 0.05}
"""The issue's bounds on what calibrate recovers, stated before any run."""
PATIENT = {"stiffness_n_per_m": {"min": 2500, "max": 6000, "distribution": "log_uniform"},
           "period_s": {"min": 3.0, "max": 5.0}, "amplitude_m": {"min": 0.006, "max": 0.012},
           "ft_force_noise_n": {"min": 0.1, "max": 0.5}}
"""The hidden patients: `paper` with these drawn (a regular breath: the period bound is on one patient's period)."""
REPLAY_RIGHT_MAX_MM = 0.1
REPLAY_OFF_S, REPLAY_OFF_RATIO, REPLAY_OFF_MIN_MM = 0.015, 3.0, 0.1
"""Stated before the runs: the twin's own description replays its run within 0.1 mm RMS at the flange; one with
15 ms more latency and dead time is at least 3× that and 0.1 mm."""
SEEDS = [int(s) for s in os.environ.get("AUSCULT_CALIBRATE_SEEDS", "0").split(",")]
RATE_HZ = 250.0
"""As the deploy tests: a loaded 2-core machine holds 250 Hz far more often than 500 Hz."""


@pytest.fixture()
def serial():
    with open(Path("/tmp/auscult-deploy-tests.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield
        fcntl.flock(lock, fcntl.LOCK_UN)


def hidden_member(seed: int) -> dict:
    """A member drawn from the family the `wide` preset randomises (latency 20–60 ms, dead time 10–100 % of it, the
    second-order form half the time, ζ 0.5–1) and a joint-state delay of 1–4 ms."""
    rng = np.random.default_rng(1000 + seed)
    latency = float(rng.uniform(0.020, 0.060))
    return {"command_latency_s": round(latency, 4), "dead_time_s": round(float(rng.uniform(0.1, 1.0)) * latency, 4),
            "form": "second_order" if rng.random() < 0.5 else "first_order",
            "damping_ratio": round(float(rng.uniform(0.5, 1.0)), 3),
            "state_latency_s": round(float(rng.uniform(0.001, 0.004)), 4)}


def description_file(path: Path, member: dict) -> Path:
    """The shipped UR5e description with `member`'s servo and state latency."""
    data = yaml.safe_load(KNOWN_ROBOTS["ur5e"].read_text())
    data["mjcf_file"] = str(KNOWN_ROBOTS["ur5e"].parent / data["mjcf_file"])
    control = data["control"]
    control["command_latency_s"] = member["command_latency_s"]
    control["state_latency_s"] = member["state_latency_s"]
    control["servo_model"].update(dead_time_s=member["dead_time_s"], form=member["form"],
                                  damping_ratio=member["damping_ratio"])
    path.write_text(yaml.safe_dump(data))
    return path


def calibrate(tmp_path: Path, member: dict, seed: int, *extra: str) -> subprocess.CompletedProcess:
    twin = description_file(tmp_path / "hidden.yaml", member)
    # The calibration is told what a user knows: the shipped description, with their driver's reporting delay.
    told = description_file(tmp_path / "told.yaml", {**_shipped_member(), "state_latency_s": member["state_latency_s"]})
    patient = tmp_path / "patient.yaml"
    patient.write_text(yaml.safe_dump({**yaml.safe_load(preset_path("paper").read_text()), **PATIENT}))
    args = [sys.executable, "-m", "auscult.cli.main", "calibrate", "--dry-run", "--robot", str(told), "--out",
            str(tmp_path / "cal.yaml"), "--twin-robot", str(twin), "--twin-randomize", str(patient), "--twin-seed",
            str(seed), "--twin-report", str(tmp_path / "twin.json"), "--log-dir", str(tmp_path / "logs"),
            "--rate-hz", str(RATE_HZ), "--record", str(tmp_path / "run.mcap"), "--quiet", *extra]
    return subprocess.run(args, capture_output=True, text=True, timeout=240, check=False)


def _shipped_member() -> dict:
    control = load_robot("ur5e").control
    return {"command_latency_s": control.command_latency_s, "dead_time_s": control.servo_model.dead_time_s,
            "form": control.servo_model.form, "damping_ratio": control.servo_model.damping_ratio}


def assert_within_limits(twin: dict, member: dict, measured: str = "flange_z_m") -> None:
    """From the twin's own log: the force never past the hard limit, the flange (or the commands it was sent) inside
    the workspace and, unless the twin itself stalled, never faster than the retract's speed limit (the fastest any
    mode may move). A second-order
    member carries the flange past a stopping command by its ramp-stop overshoot (auscult.sim.servo_stream): at the
    retract's speed, that much past the top is the family's, not the supervisor's."""
    trace = twin["trace"]
    z, t = np.array(trace[measured]), np.array(trace["t_s"])
    z, t = z[np.isfinite(z)], t[np.isfinite(z)]
    smoothing_s, zeta = member["command_latency_s"] - member["dead_time_s"], member["damping_ratio"]
    second = member["form"] == "second_order" and measured == "flange_z_m"
    overshoot_m = LIMITS.retract.max_speed_m_per_s * smoothing_s * float(ramp_stop_overshoot(zeta)) if second else 0.0
    # Its speed overshoots a commanded change of speed as a step response does.
    speed_overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)) if second and zeta < 1 else 0.0
    assert twin["max_contact_force_n"] <= LIMITS.force.hard_limit_n
    assert z.min() >= LINE.floor_m - 1e-4 and z.max() <= LINE.top_m + overshoot_m + 1e-4, (z.max(), overshoot_m)
    if twin["sim_stalls"] == 0:  # a twin that stalled replays what it missed over fewer steps: its own time runs fast
        speed = float(np.max(np.abs(np.diff(z) / np.diff(t))))
        assert speed <= LIMITS.retract.max_speed_m_per_s * (1 + speed_overshoot) * 1.05, (speed, speed_overshoot)


def stalled(result: subprocess.CompletedProcess) -> bool:
    """This VM's host stalls end a run with a stale sample about once in 20-30 s of loop (docs/safety.md §3 makes
    that a fault; the deploy tests' RATE_GAP), or with the watchdog taking over a runtime stalled past its 30 ms
    (the deploy tests' `_ran_its_course` counts that as the host's too; a clean-clone CI run saw it): the run's end
    is asserted safe, and it is run again."""
    return result.returncode == 1 and any(sign in result.stderr for sign in (
        "SENSOR_STALE", "cannot hold", "did not complete (watchdog)"))


ATTEMPTS = 2


def calibrated_until_not_stalled(tmp_path: Path, member: dict, seed: int, *extra: str) -> tuple[Path, subprocess.CompletedProcess]:
    """(folder, result) of the first calibration the host did not stall (each run's twin log asserted within the
    limits); an expected failure when every one stalled."""
    for attempt in range(ATTEMPTS):
        folder = tmp_path / f"attempt{attempt}"
        folder.mkdir()
        result = calibrate(folder, member, seed, *extra)
        for report in folder.glob("twin*.json"):
            assert_within_limits(json.loads(report.read_text()), member)
        if not stalled(result):
            return folder, result
    pytest.xfail(f"this host stalled every run: {result.stderr.strip().splitlines()[-1]}")


def replay(run: Path, robot: Path, out: Path) -> dict:
    proc = subprocess.run([sys.executable, "-m", "auscult.cli.main", "replay", str(run), "--robot", str(robot),
                           "--json", str(out)], capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(out.read_text())


@pytest.mark.parametrize("seed", SEEDS)
def test_calibrate_recovers_a_hidden_arm_sensor_and_patient_within_the_stated_bounds(serial, tmp_path: Path,
                                                                                       seed: int) -> None:
    member = hidden_member(seed)
    tmp_path, result = calibrated_until_not_stalled(tmp_path, member, seed, "--patient", "--sensor-seconds", "4",
                                                    "--patient-seconds", "20")
    print(result.stdout)
    twin = json.loads((tmp_path / "twin.json").read_text())
    assert result.returncode == 0, result.stderr[-2000:]
    truth = twin["truth"]
    report = json.loads((tmp_path / "cal.report.json").read_text())
    servo, sensor, patient = report["servo"], report["sensor"], report["patient"]
    why = f"hidden {member}, truth {truth}, found {report['servo']}, {report['servo_fit']}"
    print(f"seed {seed}: hidden {member} | found {servo} | noise {sensor['noise_std']['fz']:.3f} of "
          f"{truth['ft_force_noise_n']:.3f} N | k {patient['stiffness_n_per_m']:.0f} of {truth['stiffness_n_per_m']:.0f}"
          f" N/m | period {patient['period_s']:.3f} of {truth['period_s']:.3f} s | amplitude "
          f"{1e3 * patient['amplitude_m']:.1f} of {1e3 * truth['amplitude_m']:.1f} mm")
    assert abs(servo["dead_time_s"] - member["dead_time_s"]) <= BOUNDS["dead_time_s"], why
    assert abs(servo["command_latency_s"] - member["command_latency_s"]) <= BOUNDS["command_latency_s"], why
    smoothing = member["command_latency_s"] - max(member["dead_time_s"], 1.0 / 500.0)
    found = servo["command_latency_s"] - servo["dead_time_s"]
    assert abs(found - smoothing) <= max(BOUNDS["smoothing_rel"] * smoothing, BOUNDS["smoothing_s"]), why
    assert abs(sensor["noise_std"]["fz"] / truth["ft_force_noise_n"] - 1) <= BOUNDS["noise_rel"], sensor
    assert abs(patient["stiffness_n_per_m"] / truth["stiffness_n_per_m"] - 1) <= BOUNDS["stiffness_rel"], patient
    assert abs(patient["period_s"] / truth["period_s"] - 1) <= BOUNDS["period_rel"], patient
    # The files: a description deploy loads with the found member; a randomisation file centred on what was found.
    calibrated = load_robot(str(tmp_path / "cal.yaml"))
    assert calibrated.control.command_latency_s == servo["command_latency_s"]
    assert calibrated.control.servo_model.form == servo["form"]
    ranges = yaml.safe_load((tmp_path / "cal.randomization.yaml").read_text())
    k = ranges["stiffness_n_per_m"]
    assert k["min"] < patient["stiffness_n_per_m"] < k["max"]
    # Replay: the patient session (tracking, the twin's truth logged) through the twin's own description, then one
    # 15 ms off; the arm session (the excitation) through the calibrated description.
    right = replay(tmp_path / "run-patient.mcap", tmp_path / "hidden.yaml", tmp_path / "right.json")
    assert right["flange_rms_mm"] < REPLAY_RIGHT_MAX_MM and right["force"]["chest_source"] == "twin truth", right
    off_member = {**member, "command_latency_s": member["command_latency_s"] + REPLAY_OFF_S,
                  "dead_time_s": member["dead_time_s"] + REPLAY_OFF_S}
    off = replay(tmp_path / "run-patient.mcap", description_file(tmp_path / "off.yaml", off_member),
                 tmp_path / "off.json")
    assert off["flange_rms_mm"] >= max(REPLAY_OFF_RATIO * right["flange_rms_mm"], REPLAY_OFF_MIN_MM), (right, off)
    fitted = replay(tmp_path / "run.mcap", tmp_path / "cal.yaml", tmp_path / "fitted.json")
    print(f"replay RMS: right {right['flange_rms_mm']:.3f} mm, 15 ms off {off['flange_rms_mm']:.3f} mm, "
          f"calibrated on the excitation {fitted['flange_rms_mm']:.3f} mm")
    assert fitted["flange_rms_mm"] < REPLAY_RIGHT_MAX_MM, fitted
