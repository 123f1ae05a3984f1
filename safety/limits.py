"""Typed, validated safety limits with units: what the supervisor enforces and the patient it must cope with.

One file per robot (`configs/<robot>.yaml`); every field is required except the debounce count, so a limit that
protects a patient is never a silent default. Field descriptions say the unit and exactly when a limit trips:
force, torque and force-step thresholds trip when *reached*; allowed ranges (ages, steps, workspace, depth, contact
time, joint checks) are closed, so a value on the bound is allowed and one beyond it trips.

Besides per-field checks the model checks that the limits fit together and fit the `patient` envelope (docs/safety.md §1:
a retract must outrun the chest and clear its whole excursion). Each problem is reported as its own
`file: group.field: message` line, and each cross-group check runs whenever the groups it reads are valid, so one
bad group hides no other problem.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ModelWrapValidatorHandler, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from auscult.config_io import FILE_FIELD, load_yaml_model
from auscult.errors import ConfigError
from auscult.safety.smoother import AxisLimits

ISO_TS_15066_CHEST_N = 140.0
"""ISO/TS 15066 quasi-static contact limit for the chest (docs/reference.md §7); no hard limit may exceed it."""
RETRACT_SPEED_FACTOR = 1.5
"""A retract must be this many times faster than the chest's peak speed: it first has to reverse a descending
setpoint, behind the arm's ~35 ms command delay, before it gains on the chest."""
RETRACT_DISTANCE_MARGIN_M = 0.005
"""Clearance a retract keeps beyond the chest's full excursion 2·α_max [m]."""
CONFIG_DIR = Path(__file__).resolve().parent / "configs"


class _Group(BaseModel):
    """Strict: a quoted "15" or a `true` where a number is due is a wrong type, not silently a number."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)


def _positive(description: str) -> Any:
    return Field(gt=0, description=description)


class ForceLimits(_Group):
    """The task's force target and the two force limits (docs/safety.md §4: hard on raw force, soft on filtered)."""

    desired_n: float = _positive("contact force the controller tracks [N]")
    success_band_n: float = _positive("half-width of the success band around desired_n [N]")
    soft_limit_n: float = _positive(
        "filtered force that, when reached, stops any further descent; the controller may only lift [N]"
    )
    soft_limit_persist_s: float = _positive(
        "time the filtered force may stay at or above soft_limit_n before the supervisor retracts [s]"
    )
    hard_limit_n: float = _positive(
        "raw force that, reached on hard_limit_debounce_samples consecutive samples, retracts [N]"
    )
    hard_limit_debounce_samples: int = Field(
        2, ge=1, description="consecutive raw samples at or above hard_limit_n (or torque_limit_n_m) that trip [-]"
    )
    torque_limit_n_m: float = _positive(
        "raw torque magnitude at the F/T sensor that, reached on as many consecutive samples, retracts [N·m]"
    )

    @model_validator(mode="after")
    def _ordered(self) -> ForceLimits:
        band_low_n, band_top_n = self.desired_n - self.success_band_n, self.desired_n + self.success_band_n
        _raise_failed(
            [
                (
                    band_low_n <= 0,
                    ("desired_n",),
                    self.desired_n,
                    f"the success band {self.desired_n:g} ± {self.success_band_n:g} N must lie above 0 N",
                ),
                (
                    self.soft_limit_n <= band_top_n,
                    ("soft_limit_n",),
                    self.soft_limit_n,
                    f"{self.soft_limit_n:g} N must be above the success band's top {band_top_n:g} N "
                    "(desired_n + success_band_n), or tracking itself trips it",
                ),
                (
                    self.hard_limit_n <= self.soft_limit_n,
                    ("hard_limit_n",),
                    self.hard_limit_n,
                    f"{self.hard_limit_n:g} N must be above soft_limit_n {self.soft_limit_n:g} N",
                ),
                (
                    self.hard_limit_n > ISO_TS_15066_CHEST_N,
                    ("hard_limit_n",),
                    self.hard_limit_n,
                    f"{self.hard_limit_n:g} N exceeds ISO/TS 15066's chest limit {ISO_TS_15066_CHEST_N:g} N",
                ),
            ]
        )
        return self


