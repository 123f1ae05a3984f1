"""Shared fixtures: the UR5e description and its DH table, loaded once per test session."""

import numpy as np
import pytest

from auscult.kinematics import DHTable
from auscult.robots import load_robot


@pytest.fixture(scope="session")
def robot():
    return load_robot("ur5e")


@pytest.fixture(scope="session")
def dh(robot):
    return DHTable.from_description(robot)


@pytest.fixture(scope="session")
def home(robot):
    return np.array(robot.home_joint_positions_rad)
