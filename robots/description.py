"""Typed robot descriptions loaded from YAML, so names, limits and frames live in files a user can edit.

The ROS 2 runtime, the simulation and the kinematics read joint names, limits, frames and topic names from a
`RobotDescription`, never from constants in code; a typo fails at load time with the file and the field named.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Final, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PositiveFloat, PrivateAttr, ValidationError, model_validator

from auscult.config_io import load_yaml_model, validation_problems
from auscult.errors import ConfigError

_ROBOTS_DIR = Path(__file__).resolve().parent

KNOWN_ROBOTS: Final[dict[str, Path]] = {"ur5e": _ROBOTS_DIR / "ur5e" / "ur5e.yaml"}
"""Robot names `load_robot` accepts, and the description file each stands for."""

_N_JOINTS: Final = 6  # the kinematics (auscult.kinematics.DHTable) is written for 6-joint arms

Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
JointVector = Annotated[list[float], Field(min_length=_N_JOINTS, max_length=_N_JOINTS)]
RosName = Annotated[str, Field(pattern=r"^/[A-Za-z0-9_/]+$")]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class DHParameters(_Strict):
    """Standard DH table: joint i maps frame i−1 to i by Rz(θᵢ)·Tz(dᵢ)·Tx(aᵢ)·Rx(αᵢ)."""

    source: str = Field(description="Where the numbers come from (data sheet, paper).")
    d_m: JointVector = Field(description="Offsets dᵢ along the previous z axis, m.")
    a_m: JointVector = Field(description="Link lengths aᵢ along the new x axis, m.")
    alpha_rad: JointVector = Field(description="Link twists αᵢ about the new x axis, rad.")


class JointDescription(_Strict):
    """One joint's name (as the driver names it) and its limits."""

    name: str = Field(min_length=1, description="Joint name used by the MJCF and the ROS 2 driver.")
    position_limits_rad: tuple[float, float] = Field(description="Lower and upper joint angle, rad.")
    velocity_limit_rad_per_s: PositiveFloat = Field(description="Largest joint speed, rad/s.")
    effort_limit_n_m: PositiveFloat = Field(description="Largest joint torque, N·m.")

    @model_validator(mode="after")
    def _limits_ordered(self) -> JointDescription:
        lower, upper = self.position_limits_rad
        if not lower < upper:
            raise ValueError(f"position_limits_rad must be [lower, upper] with lower < upper, got {[lower, upper]}")
        return self


class FramesDescription(_Strict):
    """TF frame names the driver publishes (docs/reference.md §7)."""

    base_frame: str = Field(description="Robot base frame, in which poses and the workspace are expressed.")
    tool_frame: str = Field(description="Flange frame (DH frame 6, z out of the flange).")
    ft_frame: str = Field(description="Frame of the wrench topic.")


class SpringMountDescription(_Strict):
    """Optional passive spring between the flange and the stethoscope head, in series with the skin."""

    fitted: bool = Field(description="Whether the mount is on the robot.")
    stiffness_n_per_m: PositiveFloat = Field(description="Spring stiffness along the tool axis, N/m.")
    travel_m: PositiveFloat = Field(description="Spring travel before the end stop, m.")
    end_of_travel_switch_m: PositiveFloat | None = Field(
        description="Compression at which the end-of-travel switch closes, m (at most travel_m); null: no switch. "
                    "A closed switch shows the true force is at least stiffness × this, whatever the F/T sensor "
                    "reads (docs/safety.md §8).")
    switch_input_pin: int | None = Field(
        None, ge=0, le=17, description="The controller's digital input the switch is wired to: its pin in the "
                                       "driver's ur_msgs/IOStates digital_in_states (0–7 standard, 8–15 "
                                       "configurable, 16–17 the tool connector's); needed once the mount is fitted.")
    switch_input_at_end_of_travel: bool | None = Field(
        None, description="The input's level once the switch has closed; needed once the mount is fitted. false: a "
                          "normally-closed contact holds the input high until the end of travel, so a broken wire "
                          "also reads as end of travel (fail-safe).")

    @model_validator(mode="after")
    def _switch_within_travel(self) -> SpringMountDescription:
        if self.end_of_travel_switch_m is not None and self.end_of_travel_switch_m > self.travel_m:
            raise ValueError(f"end_of_travel_switch_m ({self.end_of_travel_switch_m} m) is beyond travel_m "
                             f"({self.travel_m} m): the switch could never close")
        wiring = (self.switch_input_pin, self.switch_input_at_end_of_travel)
        if self.fitted and self.end_of_travel_switch_m is not None and None in wiring:
            raise ValueError("a fitted mount's switch is read from the controller's inputs: give switch_input_pin "
                             "and switch_input_at_end_of_travel")
        return self


