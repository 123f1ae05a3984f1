"""`auscult bench loop`: what one control cycle costs and what rate the loop holds over DDS.

0. Host: how late a bare periodic sleeper at the runtime's priority wakes on this machine (`host_timing`), the floor
   under the loop figures below, beside the sensor timeout that a late cycle trips.
1. Compute: the full pipeline (filter → observation → controller → supervisor → IK → joint check) for one robot,
   timed per cycle in this process while it drives the twin's physics directly (no ROS), from the approach through
   tracking, against the control period's budget.
2. Over DDS: a short dry run (the runtime in this process, the twin and the watchdog in their own) and its loop
   statistics: achieved rate, period jitter, overruns and the runtime's own per-cycle compute.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from auscult.deploy.controllers import load_controller
from auscult.deploy.host_timing import wake_lateness
from auscult.deploy.pipeline import DeployPipeline
from auscult.deploy.twin_driver import TwinPlant
from auscult.errors import ConfigError
from auscult.robots import load_robot
from auscult.safety.limits import load_safety_limits, shipped_limits_path
from auscult.safety.state import State

TARGET_P99_MS = 0.3
START_ABOVE_REFERENCE_M = 0.012


STAGES = ("filter", "kinematics", "cycle")
"""The three calls timed per cycle: `on_wrench` (the Kalman filter), `on_joints` (the flange from the joint state) and
`tick` (observation, controller, supervisor with its smoother, IK, joint-command gate)."""


@dataclass
class ComputeResult:
    cycles: int
    budget_ms: float
    p50_ms: float
    p99_ms: float
    max_ms: float
    track_p99_ms: float
    track_cycles: int
    stage_p50_ms: dict[str, float]
    """p50 of each of `STAGES`, so a user sees where the cycle goes."""


def pipeline_compute(controller_name: str = "policy", cycles: int = 3000, seed: int = 0) -> ComputeResult:
    """Time the pipeline per cycle while it closes the loop on the twin's physics in-process."""
    robot = load_robot("ur5e")
    limits = load_safety_limits(shipped_limits_path(robot.name))
    rate = robot.control.rate_hz
    controller = load_controller(controller_name, None, robot, rate, limits.force.desired_n)
    rate = controller.rate_hz or rate
    plant = TwinPlant(robot, "paper", seed, start_z_m=None)
    plant.core.rest_arm_at(np.array([True]), plant.line.joints_at(plant.line.reference_z_m +
                                                                  START_ABOVE_REFERENCE_M)[None])
    plant.q_target = plant.core.joint_positions_rad[0]
    plant.zero_sensor()
    pipe = DeployPipeline(plant.line, limits, controller, 1.0 / rate)
    pipe.on_joints(0.0, plant.core.joint_positions_rad[0], plant.core.joint_velocities_rad_per_s[0])
    pipe.on_wrench(0.0, plant.wrench())
    pipe.start()
    times, states = np.zeros(cycles), np.zeros(cycles, dtype=int)
    stage_s = np.zeros((cycles, len(STAGES)))
    q = plant.q_target
    driver_steps = max(1, round(1.0 / (rate * plant.dt_s)))  # the twin's 500 Hz steps per control cycle
    for k in range(cycles):
        now = (k + 1) / rate
        wrenches = []
        for _ in range(driver_steps):
            plant.step(q)
            wrenches.append(plant.wrench())
        wrench = np.mean(wrenches, axis=0)  # as the runtime averages a period's samples
        t0 = time.perf_counter()
        pipe.on_wrench(now, wrench)
        t1 = time.perf_counter()
        pipe.on_joints(now, plant.core.joint_positions_rad[0], plant.core.joint_velocities_rad_per_s[0])
        t2 = time.perf_counter()
        cycle = pipe.tick(now)
        t3 = time.perf_counter()
        times[k], stage_s[k] = t3 - t0, (t1 - t0, t2 - t1, t3 - t2)
        states[k] = cycle.state
        if cycle.q_cmd is not None:
            q = cycle.q_cmd
    ms = 1e3 * times
    track = ms[states == State.TRACK]
    stage_p50 = {name: float(1e3 * np.percentile(stage_s[:, i], 50)) for i, name in enumerate(STAGES)}
    return ComputeResult(cycles, 1e3 / rate, float(np.percentile(ms, 50)), float(np.percentile(ms, 99)),
                         float(ms.max()), float(np.percentile(track, 99)) if track.size else float("nan"),
                         int(track.size), stage_p50)


