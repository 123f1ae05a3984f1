"""The calibration's fits and files against analytic or simulated truth: the servo fit recovers a member of the
family from `ServoStream`'s own response and refuses one outside it; the sensor and patient estimates recover noise,
drift, stiffness and breathing from synthetic records; the files it writes load, carry the member, and deploy refuses
a policy that never trained on it."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

from auscult.calibration.estimates import EstimateError, estimate_patient, estimate_sensor
from auscult.calibration.excitation import ExcitationPath
from auscult.calibration.outputs import calibrated_description, command_member, randomization_data
from auscult.calibration.servo_fit import fit_servo
from auscult.deploy.controllers import load_controller
from auscult.errors import ConfigError
from auscult.randomization import RandomizationConfig
from auscult.robots import RobotDescription, load_robot
from auscult.safety.limits import load_safety_limits, shipped_limits_path
from auscult.sim.servo_stream import ServoStream
from test_servo_member import member_description, one_member_bundle

DT_S = 0.002
LIMITS = load_safety_limits(shipped_limits_path("ur5e"))
PATH = ExcitationPath.plan(0.35, 0.385, 0.41, LIMITS.calibration.max_speed_m_per_s,
                           LIMITS.calibration.max_accel_m_per_s2, LIMITS.tracking.max_step_m, 1 / DT_S)
REPORT_DELAY_S = 0.003
"""The response is received this late (+ up to 0.5 ms of jitter)."""


def servo_response(latency_s: float, dead_fraction: float, second_order: bool, zeta: float, seed: int = 0):
    """The excitation through the simulator's own servo model: commands at their send times, the response as a
    runtime would receive it (late by REPORT_DELAY_S plus a random 0-0.5 ms)."""
    stream = ServoStream(1, 1, 4, DT_S / 4, 0.1)
    stream.configure(np.array([True]), np.array([latency_s]), np.array([0.0]), np.array([dead_fraction]),
                     np.array([second_order]), np.array([zeta]))
    t = np.arange(0.0, PATH.still_from_s + 0.5, DT_S)
    z = PATH.sample(t)
    stream.reset(np.array([True]), np.array([[z[0]]]))
    y = np.array([stream.push(np.array([[zk]]))[0][0, -1, 0] for zk in z])
    received = t + REPORT_DELAY_S + np.random.default_rng(seed).uniform(0.0, 0.0005, t.size)
    window = (t >= PATH.servo_window_s[0]) & (t <= PATH.servo_window_s[1])
    return t[window], z[window], received[window], y[window]


@cache
def fitted(latency_s: float, dead_fraction: float, second_order: bool, zeta: float):
    return fit_servo(*servo_response(latency_s, dead_fraction, second_order, zeta))


NOMINAL = fitted(0.035, 5 / 35, False, 0.7)
"""The shipped member's fit: the reference the others are measured from (the response's timing convention — when a
substep's target counts as measured, how a linear interpolation compares with the held commands — is a constant
offset of every fitted dead time, the same for each member)."""


@pytest.mark.parametrize(("latency_s", "dead_fraction", "second_order", "zeta"), [
    (0.050, 0.5, True, 0.6),
    (0.022, 0.45, True, 0.52),
    (0.055, 0.12, False, 0.7),
    (0.040, 0.95, False, 0.7),
])
def test_the_fit_follows_the_member_one_for_one(latency_s, dead_fraction, second_order, zeta) -> None:
    assert NOMINAL.fits and NOMINAL.form == "first_order"
    assert NOMINAL.smoothing_s == pytest.approx(0.030, abs=0.001)
    fit = fitted(latency_s, dead_fraction, second_order, zeta)
    assert fit.fits and fit.form == ("second_order" if second_order else "first_order")
    # The stream's dead time never goes under one period.
    dead_s = max(dead_fraction * latency_s, DT_S)
    assert fit.round_trip_dead_time_s - NOMINAL.round_trip_dead_time_s == pytest.approx(dead_s - 0.005, abs=0.001)
    assert fit.round_trip_s - NOMINAL.round_trip_s == pytest.approx(latency_s - 0.035, abs=0.001)
    if second_order:
        assert fit.damping_ratio == pytest.approx(zeta, abs=0.05)
    assert fit.residual_rms_m < 0.01 * fit.motion_rms_m


def test_a_member_outside_the_family_cannot_be_fitted() -> None:
    fit = fit_servo(*servo_response(0.035, 0.3, True, 0.15))  # 62 % overshoot; the family's ζ is 0.5-1
    assert not fit.fits and "no member of the servo family" in fit.reason


def test_the_twin_with_a_member_outside_the_family_is_cannot_fit_and_the_session_says_so_in_one_line(tmp_path) -> None:
    """The twin's own plant (MuJoCo arm and servo model) with ζ 0.15, driven by the excitation as a session sends it,
    its joints reported 2 ms late: the arm session's analysis refuses it (the e2e tests the DDS path in family)."""
    import yaml

    from auscult.calibration.program import CalibrationPlan, CalibrationProgram
    from auscult.calibration.session import analyse_arm
    from auscult.deploy.line import DeployLine
    from auscult.deploy.twin_driver import TwinPlant
    from auscult.robots import KNOWN_ROBOTS

    data = yaml.safe_load(KNOWN_ROBOTS["ur5e"].read_text())
    data["mjcf_file"] = str(KNOWN_ROBOTS["ur5e"].parent / data["mjcf_file"])
    data["control"]["servo_model"].update(dead_time_s=0.01, form="second_order", damping_ratio=0.15)
    (tmp_path / "ringing.yaml").write_text(yaml.safe_dump(data))
    robot = load_robot(str(tmp_path / "ringing.yaml"))
    plant, line = TwinPlant(robot, "none", 0), DeployLine(robot, LIMITS)
    program = CalibrationProgram(CalibrationPlan("arm", sensor_s=1.0), LIMITS, 1 / DT_S)
    rec, (begin, end) = program.recording, PATH.servo_window_s
    for k in range(int((end + 0.5) / DT_S)):
        z_cmd = PATH.z_m(k * DT_S)
        rec.t_cmd_s.append(k * DT_S)
        rec.z_cmd_m.append(z_cmd)
        plant.step(line.joints_at(z_cmd))
        rec.t_joint_s.append(k * DT_S + 0.002)
        rec.z_joint_m.append(line.flange(plant.core.joint_positions_rad[0]).z_m)
    rec.marks.update(servo_from_s=begin, servo_to_s=end)
    with pytest.raises(ConfigError, match="cannot fit, nothing written: no member of the servo family") as info:
        analyse_arm(program)
    assert len(info.value.problems) == 1