class Workspace(_Group):
    """Box around the auscultation site, relative to the flange height at which the head touches the resting
    chest (end-exhale); the site lies inside it."""

    half_width_x_m: float = _positive("allowed |x| of the flange from the site, base frame [m]")
    half_width_y_m: float = _positive("allowed |y| of the flange from the site, base frame [m]")
    z_min_m: float = Field(lt=0, description="lowest setpoint, relative to the site (below it: negative) [m]")
    z_max_m: float = _positive("highest setpoint, relative to the site [m]")

    def z_box_m(self, site_z_m: Any, mount_drop_m: Any = 0.0) -> tuple[Any, Any]:
        """(floor, top) flange heights around a site's height: a fitted spring mount's drop lowers only the floor
        (its compression lowers the flange without pressing harder); floats or arrays, as given."""
        return site_z_m + self.z_min_m - mount_drop_m, site_z_m + self.z_max_m


class IndentationLimits(_Group):
    """Depth below the contact-onset height: catches a sensor that reads too little (docs/safety.md §8)."""

    max_depth_m: float = _positive(
        "allowed depth of the setpoint, the controller's target and the measured flange below the flange height "
        "at contact onset [m]"
    )


class AxisGroup(_Group):
    """Jerk-limited motion limits along z."""

    max_speed_m_per_s: float = _positive("speed limit [m/s]")
    max_accel_m_per_s2: float = _positive("acceleration limit [m/s²]")
    max_jerk_m_per_s3: float = _positive("jerk limit [m/s³]")

    def axis_limits(self, max_speed_m_per_s: float | None = None) -> AxisLimits:
        """These limits for the smoother, optionally with a lower speed limit."""
        speed = self.max_speed_m_per_s if max_speed_m_per_s is None else max_speed_m_per_s
        return AxisLimits(speed, self.max_accel_m_per_s2, self.max_jerk_m_per_s3)


class TrackingLimits(AxisGroup):
    """Motion while the controller is in charge."""

    max_step_m: float = _positive("allowed |Δz| of one controller command; beyond it the command is a fault [m]")


class ApproachLimits(_Group):
    """The descent to the chest (the tracking jerk limit applies)."""

    speed_m_per_s: float = _positive("descent speed until contact [m/s]")
    max_accel_m_per_s2: float = _positive(
        "acceleration limit of the descent [m/s²]: the F/T sensor reads the tool's inertia (mass × acceleration), "
        "which must stay far below contact_detect_n, or an approach from rest takes its own start for contact"
    )
    contact_persist_s: float = Field(ge=0, description=(
        "time the filtered force must stay at or above contact_detect_n before it counts as contact [s]: a noisy "
        "sensor's filtered reading crosses the threshold in air for a few milliseconds at a time"))
    contact_detect_n: float = _positive("filtered force that, when reached, hands over to the controller [N]")


class RetractLimits(AxisGroup):
    """The retract away from the chest: limits of its own (docs/safety.md §1), at least the tracking limits so a retract
    can start from any tracking state."""

    distance_m: float = _positive(
        "rise above the setpoint at the fault (capped at the workspace top, which clears the chest) [m]"
    )


class WatchdogLimits(_Group):
    """Ages measured from the supervisor's clock (docs/safety.md §3): a few control cycles, at most 10 ms."""

    sensor_timeout_s: float = Field(gt=0, le=0.010, description="allowed age of the latest sensor sample [s]")
    controller_timeout_s: float = Field(gt=0, le=0.010, description="allowed age of the controller's command [s]")


class ContactLimits(_Group):
    """How long contact may last and when it counts as lost."""

    max_duration_s: float = _positive("allowed time from contact onset; beyond it the supervisor retracts [s]")
    lost_force_n: float = _positive("filtered force below which contact counts as lost [N]")
    lost_duration_s: float = _positive("time since the force fell below lost_force_n, without regaining "
                                       "approach.contact_detect_n, that retracts [s]")


GEOMETRY_BLOCKS = 6
"""The geometric check's window is this many blocks: each block's mean enters the window when the block ends."""


class SensorCheck(_Group):
    """The tests against a lying sensor (docs/safety.md §8): the innovation test and the geometric second opinion."""

    max_force_step_n: float = _positive(
        "raw force change between consecutive samples, beyond what the flange's motion and the chest's peak speed "
        "can explain at max stiffness, that trips when reached [N]"
    )
    geometry_settle_s: float = _positive(
        "time after each hand-over before the geometric check's reference window starts [s]"
    )
    geometry_window_s: float = _positive(
        "the geometric check's window: flange height and raw force are averaged over it (whole breaths, so the "
        "breathing averages out), first as the reference, then sliding by a sixth of it [s]"
    )
    geometry_tolerance_n: float = _positive(
        "how far the sensed force's window-mean rise may fall below the rise the flange's sinking implies at the "
        "envelope's softest chest (patient.min_stiffness_n_per_m) before it is a lie, when reached [N]"
    )

    @property
    def geometry_block_s(self) -> float:
        """One block of the geometric check's window [s]."""
        return self.geometry_window_s / GEOMETRY_BLOCKS


