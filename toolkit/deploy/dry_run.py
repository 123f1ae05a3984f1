"""`auscult deploy`: one deployment session — the runtime in this process, the watchdog and (dry run) the twin in
their own processes.

Dry run (`--dry-run`): a fresh ROS domain is leased (lock file) and confined to loopback discovery, the twin
(`auscult sim-driver`) is started in it, and nothing outside this host can be addressed: a real robot is never
commanded. `--domain-id N` instead uses a twin already serving domain N (it must be one: its node is looked for).
Live (no `--dry-run`): the runtime talks to the driver on the current ROS domain; it refuses to move without
`--confirm-motion` and an explicit, valid `--safety` file. `--shadow` reads the live robot and publishes the
commands it would send on `<command topic>/shadow` only (no watchdog, no zeroing, nothing commanded).

Child processes run in their own sessions, so a terminal's Ctrl-C reaches only the runtime, which then retracts
through the twin (or the robot) before the children are stopped.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from auscult.controllers.base import online_estimates
from auscult.deploy import ros_io
from auscult.deploy.controllers import DeployController, load_controller
from auscult.deploy.exclusivity import RunMark
from auscult.deploy.summary import RunSummary, print_status
from auscult.deploy.watchdog import DEFAULT_HEARTBEAT_TIMEOUT_S
from auscult.errors import ConfigError
from auscult.robots import KNOWN_ROBOTS, RobotDescription, load_robot
from auscult.safety.limits import load_safety_limits, require_action_bound, shipped_limits_path

if TYPE_CHECKING:
    from auscult.deploy.runtime_node import Program, Runtime

TWIN_START_TIMEOUT_S = 30.0
CHILD_STOP_TIMEOUT_S = 5.0


@dataclass
class DeployRequest:
    robot: str = "ur5e"
    dry_run: bool = False
    shadow: bool = False
    confirm_motion: bool = False
    policy: Path | None = None
    controller: str = "policy"
    safety: Path | None = None
    duration_s: float = 20.0
    rate_hz: float | None = None
    record: Path | None = None
    summary_json: Path | None = None
    domain_id: int | None = None
    connect_timeout_s: float = 10.0
    watchdog_timeout_s: float = DEFAULT_HEARTBEAT_TIMEOUT_S
    auto_rearm: bool = False
    end_at_rest: bool = False
    rearm_file: Path | None = None
    twin_faults: list[str] = field(default_factory=list)
    twin_randomize: str = "paper"
    twin_seed: int = 0
    twin_start_z_m: float | None = None
    twin_report: Path | None = None
    baselines: Path | None = None
    """A classical controller's parameters (a baselines file, as `auscult eval --baselines`); None: designed."""
    twin_servo: str | None = None
    twin_robot: Path | None = None
    """Dry run: the twin's own robot description (a hidden arm for `auscult calibrate`'s tests; default: --robot's)."""
    log_dir: Path | None = None
    status: bool = True
    program: Program | None = None
    """The session's plan instead of approach-and-track (`auscult calibrate`)."""
    desired_force_n: float | None = None
    """The force to track (None: the safety file's force.desired_n; a policy must have trained on it)."""
    wrap_controller: Callable[[DeployController, float], DeployController] | None = None
    """Applied to the loaded controller and the control rate (`auscult calibrate` adds its probe)."""


def _child(args: list[str], env: dict[str, str], log: Path) -> subprocess.Popen:
    with log.open("w") as out:
        return subprocess.Popen([sys.executable, "-m", "auscult.cli.main", *args], env=env, stdout=out,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)


