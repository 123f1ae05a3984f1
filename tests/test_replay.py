"""`auscult replay` on MCAPs written here with the project's RunLog from a known command stream run through the twin
(`TwinPlant`), logged as the runtime logs a run: the replay must predict the logged flange to within what the log's
timing leaves (the motion over the log's clock offset), a description whose dead time is 15 ms off must be off by the
motion over those 15 ms, and bad input must give one error line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("rclpy")
pytest.importorskip("mcap")

from auscult.deploy import ros_io
from auscult.deploy.recorder import RunLog
from auscult.deploy.replay import fit_stiffness, replay_run
from auscult.deploy.twin_driver import TwinPlant
from auscult.errors import ConfigError
from auscult.robots import KNOWN_ROBOTS

T0_NS = 1_766_000_000_000_000_000
"""The first command's log time: a system clock's nanoseconds, as the runtime logs."""
COMMAND_DT_S = 0.004
"""A 250 Hz controller."""
MOTION_S, PERIOD_S, AMPLITUDE_M = 2.0, 1.0, 0.005
"""The commanded flange sweeps down and back by 5 mm once a second (peak speed π·5 mm/s), clear of the chest."""
STIFFNESS_N_PER_M = 3800.0
SAG_M = 2e-6
"""What a replay resting the arm at the logged joints may differ by at the start: the arm sags ~1 µm under gravity
from where it was put at rest (measured), and the logged rest is the sagged one."""
OFF_S = 0.015
TRUTH_INTERPOLATION_M, TRUTH_INTERPOLATION_N = 1.2e-6, 0.002
"""The 100 Hz truth interpolated linearly over 10 ms (h): at most a·h²/8 off, the flange's a = 0.1 m/s², the
force's 2 N at 1.4 Hz."""


def _commands(plant: TwinPlant) -> tuple[np.ndarray, np.ndarray]:
    """Send times after the first command [s] and joint commands: a joint-space blend from the rest pose to the pose
    5 mm lower and back, raised-cosine in time. Each command after the first is sent up to 2 ms late, as a runtime's
    cycle jitters, so none is sent on a twin's tick, where floating point would decide which tick takes it."""
    q0 = plant.core.joint_positions_rad[0]
    low = plant.line.joints_at(plant.line.flange(q0).z_m - AMPLITUDE_M)
    t_s = np.arange(0.0, MOTION_S, COMMAND_DT_S)
    t_s[1:] += np.random.default_rng(0).uniform(0.1e-3, 1.9e-3, len(t_s) - 1)
    s = 0.5 * (1.0 - np.cos(2 * np.pi * t_s / PERIOD_S))
    return t_s, q0 + s[:, None] * (low - q0)


def _write_run(path: Path, robot, lag_s: float = 0.0, truth: bool = True) -> None:
    """Run the commands through a twin whose clock is `lag_s` behind the log's and log the run as the runtime does:
    joint states (driver order, control.state_latency_s late), the wrench and, with `truth`, the twin's truth at
    100 Hz. Each period executes the newest command sent by its start and its end state is received at its end (the
    replay's timing; `lag_s` is a departure from it). The chest is synthetic: a true force of 5 ± 2 N on a surface
    riding on the flange, so the stiffness fit has a known answer."""
    from geometry_msgs.msg import WrenchStamped
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    topics = robot.ros2.topics
    plant = TwinPlant(robot, "none", start_z_m=_start_z_m(robot))
    cmd_t, cmd_q = _commands(plant)
    names = sorted(robot.joint_names)
    order = [robot.joint_names.index(n) for n in names]
    delay = round(robot.control.state_latency_s / plant.dt_s)
    history = [plant.core.joint_positions_rad[0]] * (delay + 1)
    log = RunLog(path)
    sent = 0
    for k in range(-5, int((MOTION_S + 0.2) / plant.dt_s)):  # from 10 ms at rest before the first command
        tick_s = k * plant.dt_s  # the twin takes the commands sent by its tick, then steps
        while sent < len(cmd_t) and cmd_t[sent] <= tick_s:
            log.add(topics.position_commands.name, topics.position_commands.type, _ns(cmd_t[sent]),
                    Float64MultiArray(data=cmd_q[sent].tolist()))
            plant.q_target = cmd_q[sent]
            sent += 1
        plant.step(plant.q_target)
        history = [*history[1:], plant.core.joint_positions_rad[0]]
        now_s = tick_s + plant.dt_s + lag_s
        log.add(topics.joint_states.name, "sensor_msgs/msg/JointState", _ns(now_s),
                JointState(name=names, position=history[0][order].tolist(), velocity=[0.0] * 6, effort=[0.0] * 6))
        force_n = 5.0 + 2.0 * math.sin(2 * math.pi * now_s / 0.7)
        wrench = WrenchStamped()
        wrench.wrench.force.z = -force_n
        log.add(topics.wrench.name, topics.wrench.type, _ns(now_s), wrench)
        if truth and k % 5 == 0:
            flange_z = plant.flange_z_m
            log.add(ros_io.TRUTH_TOPIC, "std_msgs/msg/Float64MultiArray", _ns(now_s), Float64MultiArray(
                data=[now_s, force_n, flange_z + force_n / STIFFNESS_N_PER_M + 0.12, flange_z]))
    log.close()


