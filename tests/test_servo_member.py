"""The servo member of a real arm: stated by the robot description, refused when impossible (check-config, the
twin's --servo) or outside the family the policy trained on (deploy)."""

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from auscult.cli.main import app
from auscult.controllers.bundle import DEFAULT_BUNDLE_DIR, MANIFEST_FILE, load_bundle
from auscult.errors import ConfigError
from auscult.randomization import load_randomization
from auscult.randomization.params import PRESET_DIR, SERVO_MEMBER_FIELDS, SERVO_NOMINAL_DEAD_TIME_FRACTION
from auscult.robots import load_robot
from auscult.robots.description import KNOWN_ROBOTS

SHIPPED = KNOWN_ROBOTS["ur5e"].read_text()


def test_the_shipped_description_states_the_nominal_member_for_its_servoj_settings():
    control = load_robot("ur5e").control
    assert control.servo_model.dead_time_s == 0.005 and control.servo_model.form == "first_order"
    assert (control.servo_model.servoj_gain, control.servo_model.servoj_lookahead_time_s) == (
        control.servoj.gain, control.servoj.lookahead_time_s)
    assert control.servo_randomization() == {"command_latency_s": 0.035,
                                             "servo_dead_time_fraction": SERVO_NOMINAL_DEAD_TIME_FRACTION,
                                             "servo_second_order_share": 0.0, "servo_damping_ratio": 0.7}


def member_description(latency_s: float, dead_time_s: float, form: str = "first_order", damping_ratio: float = 0.7):
    """The shipped UR5e description with this command latency and servo member (in memory, its MJCF absolute)."""
    import yaml

    from auscult.robots import RobotDescription

    data = yaml.safe_load(SHIPPED)
    data["mjcf_file"] = str(KNOWN_ROBOTS["ur5e"].parent / data["mjcf_file"])
    data["control"]["command_latency_s"] = latency_s
    data["control"]["servo_model"].update(dead_time_s=dead_time_s, form=form, damping_ratio=damping_ratio)
    return RobotDescription.model_validate(data)


def _robot_file(tmp_path, old: str, new: str):
    path = tmp_path / "robot.yaml"
    text = SHIPPED.replace("mjcf_file: ur5e.xml", f"mjcf_file: {KNOWN_ROBOTS['ur5e'].parent / 'ur5e.xml'}")
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return path


def _preset_file(tmp_path, old: str, new: str):
    path = tmp_path / "preset.yaml"
    text = (PRESET_DIR / "paper.yaml").read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("kind, old, new, message", [
    ("robot", "dead_time_s: 0.005 ", "dead_time_s: -0.005 ", "servo_model.dead_time_s: Input should be greater than "
                                                             "or equal to 0"),
    ("robot", "dead_time_s: 0.005 ", "dead_time_s: 0.05 ", "0.05 s is longer than the command latency (0.035 s)"),
    ("robot", "damping_ratio: 0.7 ", "damping_ratio: 0.0 ", "servo_model.damping_ratio: Input should be greater "
                                                            "than 0"),
    ("robot", "servoj_lookahead_time_s: 0.03", "servoj_lookahead_time_s: 0.1", "servo_model applies to servoj gain "
                                                                               "2000, lookahead_time 0.1 s"),
    ("preset", "servo_dead_time_fraction: 0.14285714285714285", "servo_dead_time_fraction: 1.2",
     "servo_dead_time_fraction: value 1.2 fraction is outside the physical bounds ≥ 0, ≤ 1"),
    ("preset", "servo_dead_time_fraction: 0.14285714285714285", "servo_dead_time_fraction: -0.1",
     "servo_dead_time_fraction: value -0.1 fraction is outside the physical bounds"),
    ("preset", "servo_damping_ratio: 0.7", "servo_damping_ratio: 0", "servo_damping_ratio: value 0 – is outside the "
                                                                     "physical bounds > 0"),
    ("preset", "servo_second_order_share: 0.0", "servo_second_order_share: 1.5", "servo_second_order_share: value "
                                                                                 "1.5 probability is outside"),
])
def test_check_config_refuses_an_impossible_member_in_one_line(tmp_path, kind, old, new, message):
    path = (_robot_file if kind == "robot" else _preset_file)(tmp_path, old, new)
    result = CliRunner().invoke(app, ["check-config", str(path)])
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], result.output


def test_check_config_accepts_the_shipped_description_and_presets(tmp_path):
    result = CliRunner().invoke(app, ["check-config", str(_robot_file(tmp_path, "form: first_order", "form: "
                                                                                 "second_order")),
                                      *(str(PRESET_DIR / f"{n}.yaml") for n in ("paper", "wide", "narrow"))])
    assert result.exit_code == 0, result.output
    assert "(robot)" in result.output


@pytest.mark.parametrize("text, message", [
    ("dead_time_fraction=1.2", "dead_time_fraction: 1.2 is outside [0, 1]"),
    ("dead_time_fraction=-0.1", "dead_time_fraction: -0.1 is outside [0, 1]"),
    ("dead_time_s=0.05", "0.05 s is longer than the command latency"),
    ("dead_time_s=-0.001", "servo_model.dead_time_s: Input should be greater than or equal to 0"),
    ("damping=0", "servo_model.damping_ratio: Input should be greater than 0"),
    ("form=third_order", "servo_model.form: Input should be 'first_order' or 'second_order'"),
    ("lag=3", "'lag=3': expected KEY=VALUE"),
])
def test_a_twin_servo_member_that_cannot_be_is_one_line_each(text, message):
    with pytest.raises(ConfigError) as info:
        load_robot("ur5e").control.with_servo_member(text, "--twin-servo")
    assert len(info.value.problems) == 1 and message in info.value.problems[0], info.value.problems