def test_no_motion_is_no_fit() -> None:
    t = np.arange(0.0, 5.0, DT_S)
    fit = fit_servo(t, np.full_like(t, 0.39), t + 0.003, np.full_like(t, 0.39))
    assert not fit.fits and "no motion" in fit.reason


def test_the_excitation_keeps_within_its_band_and_the_calibration_limits() -> None:
    t = np.arange(0.0, PATH.still_from_s + 1.0, DT_S)
    z = PATH.sample(t)
    v, a = np.gradient(z, DT_S), np.gradient(np.gradient(z, DT_S), DT_S)
    assert z.min() >= 0.385 and z.max() <= 0.41 - 0.002
    assert np.abs(v).max() <= 0.8 * LIMITS.calibration.max_speed_m_per_s
    assert np.abs(np.diff(z)).max() <= LIMITS.tracking.max_step_m
    assert np.abs(a).max() <= LIMITS.calibration.max_accel_m_per_s2


def wrist_steps_n(robot: RobotDescription, speed_m_per_s: float, rate_hz: float, seconds: float = 0.5) -> np.ndarray:
    """The pressing force's sample-to-sample steps the runtime reads out of contact while it commands a rise at
    `speed_m_per_s` (reached at the calibration's acceleration) through the twin's plant (noiseless): its ticks
    late by 0–1.5 ms, as on this VM, the driver's 500 Hz playing the newest command it has."""
    import mujoco

    from auscult.deploy.twin_driver import TwinPlant

    plant = TwinPlant(robot, randomize="none")
    plant.core.models[0].opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    z0, accel = plant.line.home_z_m, LIMITS.calibration.max_accel_m_per_s2
    ticks = np.arange(0.0, seconds, 1.0 / rate_hz)
    ticks += np.random.default_rng(0).uniform(0.0, 0.0015, ticks.size)
    q, read, newest, k = plant.line.joints_at(z0), [], 0.0, 0
    for step in range(round(seconds / plant.dt_s)):
        while k < ticks.size and ticks[k] <= step * plant.dt_s:
            t = ticks[k]
            rise = 0.5 * accel * min(t, speed_m_per_s / accel) ** 2 + speed_m_per_s * max(t - speed_m_per_s / accel, 0)
            read.append(newest)
            q, k = plant.line.joints_at(z0 + rise), k + 1
        plant.step(q)
        newest = -plant.core.measured_wrench[0][2]
    return np.abs(np.diff(read))