def _start_z_m(robot) -> float:
    """2 cm above the chest's reference: the sweep never reaches the twin's own chest."""
    from auscult.deploy.line import DeployLine
    from auscult.safety.limits import load_safety_limits, shipped_limits_path

    return DeployLine(robot, load_safety_limits(shipped_limits_path(robot.name))).reference_z_m + 0.02


def _ns(t_s: float) -> int:
    return T0_NS + round(t_s * 1e9)


def _speed_rms_m_per_s(result) -> float:
    s = result.series
    return float(np.sqrt(np.mean(np.gradient(s.logged_z_m, s.joint_t_s) ** 2)))


@pytest.fixture(scope="module")
def runs(tmp_path_factory, robot) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("replay")
    paths = {"aligned": folder / "aligned.mcap", "lagged": folder / "lagged.mcap", "real": folder / "real.mcap"}
    _write_run(paths["aligned"], robot)
    _write_run(paths["lagged"], robot, lag_s=0.001)
    _write_run(paths["real"], robot, truth=False)
    return paths


def _off_by(robot, seconds: float):
    """The description with command latency and servo dead time both `seconds` longer."""
    control = robot.control
    member = control.servo_model.model_copy(update={"dead_time_s": control.servo_model.dead_time_s + seconds})
    return robot.model_copy(update={"control": control.model_copy(update={
        "command_latency_s": control.command_latency_s + seconds, "servo_model": member})})


def test_the_replay_of_a_twin_run_predicts_its_flange_to_the_sag_of_the_rest(runs, robot):
    result = replay_run(runs["aligned"], robot)
    assert result.flange_max_mm <= 1e3 * SAG_M, result.figures()
    assert result.duration_s == pytest.approx(MOTION_S + 0.2, abs=0.01) and result.commands == 500
    assert result.force.chest_source == "twin truth" and result.force.stiffness_fitted
    assert result.force.stiffness_n_per_m == pytest.approx(STIFFNESS_N_PER_M, rel=1e-6)
    # The predicted force is the logged one but for k times the flange's difference and the truth's interpolation.
    bound_n = STIFFNESS_N_PER_M * (SAG_M + TRUTH_INTERPOLATION_M) + TRUTH_INTERPOLATION_N
    assert result.force.max_n <= bound_n, result.figures()


def test_a_clock_offset_in_the_log_costs_the_motion_over_that_offset(runs, robot):
    """The twin 1 ms behind the log's clock: each joint state is the motion 1 ms older than the replay predicts."""
    result = replay_run(runs["lagged"], robot)
    expected_m = _speed_rms_m_per_s(result) * 0.001
    assert 1e-3 * result.flange_rms_mm == pytest.approx(expected_m, rel=0.1, abs=SAG_M), result.figures()


