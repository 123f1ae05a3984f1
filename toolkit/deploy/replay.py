"""`auscult replay`: the fidelity of the twin on this arm, from a deploy run's MCAP and a robot description.

The joint commands the runtime sent are run again through the simulator's command path as the description
configures it (its `control.command_latency_s`, `servo_model` and `state_latency_s`), and the predicted motion is
compared with the logged one: the flange height of the joint states, RMS and max, and the force that motion implies.

The prediction is `TwinPlant`, the dry run's own twin (one world of the MuJoCo training core, the servoj model of
`auscult.sim.servo_stream` inside), with its contact switched off: the replay predicts the arm from its commands
alone, and the chest comes in afterwards through the force model below, so one prediction serves a dry run and a real
arm alike. It steps ~0.3 ms per 2 ms period (measured: an 8 s run in 1.1 s), and the ServoStream alone is not
equivalent: on a dry run's log its joint targets were 14 µm RMS (72 µm max) off the twin's joints, because the joint
servo and the arm's dynamics that follow it lag too, and 19 µm RMS off the log where the twin was 6 µm. Flange
heights are the deploy side's FK of the joints (`DeployLine.flange`; the twin's own line: FK does not depend on the
safety limits the line is built with).

Timing, on the log's clock (the runtime's system clock, nanoseconds): the plant ticks every control period from the
first logged command, each tick executing the newest command logged by then (the driver holds the last one), its
state at the end of the period; the arm starts at rest at the joint state logged last before the first command. A
joint state received at t is compared with the predicted joints at t − state_latency_s, as the driver reports them
that late. Every joint state from the first command on is compared. What the log cannot tell is the driver's cycle
phase and the transport delays: over five dry runs the logged motion led this prediction by 0-0.75 ms (the constant
shift that fit best), which is most of the residual, mostly in the fast retract (0.15 m/s). Commands that were not
logged (a watchdog's retract after a take-over) are not replayed: the prediction then holds the runtime's last one.

Force (compared with the logged raw force, −Fz of the wrench, in contact only), with k the chest stiffness:
- dry run (the twin's truth topic is logged): the chest is the twin's. Predicted force = true force + k·(true flange
  z − predicted flange z) where the true force is > 0 (and the 100 Hz truth, interpolated, covers the sample), k
  given or fitted to the truth: true force regressed on chest z − flange z over contact, an effective stiffness
  (MuJoCo's soft contact is in series with the skin, and the truth's chest z is the chest base's commanded height;
  3260-3360 N/m fitted where the `paper` patient's skin is 3800). What is left is the sensor model (noise, bandwidth) and the motion error.
- real arm: the chest is reconstructed from the logged flange and the logged force over k (`stiffness_n_per_m`
  required): predicted force = logged force + k·(logged flange z − predicted flange z) where the logged force exceeds
  `REAL_CONTACT_N`. The residual is then k times the flange residual: sensor error, chest motion and the command path
  model all end up in it, and this replay cannot tell them apart.
A predicted force below zero is zero (a chest cannot pull).
"""

from __future__ import annotations

import math
import struct
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from auscult.deploy import cdr, ros_io
from auscult.deploy.joint_check import JointNameMap
from auscult.env_config import EnvConfig
from auscult.errors import ConfigError
from auscult.robots import RobotDescription

REAL_CONTACT_N = 1.0
"""On a real arm the logged force above this marks contact (assumption: a few standard deviations of a wrist sensor's
noise; the force at which the twin counts first contact)."""
MIN_FIT_SAMPLES = 10
"""Contact samples of the truth needed to fit the chest stiffness."""
TRUTH_CHEST_SOURCE, RECONSTRUCTED_CHEST_SOURCE = "twin truth", "reconstructed"


@dataclass(frozen=True)
class RunRecord:
    """The streams of one run's MCAP that the replay reads, times in seconds after the first command."""

    command_t_s: np.ndarray
    command_q_rad: np.ndarray
    joint_t_s: np.ndarray
    joint_q_rad: np.ndarray
    """(n, 6) in the controller's joint order (mapped by name)."""
    wrench_t_s: np.ndarray
    wrench_force_n: np.ndarray
    """The raw pressing force, −Fz."""
    truth_t_s: np.ndarray
    truth: np.ndarray
    """(n, 4) the twin's [sim time s, true contact force N, chest z m, flange z m]; empty on a real arm."""


