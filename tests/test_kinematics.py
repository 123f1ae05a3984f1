"""DH kinematics: pose, Jacobian and IK agree with each other and with the published home pose."""

from __future__ import annotations

import numpy as np
import pytest

from auscult.kinematics import (
    DHTable,
    dh_forward,
    geometric_jacobian,
    ik_newton_step,
    pose_error,
    rotation_log,
    solve_ik,
)


def _axis_angle(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def test_zero_pose_matches_ur_geometry(dh):
    # All joints at zero: the arm lies along base −x; the flange sits at (a2 + a3, −(d4 + d6), d1 − d5).
    pose = dh_forward(np.zeros(6), dh)
    np.testing.assert_allclose(pose[:3, 3], [-0.8172, -0.2329, 0.0628], atol=1e-12)


def test_batched_forward_equals_single(dh):
    qs = np.random.default_rng(0).uniform(-np.pi, np.pi, (4, 3, 6))
    batched = dh_forward(qs, dh)
    assert batched.shape == (4, 3, 4, 4)
    np.testing.assert_allclose(batched[2, 1], dh_forward(qs[2, 1], dh), atol=1e-15)
    rot = batched[..., :3, :3]
    np.testing.assert_allclose(rot @ np.swapaxes(rot, -1, -2), np.broadcast_to(np.eye(3), rot.shape), atol=1e-12)


def test_jacobian_matches_finite_differences(dh):
    qs = np.random.default_rng(1).uniform(-np.pi, np.pi, (5, 6))
    jac = geometric_jacobian(qs, dh)
    eps = 1e-6
    for j in range(6):
        dq = np.zeros(6)
        dq[j] = eps
        plus, minus = dh_forward(qs + dq, dh), dh_forward(qs - dq, dh)
        lin = (plus[..., :3, 3] - minus[..., :3, 3]) / (2 * eps)
        ang = rotation_log(plus[..., :3, :3] @ np.swapaxes(minus[..., :3, :3], -1, -2)) / (2 * eps)
        np.testing.assert_allclose(jac[:, :3, j], lin, atol=1e-8)
        np.testing.assert_allclose(jac[:, 3:, j], ang, atol=1e-8)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.3, 2.0, np.pi - 1e-5, np.pi])
def test_rotation_log_inverts_axis_angle(angle):
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    vec = rotation_log(_axis_angle(axis, angle))
    if angle == np.pi:  # ±axis·π are the same rotation
        vec = vec * np.sign(vec @ axis)
    np.testing.assert_allclose(vec, axis * angle, atol=1e-9)


def test_home_pose_points_straight_down_elbow_up(robot, dh, home):
    pose = dh_forward(home, dh)
    np.testing.assert_allclose(pose[:3, 2], [0.0, 0.0, -1.0], atol=1e-8)
    x, y, z = pose[:3, 3]
    assert 0.35 <= np.hypot(x, y) <= 0.45 and z == pytest.approx(0.35, abs=0.01)
    tool = robot.tool
    clearance_m = 0.02
    np.testing.assert_allclose(
        robot.auscultation_site_m, [x, y, z - tool.length_m - tool.head_radius_m - clearance_m], atol=1e-6
    )
    # Elbow up: the elbow (DH frame 2 origin, the flange of the arm cut after joint 2) well above the shoulder.
    keep = np.arange(6) < 2
    upper_arm_only = DHTable(d_m=dh.d_m * keep, a_m=dh.a_m * keep, alpha_rad=dh.alpha_rad * keep)
    elbow_z = dh_forward(np.r_[home[:2], np.zeros(4)], upper_arm_only)[2, 3]
    assert elbow_z > dh.d_m[0] + 0.3
    # Far from the wrist (wrist_2 = 0, π), elbow (elbow = 0, π) and all other singularities.
    assert abs(np.sin(home[4])) > 0.9 and abs(np.sin(home[2])) > 0.5
    assert np.linalg.svd(geometric_jacobian(home, dh), compute_uv=False).min() > 0.15


@pytest.mark.parametrize("seed", range(3))
def test_solve_ik_round_trip(dh, home, seed):
    rng = np.random.default_rng(seed)
    q_true = home + rng.uniform(-0.4, 0.4, (8, 6))
    target = dh_forward(q_true, dh)
    q = solve_ik(np.broadcast_to(home, q_true.shape), target[..., :3, 3], target[..., :3, :3], dh, iters=30)
    err = pose_error(q, target[..., :3, 3], target[..., :3, :3], dh)
    assert np.abs(err[:, :3]).max() < 1e-10
    assert np.abs(err[:, 3:]).max() < 1e-10


def test_one_newton_step_tracks_micrometre_setpoint_changes(dh, home):
    # The control cycle calls one step per 2 ms from the previous command: a 1–10 µm move must land to ~1e-9 m.
    rng = np.random.default_rng(3)
    q0 = home + rng.uniform(-0.2, 0.2, (16, 6))
    pose = dh_forward(q0, dh)
    for move_m in (1e-6, 1e-5):
        delta = rng.normal(size=(16, 3))
        target_pos = pose[:, :3, 3] + move_m * delta / np.linalg.norm(delta, axis=1, keepdims=True)
        q1 = ik_newton_step(q0, target_pos, pose[:, :3, :3], dh)
        err = pose_error(q1, target_pos, pose[:, :3, :3], dh)
        assert np.linalg.norm(err[:, :3], axis=1).max() < 1e-9
        assert np.linalg.norm(err[:, 3:], axis=1).max() < 1e-8


def test_newton_step_is_bounded_at_a_singularity(dh):
    q = np.zeros(6)  # wrist singular (wrist_2 = 0) and arm stretched out
    pose = dh_forward(q, dh)
    q1 = ik_newton_step(q, pose[:3, 3] + [0.0, 0.0, 0.01], pose[:3, :3], dh, damping=1e-4)
    assert np.all(np.isfinite(q1)) and np.linalg.norm(q1 - q) < 10.0
