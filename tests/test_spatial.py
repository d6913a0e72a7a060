"""lomanip.spatial: the float-arithmetic rotation helpers against Drake's own."""

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis, Quaternion
from pydrake.math import RollPitchYaw, RotationMatrix

from lomanip.spatial import (orientation_error, rotation_exp, rotation_log, rotation_rpy, rpy_from_quaternion,
                             rpy_from_rotation)

RNG = np.random.default_rng(3)
RPYS = [RNG.uniform([-3.0, -1.4, -3.0], [3.0, 1.4, 3.0]) for _ in range(50)]


@pytest.mark.parametrize("rpy", RPYS[:10])
def test_rpy_round_trips_match_drake(rpy):
    R = RollPitchYaw(rpy).ToRotationMatrix()
    np.testing.assert_allclose(rotation_rpy(rpy), R.matrix(), atol=1e-14)
    np.testing.assert_allclose(rpy_from_rotation(R.matrix()), rpy, atol=1e-12)
    q = R.ToQuaternion().wxyz()
    np.testing.assert_allclose(rpy_from_quaternion(q), rpy, atol=1e-12)
    np.testing.assert_allclose(rpy_from_quaternion(3.0 * q), rpy, atol=1e-12)  # normalised


def test_exp_and_log_match_drakes_angle_axis():
    for angle in (0.0, 1e-9, 0.3, 2.0, np.pi - 1e-3):
        axis = RNG.normal(size=3)
        axis /= np.linalg.norm(axis)
        w = angle * axis
        R = RotationMatrix(AngleAxis(angle, axis)).matrix() if angle > 0 else np.eye(3)
        np.testing.assert_allclose(rotation_exp(w), R, atol=1e-14)
        np.testing.assert_allclose(rotation_log(R), w, atol=1e-8)


def test_orientation_error_is_the_log_of_target_times_current_transposed():
    for rpy_t, rpy in zip(RPYS[:20], RPYS[20:40]):
        R = rotation_rpy(rpy)
        expected = rotation_log(rotation_rpy(rpy_t) @ R.T)
        np.testing.assert_allclose(orientation_error(rpy_t, R), expected, atol=1e-12)
        # applying the error's rotation to R gives the target
        np.testing.assert_allclose(rotation_exp(expected) @ R, rotation_rpy(rpy_t), atol=1e-9)


def test_quaternion_of_a_rotation_near_pi_about_z():
    q = Quaternion(RollPitchYaw([0.0, 0.0, np.pi - 1e-6]).ToQuaternion().wxyz())
    assert rpy_from_quaternion(q.wxyz())[2] == pytest.approx(np.pi - 1e-6, abs=1e-12)
