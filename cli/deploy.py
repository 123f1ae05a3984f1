"""`auscult deploy`, `auscult sim-driver` and the watchdog's hidden command: the ROS 2 side of the CLI."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from auscult.cli.app import app, require, user_errors


@app.command("deploy")
@user_errors
def deploy(
    robot: Annotated[str, typer.Option(help="Robot name or description YAML.")] = "ur5e",
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Close the loop against the MuJoCo twin on an isolated "
                                          "ROS domain; never addresses a real robot.")] = False,
    policy: Annotated[Path | None, typer.Option(help="Policy bundle directory (default: the shipped policy).")] = None,
    controller: Annotated[str, typer.Option(help="policy | pi | pi_feedforward.")] = "policy",
    baselines: Annotated[Path | None, typer.Option(help="A classical controller's parameters: a baselines file as "
                                                   "`auscult eval --baselines` takes, or a shipped one by name "
                                                   "(identifying: pi_feedforward finds the arm's latency while it "
                                                   "tracks; default: designed).")] = None,
    safety: Annotated[Path | None, typer.Option(help="Safety-limit file (default: the robot's shipped one; "
                                                "required for a live run).")] = None,
    duration: Annotated[float, typer.Option(help="Seconds of motion before the runtime stops.")] = 20.0,
    record: Annotated[Path | None, typer.Option(help="Write an MCAP log of the run here.")] = None,
    summary_json: Annotated[Path | None, typer.Option(help="Write the summary as JSON here.")] = None,
    shadow: Annotated[bool, typer.Option("--shadow", help="Live robot, read only: publish the would-be commands on "
                                         "<command topic>/shadow.")] = False,
    confirm_motion: Annotated[bool, typer.Option("--confirm-motion", help="Required to command a real robot.")] = False,
    rate_hz: Annotated[float | None, typer.Option(help="Control rate for a classical controller (a policy runs at "
                                                  "its manifest's rate).")] = None,
    domain_id: Annotated[int | None, typer.Option(help="Dry run: use the twin already serving this ROS domain.")] = None,
    connect_timeout: Annotated[float, typer.Option(help="Seconds to wait for the driver.")] = 10.0,
    watchdog_timeout: Annotated[float, typer.Option(
        help="Heartbeat silence that makes the watchdog retract \\[s].")] = 0.03,
    auto_rearm: Annotated[bool, typer.Option("--auto-rearm", help="Dry run: re-arm by itself after a fault's "
                                             "response (otherwise with the one-time code it prints).")] = False,
    end_at_rest: Annotated[bool, typer.Option("--end-at-rest", help="End the session once a fault's stop has come "
                                              "to rest, instead of offering a re-arm until the duration is over "
                                              "(unattended runs: scripts, CI).")] = False,
    rearm_file: Annotated[Path | None, typer.Option(help="The file to write the printed re-arm code into (default: "
                                                    "rearm in the log folder); a terminal's line works too.")] = None,
    twin_fault: Annotated[list[str] | None, typer.Option(help="Dry run: a fault for the twin, "
                                                         "KIND@\\[c]START[:DURATION][=VALUE]; repeatable.")] = None,
    twin_randomize: Annotated[str, typer.Option(help="Dry run: the twin's patient (randomisation preset).")] = "paper",
    twin_seed: Annotated[int, typer.Option(help="Dry run: the twin's seed.")] = 0,
    twin_servo: Annotated[str | None, typer.Option(help="Dry run: the twin's servo member (as sim-driver --servo); "
                                                   "default: the robot description's.")] = None,
    twin_robot: Annotated[Path | None, typer.Option(help="Dry run: the twin's own robot description (an arm other "
                                                    "than the one --robot tells the runtime about).")] = None,
    twin_start_z: Annotated[float | None, typer.Option(help="Dry run: the twin's start flange height \\[m] "
                                                       "(default: the home pose).")] = None,
    twin_report: Annotated[Path | None, typer.Option(help="Dry run: where the twin writes its report.")] = None,
    log_dir: Annotated[Path | None, typer.Option(help="Keep the twin's and the watchdog's logs here (default: a new "
                                                 "temporary folder, named in the summary).")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No live status line.")] = False,
) -> None:
    """Run the safety-supervised force loop over ROS 2: against the MuJoCo twin with --dry-run, else the UR driver."""
    from auscult.deploy.dry_run import DeployRequest, run_deploy
    from auscult.deploy.summary import format_summary

    require("--rate-hz", rate_hz, above=0.0)
    require("--connect-timeout", connect_timeout, above=0.0)
    require("--watchdog-timeout", watchdog_timeout, above=0.0)
    require("--twin-start-z", twin_start_z)
    require("--twin-seed", twin_seed, at_least=0)
    summary = run_deploy(DeployRequest(
        robot=robot, dry_run=dry_run, shadow=shadow, confirm_motion=confirm_motion, policy=policy,
        controller=controller, baselines=baselines, safety=safety, duration_s=duration, rate_hz=rate_hz, record=record,
        summary_json=summary_json, domain_id=domain_id, connect_timeout_s=connect_timeout,
        watchdog_timeout_s=watchdog_timeout, auto_rearm=auto_rearm, end_at_rest=end_at_rest,
        rearm_file=rearm_file,
        twin_faults=list(twin_fault or []),
        twin_randomize=twin_randomize, twin_seed=twin_seed, twin_start_z_m=twin_start_z, twin_report=twin_report,
        twin_servo=twin_servo, twin_robot=twin_robot, log_dir=log_dir, status=not quiet))
    typer.echo(format_summary(summary))


SERVO_MEMBER_HELP = ("The servo member the twin runs instead of the robot description's control.servo_model, e.g. "
                     "dead_time_fraction=0.9,form=second_order,damping=0.6 (keys: dead_time_fraction, dead_time_s, "
                     "form, damping).")


@app.command("sim-driver")
@user_errors
def sim_driver(
    robot: Annotated[str, typer.Option(help="Robot name or description YAML.")] = "ur5e",
    randomize: Annotated[str, typer.Option(help="The patient: randomisation preset or YAML file.")] = "paper",
    seed: Annotated[int, typer.Option(help="Seed of the patient and the sensor noise.")] = 0,
    fault: Annotated[list[str] | None, typer.Option(help="KIND@\\[c]START[:DURATION][=VALUE], KIND one of "
                                                    "wrench_dropout, stale_wrench, force_spike, program_stop, "
                                                    "speed_scaling, lost_contact, runtime_kill, bias_drift, foreign_command, "
                                                    "foreign_wrench; repeatable "
                                                    "(see auscult.deploy.twin_driver).")] = None,
    duration: Annotated[float | None, typer.Option(help="Stop after this many simulated seconds.")] = None,
    start_z: Annotated[float | None, typer.Option(help="Start flange height \\[m] (default: the home pose).")] = None,
    ft_bias: Annotated[float, typer.Option(help="Unzeroed F/T bias on the normal force \\[N].")] = 1.5,
    runtime_pid: Annotated[int | None, typer.Option(help="Process the runtime_kill fault kills.")] = None,
    parent_pid: Annotated[int | None, typer.Option(help="Exit 3 s after this process ends.")] = None,
    report: Annotated[Path | None, typer.Option(help="Write the twin's JSON report here at exit.")] = None,
    servo: Annotated[str | None, typer.Option(help=SERVO_MEMBER_HELP)] = None,
) -> None:
    """Serve the UR driver's ROS 2 topics and services from the MuJoCo patient scene (the dry run's twin)."""
    from auscult.deploy.twin_driver import run_sim_driver
    from auscult.robots import load_robot

    require("--seed", seed, at_least=0)
    require("--duration", duration, above=0.0)
    require("--start-z", start_z)
    require("--ft-bias", ft_bias)
    desc = load_robot(robot)
    if servo is not None:
        desc = desc.model_copy(update={"control": desc.control.with_servo_member(servo, "--servo")})
    run_sim_driver(desc, randomize, seed, list(fault or []), runtime_pid, parent_pid, duration, report,
                   start_z, ft_bias)


@app.command("watchdog", hidden=True)
@user_errors
def watchdog(
    robot: Annotated[str, typer.Option(help="Robot name or description YAML.")] = "ur5e",
    safety: Annotated[Path | None, typer.Option(help="Safety-limit file (default: the robot's shipped one).")] = None,
    rate_hz: Annotated[float, typer.Option(help="Rate of the retract stream.")] = 500.0,
    timeout: Annotated[float, typer.Option(help="Heartbeat silence that triggers the retract \\[s].")] = 0.03,
    result: Annotated[Path | None, typer.Option(help="Write the outcome as JSON here.")] = None,
    run_mark: Annotated[str, typer.Option(help="The run's nonce: its commands carry it, the watchdog's name too.")] = "",
) -> None:
    """The deploy runtime's watchdog process (started by `auscult deploy`)."""
    from dataclasses import asdict

    from auscult.deploy.exclusivity import RunMark
    from auscult.deploy.watchdog import run_watchdog
    from auscult.robots import load_robot
    from auscult.safety.limits import load_safety_limits, shipped_limits_path

    require("--rate-hz", rate_hz, above=0.0)
    require("--timeout", timeout, above=0.0)
    if not run_mark.isalnum():
        from auscult.errors import ConfigError

        raise ConfigError("--run-mark: the run's nonce (letters and digits) is required")
    desc = load_robot(robot)
    outcome = run_watchdog(desc, load_safety_limits(safety or shipped_limits_path(desc.name)), rate_hz, timeout,
                           RunMark(run_mark))
    if result is not None:
        result.write_text(json.dumps(asdict(outcome)) + "\n", encoding="utf-8")
    typer.echo(outcome.reason)