def test_the_calibration_speed_keeps_a_servo_without_smoothing_from_shaking_the_sensor_into_a_lie() -> None:
    """A member that is all dead time (20 ms, the family's edge) follows each command as a step: at tracking's
    0.1 m/s the tool's inertia reads force steps past sensor_check.max_force_step_n (the lying-sensor check stopped
    calibrate's rise on such a member); at calibration.max_speed_m_per_s well below it."""
    robot = member_description(0.020, 0.020)
    bound_n = LIMITS.sensor_check.max_force_step_n
    assert wrist_steps_n(robot, LIMITS.tracking.max_speed_m_per_s, 500.0).max() > 2 * bound_n
    assert wrist_steps_n(robot, LIMITS.calibration.max_speed_m_per_s, 500.0).max() < 0.75 * bound_n
    assert LIMITS.calibration.max_speed_m_per_s <= LIMITS.tracking.max_speed_m_per_s


def test_the_sensor_estimate_recovers_noise_and_drift() -> None:
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 10.0, DT_S)
    noise = np.array([0.2, 0.25, 0.3, 0.01, 0.01, 0.02])
    wrench = rng.normal(0.0, noise, (t.size, 6))
    wrench[:, 2] -= 0.02 * t  # the pressing force (−Fz) drifts up at 0.02 N/s
    est = estimate_sensor(t, wrench)
    assert est.noise_std["fz"] == pytest.approx(0.3, rel=0.05) and est.noise_std["fx"] == pytest.approx(0.2, rel=0.05)
    assert est.normal_drift_n_per_s == pytest.approx(0.02, abs=4 * est.normal_drift_std_n_per_s)
    assert est.normal_drift_std_n_per_s == pytest.approx(0.3 / math.sqrt(np.sum((t - t.mean()) ** 2)), rel=0.05)
    with pytest.raises(EstimateError, match="frozen"):
        estimate_sensor(t, np.zeros((t.size, 6)))


def test_the_patient_estimate_recovers_stiffness_period_and_amplitude() -> None:
    """A chest breathing at 4.2 s, ±8 mm, skin 4500 N/m + 20 N·s/m; the flange follows it imperfectly with the 3.1 Hz
    probe on top; the force is the skin's answer plus noise; the joints are reported 2 ms late."""
    rng = np.random.default_rng(0)
    k, c, period, amplitude, state_latency = 4500.0, 20.0, 4.2, 0.008, 0.002
    t = np.arange(0.0, 22.0, DT_S)
    chest = amplitude * np.sin(2 * np.pi * t / period)
    flange = 0.9 * amplitude * np.sin(2 * np.pi * (t - 0.1) / period) + 0.00025 * np.sin(2 * np.pi * 3.1 * t)
    indentation = 0.0007 + chest - flange
    force = k * indentation + c * np.gradient(indentation, DT_S) + rng.normal(0.0, 0.3, t.size)
    est = estimate_patient(t + state_latency, flange, t, force, (0.0, 22.0), state_latency, 3.1)
    assert est.stiffness_n_per_m == pytest.approx(k, rel=0.03)
    assert est.period_s == pytest.approx(period, rel=0.02)
    assert est.amplitude_m == pytest.approx(amplitude, rel=0.05)
    assert est.breaths >= 3
    with pytest.raises(EstimateError, match="too short"):
        estimate_patient(t, flange, t, force, (0.0, 4.0), state_latency, 3.1)