class DriftLimits(_Group):
    """The hold budget against a drifting F/T reading (docs/safety.md §16): every force limit reads the same sensor,
    so a drift walks the true force away from the reading unseen; a contact is therefore cut into holds of
    force_budget_n / sensor_rate_n_per_s from the last zeroing, each followed by a re-zero cycle."""

    sensor_rate_n_per_s: float = _positive(
        "the fastest drift the F/T reading may have (a datasheet or measured value; a measurement may only raise it) "
        "[N/s]"
    )
    force_budget_n: float = _positive(
        "the true-force error drift may expose the patient to before the sensor is zeroed again [N]"
    )
    clearance_m: float = _positive(
        "height of the re-zero pose above the chest's highest reach (2·patient.max_amplitude_m above the site) [m]"
    )
    still_s: float = _positive(
        "time the arm must be at rest at the re-zero pose (setpoint arrived, measured flange within 0.5 mm of it) "
        "before the sensor is zeroed [s]"
    )

    @property
    def hold_s(self) -> float:
        """Time from a zeroing after which the drift may have used up the budget [s]."""
        return self.force_budget_n / self.sensor_rate_n_per_s


class CalibrationLimits(_Group):
    """The calibration's excitation out of contact (docs/safety.md §17); tracking's jerk limit applies."""

    max_speed_m_per_s: float = _positive(
        "speed limit of the excitation and of its rise to the excitation's floor [m/s]: a servo with almost no "
        "smoothing follows each command as a step, so the tool's inertia reads the command stream's steps and "
        "catch-ups as force steps, which grow with the speed and must stay below sensor_check.max_force_step_n")
    max_accel_m_per_s2: float = _positive(
        "acceleration limit of the excitation [m/s²]: the F/T sensor reads the tool's inertia, which must stay well "
        "below approach.contact_detect_n (0.3 kg × 2 m/s² is 0.6 N), or the excitation takes itself for a touch")


class JointCommandLimits(_Group):
    """Checks on the joint command from the IK stage (docs/safety.md §6)."""

    max_tracking_error_rad: float = _positive("allowed max over joints of |q_cmd − q_meas| [rad]")
    max_step_rad: float = _positive("allowed max over joints of the per-cycle change of q_cmd [rad]")
    min_manipulability: float = _positive(
        "lowest allowed Yoshikawa manipulability √det(J Jᵀ) of the 6×6 geometric Jacobian [m³]"
    )
    max_xy_drift_m: float = _positive("allowed horizontal distance of the flange from the commanded line [m]")
    max_orientation_drift_rad: float = _positive("allowed angle between measured and commanded tool orientation [rad]")


class PatientEnvelope(_Group):
    """The breathing chest the limits must cope with (docs/reference.md §4, the `wide` randomisation preset)."""

    max_amplitude_m: float = _positive("largest breathing amplitude α (half the peak-to-peak excursion) [m]")
    min_period_s: float = _positive("shortest breathing period T [s]")
    max_stiffness_n_per_m: float = _positive("stiffest chest under the head [N/m]")
    min_stiffness_n_per_m: float = _positive(
        "softest chest under the head [N/m]: the geometric check's force per metre of indentation"
    )

    @property
    def peak_speed_m_per_s(self) -> float:
        """The chest's fastest motion, 2π·α_max/T_min."""
        return 2 * math.pi * self.max_amplitude_m / self.min_period_s


Check = tuple[bool, tuple[str, ...], float, str]
"""(failed, location of the field to change, its value, message)."""


def _retract_outruns_chest(retract: RetractLimits, patient: PatientEnvelope) -> list[Check]:
    chest, need = patient.peak_speed_m_per_s, RETRACT_SPEED_FACTOR * patient.peak_speed_m_per_s
    speed = retract.max_speed_m_per_s
    return [
        (
            speed < need,
            ("retract", "max_speed_m_per_s"),
            speed,
            f"{speed:g} m/s is below {RETRACT_SPEED_FACTOR:g} × the chest's peak speed 2π·α_max/T_min = "
            f"{chest:.4g} m/s (patient α_max {patient.max_amplitude_m:g} m, T_min {patient.min_period_s:g} s); "
            f"raise it to at least {need:.4g} m/s",
        )
    ]


