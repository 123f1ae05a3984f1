"""Deploy building blocks without DDS: joint-name mapping, the joint-command gate at its bounds, fault specs, the
pipeline's start from measurement, MCAP schemas, and the CLI's one-line refusals."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from auscult.deploy.joint_check import JointCommandGate, JointNameMap
from auscult.deploy.twin_driver import FaultSpec
from auscult.errors import ConfigError
from auscult.safety.limits import load_safety_limits, shipped_limits_path

DT_S = 0.002


@pytest.fixture(scope="module")
def limits():
    return load_safety_limits(shipped_limits_path("ur5e"))


def test_name_map_maps_alphabetical_joint_states_by_name(robot):
    names = robot.joint_names
    message_names = sorted(names)
    assert message_names != names  # the driver's order really differs from the controller's
    q = np.arange(6, dtype=float)  # controller order
    name_map = JointNameMap(names)
    in_message = name_map.from_controller(message_names, q)
    assert [in_message[message_names.index(n)] for n in names] == list(q)
    np.testing.assert_array_equal(name_map.to_controller(message_names, in_message), q)
    assert np.all(np.isnan(name_map.to_controller(message_names, [])))


def test_name_map_missing_joint_is_a_one_line_error(robot):
    with pytest.raises(ConfigError, match="missing from the message"):
        JointNameMap(robot.joint_names).to_controller(robot.joint_names[:5], np.zeros(5))


def test_gate_pins_the_step_and_tracking_bounds(robot, home, limits):
    gate = JointCommandGate(robot, limits, DT_S)
    step, err = limits.joint_command.max_step_rad, limits.joint_command.max_tracking_error_rad
    assert gate.check(home, home, home).ok
    home = np.zeros(6)  # exact arithmetic at the bounds
    at_step = home + np.array([step, 0, 0, 0, 0, 0])
    assert gate.check(at_step, home, at_step).ok  # on the bound: allowed
    over = home + np.array([math.nextafter(step, 1.0), 0, 0, 0, 0, 0])
    result = gate.check(over, home, over)
    assert not result.ok and "steps" in result.reasons[0]
    at_error = home + np.array([0, 0, err, 0, 0, 0])
    assert gate.check(at_error, at_error, home).ok
    far = home + np.array([0, 0, err + 1e-6, 0, 0, 0])
    assert not gate.check(far, far, home).ok


def test_gate_refuses_joint_limits_and_nan(robot, home, limits):
    gate = JointCommandGate(robot, limits, DT_S)
    elbow = robot.joint_names.index("elbow_joint")
    beyond = home.copy()
    beyond[elbow] = math.nextafter(robot.joints[elbow].position_limits_rad[1], 10.0)
    result = gate.check(beyond, None, beyond)
    assert not result.ok and "outside its limits" in result.reasons[0]
    assert not gate.check(np.full(6, np.nan), home, home).ok


def test_gate_step_also_respects_the_joint_speed_limit(robot, limits):
    gate = JointCommandGate(robot, limits, dt_s=0.001)  # at 1 kHz 180°/s allows 0.00314 rad per cycle
    assert np.allclose(gate.max_step_rad, np.pi * 0.001)


@pytest.mark.parametrize(("text", "kind", "start", "duration", "value", "contact"), [
    ("wrench_dropout@c1.5:0.1", "wrench_dropout", 1.5, 0.1, 0.0, True),
    ("force_spike@2:0.01=20", "force_spike", 2.0, 0.01, 20.0, False),
    ("runtime_kill@c1", "runtime_kill", 1.0, math.inf, 0.0, True),
    ("lost_contact@c1:0.3=0.03", "lost_contact", 1.0, 0.3, 0.03, True),
])
def test_fault_spec_parses(text, kind, start, duration, value, contact):
    spec = FaultSpec.parse(text)
    assert (spec.kind, spec.start_s, spec.duration_s, spec.value, spec.after_contact) == (
        kind, start, duration, value, contact)


@pytest.mark.parametrize("text", ["nosuch@1", "force_spike@1", "wrench_dropout@1=3", "wrench_dropout",
                                  "lost_contact@1:0.3=-0.03", "cough@1", "drop_wrench@1"])
def test_fault_spec_refuses_malformed(text):
    with pytest.raises(ConfigError):
        FaultSpec.parse(text)


def test_pipeline_first_command_is_the_measured_position_then_follows_the_line(robot, limits):
    from auscult.deploy.controllers import load_controller
    from auscult.deploy.line import DeployLine
    from auscult.deploy.pipeline import DeployPipeline
    from auscult.safety.state import State

    line = DeployLine(robot, limits)
    pipe = DeployPipeline(line, limits, load_controller("pi", None, robot, 500.0, limits.force.desired_n), DT_S)
    q_meas = line.joints_at(line.home_z_m) + 1e-4  # a little off the line, as a real arm is
    pipe.on_joints(0.0, q_meas, np.zeros(6))
    pipe.on_wrench(0.0, np.zeros(6))
    pipe.start()
    first = pipe.tick(DT_S)
    np.testing.assert_array_equal(first.q_cmd, q_meas)
    assert first.state == State.APPROACH
    pipe.on_joints(DT_S, q_meas, np.zeros(6))
    pipe.on_wrench(DT_S, np.zeros(6))
    second = pipe.tick(2 * DT_S)
    assert np.max(np.abs(second.q_cmd - q_meas)) <= limits.joint_command.max_step_rad


def _mounted(robot):
    mount = robot.tool.spring_mount.model_copy(update={"fitted": True})
    return robot.model_copy(update={"tool": robot.tool.model_copy(update={"spring_mount": mount})})


def _started_at_home(robot, limits):
    """A pipeline for `robot` started from the home pose with zero force: (pipeline, home joints)."""
    from auscult.deploy.controllers import load_controller
    from auscult.deploy.line import DeployLine
    from auscult.deploy.pipeline import DeployPipeline

    line = DeployLine(robot, limits)
    pipe = DeployPipeline(line, limits, load_controller("pi", None, robot, 500.0, limits.force.desired_n), DT_S)
    q = line.joints_at(line.home_z_m)
    pipe.on_joints(0.0, q, np.zeros(6))
    pipe.on_wrench(0.0, np.zeros(6))
    pipe.start()
    return pipe, q


@pytest.mark.parametrize(("switch", "expect"), [
    (None, "SENSOR_STALE"),  # a mount whose input stream never arrived: the sample is not fresh
    (False, None),
    (True, "END_OF_TRAVEL"),
])
def test_with_a_spring_mount_the_pipeline_reads_its_switch_as_a_sensor(robot, limits, switch, expect):
    from auscult.safety.fault import Fault

    pipe, q = _started_at_home(_mounted(robot), limits)
    faults = 0
    for k in range(1, 4):
        pipe.on_joints(k * DT_S, q, np.zeros(6))
        pipe.on_wrench(k * DT_S, np.zeros(6))
        if switch is not None:
            pipe.on_switch(k * DT_S, switch)
        faults |= pipe.tick(k * DT_S + 1e-4).faults
    assert {f.name for f in Fault if faults & f} == (set() if expect is None else {expect})


def test_a_rigid_tool_needs_no_switch_samples(robot, limits):
    pipe, _q = _started_at_home(robot, limits)
    assert not pipe.watch_switch and pipe.tick(1e-4).faults == 0


@pytest.mark.parametrize(("samples", "expected"), [
    ([{16: True}], (False, False)),                  # normally closed: high while the spring has travel left
    ([{16: False}], (True, False)),                  # the end of travel (or a broken wire)
    ([{16: True}, {16: False}, {16: True}], (True, False)),  # a closure between two ticks is not lost
    ([{16: True}, {15: True}], (True, True)),         # a sample without the pin: closed (fail-safe)
])
def test_the_runtime_reads_the_switch_fail_safe(samples, expected):
    from auscult.deploy.runtime_node import switch_reading

    assert switch_reading(samples, 16, False) == expected
    # Wired normally open instead (the level at the end of travel is high), the same samples read inverted.
    if not expected[1]:
        flipped = [{pin: not level for pin, level in s.items()} for s in samples]
        assert switch_reading(flipped, 16, True) == expected


def test_ros2msg_schema_appends_nested_definitions():
    pytest.importorskip("rclpy")
    from auscult.deploy.recorder import ros2msg_schema

    text = ros2msg_schema("geometry_msgs/msg/WrenchStamped").decode()
    for nested in ("MSG: std_msgs/Header", "MSG: builtin_interfaces/Time", "MSG: geometry_msgs/Wrench",
                   "MSG: geometry_msgs/Vector3"):
        assert text.count(nested) == 1
    assert "=" * 80 in text


def _cli(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "auscult.cli.main", *args], capture_output=True, text=True,
                          timeout=timeout, check=False)


def test_live_run_without_confirmation_is_refused_in_one_line():
    out = _cli("deploy", "--robot", "ur5e", "--duration", "1")
    assert out.returncode == 1
    assert out.stderr.strip().count("\n") == 0 and "--confirm-motion" in out.stderr
    assert "Traceback" not in out.stderr


def test_unknown_robot_is_one_line():
    out = _cli("deploy", "--robot", "ur99", "--dry-run")
    assert out.returncode == 1 and "unknown robot 'ur99'" in out.stderr and "Traceback" not in out.stderr


def test_a_desired_force_the_policy_never_trained_at_is_refused_before_anything_starts(tmp_path):
    from auscult.safety.limits import shipped_limits_path

    safety = tmp_path / "ur5e_8n.yaml"
    safety.write_text(shipped_limits_path("ur5e").read_text().replace("desired_n: 5.0 ", "desired_n: 8.0 ", 1))
    out = _cli("deploy", "--robot", "ur5e", "--dry-run", "--safety", str(safety), "--duration", "1")
    assert out.returncode == 1 and "Traceback" not in out.stderr
    assert out.stderr.strip().count("\n") == 0
    assert "asks a desired force of 8 N, but this policy was trained at" in out.stderr, out.stderr


@pytest.mark.parametrize(("timeout_s", "rate_hz", "refused"), [
    (0.030, 50.0, True),  # a beat every 20 ms
    (0.030, 66.0, True),
    (0.030, 67.0, False),
    (0.007, 500.0, True),  # beats every 4 ms (the heartbeat period), not every 2 ms cycle
    (0.008, 500.0, False),
    (0.008, 400.0, True),  # every other cycle: 5 ms
    (0.010, 400.0, False),
    (math.nan, 500.0, True),
])
def test_a_watchdog_timeout_under_two_heartbeats_is_refused(timeout_s, rate_hz, refused):
    from auscult.deploy.dry_run import require_watchdog_margin
    from auscult.errors import ConfigError

    if refused:
        with pytest.raises(ConfigError, match="is under two heartbeats"):
            require_watchdog_margin(timeout_s, rate_hz)
    else:
        require_watchdog_margin(timeout_s, rate_hz)


def test_deploy_refuses_a_watchdog_timeout_under_two_heartbeats_in_one_line():
    out = _cli("deploy", "--robot", "ur5e", "--dry-run", "--controller", "pi", "--rate-hz", "50", "--duration", "1")
    assert out.returncode == 1 and "Traceback" not in out.stderr and out.stderr.strip().count("\n") == 0
    assert "--watchdog-timeout 30 ms is under two heartbeats at 50 Hz (40 ms)" in out.stderr, out.stderr


def test_the_host_wake_up_probe_counts_every_tick_and_gives_the_scheduler_back():
    from auscult.deploy.host_timing import wake_lateness

    before = os.sched_getscheduler(0), os.sched_getparam(0)
    result = wake_lateness(0.2, 500.0, (0.0, 2.0, 8.0))
    assert (os.sched_getscheduler(0), os.sched_getparam(0)) == before
    assert result.ticks == 100
    assert 0.0 <= result.p50_ms <= result.p99_ms <= result.p999_ms <= result.max_ms
    counts = list(result.late_over_ms.values())
    assert counts == sorted(counts, reverse=True) and counts[0] == 100  # every wake-up is after its deadline
    assert result.steal_pct is None or 0.0 <= result.steal_pct <= 100.0


def test_the_printed_summary_says_when_the_watchdog_took_the_arm():
    from auscult.deploy.summary import format_summary

    run = {"mode": "dry-run", "controller": "policy", "rate_hz": 500.0, "states_visited": ["APPROACH"], "faults": [],
           "log_dir": "/tmp/logs"}
    assert "watchdog took over" not in format_summary({**run, "watchdog_took_over": False})
    assert "the watchdog took over the arm" in format_summary({**run, "watchdog_took_over": True})
    identified = format_summary({**run, "controller_estimates": {"latency_told_s": 0.035, "latency_used_s": 0.0183}})
    assert "latency identified while tracking: 18.3 ms, told 35.0 ms" in identified
    assert "latency identified" not in format_summary({**run, "controller_estimates": {}})


def test_the_run_log_streams_to_disk_and_its_float_fast_path_is_ros_cdr(tmp_path):
    """The MCAP grows while the run goes (nothing held to the end), and a closed file reads back whole."""
    pytest.importorskip("mcap")
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message, serialize_message
    from std_msgs.msg import Float64

    from auscult.deploy.recorder import RunLog, read_topics

    log = RunLog(tmp_path / "run.mcap")
    sizes = []
    for k in range(60_000):
        log.add("/auscult/log/filtered_force_n", "std_msgs/msg/Float64", k * 2_000_000, 5.0 + 1e-4 * k)
        if k % 20_000 == 19_999:
            sizes.append((tmp_path / "run.mcap").stat().st_size)
    assert sizes[0] > 0 and sizes[0] < sizes[1] < sizes[2]  # written as it goes, chunk by chunk
    assert log.close() == 60_000 and log.close() == 60_000  # closing twice is harmless
    assert read_topics(tmp_path / "run.mcap") == {"/auscult/log/filtered_force_n": 60_000}
    with (tmp_path / "run.mcap").open("rb") as stream:
        reader = make_reader(stream)
        assert reader.get_summary().statistics.message_count == 60_000  # the index and footer are there
        _schema, _channel, message = next(iter(reader.iter_messages()))
    assert message.data == serialize_message(Float64(data=5.0))
    assert deserialize_message(message.data, Float64).data == 5.0


def test_the_pipeline_runs_a_re_zero_cycle_and_restarts_its_filter_at_the_zeroed_reading(robot, limits):
    """A perfect arm (measured = commanded) and a wrench that reads 5 N on the chest: a 5 s hold budget spent, the
    pipeline asks for a zeroing at the pose and, once told, restarts its filter at the zeroed reading and re-approaches;
    the summary counts the cycle beside the tracking."""
    from auscult.deploy.controllers import load_controller
    from auscult.deploy.line import DeployLine
    from auscult.deploy.pipeline import DeployPipeline
    from auscult.deploy.summary import RunStats, RunSummary
    from auscult.safety.state import State
    from supervisor_bench import limits_with

    short = limits_with(drift__sensor_rate_n_per_s=1.0, drift__force_budget_n=5.0, approach__speed_m_per_s=0.02,
                        drift__clearance_m=0.005)
    line = DeployLine(robot, short)
    pipe = DeployPipeline(line, short, load_controller("pi", None, robot, 500.0, short.force.desired_n), DT_S)
    q = line.joints_at(line.reference_z_m + 0.002)
    pipe.on_joints(0.0, q, np.zeros(6))
    pipe.on_wrench(0.0, np.zeros(6))
    pipe.start(zeroed_s=0.0)
    stats = RunStats(short, 500.0)
    k, cycle = 0, None
    while cycle is None or not cycle.zero_requested:
        k += 1
        now = k * DT_S
        z = line.flange(q).z_m
        on_chest = z <= line.reference_z_m + 0.001
        # Off the chest the drifted sensor reads 2 N low (Fz > 0 is pulling); on it 5 N of pressing.
        pipe.on_wrench(now, np.array([0, 0, -5.0 if on_chest else 2.0, 0, 0, 0]))
        pipe.on_joints(now, q, np.zeros(6))
        cycle = pipe.tick(now)
        stats.record(cycle.state, cycle.filtered_force_n, math.nan, False, cycle.in_cycle)
        q = cycle.q_cmd if cycle.q_cmd is not None else q
        assert k < 20_000, "no zeroing was asked for"
    assert cycle.state == State.REZERO_WAIT and cycle.in_cycle
    assert pipe.filtered_force_n == pytest.approx(-2.0, abs=0.05)
    pipe.on_wrench(now, np.zeros(6))  # the driver zeroed: the reading at the pose is 0 now
    assert pipe.sensor_zeroed(now)
    assert pipe.filtered_force_n == 0.0
    after = pipe.tick(now + DT_S)
    assert after.state == State.APPROACH and after.in_cycle and not after.zero_requested
    summary = RunSummary.of(stats)
    assert summary.time_in_rezero_cycles_s > 0
    track_s = summary.time_in_state_s["TRACK"]
    assert summary.duty_cycle_pct == pytest.approx(100 * track_s / (track_s + summary.time_in_rezero_cycles_s),
                                                   abs=0.01)


def test_a_retract_the_arm_stops_following_waits_for_it_and_ends_where_it_measures_the_goal(robot, limits):
    """The arm stalls for a second just after a retract starts (a driver or host that stops following). The joint
    check refuses commands that run more than its tracking bound ahead, so the retract restarts from the last command
    sent instead of running its setpoint on to the goal and calling itself done there with the arm short of it; once
    the arm follows again the retract goes on and is over only where the measured flange reaches the goal."""
    from auscult.deploy.controllers import load_controller
    from auscult.deploy.line import DeployLine
    from auscult.deploy.pipeline import DeployPipeline
    from auscult.safety.state import State

    line = DeployLine(robot, limits)
    pipe = DeployPipeline(line, limits, load_controller("pi", None, robot, 500.0, limits.force.desired_n), DT_S)
    q = line.joints_at(line.reference_z_m + 0.002)  # below the hold height: a stop here retracts
    start_z = line.flange(q).z_m
    pipe.on_joints(0.0, q, np.zeros(6))
    pipe.on_wrench(0.0, np.zeros(6))
    pipe.start()
    gate = JointCommandGate(robot, limits, DT_S)
    k, sent, states, refused = 0, None, [], 0
    stall = range(10, 510)  # 1 s from the 10th cycle of the retract: longer than the whole retract takes
    while k < 3000 and (not states or states[-1] != State.DONE):
        k += 1
        now = k * DT_S
        if k == 5:
            pipe.request_stop()
        pipe.on_wrench(now, np.zeros(6))
        pipe.on_joints(now, q, np.zeros(6))
        cycle = pipe.tick(now)
        states.append(cycle.state)
        if cycle.q_cmd is None:
            refused += k > 5
        else:
            if sent is not None:  # every command sent is one the driver may be given after the last
                assert np.max(np.abs(cycle.q_cmd - sent)) <= gate.max_step_rad.min() + 1e-12
            sent = cycle.q_cmd
        if (k - 5) not in stall:
            q = sent  # a following arm is where it was told; a stalled one stays put
        if (k - 5) in stall:
            assert cycle.state == State.RETRACT, f"the retract ended at cycle {k} with the arm stalled"
    assert refused > 0, "the stall never ran the retract into the joint check"
    assert states[-1] == State.DONE
    assert line.flange(q).z_m == pytest.approx(start_z + limits.retract.distance_m, abs=0.0005)


def test_a_classical_controller_runs_a_baselines_files_parameters_and_the_policy_refuses_one(robot, limits, tmp_path):
    """`--baselines FILE` gives `deploy` the parameters `auscult eval --baselines` would use (here the latency
    identification on); without it the designed ones; a policy, a malformed file and a bad value are one-line
    refusals."""
    import yaml

    from auscult.deploy.controllers import load_controller
    from auscult.errors import ConfigError

    good = tmp_path / "identifying.yaml"
    good.write_text(yaml.safe_dump({"baselines": {"pi_feedforward": {"params": {"latency_identification_s": 2.0}}}}))
    loaded = load_controller("pi_feedforward", None, robot, 500.0, limits.force.desired_n, good)
    assert loaded.controller.config.latency_identification_s == 2.0 and str(good) in loaded.label
    designed = load_controller("pi_feedforward", None, robot, 500.0, limits.force.desired_n)
    assert designed.controller.config.latency_identification_s == 0.0
    with pytest.raises(ConfigError, match="--baselines: the policy takes no baseline parameters"):
        load_controller("policy", None, robot, 500.0, limits.force.desired_n, good)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"baselines": {"pi_feedforward": {"params": {"latency_identification_s": -1}}}}))
    with pytest.raises(ConfigError, match="latency_identification_s"):
        load_controller("pi_feedforward", None, robot, 500.0, limits.force.desired_n, bad)
    out = _cli("deploy", "--dry-run", "--controller", "pi_feedforward", "--baselines", str(bad))
    assert out.returncode == 1 and out.stderr.strip().count("\n") == 0 and "Traceback" not in out.stderr, out.stderr
