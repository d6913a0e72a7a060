"""The robot's limbs and the layouts of the signals that carry their wrenches: defined here once, for every module.

- ``FEET``, ``HANDS``: the limbs, in the order of every port, log channel and array that holds one entry per limb;
- a *hand wrench* vector (ports ``hand_wrenches``, the log's ``est.hand_wrenches``): per hand, left first,
  [position (3), moment about it (3), force (3)], world frame, acting on the robot (what a wrist sensor reads);
- a *spatial force* (every other wrench port): [moment (3), force (3)], Drake's order.

Pure numpy.
"""

from __future__ import annotations

import numpy as np

FEET = ("left", "right")
HANDS = ("left", "right")

HAND_WRENCH_WIDTH = 9  # per hand: position, moment, force


def pack_hand_wrenches(positions: np.ndarray, moments: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """(H, 3) positions, moments, forces -> flat vector of H * HAND_WRENCH_WIDTH."""
    return np.concatenate([positions, moments, forces], axis=1).ravel()


def hand_wrench_triples(values) -> list[tuple]:
    """``unpack_hand_wrenches`` for a list of floats: [(position, moment, force), ...] per hand, each a list of 3."""
    w = HAND_WRENCH_WIDTH
    return [(values[i : i + 3], values[i + 3 : i + 6], values[i + 6 : i + 9]) for i in range(0, len(values), w)]


def unpack_hand_wrenches(vec: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of ``pack_hand_wrenches``: (positions, moments, forces), each (..., H, 3) views of ``vec`` (...,
    H * HAND_WRENCH_WIDTH): one tick's vector, or a log's rows."""
    v = np.asarray(vec)
    v = v.reshape(v.shape[:-1] + (-1, HAND_WRENCH_WIDTH))
    return v[..., 0:3], v[..., 3:6], v[..., 6:9]