@dataclass
class ReplaySeries:
    """What the plot draws, times in seconds after the first command."""

    joint_t_s: np.ndarray
    logged_z_m: np.ndarray
    predicted_z_m: np.ndarray
    force_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    logged_force_n: np.ndarray = field(default_factory=lambda: np.zeros(0))
    predicted_force_n: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """NaN out of contact."""


@dataclass(frozen=True)
class ForceFigures:
    """Predicted vs logged raw force over the contact samples."""

    chest_source: str
    stiffness_n_per_m: float
    stiffness_fitted: bool
    samples: int
    rms_n: float
    max_n: float


@dataclass
class ReplayResult:
    """The replay's figures (`figures()`, what --json writes) and its series (for the plot)."""

    robot: str
    command_latency_s: float
    servo_dead_time_s: float
    servo_form: str
    state_latency_s: float
    commands: int
    joint_samples: int
    duration_s: float
    flange_rms_mm: float
    flange_max_mm: float
    force: ForceFigures | None
    """None when no wrench sample falls in contact."""
    predict_wall_s: float
    series: ReplaySeries
    prediction: str = "TwinPlant (the MuJoCo twin, contact off)"

    def figures(self) -> dict:
        figures = {k: v for k, v in vars(self).items() if k not in ("series", "force")}
        return figures | {"force": vars(self.force) if self.force is not None else None}


def replay_run(path: Path, robot: RobotDescription, stiffness_n_per_m: float | None = None) -> ReplayResult:
    """Replay the run logged at `path` through `robot`'s command path (see the module docstring)."""
    if stiffness_n_per_m is not None and not (math.isfinite(stiffness_n_per_m) and stiffness_n_per_m > 0):
        raise ConfigError(f"--stiffness: expected a finite chest stiffness > 0 N/m, got {stiffness_n_per_m}")
    record = read_run(path, robot)
    if not record.truth.size and stiffness_n_per_m is None:
        raise ConfigError(f"{path}: a real arm's run (no twin truth logged): --stiffness N/m is needed to reconstruct "
                          "the chest from the logged force")
    plant = arm_only_twin(robot, _rest_joints(record))
    started = time.perf_counter()
    sim = predict(plant, record)
    wall_s = time.perf_counter() - started
    control = robot.control
    compared = record.joint_t_s >= 0.0
    joint_t_s = record.joint_t_s[compared]
    series = ReplaySeries(joint_t_s, _flange_z(plant.line, record.joint_q_rad[compared]),
                          np.interp(joint_t_s - control.state_latency_s, sim.t_s, _flange_z(plant.line, sim.q_rad)))
    force = _force_figures(record, series, sim, stiffness_n_per_m, control.state_latency_s)
    error_m = series.logged_z_m - series.predicted_z_m
    return ReplayResult(
        robot=robot.name, command_latency_s=control.command_latency_s,
        servo_dead_time_s=control.servo_model.dead_time_s, servo_form=control.servo_model.form,
        state_latency_s=control.state_latency_s, commands=len(record.command_t_s), joint_samples=len(joint_t_s),
        duration_s=float(joint_t_s[-1]), flange_rms_mm=1e3 * float(np.sqrt(np.mean(error_m**2))),
        flange_max_mm=1e3 * float(np.max(np.abs(error_m))), force=force, predict_wall_s=wall_s, series=series)