def calibrated(dead_fraction: float) -> RobotDescription:
    robot = load_robot("ur5e")
    return RobotDescription.model_validate(calibrated_description(robot, fitted(0.04, dead_fraction, False, 0.7)))


def test_the_calibrated_description_carries_the_member_and_deploy_refuses_a_policy_that_never_trained_on_it(
        tmp_path) -> None:
    robot = calibrated(0.8)
    member = robot.control.servo_model
    offset_s = NOMINAL.round_trip_s - 0.035  # the synthetic response's timing (see NOMINAL)
    assert robot.control.command_latency_s == pytest.approx(0.04 + offset_s - robot.control.state_latency_s,
                                                            abs=0.0015)
    assert member.dead_time_s == pytest.approx(0.032 + offset_s - robot.control.state_latency_s, abs=0.0015)
    assert "auscult calibrate" in member.source and robot.mjcf_path.is_file()
    # The shipped policy trained on dead time 10-100 % of the latency: it takes the 80 %-dead-time arm. A bundle
    # that trained on the 5 ms + 30 ms member only (as policies before the servo family did) refuses it.
    assert load_controller("policy", None, robot, 500.0, LIMITS.force.desired_n).label
    with pytest.raises(ConfigError, match="dead time"):
        load_controller("policy", one_member_bundle(tmp_path), robot, 500.0, LIMITS.force.desired_n)
    # The classical baseline takes the identified latency.
    assert load_controller("pi_feedforward", None, robot, 500.0, LIMITS.force.desired_n).label == "pi_feedforward"


def test_the_randomization_file_is_centred_on_what_was_identified() -> None:
    robot = calibrated(0.5)
    member = command_member(fitted(0.04, 0.5, False, 0.7), robot.control.state_latency_s)
    sensor = {"noise_std": {"fz": 0.4}, "normal_drift_n_per_s": 0.01, "normal_drift_std_n_per_s": 0.001}
    patient = {"stiffness_n_per_m": 4000.0, "stiffness_std_n_per_m": 50.0, "period_s": 4.0, "period_spread_s": 0.05,
               "amplitude_m": 0.008, "amplitude_spread_m": 0.0005}
    cfg = RandomizationConfig.model_validate(randomization_data("wide", member, sensor, patient))
    assert cfg.stiffness_n_per_m.min == pytest.approx(3400) and cfg.stiffness_n_per_m.max == pytest.approx(4600)
    assert cfg.period_s.min == pytest.approx(3.8) and cfg.period_s.max == pytest.approx(4.2)
    assert cfg.command_latency_s.min < member["command_latency_s"] < cfg.command_latency_s.max
    assert cfg.ft_force_noise_n.min == pytest.approx(0.32) and cfg.ft_drift_n_per_s.max == pytest.approx(0.012)
    assert cfg.servo_second_order_share.max == 0.0
    assert cfg.surface_tilt_deg == RandomizationConfig.model_validate(
        randomization_data("wide", member, sensor, None)).surface_tilt_deg  # the rest is the base's


def test_train_and_a_grid_take_the_calibrated_randomization_file(tmp_path) -> None:
    """The flow after a calibration: `auscult train --randomize FILE` trains on it, a grid's `base:` evaluates on it."""
    from typer.testing import CliRunner

    from auscult.calibration.outputs import write_yaml
    from auscult.cli.main import app
    from auscult.evaluation.scenarios import load_grid

    robot = calibrated(0.5)
    member = command_member(fitted(0.04, 0.5, False, 0.7), robot.control.state_latency_s)
    sensor = {"noise_std": {"fz": 0.25}, "normal_drift_n_per_s": 0.0, "normal_drift_std_n_per_s": 0.001}
    patient = {"stiffness_n_per_m": 4200.0, "stiffness_std_n_per_m": 40.0, "period_s": 3.6, "period_spread_s": 0.1,
               "amplitude_m": 0.007, "amplitude_spread_m": 0.0004}
    path = tmp_path / "my_ur5e.randomization.yaml"
    write_yaml(path, RandomizationConfig.model_validate(
        randomization_data("wide", member, sensor, patient)).model_dump(mode="json"), "calibrated")
    result = CliRunner().invoke(app, ["train", "--randomize", str(path), "--iterations", "1", "--num-envs", "4",
                                      "--run-dir", str(tmp_path / "run")])
    assert result.exit_code == 0, result.output
    grid_file = tmp_path / "mine.yaml"
    grid_file.write_text(f"description: my patient\nbase: {path}\nseeds: [1]\nscenarios:\n"
                         "  - {name: as measured, values: {}}\n")
    grid = load_grid(grid_file)
    assert grid.scenarios[0].randomization.stiffness_n_per_m.min == pytest.approx(4200 - 630)


