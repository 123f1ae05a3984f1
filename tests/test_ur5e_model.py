"""The UR5e MJCF against UR's published data and the DH kinematics, its stiff servo, and its description file."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml

from auscult.errors import ConfigError
from auscult.kinematics import DHTable, dh_forward, geometric_jacobian
from auscult.robots import KNOWN_ROBOTS, load_robot

# UR's published link masses (kg) and centres of mass in DH frame i (m), docs/reference.md §7 — restated here, not read
# from the MJCF, so the test checks the MJCF's conversion into its own body frames.
PUBLISHED_MASS_KG = [3.761, 8.058, 2.846, 1.37, 1.3, 0.365]
PUBLISHED_COM_DH_M = [
    [0, -0.02561, 0.00193], [0.2125, 0, 0.11336], [0.15, 0, 0.0265],
    [0, -0.0018, 0.01634], [0, 0.0018, 0.01634], [0, 0, -0.001159],
]
LINKS = ["shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link"]
DRIVER_JOINT_ORDER = [
    "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint",
]
MAX_DEFLECTION_AT_10N_M = 5e-5  # the arm must be far stiffer than the patient (docs/architecture.md, simulation model)


@pytest.fixture(scope="module")
def model(robot):
    return mujoco.MjModel.from_xml_path(str(robot.mjcf_path))


def _configs(home):
    rng = np.random.default_rng(7)
    fixed = [np.zeros(6), home, np.array([0.5, -2.0, 1.0, -0.3, 1.2, -2.5]), np.array([-3.0, -0.5, -2.5, 2.0, -0.1, 4])]
    return fixed + list(rng.uniform(-np.pi, np.pi, (6, 6)))


def _holding(model, q, qdot=None):
    """Data at q with both servo halves commanded to hold q (zero velocity unless given)."""
    data = mujoco.MjData(model)
    data.qpos[:] = q
    data.ctrl[:6] = q
    data.ctrl[6:] = 0.0 if qdot is None else qdot
    mujoco.mj_forward(model, data)
    return data


# --- the MJCF itself -------------------------------------------------------------------------------------------------


def test_compiles_with_described_names_limits_and_settings(robot, model):
    assert [model.joint(i).name for i in range(model.njnt)] == robot.joint_names == DRIVER_JOINT_ORDER
    for j in robot.joints:
        np.testing.assert_allclose(model.joint(j.name).range, j.position_limits_rad)
        effort = j.effort_limit_n_m
        np.testing.assert_allclose(model.jnt_actfrcrange[model.joint(j.name).id], [-effort, effort])
        pos, vel = model.actuator(f"{j.name}_pos"), model.actuator(f"{j.name}_vel")
        assert pos.trnid[0] == vel.trnid[0] == model.joint(j.name).id
        np.testing.assert_allclose(pos.ctrlrange, j.position_limits_rad)
        np.testing.assert_allclose(vel.ctrlrange, [-j.velocity_limit_rad_per_s, j.velocity_limit_rad_per_s])
    assert model.nu == 12
    assert model.opt.timestep == 0.0005 and model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.81])
    assert model.site("flange_site").bodyid[0] == model.body("flange").id
    assert model.body("flange").parentid[0] == model.body("wrist_3_link").id
    assert model.body("flange").jntnum[0] == 0
    np.testing.assert_array_equal(model.body_gravcomp[[model.body(b).id for b in LINKS]], 1.0)
    assert np.all(model.dof_armature > 0)


def test_masses_and_centres_of_mass_are_the_published_ones(model, dh, home):
    np.testing.assert_allclose([model.body(b).mass[0] for b in LINKS], PUBLISHED_MASS_KG)
    data = mujoco.MjData(model)
    for q in _configs(home)[:4]:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for i, body in enumerate(LINKS):
            # DH frame i+1 is the flange of the arm cut after joint i+1: zero the later links' parameters.
            keep = np.arange(6) <= i
            cut = DHTable(d_m=dh.d_m * keep, a_m=dh.a_m * keep, alpha_rad=dh.alpha_rad * keep)
            frame = dh_forward(np.where(keep, q, 0.0), cut)
            expected = frame[:3, :3] @ PUBLISHED_COM_DH_M[i] + frame[:3, 3]
            np.testing.assert_allclose(data.body(body).xipos, expected, atol=1e-9, err_msg=body)


def test_inertias_are_physical(model):
    for body in LINKS:
        inertia = model.body(body).inertia
        assert np.all(inertia > 0) and np.all(inertia.sum() - 2 * inertia >= 0), body  # triangle inequality


def test_flange_pose_matches_dh_forward(model, dh, home):
    data = mujoco.MjData(model)
    for q in _configs(home):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        pose = dh_forward(q, dh)
        np.testing.assert_allclose(data.body("flange").xpos, pose[:3, 3], atol=1e-9)
        np.testing.assert_allclose(data.site("flange_site").xpos, pose[:3, 3], atol=1e-9)
        np.testing.assert_allclose(data.body("flange").xmat.reshape(3, 3), pose[:3, :3], atol=1e-9)


def test_jacobian_matches_mujoco(model, dh, home):
    data = mujoco.MjData(model)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    for q in _configs(home):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_jacSite(model, data, jacp, jacr, model.site("flange_site").id)
        jac = geometric_jacobian(q, dh)
        np.testing.assert_allclose(jac[:3], jacp, atol=1e-9)
        np.testing.assert_allclose(jac[3:], jacr, atol=1e-9)


# --- the servo -------------------------------------------------------------------------------------------------------


def test_arm_holds_still_under_gravity(model, home):
    data = _holding(model, home)
    start = data.site("flange_site").xpos.copy()
    for _ in range(int(round(1.0 / model.opt.timestep))):
        mujoco.mj_step(model, data)
    assert np.linalg.norm(data.site("flange_site").xpos - start) < 1e-5


@pytest.mark.parametrize("direction", [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1],
                                       [1, 1, 1]])
def test_10n_at_the_flange_barely_deflects_it(model, home, direction):
    data = _holding(model, home)
    start = data.site("flange_site").xpos.copy()
    force = 10.0 * np.asarray(direction, float) / np.linalg.norm(direction)
    data.xfrc_applied[model.body("flange").id, :3] = force
    for _ in range(400):  # 0.2 s: tens of servo time constants
        mujoco.mj_step(model, data)
    assert np.abs(data.qvel).max() < 1e-9  # at steady state
    deflection = data.site("flange_site").xpos - start
    assert np.linalg.norm(deflection) < MAX_DEFLECTION_AT_10N_M
    assert deflection @ force > 0  # it yields along the push: a real spring, not noise


def test_small_joint_step_settles_in_milliseconds_without_ringing(model, home):
    step_rad = 1e-4  # below the effort limit for every joint (kp·step < 28 N·m)
    dt = model.opt.timestep
    for j in range(6):
        data = _holding(model, home)
        data.ctrl[j] += step_rad
        response = np.empty(200)
        for k in range(response.size):  # 100 ms
            mujoco.mj_step(model, data)
            response[k] = (data.qpos[j] - home[j]) / step_rad
        outside = np.flatnonzero(np.abs(response - 1.0) > 0.02)
        settle_s = (outside[-1] + 1) * dt if outside.size else 0.0
        assert settle_s < 0.010, f"joint {j} settles to 2 % in {settle_s * 1e3:.1f} ms"
        assert response.max() < 1.05, f"joint {j} overshoots {100 * (response.max() - 1):.1f} %"
        assert np.abs(response[-100:] - 1.0).max() < 1e-6, f"joint {j} still moving after 50 ms"


def test_large_step_saturates_then_settles(model, home):
    # 20 mrad on every joint: far beyond 150/kp, so the effort limit clamps the servo; it must still converge.
    data = _holding(model, home)
    data.ctrl[:6] = home + 0.02
    peak_n_m = 0.0
    for _ in range(int(round(0.3 / model.opt.timestep))):
        mujoco.mj_step(model, data)
        peak_n_m = max(peak_n_m, np.abs(data.qfrc_actuator[:3]).max())
    assert peak_n_m == pytest.approx(150.0)
    np.testing.assert_allclose(data.qpos, home + 0.02, atol=1e-6)
    assert np.abs(data.qvel).max() < 1e-4


def test_velocity_feed_forward_removes_ramp_lag(model, home):
    speed_rad_per_s = 0.05
    lags = {}
    for feed_forward in (False, True):
        data = _holding(model, home)
        for _ in range(200):  # 100 ms: the start-up transient has died out
            data.ctrl[:6] = home + speed_rad_per_s * data.time
            data.ctrl[6:] = speed_rad_per_s if feed_forward else 0.0
            mujoco.mj_step(model, data)
        lags[feed_forward] = np.abs(home + speed_rad_per_s * data.time - data.qpos).max()
    assert lags[False] > 1e-5  # kv·speed/kp of lag without feed-forward
    assert lags[True] < 0.05 * lags[False]


# --- the description file --------------------------------------------------------------------------------------------


def test_description_loads_in_driver_order(robot):
    assert "ur5e" in KNOWN_ROBOTS
    assert robot.joint_names == DRIVER_JOINT_ORDER
    assert robot.mjcf_path.is_absolute() and robot.mjcf_path.name == "ur5e.xml"
    assert robot.frames.base_frame == "base" and robot.frames.tool_frame == "tool0"
    assert robot.frames.ft_frame == "tool0_controller"
    assert robot.ros2.topics.position_commands.name == "/forward_position_controller/commands"
    assert robot.ros2.topics.robot_program_running.durability == "transient_local"
    assert robot.control.rate_hz == 500.0 and robot.control.command_latency_s == pytest.approx(0.035)
    np.testing.assert_allclose(robot.dh.d_m, [0.1625, 0, 0, 0.1333, 0.0997, 0.0996])


def test_unknown_robot_lists_the_known_ones():
    with pytest.raises(ConfigError) as info:
        load_robot("ur10e")
    assert len(info.value.problems) == 1
    assert "ur10e" in info.value.problems[0] and "ur5e" in info.value.problems[0]


def test_malformed_file_names_file_and_field(tmp_path: Path):
    data = yaml.safe_load(KNOWN_ROBOTS["ur5e"].read_text())
    data["joints"][2]["effort_limit_n_m"] = -1.0
    data["tool"]["mass_kgs"] = 0.2
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as info:
        load_robot(str(path))
    text = "\n".join(info.value.problems)
    assert str(path) in text and "joints.2.effort_limit_n_m" in text and "tool.mass_kgs" in text


def test_home_outside_limits_is_rejected(tmp_path: Path):
    data = yaml.safe_load(KNOWN_ROBOTS["ur5e"].read_text())
    data["home_joint_positions_rad"][2] = 3.5  # elbow beyond ±π
    data["mjcf_file"] = str(KNOWN_ROBOTS["ur5e"].parent / "ur5e.xml")
    path = tmp_path / "bad_home.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="elbow_joint"):
        load_robot(str(path))
