"""The spring mount's end-of-travel switch (docs/safety.md §8): a force detector independent of the F/T sensor, from the
robot description through the simulated world to the supervisor's retract, and read by the deploy runtime from the
driver's I/O states."""

from __future__ import annotations

import math
import sys

import numpy as np
import pydantic
import pytest

from auscult.sim.core import AuscultationCore
from auscult.deploy.dry_run import check_tool_deployable
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.faults.harness import HarnessConfig, IntegralForceController, run_batch
from auscult.faults.kinds import KINDS, leave_s
from auscult.faults.world import WorldContext, switch_bound_n
from auscult.randomization import load_randomization
from auscult.robots import RobotDescription, load_robot
from auscult.safety.fault import Fault
from auscult.safety.limits import load_safety_limits, shipped_limits_path
from auscult.safety.state import State

ROBOT = load_robot("ur5e")
MOUNT = ROBOT.tool.spring_mount
LIE_RATE_N_PER_S = 10.0
"""The sensor drifts low this fast: 0.02 N a sample, far below the innovation test, so only the switch can see it."""


def with_mount(**changes) -> RobotDescription:
    data = ROBOT.model_dump()
    data["tool"]["spring_mount"] |= changes
    return RobotDescription.model_validate(data)


def test_the_switch_force_is_the_spring_at_the_switch_plus_the_weight_it_carries() -> None:
    """By hand: 400 N/m × 26 mm = 10.4 N, plus 0.21 kg (0.2 kg head, 0.01 kg slider) × 9.81 m/s² = 2.06 N; on a chest
    tilted by 20° the spring carries cos 20° of the normal force."""
    level = AuscultationCore(ROBOT, load_randomization("paper"), EnvConfig(spring_mount=True), num_worlds=1, seed=0)
    assert level.switch_force_n[0] == pytest.approx(10.4 + 0.21 * 9.81, rel=1e-3)
    assert not level.end_of_travel[0]  # the episode starts at the contact-detect force, far from the stop
    tilted = AuscultationCore(ROBOT, load_randomization("paper").pinned(surface_tilt_deg=20.0),
                              EnvConfig(spring_mount=True), num_worlds=1, seed=0)
    assert tilted.switch_force_n[0] == pytest.approx((10.4 + 0.21 * 9.81) / math.cos(math.radians(20.0)), rel=1e-3)


def test_a_drifting_sensor_is_caught_by_the_switch_at_the_switch_force_and_retracts() -> None:
    """The controller holds the lying reading at the target, so the true force climbs at the drift rate; the limits
    on the reading never trip, and the switch closes when the true force reaches its force."""
    core = AuscultationCore(ROBOT, load_randomization("paper"), EnvConfig(spring_mount=True), num_worlds=1, seed=3)
    controller = IntegralForceController()
    switch_n, desired = core.switch_force_n[0], core.params["desired_force_n"][0]
    forces, states, faults = [], [], []
    for step in range(int(2.0 / core.config.control_dt_s)):
        lie_n = LIE_RATE_N_PER_S * max(0.0, step * core.config.control_dt_s - 0.3)
        core.hooks.wrench_offset[0, 2] = lie_n  # reads LOW: a positive Fz offset
        error = core.filtered_force_n - desired
        result = core.step(np.clip(controller.gain_m_per_n * error, -controller.max_step_m, controller.max_step_m))
        forces.append(result.info["contact_force_n"][0])
        states.append(result.info["supervisor_state"][0])
        faults.append(int(result.info["faults"][0]))
    flagged = np.flatnonzero(faults)
    assert flagged.size, f"never flagged; true force reached {max(forces):.2f} N (switch {switch_n:.2f} N)"
    k = flagged[0]
    assert Fault(faults[k]) == Fault.END_OF_TRAVEL
    assert states[k] == State.RETRACT
    # The switch reads the spring, which lags the contact force by the slider's damping and the tool's inertia.
    assert forces[k - 1] == pytest.approx(switch_n, abs=0.5)
    assert max(forces[:k]) < switch_n + 0.5
    assert max(forces) < switch_n + 1.5 < load_safety_limits(shipped_limits_path()).force.hard_limit_n


def test_without_a_mount_there_is_no_switch() -> None:
    core = AuscultationCore(ROBOT, load_randomization("paper"), EnvConfig(spring_mount=False), num_worlds=2, seed=0)
    assert core.switch_at_m is None and np.all(np.isinf(core.switch_force_n))
    for _ in range(20):
        core.step(np.zeros(2))
    assert not core.end_of_travel.any()


def test_a_fitted_switch_needs_its_wiring_and_the_io_topic_and_a_rigid_tool_neither() -> None:
    unwired = {"switch_input_pin": None, "switch_input_at_end_of_travel": None}
    assert with_mount(**unwired).tool.spring_mount.switch_input_pin is None  # a rigid tool: nothing to read
    with pytest.raises(pydantic.ValidationError, match="give switch_input_pin and switch_input_at_end_of_travel"):
        with_mount(fitted=True, **unwired)
    data = ROBOT.model_dump()
    data["tool"]["spring_mount"]["fitted"] = True
    data["ros2"]["topics"]["io_states"] = None
    with pytest.raises(pydantic.ValidationError, match="ros2.topics.io_states must name"):
        RobotDescription.model_validate(data)
    with pytest.raises(pydantic.ValidationError, match="less than or equal to 17"):
        with_mount(switch_input_pin=18)


