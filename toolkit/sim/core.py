"""The one simulation core behind both the Gymnasium env and the batched rsl-rl env, over N MuJoCo worlds.

Every control step runs the pipeline of docs/architecture.md on all worlds at once:
Δz → safety supervisor (limits, faults, Ruckig jerk-limited setpoint) → IK along the vertical line → servoj delay
line → MuJoCo (mujoco.rollout in chunks on all cores, `auscult.sim.world_stepper`, one model per world) → zeroed
wrench → sensor model → Kalman filter → observation, reward, termination (the supervisor overriding the controller
ends an episode).
Both envs are thin adapters over this class, so they cannot drift apart.

Each world draws its randomisation, patient phase and noise from its own generator seeded by (seed, world index), so
a world's trajectory does not depend on how many other worlds run beside it.

At ~570 lines this is longer than the project's other modules on purpose: `step` reads top to bottom in the data
flow's order, and each stage's maths already lives in its own module (scene, breathing, servo stream, sensor model,
wrench, rewards, the safety layer); what remains is the batch's state and the order the stages run in.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from auscult.sim.breathing import BatchBreathing, BreathingParams
from auscult.compiled import kernel
from auscult.env_config import EnvConfig
from auscult.line_ik import ToolLine
from auscult.observations import ObservationBuilder
from auscult.randomization import RandomizationConfig
from auscult.sim.rewards import compute_rewards
from auscult.robots import RobotDescription
from auscult.robots.description import mount_workspace_drop_m
from auscult.safety.force_filter import BatchForceKalmanFilter, KalmanNoise
from auscult.safety.limits import require_action_bound, resolve_safety_limits
from auscult.safety.state import TRACK
from auscult.safety.supervisor import ControllerCommand, SensorSample, Supervisor
from auscult.sim.scene import build_scene
from auscult.sim.sensor_model import BatchSensorModel, SensorParams
from auscult.sim.servo_stream import ServoStream
from auscult.sim.world_params import apply_world_params
from auscult.sim.world_stepper import PoolStepper, WorldStepper
from auscult.sim.wrench import external_wrench_tool, normal_force_n

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
CONTROL_SPEC = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_MOCAP_POS
MAX_AMPLITUDE_M = RandomizationConfig.specs()["amplitude_m"].le
"""The deepest exhale any randomisation may ask for: the IK table covers it."""
NOISE_BLOCK_STEPS = 512
"""Per-world noise is drawn in blocks of this many steps: one generator call per world per block, not per step."""


@dataclass
class FaultHooks:
    """Realisable faults a harness injects, per world, before a step (all neutral by default).

    drop_sample: the wrench/joint sample of this step is not received. sample_delay_s: the sample arrives this much
    late (its receive time lags the clock). wrench_offset: (N, 6) added to the measured wrench (spikes, bias jumps,
    drift), tool frame. wrench_nan: the measured wrench is NaN. base_offset_m: added to the chest base height (a
    cough, the patient moving away). stiffness_scale: multiplies the sampled skin stiffness.
    """

    drop_sample: np.ndarray
    sample_delay_s: np.ndarray
    wrench_offset: np.ndarray
    wrench_nan: np.ndarray
    base_offset_m: np.ndarray
    stiffness_scale: np.ndarray

    @classmethod
    def neutral(cls, n: int) -> FaultHooks:
        return cls(np.zeros(n, dtype=bool), np.zeros(n), np.zeros((n, 6)), np.zeros(n, dtype=bool), np.zeros(n),
                   np.ones(n))


@dataclass
class StepResult:
    """Everything one control step produces, as (N,)-leading numpy arrays."""

    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    info: dict[str, np.ndarray]


class AuscultationCore:
    """N auscultation worlds stepped together; see the module docstring for the pipeline."""

    def __init__(self, robot: RobotDescription, randomization: RandomizationConfig | Sequence[RandomizationConfig],
                 config: EnvConfig, num_worlds: int, seed: int = 0, num_threads: int | None = None,
                 stepper: type[WorldStepper] | type[PoolStepper] = WorldStepper):
        """randomization: one config for every world, or one per world (evaluation grids pin each world to its own
        scenario); `self.randomization` is then the first world's. stepper: what steps the worlds' physics
        (`auscult.sim.world_stepper`; `auscult bench sim --vs-pool` passes the pool baseline)."""
        self.robot = robot
        if isinstance(randomization, RandomizationConfig):
            self.world_randomizations = [randomization] * num_worlds
        else:
            self.world_randomizations = list(randomization)
            if len(self.world_randomizations) != num_worlds:
                raise ValueError(f"randomization: got {len(self.world_randomizations)} configs for {num_worlds} worlds")
        self.randomization = self.world_randomizations[0]
        self.config = config
        self.limits = resolve_safety_limits(config.safety_limits)
        require_action_bound(config.action_bound_m, self.limits, "action_bound_m")
        self.num_worlds = n = num_worlds
        self.nominal_model, self.layout = build_scene(robot, config.spring_mount)
        self.physics_dt_s = float(self.nominal_model.opt.timestep)
        self.substeps = int(round(config.control_dt_s / self.physics_dt_s))
        if abs(self.substeps * self.physics_dt_s - config.control_dt_s) > 1e-9 or self.substeps < 2:
            raise ValueError(f"control_dt_s={config.control_dt_s} is not a multiple of at least two physics steps "
                             f"of {self.physics_dt_s}")
        self.models = [copy.copy(self.nominal_model) for _ in range(n)]
        threads = num_threads if num_threads is not None else min(n, max(1, len(available_cores())))
        self._stepper = stepper(self.models, self.nominal_model, threads, CONTROL_SPEC)
        self._scratch = mujoco.MjData(self.nominal_model)
        nstate = mujoco.mj_stateSize(self.nominal_model, STATE_SPEC)
        self._state = np.zeros((n, nstate))
        self._out_state = np.zeros((n, self.substeps, nstate))
        self._out_sensor = np.zeros((n, self.substeps, self.nominal_model.nsensordata))
        nq, nv = self.nominal_model.nq, self.nominal_model.nv
        self._qvel_cols = slice(1 + nq, 1 + nq + nv)  # FULLPHYSICS state: time, qpos, qvel, ...
        self._warmstart = np.zeros((n, nv))
        lay = self.layout
        # Forces are averaged over the control period, as a sensor's anti-aliasing filter does: a single substep
        # of contact chatter between the light skin patch and the stiff arm should not read as a 2 ms force sample.
        self._period_averaged_cols = np.concatenate([np.arange(cols.start, cols.stop) for cols in (
            lay.sensor_ft_force, lay.sensor_ft_torque, lay.sensor_contact_force)])
        nu = self.nominal_model.nu
        self._control = np.zeros((n, self.substeps, nu + 3 * self.nominal_model.nmocap))
        self._mocap_cols = slice(nu + 3 * self.layout.chest_mocap_id, nu + 3 * self.layout.chest_mocap_id + 3)

        home = np.asarray(robot.home_joint_positions_rad, dtype=float)
        site = self.layout.chest_base_pos_m
        z_nominal = site[2] + self.layout.head_radius_m + self.layout.tool_length_m
        self._z_touch_nominal_m = z_nominal
        ws = self.limits.workspace
        # Every setpoint the workspace allows, for any breathing amplitude the randomisation accepts, with or
        # without the spring mount's travel.
        mount_travel = robot.tool.spring_mount.travel_m
        self.ik = ToolLine.of(robot, site[:2]).ik(z_nominal - MAX_AMPLITUDE_M - mount_travel + ws.z_min_m,
                                                  z_nominal + ws.z_max_m)
        self._head_com_m = np.array([0.0, 0.0, self.layout.tool_length_m])

        p = config.pipeline
        self._rngs = [np.random.default_rng([seed, i]) for i in range(n)]
        self._noise = np.zeros((n, NOISE_BLOCK_STEPS, 7))
        self._noise_index = np.full(n, NOISE_BLOCK_STEPS)
        self._noise_steps_left = 0  # steps every world can draw before one needs a new block
        self.breathing = BatchBreathing(n)
        self.servo = ServoStream(n, 6, self.substeps, self.physics_dt_s, config.max_latency_s)
        self.sensor = BatchSensorModel(n, config.control_dt_s)
        self.filter = BatchForceKalmanFilter(
            n, config.control_dt_s, KalmanNoise(p.filter_measurement_noise_n, p.filter_force_rate_noise_n_per_s2,
                                                initial_rate_std_n_per_s=50.0))
        self.workspace_reference_z_m = np.full(n, z_nominal)
        """Per world, the flange height the safety workspace is measured from (head on the deepest-exhale chest)."""
        self.mount_drop_m = np.zeros(n)
        """Per world, how much lower a fitted spring mount's compression puts the workspace floor (0 without one)."""
        self.supervisor = Supervisor(n, self.limits, config.control_dt_s, site_z_m=self.workspace_reference_z_m)
        self.time_s = 0.0
        self._sample_time_s = np.zeros(n)
        self.hooks = FaultHooks.neutral(n)
        self._stiffness_applied = np.ones(n)
        self.supervisor_output = None
        self.observations = ObservationBuilder(n, config.history_len, config.history_stride,
                                               command_latency=config.observe_command_latency,
                                               pz_history_len=config.pz_history_len,
                                               pz_history_stride=config.pz_history_stride)

        self.params: dict[str, np.ndarray] = {name: np.zeros(n) for name in RandomizationConfig.model_fields}
        self._tilt_azimuth = np.zeros(n)
        self._offset_xy = np.zeros((n, 2))
        self._tangential_dir = np.zeros((n, 2))
        self.q_cmd = np.tile(home, (n, 1))
        self.z_onset = np.zeros(n)
        self.episode_step = np.zeros(n, dtype=np.int64)
        self.max_episode_steps = int(round(config.episode_length_s / config.control_dt_s))
        self._last_force_n = np.zeros(n)
        self.measured_wrench = np.zeros((n, 6))
        self._zero_wrench = np.zeros((n, 6))
        self._last_state = np.full(n, TRACK, dtype=np.int8)
        """The supervisor's state after the last step (TRACK after a reset, which starts in contact)."""
        """What the last zeroing (a re-zero cycle's) subtracts from the read-out; 0 since the episode's reset."""
        self._clean_wrench = np.zeros((n, 6))
        """The last read-out before the zero's subtraction, without noise: what a zeroing takes."""
        self.filtered_force_n = np.zeros(n)
        self.filtered_rate_n_per_s = np.zeros(n)
        self.contact_force_n = np.zeros(n)
        self.deformation_m = np.zeros(n)
        self.flange_z_m = np.zeros(n)
        self.flange_vz_m_per_s = np.zeros(n)
        self.end_of_travel = np.zeros(n, dtype=bool)
        """Per world, the spring mount's end-of-travel switch is closed (always False without a fitted switch)."""
        switch_m = robot.tool.spring_mount.end_of_travel_switch_m
        self.switch_at_m = switch_m if self.layout.mount_qpos_adr is not None else None
        """Mount compression at which the end-of-travel switch closes [m]; None without a fitted mount and switch."""
        self.reset(np.ones(n, dtype=bool))

    # -- reset -------------------------------------------------------------------------------------------------------
    def reset(self, mask: np.ndarray, seed: int | None = None, world_seeds: Sequence | None = None) -> None:
        """Start new episodes in the masked worlds at the approach's hand-over to tracking.

        seed reseeds world i with (seed, i); world_seeds (one per world, an int or a sequence of ints) reseeds
        world i with world_seeds[i] alone, so the same seed gives the same patient and noise in any world (evaluation
        runs every controller on identical episodes).

        The approach (owned by the supervisor) ends when the contact-detect force is reached; we start from that
        state directly: tool at rest on the skin, skin pressed to the onset force at a random breathing phase.
        """
        mask = np.asarray(mask, dtype=bool)
        rows = np.flatnonzero(mask)
        if rows.size == 0:
            return
        if seed is not None:
            for i in rows:
                self._rngs[i] = np.random.default_rng([seed, i])
        if world_seeds is not None:
            for i in rows:
                self._rngs[i] = np.random.default_rng(world_seeds[i])
        names = list(RandomizationConfig.model_fields)
        for i in rows:
            rng = self._rngs[i]
            sample = self.world_randomizations[i].sample(rng, 1)
            for name in names:
                self.params[name][i] = sample[name][0]
            self._tilt_azimuth[i] = rng.uniform(0, 2 * np.pi)
            angle = rng.uniform(0, 2 * np.pi)
            self._offset_xy[i] = self.params["surface_offset_m"][i] * np.sqrt(rng.random()) * np.array(
                [np.cos(angle), np.sin(angle)])
            angle = rng.uniform(0, 2 * np.pi)
            self._tangential_dir[i] = [np.cos(angle), np.sin(angle)]
            apply_world_params(self.models[i], self.nominal_model, self.layout,
                               {k: v[i] for k, v in self.params.items()}, self._tilt_azimuth[i])
        self._noise_index[rows] = NOISE_BLOCK_STEPS  # the new episode's noise starts from the (re)seeded stream
        self._noise_steps_left = 0
        prm = self.params
        self.breathing.reset(mask, BreathingParams.of_world_params(prm), self._rngs,
            phase=np.array([self._rngs[i].random() if mask[i] else 0.0 for i in range(self.num_worlds)]))
        base_z = self.breathing.displacement_m

        layout = self.layout
        k = prm["stiffness_n_per_m"][rows]
        onset_n = self.limits.approach.contact_detect_n
        skin_q = -onset_n / k
        site = layout.chest_base_pos_m
        chest_xy = site[:2] + self._offset_xy[rows]
        normal = self._surface_normal(rows)
        plane_point = np.column_stack([chest_xy, site[2] + base_z[rows]]) + normal * skin_q[:, None]
        head_xy = np.broadcast_to(site[:2], (rows.size, 2))
        # Head centre one radius off the (tilted) skin plane, straight above the nominal site.
        head_z = plane_point[:, 2] + (layout.head_radius_m - np.sum(normal[:, :2] * (head_xy - plane_point[:, :2]),
                                                                    axis=1)) / normal[:, 2]
        mount_q = np.zeros(rows.size)
        if layout.mount_qpos_adr is not None:
            # The spring carries the contact force less the tool's weight (down to the free stop at 0).
            spring_n = np.maximum(onset_n - self._mount_carried_weight_n(rows), 0.0)
            mount_q = -spring_n / prm["mount_stiffness_n_per_m"][rows]
        flange_pos = np.column_stack([head_xy, head_z + layout.tool_length_m + mount_q])
        q = self.ik(flange_pos[:, 2])

        d = self._scratch
        true_wrench = np.zeros((rows.size, 6))
        for r, i in enumerate(rows):
            mujoco.mj_resetData(self.models[i], d)
            d.qpos[layout.arm_qpos_adr] = q[r]
            d.qpos[layout.skin_qpos_adr] = skin_q[r]
            if layout.mount_qpos_adr is not None:
                d.qpos[layout.mount_qpos_adr] = mount_q[r]
            chest_pos = [*chest_xy[r], site[2] + base_z[i]]
            d.mocap_pos[layout.chest_mocap_id] = chest_pos
            d.qpos[layout.chest_qpos_adr:layout.chest_qpos_adr + 7] = [*chest_pos, 1.0, 0.0, 0.0, 0.0]
            d.ctrl[layout.pos_actuator_ids] = q[r]
            mujoco.mj_forward(self.models[i], d)
            mujoco.mj_getState(self.models[i], d, self._state[i], STATE_SPEC)
            true_wrench[r] = self._zeroed_wrench(d.sensordata[None], np.array([i]))[0]

        self._warmstart[rows] = 0.0
        self.q_cmd[rows] = q
        self.end_of_travel[rows] = self.switch_at_m is not None and -mount_q >= self.switch_at_m
        self.servo.configure(mask, prm["command_latency_s"], prm["command_latency_jitter_s"],
                             prm["servo_dead_time_fraction"], prm["servo_second_order_share"] > 0.5,
                             prm["servo_damping_ratio"])
        self.servo.reset(mask, self.q_cmd)
        self.z_onset[rows] = flange_pos[:, 2]
        self._stiffness_applied[rows] = 1.0
        self.hooks.stiffness_scale[rows] = 1.0

        full_wrench = np.zeros((self.num_worlds, 6))
        full_wrench[rows] = true_wrench
        self._zero_wrench[rows] = 0.0
        self._last_state[rows] = TRACK
        self.sensor.reset(mask, self._sensor_params(), full_wrench)
        self.measured_wrench[rows] = true_wrench
        self.filter.reset(mask, normal_force_n(full_wrench))
        self.filtered_force_n[rows] = normal_force_n(true_wrench)
        self.filtered_rate_n_per_s[rows] = 0.0
        self.contact_force_n[rows] = onset_n
        self._last_force_n[rows] = onset_n
        self.deformation_m[rows] = -skin_q
        self.flange_z_m[rows] = flange_pos[:, 2]
        self.flange_vz_m_per_s[rows] = 0.0
        self.episode_step[rows] = 0
        self.observations.reset(mask, self.filtered_force_n - prm["desired_force_n"])
        self._sample_time_s[rows] = self.time_s
        self.workspace_reference_z_m[rows], self.mount_drop_m[rows] = self._end_exhale_touch_z(rows)
        self.supervisor.reset(mask, site_z_m=self.workspace_reference_z_m, mount_drop_m=self.mount_drop_m)
        self.supervisor.start_tracking(mask, self.time_s, self.z_onset, normal_force_n(full_wrench))

    def _end_exhale_touch_z(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(reference, drop) per world: the flange height at which the head touches the chest at its deepest exhale
        (the height the safety workspace is measured from), and how much lower a fitted spring mount's compression
        at the hard limit puts the workspace floor (0 without a mount)."""
        p = self.params
        # Breath levels are truncated at 3 sigma of their variability (auscult.sim.breathing), so this is a true bound.
        trough_m = (p["amplitude_m"][rows] * (1.0 + 3.0 * p["amplitude_variability"][rows])
                    + p["heartbeat_amplitude_m"][rows])
        drop = np.zeros(rows.size)
        if self.layout.mount_qpos_adr is not None:
            drop = mount_workspace_drop_m(self.limits.force.hard_limit_n, p["mount_stiffness_n_per_m"][rows],
                                          self.robot.tool.spring_mount.travel_m)
        return self._z_touch_nominal_m - trough_m, drop

    @property
    def switch_force_n(self) -> np.ndarray:
        """Per world, the normal contact force at which the end-of-travel switch closes [N] (inf without one). The
        vertical spring carries the tool's weight and the vertical share of the contact force, cos(tilt) of it on a
        tilted chest (friction on the skin shifts this by a few per cent either way)."""
        if self.switch_at_m is None:
            return np.full(self.num_worlds, np.inf)
        axial_n = self.params["mount_stiffness_n_per_m"] * self.switch_at_m + self._mount_carried_weight_n()
        return axial_n / np.cos(np.deg2rad(self.params["surface_tilt_deg"]))

    def _mount_carried_weight_n(self, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """Weight on the mount's spring per world [N]: the slider and the tool below it (masses are randomised)."""
        bodies = list(self.layout.tool_body_ids)  # the head and, with the mount, its slider: all ride the spring
        mass_kg = np.array([self.models[i].body_mass[bodies].sum() for i in np.arange(self.num_worlds)[rows]])
        return mass_kg * -self.nominal_model.opt.gravity[2]

    def _surface_normal(self, rows: np.ndarray) -> np.ndarray:
        tilt = np.deg2rad(self.params["surface_tilt_deg"][rows])
        az = self._tilt_azimuth[rows]
        # Rotating +z by `tilt` about the horizontal axis (cos az, sin az, 0).
        return np.column_stack([np.sin(tilt) * np.sin(az), -np.sin(tilt) * np.cos(az), np.cos(tilt)])

    def _sensor_params(self) -> SensorParams:
        p = self.params
        return SensorParams(force_noise_n=p["ft_force_noise_n"], torque_noise_nm=p["ft_torque_noise_nm"],
                            bias_n=p["ft_bias_n"], drift_n_per_s=p["ft_drift_n_per_s"],
                            bandwidth_hz=p["ft_bandwidth_hz"], latency_s=p["obs_latency_s"])

    def _next_noise(self) -> np.ndarray:
        """This step's (N, 7) draws: 6 standard normals for the sensor, 1 uniform for command jitter."""
        if self._noise_steps_left <= 0:  # some world's block is used up: draw its next one
            for i in np.flatnonzero(self._noise_index >= NOISE_BLOCK_STEPS):
                self._noise[i, :, :6] = self._rngs[i].standard_normal((NOISE_BLOCK_STEPS, 6))
                self._noise[i, :, 6] = self._rngs[i].random(NOISE_BLOCK_STEPS)
                self._noise_index[i] = 0
            self._noise_steps_left = NOISE_BLOCK_STEPS - int(self._noise_index.max())
        self._noise_steps_left -= 1
        row = np.empty((self.num_worlds, self._noise.shape[2]))
        _take_noise(self._noise, self._noise_index, row)
        return row

    def _zeroed_wrench(self, sensordata: np.ndarray, rows: np.ndarray) -> np.ndarray:
        lay = self.layout
        return external_wrench_tool(sensordata[:, lay.sensor_ft_force], sensordata[:, lay.sensor_ft_torque],
                                    sensordata[:, lay.sensor_flange_quat], self.params["tool_mass_kg"][rows],
                                    self._head_com_m)

    # -- step --------------------------------------------------------------------------------------------------------
    def step(self, dz_m: np.ndarray, issued_s: np.ndarray | None = None) -> StepResult:
        """Advance every world by one control step with the controller's Δz (N,) in metres.

        issued_s: when the controller computed each Δz (default: now); a harness passes older times to model a
        frozen controller. The supervisor ticks at this step's clock time with the latest sensor sample.
        """
        cfg = self.config
        dz_m = np.asarray(dz_m, dtype=float).reshape(self.num_worlds)
        now = self.time_s
        sample = SensorSample(received_s=self._sample_time_s, force_raw_n=normal_force_n(self.measured_wrench),
                              force_filtered_n=self.filtered_force_n,
                              torque_n_m=_row_norm(self.measured_wrench[:, 3:]), z_m=self.flange_z_m,
                              end_of_travel=self.end_of_travel)
        command = ControllerCommand(dz_m=dz_m, issued_s=now if issued_s is None else issued_s)
        out = self.supervisor.tick(now, sample, command)
        self.supervisor_output = out
        if out.zero_requested.any():
            self._zero_sensor(out.zero_requested, now)
        # A re-zero cycle's re-approach hands over again: a fresh onset and history, as an episode's start.
        handed = (out.state == TRACK) & (self._last_state != TRACK)
        self._last_state = out.state
        if handed.any():
            self.z_onset = np.where(handed, np.maximum(self.flange_z_m, out.z_m), self.z_onset)
            self.observations.reset(handed, self.filtered_force_n - self.params["desired_force_n"])
        physics_ok = self.advance(self.ik(out.z_m))
        self.episode_step += 1
        desired = self.params["desired_force_n"]
        self.observations.push(self.filtered_force_n - desired, np.where(np.isfinite(dz_m), dz_m, 0.0),
                               self.flange_z_m - self.z_onset)

        rewards = compute_rewards(cfg.reward, self.contact_force_n, self._last_force_n, desired)
        self._last_force_n = self.contact_force_n.copy()
        # A re-zero cycle is planned, not an override: the episode goes on, and its steps earn nothing.
        overridden = ~out.controller_in_charge & ~out.in_cycle
        terminated = overridden | ~physics_ok
        reward = rewards.pop("total") - np.where(terminated, rewards["termination_penalty"], 0.0)
        reward = np.where(out.in_cycle, 0.0, reward)
        truncated = (self.episode_step >= self.max_episode_steps) & ~terminated
        info = {
            "contact_force_n": self.contact_force_n.copy(),
            "deformation_m": self.deformation_m.copy(),
            "desired_force_n": desired.copy(),
            "force_error_n": self.contact_force_n - desired,
            "filtered_force_n": self.filtered_force_n.copy(),
            "supervisor_state": out.state.copy(),
            "faults": out.faults.copy(),
            "overridden": overridden,
            "in_cycle": out.in_cycle.copy(),
            "handed_over": handed,
            "physics_error": ~physics_ok,
            **{f"reward_{k}": v for k, v in rewards.items() if k != "termination_penalty"},
        }
        return StepResult(reward=reward, terminated=terminated, truncated=truncated, info=info)

    def advance(self, q_cmd: np.ndarray) -> np.ndarray:
        """The physics half of `step`: stream the joint command (N, 6) [rad] through the servoj model, step MuJoCo one
        control period and read the sensors (wrench, filter, flange), with no supervisor, IK or reward. Returns the
        (N,) mask of worlds whose physics stayed finite. The twin driver (auscult.deploy.twin_driver) calls this with
        the joint commands streamed to it, so it tracks them exactly as training does."""
        cfg = self.config
        hooks = self.hooks
        now = self.time_s
        self.q_cmd = np.asarray(q_cmd, dtype=float).reshape(self.num_worlds, 6)
        noise = self._next_noise()
        q_des, qdot_des = self.servo.push(self.q_cmd, noise[:, 6])
        lay = self.layout
        self._control[:, :, lay.pos_actuator_ids] = q_des
        self._control[:, :, lay.vel_actuator_ids] = qdot_des
        base_z = self.breathing.advance(cfg.control_dt_s, self.substeps) + hooks.base_offset_m[:, None]
        phase = self.breathing.phase
        tangential = self.params["surface_tangential_amplitude_m"] * np.sin(2 * np.pi * phase)
        site = lay.chest_base_pos_m
        mocap = self._control[:, :, self._mocap_cols]
        mocap[:, :, :2] = (site[:2] + self._offset_xy + self._tangential_dir * tangential[:, None])[:, None, :]
        mocap[:, :, 2] = site[2] + base_z
        self._control[:, :, self._mocap_cols] = mocap
        self._apply_stiffness_scale()

        self._stepper.step(self._state, self._control, self._warmstart, self.substeps, self._out_state,
                           self._out_sensor)
        sens = np.empty((self.num_worlds, self._out_sensor.shape[2]))
        physics_ok = np.empty(self.num_worlds, dtype=bool)
        _read_period(self._out_state, self._out_sensor, self._qvel_cols.start, self._qvel_cols.stop,
                     self._period_averaged_cols, self.physics_dt_s, self._state, self._warmstart, sens, physics_ok)
        self.time_s = now + cfg.control_dt_s

        measured = (self.sensor.step(self._zeroed_wrench(sens, slice(None)), noise[:, :6]) + hooks.wrench_offset
                    - self._zero_wrench)
        self._clean_wrench = self.sensor.clean + hooks.wrench_offset
        measured[hooks.wrench_nan] = np.nan
        received = ~hooks.drop_sample
        self.measured_wrench = np.where(received[:, None], measured, self.measured_wrench)
        self._sample_time_s = np.where(received, self.time_s - hooks.sample_delay_s, self._sample_time_s)
        estimate = self.filter.update(np.where(received, normal_force_n(measured), np.nan))
        self.filtered_force_n, self.filtered_rate_n_per_s = estimate.force_n, estimate.rate_n_per_s
        self.contact_force_n = sens[:, lay.sensor_contact_force][:, 0]
        self.deformation_m = np.maximum(-self._state[:, 1 + lay.skin_qpos_adr], 0.0)  # state[0] is time
        self.flange_z_m = np.where(received, sens[:, lay.sensor_flange_pos][:, 2], self.flange_z_m)
        self.flange_vz_m_per_s = sens[:, lay.sensor_flange_linvel][:, 2]
        if self.switch_at_m is not None:
            # The mount's slide joint runs from 0 (free) to -travel (on the stop): compression is -qpos.
            self.end_of_travel = -self._state[:, 1 + lay.mount_qpos_adr] >= self.switch_at_m
        return physics_ok

    def _zero_sensor(self, mask: np.ndarray, now_s: float) -> None:
        """The supervisor's zeroing request: the read-out from now on is relative to the current one (the arm is
        still, off the chest), taken without noise as an average over many samples would be; the force filter
        restarts at the zeroed reading."""
        self._zero_wrench[mask] = self._clean_wrench[mask]
        self.filter.reset(mask, 0.0)
        self.supervisor.sensor_zeroed(mask, now_s)

    def rest_arm_at(self, mask: np.ndarray, q: np.ndarray) -> None:
        """Put the masked worlds' arm at rest at joint angles q (N, 6) with the skin relaxed and the servo stream
        filled with q: the start of a deployment, away from the chest (call after `reset`, which starts in contact).
        The arm must be clear of the chest; the supervisor is left untouched (the twin does not tick it)."""
        lay, rows = self.layout, np.flatnonzero(np.asarray(mask, dtype=bool))
        q = np.asarray(q, dtype=float).reshape(self.num_worlds, 6)
        d = self._scratch
        for i in rows:
            mujoco.mj_setState(self.models[i], d, self._state[i], STATE_SPEC)
            d.qpos[lay.arm_qpos_adr] = q[i]
            d.qvel[:] = 0.0
            d.qpos[lay.skin_qpos_adr] = 0.0
            if lay.mount_qpos_adr is not None:
                d.qpos[lay.mount_qpos_adr] = 0.0
            d.ctrl[lay.pos_actuator_ids] = q[i]
            d.ctrl[lay.vel_actuator_ids] = 0.0
            mujoco.mj_forward(self.models[i], d)
            mujoco.mj_getState(self.models[i], d, self._state[i], STATE_SPEC)
            self.flange_z_m[i] = d.sensordata[lay.sensor_flange_pos][2]
        self._warmstart[rows] = 0.0
        self.q_cmd[rows] = q[rows]
        self.servo.reset(mask, self.q_cmd)
        zero = np.zeros((self.num_worlds, 6))
        self.sensor.reset(mask, self._sensor_params(), zero)
        self.measured_wrench[rows] = 0.0
        self.filter.reset(mask, 0.0)
        self.contact_force_n[rows] = self.deformation_m[rows] = self.flange_vz_m_per_s[rows] = 0.0
        self.end_of_travel[rows] = False

    def load_world(self, world: int, data: mujoco.MjData) -> None:
        """Put world `world`'s current physics state into `data` (for `models[world]`) with its kinematics computed:
        what a renderer or viewer draws, without touching the stepped state."""
        mujoco.mj_setState(self.models[world], data, self._state[world], STATE_SPEC)
        mujoco.mj_forward(self.models[world], data)

    @property
    def nominal_mount_stiffness_n_per_m(self) -> float | None:
        """The fitted spring mount's nominal stiffness (the robot description's), None without a mount: what a
        controller is told, as on the real arm."""
        return self.robot.tool.spring_mount.stiffness_n_per_m if self.layout.mount_qpos_adr is not None else None

    @property
    def joint_positions_rad(self) -> np.ndarray:
        """(N, 6) measured arm joint angles, in the robot description's joint order."""
        return self._state[:, 1 + self.layout.arm_qpos_adr].copy()  # FULLPHYSICS state: time first

    @property
    def joint_velocities_rad_per_s(self) -> np.ndarray:
        """(N, 6) measured arm joint velocities, in the robot description's joint order."""
        return self._state[:, 1 + self.nominal_model.nq + self.layout.arm_dof_adr].copy()

    @property
    def flange_z_substeps_m(self) -> np.ndarray:
        """(N, substeps) true flange heights over the last step's physics substeps (ground truth for harnesses;
        `flange_z_m` is the measured value, which holds through a sensor dropout)."""
        return self._out_sensor[:, :, self.layout.sensor_flange_pos][:, :, 2].copy()

    def _apply_stiffness_scale(self) -> None:
        """Write changed stiffness scales (fault injection) into the affected worlds' models."""
        changed = np.flatnonzero(self.hooks.stiffness_scale != self._stiffness_applied)
        for i in changed:
            self.models[i].jnt_stiffness[self.layout.skin_joint_id] = (
                self.params["stiffness_n_per_m"][i] * self.hooks.stiffness_scale[i])
            self._stiffness_applied[i] = self.hooks.stiffness_scale[i]

    # -- observations ------------------------------------------------------------------------------------------------
    def actor_observation(self) -> np.ndarray:
        """(N, D) actor observation; the layout is `ObservationBuilder.actor_layout`."""
        return self.observations.actor(
            pz_m=self.flange_z_m - self.z_onset, vz_m_per_s=self.flange_vz_m_per_s, wrench=self.measured_wrench,
            filtered_force_n=self.filtered_force_n, filtered_rate_n_per_s=self.filtered_rate_n_per_s,
            desired_force_n=self.params["desired_force_n"],
            command_latency_s=self.params["command_latency_s"] if self.config.observe_command_latency else None)

    def critic_observation(self) -> np.ndarray:
        """(N, D + 6) privileged critic observation: actor observation plus simulation ground truth."""
        phase = self.breathing.phase
        return np.column_stack([
            self.actor_observation(), self.contact_force_n, self.params["stiffness_n_per_m"] / 1000.0,
            np.sin(2 * np.pi * phase), np.cos(2 * np.pi * phase), self.deformation_m * 1000.0,
            self.params["command_latency_s"] * 1000.0])


def available_cores() -> set[int]:
    """The CPUs this process may run on (its affinity: a container may allow fewer than the machine has)."""
    import os

    try:
        return os.sched_getaffinity(0)
    except AttributeError:
        return set(range(os.cpu_count() or 1))


def _row_norm(x: np.ndarray) -> np.ndarray:
    """np.linalg.norm(x, axis=1), the same arithmetic without its dispatch (~10 µs a step at 64 worlds)."""
    return np.sqrt((x * x).sum(axis=1))


@kernel
def _take_noise(noise, index, out):
    """Each world's next row of its noise block into `out`, advancing its index."""
    for i in range(index.shape[0]):
        out[i] = noise[i, index[i]]
        index[i] += 1


@kernel
def _read_period(out_state, out_sensor, qvel_start, qvel_stop, averaged_cols, physics_dt_s, state, warmstart, sens,
                 physics_ok):
    """The control period's rollout output per world: its final state, the solver's warm start, the sensors (the
    last substep's, with `averaged_cols` averaged over the period) and whether they are all finite."""
    worlds, substeps, _ = out_sensor.shape
    for i in range(worlds):
        state[i] = out_state[i, -1]
        # rollout does not return qacc_warmstart; the last substep's velocity change is a close, deterministic
        # stand-in, and warm-starting the contact solver this way saves ~15 % of the physics time.
        for k in range(qvel_start, qvel_stop):
            warmstart[i, k - qvel_start] = (out_state[i, -1, k] - out_state[i, -2, k]) / physics_dt_s
        sens[i] = out_sensor[i, -1]
        physics_ok[i] = np.all(np.isfinite(sens[i]))
        for c in averaged_cols:
            total = 0.0
            for j in range(substeps):
                total += out_sensor[i, j, c]
            sens[i, c] = total / substeps