def _retract_clears_chest(retract: RetractLimits, patient: PatientEnvelope) -> list[Check]:
    excursion_m = 2 * patient.max_amplitude_m
    return [
        (
            retract.distance_m < excursion_m + RETRACT_DISTANCE_MARGIN_M,
            ("retract", "distance_m"),
            retract.distance_m,
            f"{retract.distance_m:g} m does not clear the chest's excursion 2·α_max = {excursion_m:g} m plus a "
            f"{RETRACT_DISTANCE_MARGIN_M:g} m margin",
        )
    ]


def _retract_fits_workspace(workspace: Workspace, retract: RetractLimits) -> list[Check]:
    return [
        (
            workspace.z_max_m < retract.distance_m,
            ("workspace", "z_max_m"),
            workspace.z_max_m,
            f"{workspace.z_max_m:g} m is below retract.distance_m {retract.distance_m:g} m: a retract capped at the "
            "top would not clear the chest",
        )
    ]


def _floor_below_iso(workspace: Workspace, patient: PatientEnvelope) -> list[Check]:
    force_n = patient.max_stiffness_n_per_m * -workspace.z_min_m
    return [
        (
            force_n > ISO_TS_15066_CHEST_N,
            ("workspace", "z_min_m"),
            workspace.z_min_m,
            f"a floor {-workspace.z_min_m:g} m below the site presses {force_n:.4g} N into the stiffest chest "
            f"({patient.max_stiffness_n_per_m:g} N/m), above ISO/TS 15066's {ISO_TS_15066_CHEST_N:g} N",
        )
    ]


def _depth_allows_breathing(indentation: IndentationLimits, patient: PatientEnvelope) -> list[Check]:
    excursion_m = 2 * patient.max_amplitude_m
    return [
        (
            indentation.max_depth_m < excursion_m,
            ("indentation", "max_depth_m"),
            indentation.max_depth_m,
            f"{indentation.max_depth_m:g} m is less than the chest's excursion 2·α_max = {excursion_m:g} m: "
            "following a deep breath from a contact made at end-inhale would trip it",
        )
    ]


def _tracking_follows_chest(tracking: TrackingLimits, patient: PatientEnvelope) -> list[Check]:
    return [
        (
            tracking.max_speed_m_per_s < patient.peak_speed_m_per_s,
            ("tracking", "max_speed_m_per_s"),
            tracking.max_speed_m_per_s,
            f"{tracking.max_speed_m_per_s:g} m/s cannot follow the chest's peak speed "
            f"{patient.peak_speed_m_per_s:.4g} m/s",
        )
    ]


def _retract_dominates_tracking(retract: RetractLimits, tracking: TrackingLimits) -> list[Check]:
    return [
        (
            getattr(retract, name) < getattr(tracking, name),
            ("retract", name),
            getattr(retract, name),
            f"{getattr(retract, name):g} is below tracking.{name} {getattr(tracking, name):g}: a retract must be able "
            "to take over any tracking state",
        )
        for name in ("max_speed_m_per_s", "max_accel_m_per_s2", "max_jerk_m_per_s3")
    ]


def _approach_within_tracking(approach: ApproachLimits, tracking: TrackingLimits) -> list[Check]:
    return [
        (
            approach.speed_m_per_s > tracking.max_speed_m_per_s,
            ("approach", "speed_m_per_s"),
            approach.speed_m_per_s,
            f"{approach.speed_m_per_s:g} m/s exceeds tracking.max_speed_m_per_s {tracking.max_speed_m_per_s:g} m/s",
        ),
        (
            approach.max_accel_m_per_s2 > tracking.max_accel_m_per_s2,
            ("approach", "max_accel_m_per_s2"),
            approach.max_accel_m_per_s2,
            f"{approach.max_accel_m_per_s2:g} m/s² exceeds tracking.max_accel_m_per_s2 "
            f"{tracking.max_accel_m_per_s2:g} m/s²",
        ),
    ]


def _contact_below_band(approach: ApproachLimits, force: ForceLimits) -> list[Check]:
    band_low_n = force.desired_n - force.success_band_n
    return [
        (
            approach.contact_detect_n >= band_low_n,
            ("approach", "contact_detect_n"),
            approach.contact_detect_n,
            f"{approach.contact_detect_n:g} N must be below the success band's bottom {band_low_n:g} N",
        )
    ]