def mount_workspace_drop_m(hard_limit_n: float, stiffness_n_per_m: float | np.ndarray, travel_m: float) -> np.ndarray:
    """How far a fitted spring mount lowers the safety workspace: its compression at the hard limit, at most its
    travel (for one head height the flange sits that much lower), so pressing up to the hard limit stays inside."""
    return np.minimum(hard_limit_n / np.asarray(stiffness_n_per_m, dtype=float), travel_m)


class ToolDescription(_Strict):
    """The stethoscope tool on the flange; it points along tool0 z."""

    head_radius_m: PositiveFloat = Field(description="Radius of the stethoscope chest piece, m.")
    length_m: PositiveFloat = Field(description="Distance from the flange to the head centre along tool0 z, m.")
    mass_kg: PositiveFloat = Field(description="Tool mass carried by the flange, kg.")
    spring_mount: SpringMountDescription = Field(description="The optional spring mount.")


class RosTopic(_Strict):
    """A topic: its absolute name, its message type and the durability its publisher uses."""

    name: RosName = Field(description="Absolute topic name.")
    type: str = Field(pattern=r"^\w+/msg/\w+$", description="Message type, e.g. sensor_msgs/msg/JointState.")
    durability: Literal["volatile", "transient_local"] = Field(
        default="volatile", description="QoS durability a subscriber must match."
    )


class RosService(_Strict):
    """A service: its absolute name and its type."""

    name: RosName = Field(description="Absolute service name.")
    type: str = Field(pattern=r"^\w+/srv/\w+$", description="Service type, e.g. std_srvs/srv/Trigger.")


class RosControllers(_Strict):
    """Controller names to activate with switch_controller for each command mode."""

    position: str = Field(description="Controller taking joint position commands.")
    velocity: str = Field(description="Controller taking joint velocity commands.")


class RosTopics(_Strict):
    """The driver's topics the runtime uses."""

    joint_states: RosTopic = Field(description="Joint positions/velocities/efforts, in the topic's own joint order.")
    wrench: RosTopic = Field(description="Wrist force/torque in the ft frame.")
    tcp_pose: RosTopic = Field(description="Flange pose in the base frame.")
    position_commands: RosTopic = Field(description="Joint position commands (rad), controller joint order.")
    velocity_commands: RosTopic = Field(description="Joint velocity commands (rad/s), controller joint order.")
    speed_scaling: RosTopic = Field(description="Speed scaling set on the pendant, fraction 0–1.")
    robot_program_running: RosTopic = Field(description="Whether the external-control program runs.")
    io_states: RosTopic | None = Field(None, description="The controller's digital and analog I/O, where the spring "
                                                         "mount's end-of-travel switch is read; needed once the "
                                                         "mount is fitted.")


class RosServices(_Strict):
    """The driver's services the runtime uses."""

    zero_ftsensor: RosService = Field(description="Zeroes the wrist F/T sensor.")
    switch_controller: RosService = Field(description="Activates / deactivates controllers.")
    power_on: RosService = Field(description="Dashboard: power the arm on.")
    brake_release: RosService = Field(description="Dashboard: release the brakes.")
    play: RosService = Field(description="Dashboard: start the loaded program.")
    stop: RosService = Field(description="Dashboard: stop the program.")


class RosInterface(_Strict):
    """Everything the ROS 2 runtime needs to name on the driver's side."""

    controllers: RosControllers = Field(description="Controller names per command mode.")
    topics: RosTopics = Field(description="Topic names and types.")
    services: RosServices = Field(description="Service names and types.")


