"""Physics of the assembled scene: skin spring, contact force, F/T sensor convention, tool weight compensation."""

import mujoco
import numpy as np
import pytest

from auscult.kinematics import DHTable, dh_forward, ik_newton_step
from auscult.robots import load_robot
from auscult.sim.scene import build_scene
from auscult.sim.wrench import external_wrench_tool, normal_force_n

STIFFNESS_N_PER_M = 3800.0  # the paper's surface
TARGET_N = 5.0


@pytest.fixture(scope="module")
def pressed_scene():
    """Press the still skin to a steady 5 N with a slow integral force loop on the flange height."""
    robot = load_robot("ur5e")
    model, layout = build_scene(robot)
    model.jnt_stiffness[layout.skin_joint_id] = STIFFNESS_N_PER_M
    data = mujoco.MjData(model)
    dh = DHTable.from_description(robot)
    q = np.asarray(robot.home_joint_positions_rad, dtype=float)
    pose = dh_forward(q, dh)
    rot, xy, z = pose[:3, :3], pose[:2, 3], pose[2, 3]
    data.qpos[layout.arm_qpos_adr] = q
    data.ctrl[layout.pos_actuator_ids] = q
    data.mocap_pos[layout.chest_mocap_id] = layout.chest_base_pos_m
    mujoco.mj_forward(model, data)
    substeps = 4
    tool_mass = model.body_mass[layout.tool_body_ids[0]]
    com = np.array([0.0, 0.0, layout.tool_length_m])
    for _ in range(3000):  # 6 s at 500 Hz
        wrench = external_wrench_tool(data.sensordata[layout.sensor_ft_force], data.sensordata[layout.sensor_ft_torque],
                                      data.sensordata[layout.sensor_flange_quat], tool_mass, com)
        z -= np.clip(1e-5 * (TARGET_N - normal_force_n(wrench)), -2.5e-5, 2.5e-5)  # gentle integral loop, ≤ 12.5 mm/s
        q_next = ik_newton_step(q, np.array([*xy, z]), rot, dh)
        # Interpolated targets with a consistent velocity feed-forward, as a servo stream gives the stiff servo.
        data.ctrl[layout.vel_actuator_ids] = (q_next - q) / 0.002
        for j in range(substeps):
            data.ctrl[layout.pos_actuator_ids] = q + (q_next - q) * (j + 1) / substeps
            mujoco.mj_step(model, data)
        q = q_next
    return model, layout, data, wrench


def test_free_air_wrench_is_zero_after_weight_compensation():
    robot = load_robot("ur5e")
    model, layout = build_scene(robot)
    data = mujoco.MjData(model)
    data.qpos[layout.arm_qpos_adr] = robot.home_joint_positions_rad
    data.ctrl[layout.pos_actuator_ids] = robot.home_joint_positions_rad
    for _ in range(400):
        mujoco.mj_step(model, data)
    raw = data.sensordata[layout.sensor_ft_force]
    assert abs(raw[2]) == pytest.approx(model.body_mass[layout.tool_body_ids[0]] * 9.81, rel=1e-3)  # weight is seen
    wrench = external_wrench_tool(raw, data.sensordata[layout.sensor_ft_torque],
                                  data.sensordata[layout.sensor_flange_quat], model.body_mass[layout.tool_body_ids[0]],
                                  np.array([0.0, 0.0, layout.tool_length_m]))
    np.testing.assert_allclose(wrench, 0.0, atol=1e-3)


def test_steady_press_deforms_skin_by_force_over_stiffness(pressed_scene):
    model, layout, data, _ = pressed_scene
    deformation_m = -data.qpos[layout.skin_qpos_adr]
    spring_force_n = STIFFNESS_N_PER_M * deformation_m
    assert spring_force_n == pytest.approx(TARGET_N, rel=0.02)
    # 5 / 3800 = 1.316 mm, the paper's ≈ 0.13 cm
    assert deformation_m == pytest.approx(TARGET_N / STIFFNESS_N_PER_M, rel=0.10)


def test_ft_sensor_normal_force_matches_skin_spring(pressed_scene):
    model, layout, data, wrench = pressed_scene
    spring_force_n = STIFFNESS_N_PER_M * -data.qpos[layout.skin_qpos_adr]
    assert wrench[2] < 0  # pressing: the skin pushes the tool back along −z_tool
    assert normal_force_n(wrench) == pytest.approx(spring_force_n, rel=0.02)
    assert data.sensordata[layout.sensor_contact_force][0] == pytest.approx(spring_force_n, rel=0.02)
    np.testing.assert_allclose(wrench[:2], 0.0, atol=0.05)  # a flat, untilted skin gives no lateral force