def _stop_child(proc: subprocess.Popen | None, terminate: bool = True) -> int | None:
    if proc is None:
        return None
    if terminate and proc.poll() is None:
        proc.terminate()
    try:
        return proc.wait(timeout=CHILD_STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait()


def _run_runtime(runtime: Runtime) -> Exception | None:
    """Run it; an exception in the loop first stops through the pipeline, and is returned to be reported after the
    summary. FINISHED goes out only once the last command was a safe one."""
    error: Exception | None = None
    try:
        runtime.run()
    except ConfigError:
        raise
    except Exception as exc:  # noqa: BLE001 — every exception first retracts, then is reported
        error = exc
        try:
            runtime.safe_stop()
        except Exception:  # noqa: BLE001 — the pipeline itself is broken: the watchdog retracts
            raise ConfigError(f"runtime failed ({type(exc).__name__}: {exc}) and could not stop itself: "
                              "the watchdog retracted") from None
    finally:
        if error is None or runtime.pipeline is None or runtime.pipeline.at_rest:
            runtime.finish()
        ros_io.normal_priority()
    return error


def _tail(path: Path, lines: int = 3) -> str:
    try:
        return " | ".join(path.read_text(encoding="utf-8", errors="replace").strip().splitlines()[-lines:])
    except OSError:
        return ""


def check_tool_deployable(robot: RobotDescription) -> None:
    """A fitted spring mount needs its end-of-travel switch (docs/safety.md §8 makes it a lying-sensor detector) and the
    driver's I/O-state messages to read it (`pip install ./robots/ur5e/ur_msgs`, part of the README's install)."""
    mount = robot.tool.spring_mount
    if not mount.fitted:
        return
    if mount.end_of_travel_switch_m is None:
        raise ConfigError(f"robot '{robot.name}': tool.spring_mount is fitted without an end-of-travel switch, which "
                          "docs/safety.md §8 requires with a spring mount; deploy without the mount")
    try:
        ros_io.message_type(robot.ros2.topics.io_states.type)
    except ConfigError as exc:
        raise ConfigError(f"robot '{robot.name}': the spring mount's end-of-travel switch is read from "
                          f"{robot.ros2.topics.io_states.name}, but {exc}: pip install ./robots/ur5e/ur_msgs") from None


def require_watchdog_margin(timeout_s: float, rate_hz: float) -> None:
    """A timeout under two of the runtime's beats would read a beat merely not yet due as a crash (the watchdog
    retracting a healthy run, the runtime handing it the arm)."""
    beat_s = ros_io.heartbeat_interval_s(rate_hz)
    if not (math.isfinite(timeout_s) and timeout_s >= 2.0 * beat_s):
        raise ConfigError(f"--watchdog-timeout {1000 * timeout_s:g} ms is under two heartbeats at {rate_hz:g} Hz "
                          f"({2000 * beat_s:g} ms): raise the timeout or the control rate")


def _validate(req: DeployRequest):
    robot = load_robot(req.robot)
    check_tool_deployable(robot)
    if not req.dry_run and not req.shadow and (req.safety is None or not req.confirm_motion):
        raise ConfigError("refusing to command a real robot: a live run needs --confirm-motion and an explicit "
                              "--safety FILE (try --dry-run against the twin, or --shadow)")
    if not req.dry_run and (req.twin_faults or req.twin_report or req.auto_rearm or req.twin_start_z_m is not None
                            or req.twin_servo is not None or req.twin_robot is not None):
        raise ConfigError("--twin-fault, --twin-report, --twin-start-z, --twin-servo, --twin-robot and --auto-rearm "
                          "are for --dry-run only")
    if req.auto_rearm and req.end_at_rest:
        raise ConfigError("--auto-rearm and --end-at-rest: choose one (re-arm by itself after a fault's stop, or "
                          "end the session at its rest)")
    if req.twin_robot is not None:
        load_robot(str(req.twin_robot))  # a bad twin description fails before anything starts
    if req.twin_servo is not None:
        robot.control.with_servo_member(req.twin_servo, "--twin-servo")  # a bad member fails before anything starts
    limits = load_safety_limits(req.safety if req.safety is not None else shipped_limits_path(robot.name))
    rate = req.rate_hz or robot.control.rate_hz
    desired_n = limits.force.desired_n if req.desired_force_n is None else req.desired_force_n
    controller = load_controller(req.controller, req.policy, robot, rate, desired_n, req.baselines)
    if controller.rate_hz is not None:
        if req.rate_hz is not None and abs(req.rate_hz - controller.rate_hz) > 1e-9:
            raise ConfigError(f"--rate-hz {req.rate_hz:g}: the policy was trained at {controller.rate_hz:g} Hz "
                              "and must run at that rate")
        rate = controller.rate_hz
    if rate > robot.control.rate_hz:
        raise ConfigError(f"control rate {rate:g} Hz exceeds the robot's {robot.control.rate_hz:g} Hz")
    require_action_bound(controller.action_bound_m, limits, controller.label)
    if req.wrap_controller is not None:
        controller = req.wrap_controller(controller, rate)
    if not req.shadow:
        require_watchdog_margin(req.watchdog_timeout_s, rate)
    if not (req.duration_s > 0 and math.isfinite(req.duration_s)):
        raise ConfigError(f"--duration must be positive, got {req.duration_s}")
    return robot, limits, controller, rate


def _wait_for_twin(rclpy, proc: subprocess.Popen | None, log: Path, timeout_s: float) -> None:
    """Until the twin's node is visible (or the twin process died)."""
    node = rclpy.create_node("auscult_probe")
    try:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if ros_io.TWIN_NODE in node.get_node_names():
                return
            if proc is not None and proc.poll() is not None:
                raise ConfigError(f"the twin exited with code {proc.returncode}: {_tail(log)}")
            time.sleep(0.05)
    finally:
        node.destroy_node()
    raise ConfigError(f"no twin (node {ros_io.TWIN_NODE}) on ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')} within "
                      f"{timeout_s:g} s")


def run_deploy(req: DeployRequest) -> dict[str, Any]:
    """Run one session and return its summary (see the module docstring). ConfigError for every user problem."""
    robot, limits, controller, rate = _validate(req)
    rclpy = ros_io.require_ros()
    workdir = req.log_dir or Path(tempfile.mkdtemp(prefix="auscult-deploy-"))
    workdir.mkdir(parents=True, exist_ok=True)
    lease = twin = dog = None
    summary: dict[str, Any] = {"mode": "dry-run" if req.dry_run else ("shadow" if req.shadow else "live"),
                               "robot": robot.name, "controller": controller.label, "rate_hz": rate,
                               "log_dir": str(workdir)}
    safety_args = ["--safety", str(req.safety)] if req.safety is not None else []
    twin_report = req.twin_report or workdir / "twin.json"
    try:
        if req.dry_run:
            if req.domain_id is None:
                lease = ros_io.DomainLease()
                domain = lease.domain_id
            else:
                domain = req.domain_id
            os.environ.update(ros_io.localhost_only_env(domain))
        summary["ros_domain_id"] = int(os.environ.get("ROS_DOMAIN_ID", "0"))
        env = dict(os.environ)
        # The children load the description the runtime loaded: a file by its path, not the robot's name.
        robot_arg = req.robot if req.robot in KNOWN_ROBOTS else str(Path(req.robot).expanduser().resolve())
        if req.dry_run and req.domain_id is None:
            twin_robot = str(req.twin_robot.expanduser().resolve()) if req.twin_robot is not None else robot_arg
            args = ["sim-driver", "--robot", twin_robot, "--randomize", req.twin_randomize, "--seed",
                    str(req.twin_seed), "--parent-pid", str(os.getpid()), "--runtime-pid", str(os.getpid()),
                    "--report", str(twin_report)]
            args += [a for f in req.twin_faults for a in ("--fault", f)]
            if req.twin_start_z_m is not None:
                args += ["--start-z", str(req.twin_start_z_m)]
            if req.twin_servo is not None:
                args += ["--servo", req.twin_servo]
            twin = _child(args, env, workdir / "twin.log")
        mark = RunMark.new()
        if not req.shadow:
            dog = _child(["watchdog", "--robot", robot_arg, *safety_args, "--rate-hz", str(rate), "--timeout",
                          str(req.watchdog_timeout_s), "--result", str(workdir / "watchdog.json"), "--run-mark",
                          mark.nonce], env, workdir / "watchdog.log")
        # Imported once the children are starting: the pipeline's imports (filterpy, scipy: ~2 s) then load while
        # the twin and the watchdog start, not before them.
        from auscult.deploy.runtime_node import Runtime, RuntimeOptions

        realtime = ros_io.set_realtime("runtime")
        rclpy.init()
        try:
            topic = robot.ros2.topics.position_commands.name + (ros_io.SHADOW_SUFFIX if req.shadow else "")
            options = RuntimeOptions(robot, limits, controller, rate, req.duration_s, topic,
                                     connect_timeout_s=req.connect_timeout_s, zero_sensor=not req.shadow,
                                     watchdog_timeout_s=None if req.shadow else req.watchdog_timeout_s,
                                     auto_rearm=req.auto_rearm, end_at_rest=req.end_at_rest,
                                     rearm_file=req.rearm_file or workdir / "rearm",
                                     rearm_service=req.dry_run, mark=mark, read_truth=req.dry_run,
                                     record=req.record, status=print_status if req.status else None,
                                     program=req.program, desired_force_n=req.desired_force_n)
            # The runtime's node joins before the twin is up, so that its discovery settles while the twin starts
            # (docs/safety.md §14 counts the settle from the node's joining; a twin that joins later changes the
            # graph, which must then hold still again).
            runtime = Runtime(rclpy, options, realtime)
            try:
                if req.dry_run:
                    _wait_for_twin(rclpy, twin, workdir / "twin.log", TWIN_START_TIMEOUT_S)
                error = _run_runtime(runtime)
                if req.status:
                    sys.stderr.write("\n")
                summary.update(RunSummary.of(runtime.stats).as_dict())
                summary.update({"realtime": realtime, "preflight_compute_p90_ms": 1e3 * runtime.preflight_p90_s,
                                "ft_zeroed": runtime.zeroed, "watchdog_took_over": runtime.watchdog_active,
                                "stop_reason": runtime.stop_reason,
                                "controller_estimates": online_estimates(controller.controller)})
                if req.record is not None:
                    summary["record"] = {"path": str(req.record), "messages": runtime.log.close()}
            finally:
                runtime.destroy()  # its services last: an exception's stop runs first, its heartbeat still current
            if error is not None:
                who = "the watchdog retracted" if runtime.watchdog_active else "it retracted to rest"
                raise ConfigError(f"runtime failed ({type(error).__name__}: {error}); {who}")
        finally:
            rclpy.try_shutdown()
    finally:
        # The watchdog first, and it is left to end by itself: one that took over is still retracting the twin's
        # arm, which must keep running until it arrives (stopping the twin first froze a retract halfway).
        dog_code = _stop_child(dog, terminate=False) if dog is not None else None
        _stop_child(twin)
        if lease is not None:
            lease.release()
    if req.dry_run and twin_report.is_file():
        report = json.loads(twin_report.read_text(encoding="utf-8"))
        report.pop("trace", None)
        summary["twin"] = report
    watchdog_file = workdir / "watchdog.json"
    if watchdog_file.is_file():
        summary["watchdog"] = json.loads(watchdog_file.read_text(encoding="utf-8"))
    summary["watchdog_exit_code"] = dog_code
    if req.summary_json is not None:
        req.summary_json.parent.mkdir(parents=True, exist_ok=True)
        req.summary_json.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return summary