def _lost_below_contact(contact: ContactLimits, approach: ApproachLimits) -> list[Check]:
    return [
        (
            contact.lost_force_n >= approach.contact_detect_n,
            ("contact", "lost_force_n"),
            contact.lost_force_n,
            f"{contact.lost_force_n:g} N must be below approach.contact_detect_n {approach.contact_detect_n:g} N",
        )
    ]


def _geometry_window_holds_breaths(sensor_check: SensorCheck, patient: PatientEnvelope) -> list[Check]:
    need_s = 2 * patient.min_period_s
    return [
        (
            sensor_check.geometry_window_s < need_s,
            ("sensor_check", "geometry_window_s"),
            sensor_check.geometry_window_s,
            f"{sensor_check.geometry_window_s:g} s holds less than two of the shortest breaths ({need_s:g} s): the "
            "breathing would not average out of the window",
        )
    ]


def _stiffness_envelope_ordered(patient: PatientEnvelope) -> list[Check]:
    return [
        (
            patient.min_stiffness_n_per_m > patient.max_stiffness_n_per_m,
            ("patient", "min_stiffness_n_per_m"),
            patient.min_stiffness_n_per_m,
            f"{patient.min_stiffness_n_per_m:g} N/m is above max_stiffness_n_per_m {patient.max_stiffness_n_per_m:g}",
        )
    ]


def _rezero_pose_fits_workspace(drift: DriftLimits, workspace: Workspace, patient: PatientEnvelope) -> list[Check]:
    pose_m = 2 * patient.max_amplitude_m + drift.clearance_m
    return [
        (
            pose_m > workspace.z_max_m,
            ("drift", "clearance_m"),
            drift.clearance_m,
            f"the re-zero pose {pose_m:g} m above the site (2·α_max {2 * patient.max_amplitude_m:g} m + "
            f"{drift.clearance_m:g} m) is above workspace.z_max_m {workspace.z_max_m:g} m",
        )
    ]


def _hold_outlasts_reapproach(drift: DriftLimits, approach: ApproachLimits, patient: PatientEnvelope) -> list[Check]:
    reapproach_s = (2 * patient.max_amplitude_m + drift.clearance_m) / approach.speed_m_per_s
    return [
        (
            drift.hold_s < 2 * reapproach_s,
            ("drift", "force_budget_n"),
            drift.force_budget_n,
            f"a hold budget of {drift.hold_s:.4g} s (force_budget_n / sensor_rate_n_per_s) is less than twice the "
            f"re-approach from the re-zero pose ({reapproach_s:.4g} s at approach.speed_m_per_s): the arm would "
            "spend more time re-zeroing than on the chest",
        )
    ]


def _excitation_within_tracking(calibration: CalibrationLimits, tracking: TrackingLimits) -> list[Check]:
    return [
        (
            calibration.max_speed_m_per_s > tracking.max_speed_m_per_s,
            ("calibration", "max_speed_m_per_s"),
            calibration.max_speed_m_per_s,
            f"{calibration.max_speed_m_per_s:g} m/s exceeds tracking.max_speed_m_per_s "
            f"{tracking.max_speed_m_per_s:g} m/s",
        ),
        (
            calibration.max_accel_m_per_s2 > tracking.max_accel_m_per_s2,
            ("calibration", "max_accel_m_per_s2"),
            calibration.max_accel_m_per_s2,
            f"{calibration.max_accel_m_per_s2:g} m/s² exceeds tracking.max_accel_m_per_s2 "
            f"{tracking.max_accel_m_per_s2:g} m/s²",
        )
    ]


_CROSS_GROUP_CHECKS: tuple[Callable[..., list[Check]], ...] = (
    _retract_outruns_chest,
    _retract_clears_chest,
    _retract_fits_workspace,
    _floor_below_iso,
    _depth_allows_breathing,
    _tracking_follows_chest,
    _retract_dominates_tracking,
    _approach_within_tracking,
    _excitation_within_tracking,
    _contact_below_band,
    _lost_below_contact,
    _rezero_pose_fits_workspace,
    _hold_outlasts_reapproach,
    _geometry_window_holds_breaths,
    _stiffness_envelope_ordered,
)
"""Checks between groups; each one's parameters name the groups it reads."""