# -- reading the log ---------------------------------------------------------------------------------------------------
def read_run(path: Path, robot: RobotDescription) -> RunRecord:
    """The commands, joint states, wrench and twin truth of an MCAP; ConfigError for a file that is missing, not an
    MCAP, not indexed (a killed run's: `mcap recover` restores it) or without commands or joint states after them."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    topics = robot.ros2.topics
    names = {"commands": topics.position_commands.name, "joints": topics.joint_states.name,
             "wrench": topics.wrench.name, "truth": ros_io.TRUTH_TOPIC}
    if not path.is_file():
        raise ConfigError(f"{path}: no such file (the MCAP of `auscult deploy --record`)")
    streams: dict[str, list] = {key: [] for key in names}
    key_of = {topic: key for key, topic in names.items()}
    try:
        with path.open("rb") as stream:
            for _schema, channel, message in make_reader(stream).iter_messages(topics=list(names.values())):
                streams[key_of[channel.topic]].append((message.log_time, message.data))
    except (McapError, struct.error, ValueError, EOFError) as exc:
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(f"{path}: not a readable, indexed MCAP ({why}; the log of a run killed before it closed "
                          "it needs `mcap recover` first)") from None
    for key in ("commands", "joints"):
        if not streams[key]:
            raise ConfigError(f"{path}: no messages on {names[key]}; replay needs the commands and the joint states "
                              "of a deploy run's --record log")
    t0_ns = streams["commands"][0][0]
    command_t, command_q = _decode(streams["commands"], t0_ns, _float64_array(topics.position_commands.type), path,
                                   names["commands"])
    if command_q.shape[1:] != (len(robot.joint_names),):
        raise ConfigError(f"{path}: {names['commands']} carries {command_q.shape[1:]} values per command, "
                          f"{robot.name} has {len(robot.joint_names)} joints")
    joint_t, joint_q = _decode(streams["joints"], t0_ns, _joint_decoder(robot), path, names["joints"])
    measured = np.isfinite(joint_q).all(axis=1)  # a state without positions maps to NaN
    joint_t, joint_q = joint_t[measured], joint_q[measured]
    if not np.any(joint_t >= 0.0):
        raise ConfigError(f"{path}: no joint state with positions on {names['joints']} after the first command")
    wrench_t, wrench_n = _decode(streams["wrench"], t0_ns, lambda data: -cdr.wrench_sample(data).wrench[2], path,
                                 names["wrench"])
    truth_t, truth = _decode(streams["truth"], t0_ns, _float64_array("std_msgs/msg/Float64MultiArray"), path,
                             names["truth"])
    if truth.size and truth.shape[1:] != (4,):
        raise ConfigError(f"{path}: {names['truth']} carries {truth.shape[1:]} values per sample, not the twin's 4")
    return RunRecord(command_t, command_q, joint_t, joint_q, wrench_t, wrench_n, truth_t, truth)


def _decode(messages: list, t0_ns: int, decode, path: Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    """(times after t0 [s], decoded values stacked); ConfigError naming the topic if a message does not decode."""
    try:
        values = [decode(data) for _t, data in messages]
    except RuntimeError as exc:  # rclpy's deserializer: RMWError
        raise ConfigError(f"{path}: a message on {topic} does not decode ({type(exc).__name__})") from None
    if len({np.shape(v) for v in values}) > 1:
        raise ConfigError(f"{path}: the messages on {topic} differ in length")
    t_s = np.array([(t - t0_ns) * 1e-9 for t, _data in messages], dtype=float)
    return t_s, np.array(values, dtype=float)


def _float64_array(type_name: str):
    ros_io.require_ros()
    from rclpy.serialization import deserialize_message

    message_class = ros_io.message_type(type_name)
    return lambda data: np.asarray(deserialize_message(data, message_class).data, dtype=float)


def _joint_decoder(robot: RobotDescription):
    decoder, names = cdr.JointStateDecoder(), JointNameMap(robot.joint_names)

    def decode(data: bytes) -> np.ndarray:
        sample = decoder(data)
        return names.to_controller(sample.name, sample.position)

    return decode


# -- the prediction ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Prediction:
    """The twin's arm from the first command to the last joint state: at rest at t = 0, then at the end of each
    control period (the period from t − dt executed the newest command logged by t − dt)."""

    t_s: np.ndarray
    q_rad: np.ndarray
    flange_z_m: np.ndarray
    """The flange as the twin's truth topic reports it (its MuJoCo sensor, read one 0.5 ms physics substep before
    the joints it ends on: v·0.5 ms below their FK, measured): what the dry run's true flange is compared with."""