@app.command("foreign-publisher", hidden=True)
@user_errors
def foreign_publisher(
    kind: Annotated[str, typer.Option(help="command | wrench.")],
    topic: Annotated[str, typer.Option(help="The topic to publish on.")],
    rate_hz: Annotated[float, typer.Option(help="Publishing rate.")] = 125.0,
    seconds: Annotated[float, typer.Option(help="Publish this long, then exit.")] = 10.0,
    joint_names: Annotated[str, typer.Option(help="command: the controller's joint order, comma-separated.")] = "",
    joint_states_topic: Annotated[str, typer.Option(help="command: where the measured joints come from.")] = (
        "/joint_states"),
    frame_id: Annotated[str, typer.Option(help="wrench: the frame the zero wrench is stamped with.")] = "",
    report: Annotated[Path | None, typer.Option(help="Write when it started publishing here at exit.")] = None,
) -> None:
    """A node that is not the run's, on a topic the run owns (the twin's foreign_command / foreign_wrench faults)."""
    from auscult.deploy.foreign_publisher import KINDS, run_foreign_publisher
    from auscult.errors import ConfigError

    if kind not in KINDS:
        raise ConfigError(f"--kind {kind!r}: one of {', '.join(KINDS)}")
    require("--rate-hz", rate_hz, above=0.0)
    require("--seconds", seconds, above=0.0)
    names = [n for n in joint_names.split(",") if n]
    if kind == "command" and not names:
        raise ConfigError("--kind command needs --joint-names (the controller's joint order)")
    run_foreign_publisher(kind, topic, rate_hz, seconds, names, joint_states_topic, frame_id, report)
