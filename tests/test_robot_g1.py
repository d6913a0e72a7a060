"""Unitree G1 (from example-robot-data) in the closed loop: tests/robot_acceptance.py."""

import pytest

from robot_acceptance import *  # noqa: F401,F403  (the acceptance tests, run for this robot)
from robot_acceptance import skip_unless_installed

pytestmark = [pytest.mark.slow, skip_unless_installed("g1")]


@pytest.fixture(scope="module")
def robot():
    return "g1"