@pytest.mark.parametrize(("args", "says"), [
    (["--out", "{tmp}/cal.yml.txt", "--dry-run"], "is a .yaml file"),
    (["--out", "{tmp}/missing/cal.yaml", "--dry-run"], "does not exist"),
    (["--out", "{tmp}/taken.yaml", "--dry-run"], "exist(s); choose another name"),
    (["--out", "{tmp}/cal.yaml"], "refusing to command a real robot"),
    (["--out", "{tmp}/cal.yaml", "--dry-run", "--patient", "--patient-seconds", "25"], "hold budget"),
    (["--out", "{tmp}/cal.yaml", "--dry-run", "--sensor-seconds", "nan"], "--sensor-seconds"),
])
def test_calibrate_refuses_bad_input_in_one_line_before_anything_moves(tmp_path, args, says) -> None:
    from typer.testing import CliRunner

    from auscult.cli.main import app

    (tmp_path / "taken.randomization.yaml").write_text("x")
    result = CliRunner().invoke(app, ["calibrate", *(a.format(tmp=tmp_path) for a in args)])
    assert result.exit_code == 1 and says in result.stderr, result.output
    assert len(result.stderr.strip().splitlines()) == 1


def test_a_measured_drift_faster_than_the_declared_one_is_said_never_written() -> None:
    from auscult.calibration.session import _sensor_warnings

    t = np.arange(0.0, 10.0, DT_S)
    wrench = np.random.default_rng(1).normal(0.0, 0.2, (t.size, 6))
    wrench[:, 2] -= 0.3 * t  # 0.3 N/s, three times the shipped 0.1 N/s
    (warning,) = _sensor_warnings(estimate_sensor(t, wrench), LIMITS)
    assert "drift.sensor_rate_n_per_s 0.1 N/s: raise it" in warning
    wrench[:, 2] = np.random.default_rng(2).normal(0.0, 0.2, t.size)
    assert _sensor_warnings(estimate_sensor(t, wrench), LIMITS) == []


def test_a_lying_sensor_stop_in_the_servo_phase_says_what_it_most_likely_is():
    """Out of contact in the servo phase a SENSOR_LIE is the sensor or the tool shaking behind a servo with almost no
    smoothing; the line says so and what adds smoothing. Other phases and faults get no such guess."""
    from auscult.calibration.program import _hint
    from auscult.safety.fault import Fault

    assert "servoj lookahead_time" in _hint("servo", int(Fault.SENSOR_LIE | Fault.SENSOR_STALE))
    assert _hint("patient", int(Fault.SENSOR_LIE)) == ""
    assert _hint("servo", int(Fault.FORCE_HARD)) == ""


def test_a_servo_that_smooths_less_than_a_command_period_is_warned_of_at_that_rate():
    """Seed 5's kind of arm (94 % dead time, 1.5 ms of smoothing) follows a 250 Hz stream's 4 ms steps: the report
    warns, and would add the warning to a patient session's failure; the nominal 30 ms of smoothing gets none."""
    from auscult.calibration.session import _servo_warnings

    short = fitted(0.0233, 0.0218 / 0.0233, True, 0.819)
    assert short.smoothing_s < 0.004
    (warning,) = _servo_warnings(short, 250.0)
    assert "less than a command period at 250 Hz" in warning and "lookahead_time" in warning
    assert _servo_warnings(NOMINAL, 250.0) == _servo_warnings(NOMINAL, 500.0) == []
