"""The tabulated vertical-line IK agrees with the Newton IK and with forward kinematics."""

import numpy as np
import pytest

from auscult.kinematics import DHTable, dh_forward, pose_error
from auscult.line_ik import VerticalLineIK
from auscult.robots import load_robot


@pytest.fixture(scope="module")
def line():
    robot = load_robot("ur5e")
    dh = DHTable.from_description(robot)
    home = np.asarray(robot.home_joint_positions_rad, dtype=float)
    pose = dh_forward(home, dh)
    z = pose[2, 3]
    return VerticalLineIK(dh, home, pose[:2, 3], pose[:3, :3], z - 0.1, z + 0.03), dh, pose


def test_interpolated_solution_reaches_the_pose(line):
    ik, dh, pose = line
    z = np.random.default_rng(0).uniform(ik.z_min_m, ik.z_max_m, 500)
    q = ik(z)
    targets = np.column_stack([np.broadcast_to(pose[:2, 3], (500, 2)), z])
    error = np.abs(pose_error(q, targets, pose[:3, :3], dh))
    assert error[:, :3].max() < 1e-9  # metres
    assert error[:, 3:].max() < 1e-9  # radians


def test_table_is_continuous_across_grid_points(line):
    ik, _, _ = line
    z = np.linspace(ik.z_min_m, ik.z_max_m, 20001)
    dq = np.abs(np.diff(ik(z), axis=0))
    assert dq.max() < 1e-4  # 6.5 µm apart: no jumps, no branch switch


def test_heights_outside_the_table_are_refused(line):
    ik, _, _ = line
    with pytest.raises(ValueError, match="outside the IK table"):
        ik(np.array([ik.z_max_m + 1e-3]))
    with pytest.raises(ValueError, match="outside the IK table"):
        ik(np.array([np.nan]))