def run_loop_benchmark(controller_name: str = "policy", seconds: float = 6.0, host_seconds: float = 20.0
                       ) -> dict[str, Any]:
    from auscult.deploy.dry_run import DeployRequest, run_deploy

    robot = load_robot("ur5e")
    limits = load_safety_limits(shipped_limits_path(robot.name))
    host = wake_lateness(host_seconds, robot.control.rate_hz, (1e3 / robot.control.rate_hz,
                                                              1e3 * limits.watchdog.sensor_timeout_s))
    compute = pipeline_compute(controller_name)
    result = {"host": host.__dict__, "sensor_timeout_ms": 1e3 * limits.watchdog.sensor_timeout_s,
              "compute": compute.__dict__, "target_p99_ms": TARGET_P99_MS,
              "compute_within_target": compute.p99_ms <= TARGET_P99_MS, "controller": controller_name}
    try:
        summary = run_deploy(DeployRequest(dry_run=True, controller=controller_name, duration_s=seconds,
                                           status=False, twin_start_z_m=None))
    except ConfigError as exc:  # the runtime refusing a rate this host cannot hold: what was measured stays
        return {**result, "dds": {}, "dds_refused": str(exc), "realtime": None}
    return {**result, "dds": summary.get("loop", {}), "realtime": summary.get("realtime"),
            "controller": summary.get("controller")}


def format_loop_benchmark(result: dict[str, Any]) -> str:
    h, c, d = result["host"], result["compute"], result["dds"]
    steal = "n/a" if h["steal_pct"] is None else f"{h['steal_pct']:.1f} %"
    over = ", ".join(f"{n} over {t} ms" for t, n in h["late_over_ms"].items())
    lines = [(f"host wake-up lateness (a bare {h['rate_hz']:g} Hz sleeper, realtime "
              f"{'on' if h['realtime'] else 'off'}, {h['ticks']} ticks): p50 {h['p50_ms']:.3f} ms, p99 "
              f"{h['p99_ms']:.3f} ms, p99.9 {h['p999_ms']:.3f} ms, max {h['max_ms']:.2f} ms; {over} (the sensor "
              f"timeout is {result['sensor_timeout_ms']:g} ms); steal time {steal}"),
             (f"pipeline compute ({result['controller']}, {c['cycles']} cycles, {c['track_cycles']} tracking): "
              f"p50 {c['p50_ms']:.3f} ms, p99 {c['p99_ms']:.3f} ms (tracking {c['track_p99_ms']:.3f} ms), max "
              f"{c['max_ms']:.3f} ms of a {c['budget_ms']:.1f} ms budget (target p99 ≤ {result['target_p99_ms']} "
              f"ms: {'met' if result['compute_within_target'] else 'missed'}); p50 by stage: "
              + ", ".join(f"{name} {ms:.3f} ms" for name, ms in c["stage_p50_ms"].items()))]
    if result.get("dds_refused"):
        lines.append(f"over DDS with the twin: refused, {result['dds_refused']}")
    if d:
        lines.append(f"over DDS with the twin: {d['achieved_hz']:.1f} Hz of {d['target_hz']:g} Hz "
                     f"({'within' if d['rate_held'] else 'outside'} 2 %), period jitter std {d['jitter_std_ms']:.3f} "
                     f"ms, p99 {d['period_p99_ms']:.2f} ms, max {d['period_max_ms']:.2f} ms, {d['overruns']} overruns; "
                     f"runtime compute p99 {d['compute_p99_ms']:.3f} ms (with ROS I/O); realtime scheduling "
                     f"{'on' if result['realtime'] else 'off'}")
    return "\n".join(lines)