def test_the_twin_runs_the_described_member_or_the_one_it_is_given():
    from auscult.deploy.twin_driver import TwinPlant

    robot = load_robot("ur5e")
    plant = TwinPlant(robot, "paper")
    assert plant.core.params["servo_dead_time_fraction"][0] == SERVO_NOMINAL_DEAD_TIME_FRACTION
    other = robot.model_copy(update={"control": robot.control.with_servo_member(
        "dead_time_fraction=0.9,form=second_order,damping=0.6", "--servo")})
    params = TwinPlant(other, "wide").core.params
    assert params["servo_dead_time_fraction"][0] == pytest.approx(0.9)
    assert params["servo_second_order_share"][0] == 1.0 and params["servo_damping_ratio"][0] == 0.6
    assert params["command_latency_s"][0] == 0.035  # the arm's, not the wide patient's range


def test_sim_driver_refuses_a_bad_servo_member_in_one_line():
    result = CliRunner().invoke(app, ["sim-driver", "--servo", "damping=-1", "--duration", "0.01"])
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "--servo: servo_model.damping_ratio" in lines[0], result.output


def one_member_bundle(folder: Path) -> Path:
    """A copy of the shipped bundle whose manifest records no servo member terms: what a policy from before the
    servo family recorded, so the robot's nominal member is all it trained on."""
    bundle = folder / "one_member"
    shutil.copytree(DEFAULT_BUNDLE_DIR, bundle)
    manifest = json.loads((bundle / MANIFEST_FILE).read_text())
    for name in SERVO_MEMBER_FIELDS:
        manifest["randomization"]["values"].pop(name, None)
    (bundle / MANIFEST_FILE).write_text(json.dumps(manifest))
    return bundle


@pytest.mark.parametrize("member, message", [
    ("dead_time_fraction=0.9", "servo dead time (control.servo_model.dead_time_s) of 90 % of the latency, but this "
                               "policy was trained at 14.2857 % of the latency only"),
    ("form=second_order", "gives a second_order servo (control.servo_model.form), but this policy was trained on "
                          "the other form only"),
])
def test_deploy_refuses_a_servo_member_outside_the_trained_family(member, message, tmp_path):
    from auscult.deploy.controllers import load_controller

    robot = load_robot("ur5e")
    pre_family = one_member_bundle(tmp_path)
    load_controller("policy", pre_family, robot, 500.0, 5.0)  # the described nominal member: accepted
    other = robot.model_copy(update={"control": robot.control.with_servo_member(member, "x")})
    load_controller("policy", None, other, 500.0, 5.0)  # the shipped policy trained on the family: accepted
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        load_controller("policy", pre_family, other, 500.0, 5.0)


def test_deploy_refuses_servoj_settings_the_family_was_not_simulated_for():
    robot = load_robot("ur5e")
    data = robot.control.model_dump()
    data["servoj"]["lookahead_time_s"] = data["servo_model"]["servoj_lookahead_time_s"] = 0.1
    control = type(robot.control).model_validate(data)
    with pytest.raises(ConfigError, match=r"sets servoj gain 2000, lookahead_time 0.1 s, but this policy's servo "
                                          r"family was simulated for gain 2000, lookahead_time 0.03 s only"):
        load_bundle(DEFAULT_BUNDLE_DIR).require_trained_servo_member(control, "the robot description")


def test_a_bundle_trained_on_the_family_accepts_members_inside_it():
    bundle = load_bundle(DEFAULT_BUNDLE_DIR)
    wide = load_randomization("wide").model_dump(mode="json")
    record = bundle.manifest.randomization.model_copy(update={"values": wide})
    manifest = bundle.manifest.model_copy(update={"randomization": record})
    trained = type(bundle)(manifest, bundle.session)
    control = load_robot("ur5e").control.with_servo_member("dead_time_fraction=0.9,form=second_order,damping=0.6",
                                                           "x")
    trained.require_trained_servo_member(control, "desc")
    with pytest.raises(ConfigError, match="damping ratio of 0.3"):
        trained.require_trained_servo_member(control.with_servo_member("damping=0.3", "x"), "desc")


@pytest.mark.parametrize("args, message", [
    (["--dry-run", "--twin-servo", "dead_time_fraction=2"], "--twin-servo: dead_time_fraction: 2 is outside [0, 1]"),
    (["--twin-servo", "form=second_order", "--shadow"], "--twin-robot and --auto-rearm are for --dry-run only"),
    (["--dry-run", "--auto-rearm", "--end-at-rest"], "--auto-rearm and --end-at-rest: choose one"),
])
def test_deploy_refuses_a_bad_twin_servo_in_one_line_before_anything_starts(args, message):
    result = CliRunner().invoke(app, ["deploy", "--robot", "ur5e", "--duration", "1", *args])
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.output


def test_the_dry_run_hands_the_twin_its_servo_member(monkeypatch, tmp_path):
    import os

    from auscult.deploy import dry_run, ros_io

    for key in ros_io.localhost_only_env(0):  # the dry run sets these for its children: restored after the test
        monkeypatch.setenv(key, os.environ.get(key, ""))
    started = []

    def child(args, env, log):
        started.append(args)
        raise RuntimeError("stop after the twin's command line")

    monkeypatch.setattr(dry_run, "_child", child)
    request = dry_run.DeployRequest(robot="ur5e", dry_run=True, duration_s=1.0, log_dir=tmp_path,
                                    twin_servo="dead_time_fraction=0.9,form=second_order,damping=0.6", status=False)
    with pytest.raises(RuntimeError, match="twin's command line"):
        dry_run.run_deploy(request)
    assert started[0][0] == "sim-driver"
    assert started[0][started[0].index("--servo") + 1] == "dead_time_fraction=0.9,form=second_order,damping=0.6"