def test_arm_is_far_stiffer_than_the_skin(pressed_scene):
    """The tool barely moves against its command under 5 N: compliance is the patient's, not the arm's."""
    model, layout, data, _ = pressed_scene
    commanded = data.ctrl[layout.pos_actuator_ids]
    assert np.max(np.abs(data.qpos[layout.arm_qpos_adr] - commanded)) < 1e-4


def test_spring_mount_compresses_by_force_over_its_stiffness():
    """With the passive mount fitted, the head rides a 400 N/m series spring that also carries its weight."""
    robot = load_robot("ur5e")
    model, layout = build_scene(robot, spring_mount=True)
    assert layout.mount_joint_id is not None
    data = mujoco.MjData(model)
    mount_k = model.jnt_stiffness[layout.mount_joint_id]
    assert mount_k == robot.tool.spring_mount.stiffness_n_per_m
    home = np.asarray(robot.home_joint_positions_rad, dtype=float)
    data.qpos[layout.arm_qpos_adr] = home
    data.ctrl[layout.pos_actuator_ids] = home
    data.mocap_pos[layout.chest_mocap_id] = layout.chest_base_pos_m + np.array([0.0, 0.0, 0.02 + 5.0 / mount_k])
    for _ in range(8000):  # 4 s: the soft mount settles slowly
        mujoco.mj_step(model, data)
    force_n = data.sensordata[layout.sensor_contact_force][0]
    compression_m = -data.qpos[layout.mount_qpos_adr]
    moving_mass_kg = sum(model.body_subtreemass[b] for b in layout.tool_body_ids[1:])  # the slider carries the head
    assert compression_m == pytest.approx((force_n - moving_mass_kg * 9.81) / mount_k, rel=0.02)
    assert 2.0 < force_n < 8.0


def _true_force_following_the_chest(breathing_amplitude_m: float, arm_amplitude_m: float) -> np.ndarray:
    """True contact force while the flange follows the chest's own motion exactly (plus an optional motion of its
    own), under a slow integral loop to 5 N: ideal regime, 1500 N/m, a 0.5 s breath."""
    from auscult.sim.core import AuscultationCore
    from auscult.env_config import EnvConfig
    from auscult.randomization import load_randomization

    patient = load_randomization("ideal").pinned(stiffness_n_per_m=1500.0, amplitude_m=breathing_amplitude_m,
                                                  period_s=0.5)

    def core():
        c = AuscultationCore(load_robot("ur5e"), [patient], EnvConfig(), num_worlds=1, seed=7)
        c.reset(np.ones(1, dtype=bool))
        return c

    steps, dt = 1500, 0.002
    chest, base = core(), []
    for _ in range(steps):  # the same seed replays the same breathing
        chest.step(np.zeros(1))
        base.append(float(chest.breathing.displacement_m[0]))
    base = np.array([*base, base[-1]])
    arm = arm_amplitude_m * np.sin(2 * np.pi * 2.0 * dt * np.arange(steps + 1))
    c, force, f = core(), [], TARGET_N
    for k in range(steps):
        dz = (base[k + 1] - base[k]) + (arm[k + 1] - arm[k]) - 2e-6 * (TARGET_N - f)
        result = c.step(np.array([dz]))
        assert not result.terminated[0]
        f = float(result.info["contact_force_n"][0])
        force.append(f)
    return np.array(force[500:])


def _rms_above_hz(signal: np.ndarray, cutoff_hz: float, dt_s: float = 0.002) -> float:
    spectrum = np.fft.rfft(signal - signal.mean())
    spectrum[np.fft.rfftfreq(signal.size, dt_s) < cutoff_hz] = 0.0
    return float(np.sqrt(np.mean(np.fft.irfft(spectrum, signal.size) ** 2)))


def test_a_breathing_chest_followed_exactly_gives_a_smooth_contact_force():
    # A mocap-driven chest (teleported each substep, no velocity) rang the contact at ~80 Hz by 0.34 N rms here,
    # while the same motion made by the arm over a still chest gave 0.014 N: the chest's motion must be as real as
    # the arm's.
    breathing = _rms_above_hz(_true_force_following_the_chest(0.001, 0.0), 50.0)
    arm_moving = _rms_above_hz(_true_force_following_the_chest(0.0, 0.001), 50.0)
    assert breathing < 0.05 and arm_moving < 0.05, (breathing, arm_moving)
