"""A carried box (kind 'box', models/box.yaml): a free body held by both grippers from the start, at the pose
``object.offset`` in the plan's walking frame (lomanip.objects.planning.walking_frame), so it walks with the robot.

The planned hand wrenches are the box's weight and its inertial force along its planned acceleration, split over
the hands: each hand feels -m (g + a) / 2 (expected mass), so kappa = 1 + m / M (eq. 3d) while it is carried.
It has no collision geometry: it touches nothing but the grippers.
"""


from dataclasses import dataclass

import numpy as np

from lomanip.config.schema import Section, num, rows, vector
from lomanip.dynamics import GRAVITY
from lomanip.layouts import HANDS
from lomanip.objects.base import ManipulatedObject, ObjectParams, PlantHandles
from lomanip.objects.planning import compose_poses, planar_to_pose, pose_derivatives
from lomanip.objects.registry import register
from lomanip.spatial import rotation_rpy


@dataclass
class BoxModel(Section):
    """models/box.yaml. Box frame: at the box's centre, x forward (away from the robot), z up."""

    description: str = ""
    mass: float = num(5.0, 0.0, 1000.0, "kg", lo_open=True)
    size: list[float] = vector([0.3, 0.4, 0.3], 0.0, 5.0, "m", lo_open=True)
    com: list[float] = vector([0.0, 0.0, 0.0], -5.0, 5.0, "m")
    grasp_points: list[list[float]] = rows([[0.0, 0.2, 0.0], [0.0, -0.2, 0.0]], 3, -5.0, 5.0, "m", min_rows=2,
                                           max_rows=2)  # left, right


@register
class Box(ManipulatedObject):
    kind = "box"
    model_schema = BoxModel
    default_model = "box"

    def model_params(self) -> ObjectParams:
        m = self.model
        return ObjectParams(m.mass, np.asarray(m.com, float), np.asarray(m.size, float), None, None)

    def planned_pose(self, times, walking_frame):
        offset = np.asarray(self.cfg.offset, float)
        R = None
        if np.any(offset[3:] != 0.0):
            R = rotation_rpy(np.radians(offset[3:]))
        return compose_poses(planar_to_pose(walking_frame), offset[:3], R)

    def grasp_points(self):
        return {h: np.asarray(p, float) for h, p in zip(HANDS, self.model.grasp_points)}

    def planned_hand_wrenches(self, times, pose):
        """-m (g + a) / 2 on each hand, a the planned acceleration of the box's CoM (its origin's: the CoM offset
        changes it only when the box turns)."""
        dt = times[1] - times[0] if times.size > 1 else 1.0
        _, acc = pose_derivatives(pose, dt)
        f = -0.5 * self.expected.mass * (acc + np.array([0.0, 0.0, GRAVITY]))
        return {h: (f, np.zeros_like(f)) for h in HANDS}

    def add_to_plant(self, plant) -> PlantHandles:
        instance = plant.AddModelInstance(self.kind)
        body = plant.AddRigidBody(self.kind, instance, self.spatial_inertia(self.actual))
        return PlantHandles(instance, body, [])