def predict(plant, record: RunRecord) -> Prediction:
    """Step `plant` through the logged commands: each period's newest one (the driver holds the last)."""
    dt = plant.dt_s
    ticks = math.ceil(record.joint_t_s[-1] / dt) + 1
    newest = np.searchsorted(record.command_t_s, np.arange(ticks) * dt, side="right") - 1
    q_rad = np.empty((ticks + 1, record.command_q_rad.shape[1]))
    flange_z_m = np.empty(ticks + 1)
    q_rad[0] = plant.core.joint_positions_rad[0]
    flange_z_m[0] = plant.line.flange(q_rad[0]).z_m  # at rest the sensor reads the FK (it is written by a step)
    for k, i in enumerate(newest):
        plant.step(record.command_q_rad[i])
        q_rad[k + 1], flange_z_m[k + 1] = plant.core.joint_positions_rad[0], plant.flange_z_m
    return Prediction(np.arange(ticks + 1) * dt, q_rad, flange_z_m)


def arm_only_twin(robot: RobotDescription, q0_rad: np.ndarray):
    """The dry run's twin (`TwinPlant`) with the description's command path, a noiseless sensor and its contact
    switched off, at rest at q0."""
    import mujoco
    from auscult.deploy.twin_driver import TwinPlant

    latency_s, max_s = robot.control.command_latency_s, EnvConfig().max_latency_s
    if latency_s > max_s:
        raise ConfigError(f"{robot.name}: control.command_latency_s {latency_s:g} s is beyond the simulator's "
                          f"{max_s:g} s")
    plant = TwinPlant(robot, randomize="none")
    plant.core.models[0].opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    plant.core.rest_arm_at(np.array([True]), np.asarray(q0_rad, dtype=float)[None])
    return plant


def _rest_joints(record: RunRecord) -> np.ndarray:
    before = np.flatnonzero(record.joint_t_s <= 0.0)
    return record.joint_q_rad[before[-1] if before.size else 0]


def _flange_z(line, q_rad: np.ndarray) -> np.ndarray:
    """Flange height [m] of each row of joint angles, by the deploy side's kinematics (`DeployLine.flange`)."""
    return np.array([line.flange(q).z_m for q in q_rad])


# -- force -------------------------------------------------------------------------------------------------------------
def fit_stiffness(truth: np.ndarray) -> float:
    """Chest stiffness [N/m]: the slope of the true force over chest z − flange z, fitted over contact samples."""
    contact = truth[:, 1] > 0.0
    squeeze_m = truth[contact, 2] - truth[contact, 3]
    if contact.sum() < MIN_FIT_SAMPLES or np.ptp(squeeze_m) <= 0.0:
        raise ConfigError(f"the twin's truth has {int(contact.sum())} contact samples, too few to fit the chest "
                          "stiffness: give --stiffness N/m")
    return float(np.polyfit(squeeze_m, truth[contact, 1], 1)[0])


def _force_figures(record: RunRecord, series: ReplaySeries, sim: Prediction, stiffness_n_per_m: float | None,
                   state_latency_s: float) -> ForceFigures | None:
    """Predicted vs logged force at the wrench samples in contact (the module docstring's model); fills the series'
    force."""
    dry = record.truth.size > 0
    keep = record.wrench_t_s >= 0.0
    if dry:  # the truth is interpolated, never held past its ends
        keep &= (record.wrench_t_s >= record.truth_t_s[0]) & (record.wrench_t_s <= record.truth_t_s[-1])
    t_s, logged_n = record.wrench_t_s[keep], record.wrench_force_n[keep]
    # The chest as it was: the twin's true force and flange, or the logged ones.
    base_n = np.interp(t_s, record.truth_t_s, record.truth[:, 1]) if dry else logged_n
    contact = base_n > (0.0 if dry else REAL_CONTACT_N)
    series.force_t_s, series.logged_force_n = t_s, logged_n
    series.predicted_force_n = np.full(len(t_s), np.nan)
    if not contact.any():
        return None
    if dry:
        shift_m = np.interp(t_s, record.truth_t_s, record.truth[:, 3]) - np.interp(t_s, sim.t_s, sim.flange_z_m)
    else:  # the flange logged at t + state latency is the flange at t, when the wrench was read
        shift_m = np.interp(t_s + state_latency_s, series.joint_t_s, series.logged_z_m - series.predicted_z_m)
    k = stiffness_n_per_m if stiffness_n_per_m is not None else fit_stiffness(record.truth)
    series.predicted_force_n[contact] = np.maximum(base_n + k * shift_m, 0.0)[contact]
    error_n = series.predicted_force_n[contact] - logged_n[contact]
    return ForceFigures(TRUTH_CHEST_SOURCE if dry else RECONSTRUCTED_CHEST_SOURCE, float(k),
                        stiffness_n_per_m is None, int(contact.sum()), float(np.sqrt(np.mean(error_n**2))),
                        float(np.max(np.abs(error_n))))