class ServojSettings(_Strict):
    """URScript servoj parameters the driver uses for joint streaming."""

    gain: float = Field(ge=100.0, le=3000.0, description="Proportional gain, dimensionless (UR allows 100–3000).")
    lookahead_time_s: float = Field(ge=0.03, le=0.2, description="Lookahead smoothing time, s (UR allows 0.03–0.2).")
    receive_timeout_s: PositiveFloat = Field(description="Robot-side timeout for a missing command, s.")


ServoForm = Literal["first_order", "second_order"]


class ServoModelDescription(_Strict):
    """How servoj splits this arm's command latency (the servo-model family of auscult.sim.servo_stream): a pure dead
    time, then a smoothing taking the rest of the latency, first order or a second-order position loop. Stated for
    the servoj settings it was measured (or assumed) with, because lookahead_time and gain move the split."""

    dead_time_s: float = Field(ge=0.0, description="Pure dead time inside control.command_latency_s, s (the "
                                                   "simulation never uses less than one control period).")
    form: ServoForm = Field(description="The smoothing's form: first_order (a lag of time constant latency − dead "
                                        "time) or second_order (a position loop lagging a ramp by as much).")
    damping_ratio: PositiveFloat = Field(description="Damping ratio ζ of the second-order form, dimensionless "
                                                     "(unused by first_order).")
    servoj_gain: float = Field(ge=100.0, le=3000.0, description="The servoj gain this member applies to, "
                                                                "dimensionless.")
    servoj_lookahead_time_s: float = Field(ge=0.03, le=0.2, description="The servoj lookahead_time this member "
                                                                        "applies to, s.")
    source: str = Field(description="Where the member comes from.")


class ControlDescription(_Strict):
    """Timing of the real robot's command path."""

    rate_hz: PositiveFloat = Field(description="Controller cycle rate, Hz.")
    servoj: ServojSettings = Field(description="servoj settings.")
    command_latency_s: float = Field(ge=0.0, description="Nominal delay from a joint command to the motion, s.")
    command_latency_source: str = Field(description="Where the latency figure comes from.")
    state_latency_s: float = Field(0.0, ge=0.0, le=0.05, description=(
        "How late /joint_states reports the joints, s: the driver's state reporting (RTDE read, then the joint "
        "state broadcaster). Only the round trip command → /joint_states is observable, so `auscult calibrate` "
        "subtracts this from it to split off the command latency; the twin reports its joints this late."))
    servo_model: ServoModelDescription = Field(description="How the latency splits into dead time and smoothing.")

    @model_validator(mode="after")
    def _servo_model_fits(self) -> ControlDescription:
        member, servoj = self.servo_model, self.servoj
        if member.dead_time_s > self.command_latency_s:
            raise ValueError(f"servo_model.dead_time_s: {member.dead_time_s:g} s is longer than the command latency "
                             f"({self.command_latency_s:g} s) it is part of")
        if (member.servoj_gain, member.servoj_lookahead_time_s) != (servoj.gain, servoj.lookahead_time_s):
            raise ValueError(f"servo_model applies to servoj gain {member.servoj_gain:g}, lookahead_time "
                             f"{member.servoj_lookahead_time_s:g} s, but servoj sets gain {servoj.gain:g}, "
                             f"lookahead_time {servoj.lookahead_time_s:g} s: state the member for these settings")
        return self

    def servo_randomization(self) -> dict[str, float]:
        """This arm's latency and servo member as the randomisation parameters that pin them."""
        member = self.servo_model
        latency = self.command_latency_s
        return {"command_latency_s": latency,
                "servo_dead_time_fraction": member.dead_time_s / latency if latency > 0 else 1.0,
                "servo_second_order_share": 1.0 if member.form == "second_order" else 0.0,
                "servo_damping_ratio": member.damping_ratio}

    def with_servo_member(self, text: str, option: str) -> ControlDescription:
        """A copy running the member `text` gives over this one, e.g. `dead_time_fraction=0.9,form=second_order,
        damping=0.6` (keys: dead_time_fraction, dead_time_s, form, damping); ConfigError names `option`."""
        keys = {"dead_time_fraction", "dead_time_s", "form", "damping"}
        member = self.servo_model.model_dump()
        problems = []
        for item in filter(None, (part.strip() for part in text.split(","))):
            key, sep, value = (part.strip() for part in item.partition("="))
            if not sep or key not in keys:
                problems.append(f"{option}: {item!r}: expected KEY=VALUE with KEY one of {', '.join(sorted(keys))}")
            elif key == "form":
                member["form"] = value
            else:
                try:
                    number = float(value)
                except ValueError:
                    problems.append(f"{option}: {key}: expected a number, got {value!r}")
                    continue
                if key == "dead_time_fraction" and not 0.0 <= number <= 1.0:
                    problems.append(f"{option}: dead_time_fraction: {number:g} is outside [0, 1] (the dead time's "
                                    "share of the latency)")
                member["dead_time_s" if key.startswith("dead") else "damping_ratio"] = (
                    number * self.command_latency_s if key == "dead_time_fraction" else number)
        if problems:
            raise ConfigError(problems)
        try:
            return type(self).model_validate(self.model_dump() | {"servo_model": member})
        except ValidationError as exc:
            raise ConfigError(validation_problems(exc, option)) from None