def _cross_group_checks(groups: dict[str, BaseModel]) -> list[Check]:
    """Every cross-group check whose groups are all present (valid)."""
    checks: list[Check] = []
    for check in _CROSS_GROUP_CHECKS:
        names = inspect.signature(check).parameters
        if all(name in groups for name in names):
            checks += check(**{name: groups[name] for name in names})
    return checks


class SafetyLimits(_Group):
    """Every limit the supervisor enforces, for one robot."""

    force: ForceLimits
    workspace: Workspace
    indentation: IndentationLimits
    tracking: TrackingLimits
    approach: ApproachLimits
    retract: RetractLimits
    watchdog: WatchdogLimits
    contact: ContactLimits
    sensor_check: SensorCheck
    joint_command: JointCommandLimits
    drift: DriftLimits
    calibration: CalibrationLimits = Field(
        default_factory=lambda: CalibrationLimits(max_speed_m_per_s=0.01, max_accel_m_per_s2=2.0),
        description="The excitation's limits; files written before `auscult calibrate` get its 0.01 m/s and 2 m/s² "
                    "defaults.")
    patient: PatientEnvelope

    @model_validator(mode="wrap")
    @classmethod
    def _consistent(cls, data: Any, handler: ModelWrapValidatorHandler[SafetyLimits]) -> SafetyLimits:
        """Cross-group checks over every group valid on its own, so a bad group hides no other problem."""
        try:
            limits = handler(data)
        except ValidationError as exc:
            failed = _failed(_cross_group_checks(_valid_groups(data)))
            if not failed:
                raise
            # Re-carried as custom errors: the original types' message templates are not reusable as such.
            carried = [
                InitErrorDetails(type=_custom(err["type"], err["msg"]), loc=err["loc"], input=err["input"])
                for err in exc.errors(include_url=False)
            ]
            raise _error(carried + failed) from None
        _raise_failed(_cross_group_checks(dict(limits)))
        return limits


def _valid_groups(data: Any) -> dict[str, BaseModel]:
    """The groups of `data` that validate on their own."""
    groups: dict[str, BaseModel] = {}
    if isinstance(data, dict):
        for name, field in SafetyLimits.model_fields.items():
            try:
                groups[name] = field.annotation.model_validate(data[name])
            except (KeyError, ValidationError):
                continue
    return groups


def _custom(kind: str, message: str) -> PydanticCustomError:
    return PydanticCustomError(kind, "{message}", {"message": message})


def _failed(checks: list[Check]) -> list[InitErrorDetails]:
    return [
        InitErrorDetails(type=_custom("value_error", message), loc=loc, input=value)
        for failed, loc, value, message in checks
        if failed
    ]


def _error(details: list[InitErrorDetails]) -> ValidationError:
    return ValidationError.from_exception_data("SafetyLimits", details)


def _raise_failed(checks: list[Check]) -> None:
    """Raise one validation error carrying each failed check at its own field, so the loader lists them all."""
    failed = _failed(checks)
    if failed:
        raise _error(failed)


def load_safety_limits(path: str | Path) -> SafetyLimits:
    """Load and check a safety-limit file; `ConfigError` lists every problem, one `file: field: message` line each."""
    return load_yaml_model(path, SafetyLimits)


def resolve_safety_limits(name_or_path: str) -> SafetyLimits:
    """A shipped limits file by robot name, or any YAML path (an env config's `safety_limits`)."""
    is_path = "/" in name_or_path or name_or_path.endswith((".yaml", ".yml"))
    return load_safety_limits(name_or_path if is_path else shipped_limits_path(name_or_path))


def require_action_bound(bound_m: float, limits: SafetyLimits, what: str) -> None:
    """A controller whose Δz bound exceeds tracking.max_step_m would trip CONTROLLER_RANGE on its first large step:
    refuse it before anything runs."""
    if bound_m > limits.tracking.max_step_m:
        raise ConfigError(f"{what}: the Δz bound {bound_m} m exceeds the safety limit tracking.max_step_m "
                          f"{limits.tracking.max_step_m} m")


def shipped_limits_path(robot: str = "ur5e") -> Path:
    """The limits shipped for `robot`."""
    path = CONFIG_DIR / f"{robot}.yaml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in CONFIG_DIR.glob("*.yaml")))
        raise ConfigError(f"{robot}: {FILE_FIELD}: no shipped safety limits for this robot; shipped: {known}")
    return path