# -- output ------------------------------------------------------------------------------------------------------------
def format_replay(result: ReplayResult, path: Path) -> str:
    """The printed report: a few lines."""
    r, f = result, result.force
    lines = [(f"replay of {path} through {r.robot}'s command path ({1e3 * r.command_latency_s:.1f} ms latency, "
              f"{1e3 * r.servo_dead_time_s:.1f} ms dead time, {r.servo_form}; joint states "
              f"{1e3 * r.state_latency_s:.1f} ms late), predicted by {r.prediction} in {r.predict_wall_s:.1f} s"),
             (f"flange z: RMS {r.flange_rms_mm:.3f} mm, max {r.flange_max_mm:.3f} mm over {r.joint_samples} joint "
              f"states, {r.duration_s:.2f} s from the first of {r.commands} commands")]
    if f is None:
        lines.append("force: not compared (no wrench sample in contact)")
    else:
        how = "fitted to the truth" if f.stiffness_fitted else "given"
        lines.append(f"force: RMS {f.rms_n:.2f} N, max {f.max_n:.2f} N over {f.samples} contact samples; chest: "
                     f"{f.chest_source}, stiffness {f.stiffness_n_per_m:.0f} N/m ({how})")
        if f.chest_source == RECONSTRUCTED_CHEST_SOURCE:
            lines.append("  the chest is reconstructed from the logged flange and force: sensor error, chest motion and "
                         "the command-path model are one residual here, not told apart")
    return "\n".join(lines)


def write_plot(result: ReplayResult, path: Path) -> None:
    """PNG (matplotlib, Agg): logged vs predicted flange z, their difference, and the force when compared."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    s, force = result.series, result.force
    fig = Figure(figsize=(10, 8 if force else 5.5))
    FigureCanvasAgg(fig)
    axes = fig.subplots(3 if force else 2, 1, sharex=True)
    axes[0].plot(s.joint_t_s, 1e3 * s.logged_z_m, label="logged", lw=1.0)
    axes[0].plot(s.joint_t_s, 1e3 * s.predicted_z_m, label="predicted", lw=1.0, ls="--")
    axes[0].set_ylabel("flange z [mm]")
    axes[0].legend(loc="best")
    axes[0].set_title(f"{result.robot}: flange RMS {result.flange_rms_mm:.3f} mm, max {result.flange_max_mm:.3f} mm")
    axes[1].plot(s.joint_t_s, 1e3 * (s.logged_z_m - s.predicted_z_m), lw=0.8, color="#d62728")
    axes[1].set_ylabel("logged − predicted [mm]")
    if force:
        axes[2].plot(s.force_t_s, s.logged_force_n, label="logged (−Fz)", lw=0.6, alpha=0.7)
        axes[2].plot(s.force_t_s, s.predicted_force_n, label=f"predicted ({force.chest_source} chest)", lw=1.0)
        axes[2].set_ylabel("force [N]")
        axes[2].legend(loc="best")
    axes[-1].set_xlabel("time after the first command [s]")
    fig.tight_layout()
    try:
        fig.savefig(path, format="png", dpi=90)
    except OSError as exc:
        raise ConfigError(f"--plot {path}: cannot write ({exc.strerror or exc})") from None