class RobotDescription(_Strict):
    """A robot: kinematics, joints in the driver's controller order, home pose, tool, frames and ROS 2 names."""

    name: str = Field(min_length=1, description="Robot name, as given to load_robot.")
    mjcf_file: str = Field(description="MJCF of the arm, relative to the description file's folder.")
    dh: DHParameters = Field(description="Standard DH table.")
    joints: list[JointDescription] = Field(
        min_length=_N_JOINTS, max_length=_N_JOINTS, description="Joints in the ROS driver's controller order."
    )
    home_joint_positions_rad: JointVector = Field(description="Home pose, rad, in the joints' order.")
    auscultation_site_m: Vector3 = Field(
        description="Nominal chest-surface point straight below the home flange, base frame, m."
    )
    frames: FramesDescription = Field(description="TF frame names.")
    tool: ToolDescription = Field(description="The stethoscope tool.")
    ros2: RosInterface = Field(description="ROS 2 driver interface names.")
    control: ControlDescription = Field(description="Command-path timing.")

    _directory: Path = PrivateAttr(default_factory=Path.cwd)

    @model_validator(mode="after")
    def _consistent(self) -> RobotDescription:
        names = self.joint_names
        if len(set(names)) != len(names):
            raise ValueError(f"joints: names must be unique, got {names}")
        outside = [
            f"{j.name}={q!r} not in {list(j.position_limits_rad)}"
            for j, q in zip(self.joints, self.home_joint_positions_rad, strict=True)
            if not j.position_limits_rad[0] <= q <= j.position_limits_rad[1]
        ]
        if outside:
            raise ValueError(f"home_joint_positions_rad outside the joint limits: {'; '.join(outside)}")
        mount = self.tool.spring_mount
        if mount.fitted and mount.end_of_travel_switch_m is not None and self.ros2.topics.io_states is None:
            raise ValueError("tool.spring_mount is fitted with a switch: ros2.topics.io_states must name the "
                             "controller's I/O-state topic it is read from")
        return self

    @property
    def joint_names(self) -> list[str]:
        """Joint names in the driver's controller order."""
        return [j.name for j in self.joints]

    @property
    def mjcf_path(self) -> Path:
        """Absolute path of the MJCF (relative paths resolve against the description file's folder)."""
        return (self._directory / self.mjcf_file).resolve()


def _load_description_file(path: Path) -> RobotDescription:
    robot = load_yaml_model(path, RobotDescription)
    robot._directory = path.resolve().parent
    if not robot.mjcf_path.is_file():
        raise ConfigError(f"{path}: mjcf_file: {robot.mjcf_path} does not exist")
    return robot


def load_robot(name_or_path: str) -> RobotDescription:
    """The description of a known robot (see `KNOWN_ROBOTS`) or of a description YAML file at a path.

    Raises ConfigError with one line per problem: an unknown name lists the known robots; a malformed file names the
    file and the field.
    """
    if name_or_path in KNOWN_ROBOTS:
        return _load_description_file(KNOWN_ROBOTS[name_or_path])
    path = Path(name_or_path).expanduser()
    if path.is_file() or path.suffix in {".yaml", ".yml"} or len(path.parts) > 1:
        return _load_description_file(path)
    raise ConfigError(
        f"unknown robot {name_or_path!r}: known robots are {', '.join(sorted(KNOWN_ROBOTS))}"
        " (or give the path of a robot description YAML file)"
    )