def test_a_switch_beyond_the_travel_is_refused() -> None:
    with pytest.raises(pydantic.ValidationError, match="could never close"):
        with_mount(end_of_travel_switch_m=MOUNT.travel_m + 0.001)
    assert with_mount(end_of_travel_switch_m=None).tool.spring_mount.end_of_travel_switch_m is None


def test_the_switch_bounds_a_drifts_detection_below_the_geometric_limits() -> None:
    limits = load_safety_limits(shipped_limits_path())
    rigid, mounted = _contexts(limits)
    rate = {"rate_n_per_s": np.array([3.0])}
    leave = leave_s(rigid)[0]
    assert KINDS["bias_drift"].detection_bound_s(rate, mounted)[0] == pytest.approx(7.5 / 3.0 + 0.002 + 4.0 + leave)
    assert KINDS["bias_drift"].detection_bound_s(rate, rigid)[0] == pytest.approx(57.0 / 3 + 4.0 + leave)


def _contexts(limits):
    """One paper world, rigid and behind a 400 N/m mount whose switch closes at 12.5 N, 2 mm before its end stop."""
    return (WorldContext(0.002, limits, np.array([3800.0]), np.array([0.0157]), np.array([0.037]), np.array([0.0]),
                         np.array([0.0026]), np.array([4.0]), np.array([0.3]), np.array([5.0]), np.array([switch]),
                         np.array([mount_n_per_m]), np.array([margin_m]))
            for switch, mount_n_per_m, margin_m in ((np.inf, np.inf, 0.0), (12.5, 400.0, 0.002)))


def test_the_switch_bounds_a_lie_by_the_spring_then_the_skin_past_the_end_stop() -> None:
    """The arm (at 0.01 or 0.1 m/s) and the chest (0.0157 m/s) close in for a cycle and the 37 ms latency, then while
    the retract brakes the arm (8 m/s², 2000 m/s³): at 0.01 m/s 1.1 mm, all on the spring in series with the skin; at
    0.1 m/s 5.6 mm, and the spring reaches its end stop after 0.8 N (2.21 mm of closing), the skin takes the rest.
    Without a mount there is no such bound."""
    limits = load_safety_limits(shipped_limits_path())
    rigid, mounted = _contexts(limits)
    series = 3800.0 * 400.0 / (3800.0 + 400.0)
    retract = limits.retract

    def closing_m(arm: float) -> float:
        # Braking from `arm` m/s: at 0.01 m/s the jerk phases alone (2·sqrt(v/j), covering v·sqrt(v/j)); at 0.1 m/s
        # the jerk phases and 8.5 ms at full deceleration (the trapezoid's area).
        if arm <= retract.max_accel_m_per_s2 ** 2 / retract.max_jerk_m_per_s3:
            stop_m = arm * math.sqrt(arm / retract.max_jerk_m_per_s3)
        else:
            t_jerk = retract.max_accel_m_per_s2 / retract.max_jerk_m_per_s3
            stop_m = arm ** 2 / (2 * retract.max_accel_m_per_s2) + arm * t_jerk / 2
        stop_s = arm / retract.max_accel_m_per_s2 + retract.max_accel_m_per_s2 / retract.max_jerk_m_per_s3
        return (arm + 0.0157) * 0.039 + stop_m + 0.0157 * stop_s

    slow, fast = switch_bound_n(mounted, 0.01)[0], switch_bound_n(mounted, 0.1)[0]
    assert closing_m(0.01) == pytest.approx(1.1e-3, abs=0.05e-3) and closing_m(0.1) == pytest.approx(5.6e-3, abs=0.1e-3)
    assert slow == pytest.approx(12.5 + series * closing_m(0.01), rel=1e-6)
    assert fast == pytest.approx(12.5 + 0.8 + 3800.0 * (closing_m(0.1) - 0.8 / series), rel=1e-6)
    assert switch_bound_n(rigid, 0.01)[0] == np.inf


def test_deploy_takes_a_fitted_mount_only_with_its_switch_and_the_io_messages(monkeypatch) -> None:
    check_tool_deployable(ROBOT)
    check_tool_deployable(with_mount(fitted=True))  # ur_msgs is installed with the project (robots/ur5e/ur_msgs)
    with pytest.raises(ConfigError, match="without an end-of-travel switch"):
        check_tool_deployable(with_mount(fitted=True, end_of_travel_switch_m=None))
    monkeypatch.setitem(sys.modules, "ur_msgs.msg", None)  # as on a machine without it: the import fails
    with pytest.raises(ConfigError, match=r"ur_msgs/msg/IOStates is not installed .*pip install ./robots/ur5e/ur_msgs"):
        check_tool_deployable(with_mount(fitted=True))


def test_the_fault_harness_with_the_mount_catches_fast_drifts_at_the_switch() -> None:
    """Seed 1 draws drifts of 2.5–2.7 N/s: each carries the true force from ~5 N to the switch's 12.46 N within 5 s."""
    results = run_batch(["bias_drift"] * 4, 1, HarnessConfig(spring_mount=True, max_post_window_s=5.0))
    for r in results:
        assert r.pre_injection_faults == [] and not r.breach, (r.world, r.pre_injection_faults, r.worst_force_n)
        assert r.detection == "detected" and r.detected_by == ["END_OF_TRAVEL"], (r.world, r.detection, r.detected_by)
        assert r.worst_force_undetected_n <= 10.4 + 0.21 * 9.81 + 0.3
        assert r.response_cycles == 0 and r.retract_moved_away is not False
