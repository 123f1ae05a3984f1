"""Safety limits: the shipped file loads; every inconsistency is one `file: field: message` line; check-config."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from auscult.cli.main import app
from auscult.errors import ConfigError
from auscult.safety.limits import SafetyLimits, load_safety_limits, shipped_limits_path

SHIPPED: dict[str, Any] = yaml.safe_load(shipped_limits_path().read_text())


def write(tmp_path: Path, data: Any, name: str = "limits.yaml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def edited(**changes: Any) -> dict[str, Any]:
    """The shipped limits with `group__field=value` changes (value None deletes the field)."""
    data = copy.deepcopy(SHIPPED)
    for key, value in changes.items():
        group, field = key.split("__")
        if value is None:
            del data[group][field]
        else:
            data[group][field] = value
    return data


def problems(tmp_path: Path, data: Any) -> list[str]:
    path = write(tmp_path, data)
    with pytest.raises(ConfigError) as caught:
        load_safety_limits(path)
    assert all(line.startswith(f"{path}: ") for line in caught.value.problems)
    return [line.removeprefix(f"{path}: ") for line in caught.value.problems]


def test_shipped_limits_load_with_the_documented_values() -> None:
    limits = load_safety_limits(shipped_limits_path("ur5e"))
    assert isinstance(limits, SafetyLimits)
    force = limits.force
    assert (force.desired_n, force.success_band_n, force.soft_limit_n, force.hard_limit_n) == (5.0, 0.5, 10.0, 15.0)
    assert force.hard_limit_debounce_samples == 2
    assert limits.watchdog.sensor_timeout_s <= 0.010 and limits.watchdog.controller_timeout_s <= 0.010
    # docs/safety.md §1 at the envelope: retract faster than 1.5 × the chest's peak speed, over more than 2α.
    assert limits.retract.max_speed_m_per_s >= 1.5 * limits.patient.peak_speed_m_per_s
    assert limits.retract.distance_m > 2 * limits.patient.max_amplitude_m


def test_every_shipped_value_carries_a_comment() -> None:
    lines = [line for line in shipped_limits_path().read_text().splitlines() if ":" in line and line[:1] == " "]
    assert lines and all("#" in line for line in lines)


def test_debounce_defaults_to_two_samples(tmp_path: Path) -> None:
    path = write(tmp_path, edited(force__hard_limit_debounce_samples=None))
    assert load_safety_limits(path).force.hard_limit_debounce_samples == 2


def test_unknown_robot_has_no_shipped_limits() -> None:
    with pytest.raises(ConfigError, match="no shipped safety limits.*ur5e"):
        shipped_limits_path("ur3")


@pytest.mark.parametrize(
    ("changes", "field", "fragment"),
    [
        ({"force__hard_limit_n": 10.0}, "force.hard_limit_n", "must be above soft_limit_n 10 N"),
        ({"force__hard_limit_n": 150.0}, "force.hard_limit_n", "exceeds ISO/TS 15066's chest limit 140 N"),
        ({"force__soft_limit_n": 5.5}, "force.soft_limit_n", "above the success band's top 5.5 N"),
        (
            {"force__desired_n": 0.3, "approach__contact_detect_n": 0.2, "contact__lost_force_n": 0.1},
            "force.desired_n",
            "must lie above 0 N",
        ),
        ({"force__success_band_n": 0.0}, "force.success_band_n", "greater than 0"),
        ({"force__success_band_n": -0.5}, "force.success_band_n", "greater than 0"),
        ({"workspace__half_width_x_m": 0.0}, "workspace.half_width_x_m", "greater than 0"),
        ({"workspace__z_min_m": 0.01}, "workspace.z_min_m", "less than 0"),
        ({"workspace__z_max_m": -0.01}, "workspace.z_max_m", "greater than 0"),
        ({"workspace__z_max_m": 0.04}, "workspace.z_max_m", "below retract.distance_m"),
        ({"workspace__z_min_m": -0.02}, "workspace.z_min_m", "presses 160 N into the stiffest chest"),
        ({"indentation__max_depth_m": 0.03}, "indentation.max_depth_m", "less than the chest's excursion"),
        ({"tracking__max_speed_m_per_s": -0.1}, "tracking.max_speed_m_per_s", "greater than 0"),
        (
            {"tracking__max_speed_m_per_s": 0.08, "approach__speed_m_per_s": 0.005},
            "tracking.max_speed_m_per_s",
            "cannot follow the chest's peak speed 0.08378 m/s",
        ),
        ({"approach__speed_m_per_s": 0.0}, "approach.speed_m_per_s", "greater than 0"),
        ({"approach__speed_m_per_s": 0.12}, "approach.speed_m_per_s", "exceeds tracking.max_speed_m_per_s"),
        ({"approach__contact_detect_n": 4.5}, "approach.contact_detect_n", "below the success band's bottom 4.5 N"),
        ({"calibration__max_accel_m_per_s2": 6.0}, "calibration.max_accel_m_per_s2",
         "exceeds tracking.max_accel_m_per_s2"),
        ({"calibration__max_accel_m_per_s2": 0.0}, "calibration.max_accel_m_per_s2", "greater than 0"),
        ({"calibration__max_speed_m_per_s": 0.2}, "calibration.max_speed_m_per_s",
         "exceeds tracking.max_speed_m_per_s"),
        ({"calibration__max_speed_m_per_s": -0.01}, "calibration.max_speed_m_per_s", "greater than 0"),
        (
            {"retract__max_speed_m_per_s": 0.12},
            "retract.max_speed_m_per_s",
            "below 1.5 × the chest's peak speed 2π·α_max/T_min = 0.08378 m/s",
        ),
        ({"retract__max_accel_m_per_s2": 4.0}, "retract.max_accel_m_per_s2", "below tracking.max_accel_m_per_s2"),
        ({"retract__max_jerk_m_per_s3": 900.0}, "retract.max_jerk_m_per_s3", "below tracking.max_jerk_m_per_s3"),
        ({"retract__distance_m": 0.044}, "retract.distance_m", "does not clear the chest's excursion 2·α_max = 0.04"),
        ({"watchdog__sensor_timeout_s": 0.0}, "watchdog.sensor_timeout_s", "greater than 0"),
        ({"watchdog__sensor_timeout_s": 0.02}, "watchdog.sensor_timeout_s", "less than or equal to 0.01"),
        ({"watchdog__controller_timeout_s": -0.002}, "watchdog.controller_timeout_s", "greater than 0"),
        ({"contact__max_duration_s": 0.0}, "contact.max_duration_s", "greater than 0"),
        ({"contact__lost_force_n": 1.0}, "contact.lost_force_n", "below approach.contact_detect_n 1 N"),
        ({"force__hard_limit_debounce_samples": 0}, "force.hard_limit_debounce_samples", "greater than or equal to 1"),
        ({"force__hard_limit_n": float("nan")}, "force.hard_limit_n", "finite number"),
        ({"retract__distance_m": float("inf")}, "retract.distance_m", "finite number"),
        ({"force__hard_limit_n": "fifteen"}, "force.hard_limit_n", "valid number (got 'fifteen')"),
        ({"force__hard_limit_n": "15"}, "force.hard_limit_n", "valid number (got '15')"),
        ({"force__hard_limit_n": True}, "force.hard_limit_n", "valid number (got True)"),
        ({"force__hard_limit_debounce_samples": 2.5}, "force.hard_limit_debounce_samples", "valid integer"),
        ({"force__hard_limt_n": 15.0}, "force.hard_limt_n", "unknown key; did you mean 'hard_limit_n'?"),
        ({"force__torque_limit_n_m": None}, "force.torque_limit_n_m", "missing required field"),
    ],
)
def test_each_problem_is_one_line_naming_file_and_field(
    tmp_path: Path, changes: dict[str, Any], field: str, fragment: str
) -> None:
    found = problems(tmp_path, edited(**changes))
    ours = [line for line in found if line.startswith(f"{field}: ")]
    assert len(ours) == 1 and fragment in ours[0], found


def test_a_missing_group_and_an_unknown_group_are_named(tmp_path: Path) -> None:
    data = copy.deepcopy(SHIPPED)
    data["patients"] = data.pop("patient")
    assert problems(tmp_path, data) == [
        "patient: missing required field",
        "patients: unknown key; did you mean 'patient'?",
    ]


def test_all_problems_are_reported_at_once_across_groups(tmp_path: Path) -> None:
    data = edited(
        force__hard_limit_n=9.0,  # below soft: the force group itself fails
        watchdog__sensor_timeout_s=float("nan"),
        retract__distance_m=0.03,  # cross-group: still checked although other groups failed
        retract__max_speed_m_per_s=0.05,
    )
    found = problems(tmp_path, data)
    fields = sorted(line.split(": ")[0] for line in found)
    assert fields == [
        "force.hard_limit_n",
        "retract.distance_m",
        "retract.max_speed_m_per_s",  # slower than the chest
        "retract.max_speed_m_per_s",  # slower than tracking
        "watchdog.sensor_timeout_s",
    ]


def test_cross_group_checks_skip_groups_that_are_invalid(tmp_path: Path) -> None:
    # The patient group is broken, so no check against it may run on garbage or crash.
    assert problems(tmp_path, edited(patient__max_amplitude_m="deep")) == [
        "patient.max_amplitude_m: Input should be a valid number (got 'deep')"
    ]


@pytest.mark.parametrize(
    ("text", "fragment"),
    [("force: {desired_n: 5\n", "(file): invalid YAML at line 2"), ("", "(top level): expected a mapping")],
)
def test_unparseable_or_empty_file(tmp_path: Path, text: str, fragment: str) -> None:
    [line] = problems(tmp_path, text)
    assert line.startswith(fragment)


def test_check_config_accepts_the_shipped_file() -> None:
    result = CliRunner().invoke(app, ["check-config", str(shipped_limits_path())])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == f"{shipped_limits_path()}: ok (safety)"


def test_check_config_lists_every_problem_and_exits_1_without_traceback(tmp_path: Path) -> None:
    path = write(tmp_path, edited(force__soft_limit_n=20.0, retract__distance_m=0.01, contact__max_duration_s=-1))
    result = CliRunner().invoke(app, ["check-config", str(path)])
    assert result.exit_code == 1
    assert isinstance(result.exception, SystemExit)
    assert "Traceback" not in result.output
    assert result.stderr.splitlines() == [
        f"error: {path}: force.hard_limit_n: 15 N must be above soft_limit_n 20 N",
        f"error: {path}: contact.max_duration_s: Input should be greater than 0 (got -1)",
        f"error: {path}: retract.distance_m: 0.01 m does not clear the chest's excursion 2·α_max = 0.04 m plus a "
        "0.005 m margin",
    ]


def test_check_config_detects_the_safety_kind_and_accepts_it_explicitly() -> None:
    result = CliRunner().invoke(app, ["check-config", "--kind", "safety", str(shipped_limits_path())])
    assert result.exit_code == 0 and "ok (safety)" in result.stdout