def test_a_dead_time_15_ms_off_is_off_by_the_motion_over_15_ms(runs, robot):
    right = replay_run(runs["aligned"], robot)
    off = replay_run(runs["aligned"], _off_by(robot, OFF_S))
    expected_m = _speed_rms_m_per_s(off) * OFF_S
    assert 1e-3 * off.flange_rms_mm == pytest.approx(expected_m, rel=0.1), off.figures()
    assert off.flange_rms_mm >= 20 * right.flange_rms_mm and off.flange_rms_mm >= 0.05
    assert off.force.rms_n > 10 * right.force.rms_n


def test_a_real_arm_run_needs_the_stiffness_and_its_force_residual_is_k_times_the_flange_one(runs, robot):
    with pytest.raises(ConfigError, match="--stiffness"):
        replay_run(runs["real"], robot)
    result = replay_run(runs["real"], _off_by(robot, OFF_S), stiffness_n_per_m=STIFFNESS_N_PER_M)
    assert result.force.chest_source == "reconstructed" and not result.force.stiffness_fitted
    assert result.force.rms_n == pytest.approx(STIFFNESS_N_PER_M * 1e-3 * result.flange_rms_mm, rel=0.05)


def test_the_stiffness_fit_needs_contact():
    truth = np.zeros((50, 4))
    with pytest.raises(ConfigError, match="--stiffness"):
        fit_stiffness(truth)


def _without(source: Path, target: Path, topic: str) -> Path:
    """A copy of an MCAP with one topic's messages left out."""
    from mcap.reader import make_reader

    log = RunLog(target)
    with source.open("rb") as stream:
        for schema, channel, message in make_reader(stream).iter_messages():
            if channel.topic != topic:
                log.add(channel.topic, schema.name, message.log_time, message.data)
    log.close()
    return target


def _refused(args: list[str], *fragments: str) -> None:
    from auscult.cli.main import app
    from typer.testing import CliRunner

    result = CliRunner().invoke(app, ["replay", *args])
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == 1 and len(lines) == 1 and lines[0].startswith("error: "), (args, result.output)
    assert all(f in lines[0] for f in fragments), lines[0]


def test_bad_input_is_one_error_line(runs, robot, tmp_path):
    good = runs["aligned"]
    data = good.read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[: len(data) // 2])
    (tmp_path / "text.mcap").write_text("not an mcap\n")
    bad_robot = tmp_path / "robot.yaml"
    bad_robot.write_text(yaml.safe_dump({**yaml.safe_load(KNOWN_ROBOTS["ur5e"].read_text()), "joints": []}))
    topics = robot.ros2.topics
    _refused([str(tmp_path / "missing.mcap")], "no such file")
    _refused([str(tmp_path / "cut.mcap")], "mcap recover")
    _refused([str(tmp_path / "text.mcap")], "not a readable")
    _refused([str(_without(good, tmp_path / "a.mcap", topics.position_commands.name))], topics.position_commands.name)
    _refused([str(_without(good, tmp_path / "b.mcap", topics.joint_states.name))], topics.joint_states.name)
    _refused([str(good), "--robot", str(bad_robot)], str(bad_robot))
    _refused([str(good), "--stiffness", "nan"], "--stiffness")
    _refused([str(good), "--plot", str(tmp_path / "nowhere" / "p.png")], "--plot", "does not exist")


def test_the_cli_writes_its_figures_and_plot(runs, tmp_path):
    import json

    from auscult.cli.main import app
    from typer.testing import CliRunner

    out, png = tmp_path / "replay.json", tmp_path / "replay.png"
    result = CliRunner().invoke(app, ["replay", str(runs["aligned"]), "--json", str(out), "--plot", str(png)])
    assert result.exit_code == 0, result.output
    assert "flange z: RMS" in result.stdout and "chest: twin truth" in result.stdout
    figures = json.loads(out.read_text())
    assert figures["flange_rms_mm"] < 1e3 * SAG_M and figures["force"]["samples"] > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
