"""A carried box (kind 'box', models/box.yaml): a free body held by both grippers from the start, at the pose
``object.offset`` in the plan's walking frame (lomanip.objects.planning.walking_frame), so it walks with the robot.

The planned hand wrenches are the box's weight and its inertial force along its planned acceleration, split over
the hands: each hand feels -m (g + a) / 2 (expected mass), so kappa = 1 + m / M (eq. 3d) while it is carried.
It has no collision geometry: it touches nothing but the grippers.
"""


from dataclasses import dataclass

import numpy as np

from lomanip.config.schema import Section, join, num, require, rows, vector
from lomanip.dynamics import GRAVITY
from lomanip.layouts import HANDS
from lomanip.objects.base import (GRASP_SURFACE_TOLERANCE, ManipulatedObject, ObjectParams, PlantHandles, box_excess,
                                  shown)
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

    def check(self, path: str) -> None:
        check_box(join(path, "grasp_points"), join(path, "com"), self.grasp_points, self.com, self.size)


def check_box(grasp_field: str, com_field: str, grasp_points, com, size) -> None:
    """The grasp points on the surface of a box of ``size`` (within GRASP_SURFACE_TOLERANCE) and the CoM inside it;
    the errors name ``grasp_field`` or ``com_field``."""
    excess = box_excess(grasp_points, np.zeros(3), size)
    for i, e in enumerate(excess):
        require(abs(e) <= GRASP_SURFACE_TOLERANCE, grasp_field,
                f"grasp point {i} {shown(grasp_points[i])} must be on the surface of the "
                f"{shown(size)} m box (within {GRASP_SURFACE_TOLERANCE} m): it is {abs(e):.3f} m "
                f"{'outside' if e > 0 else 'inside'} it")
    require(box_excess([com], np.zeros(3), size)[0] <= 0.0, com_field,
            f"the CoM {shown(com)} must lie inside the {shown(size)} m box")


@register
class Box(ManipulatedObject):
    kind = "box"
    model_schema = BoxModel
    default_model = "box"
    actual_fields = ("mass", "com", "size", "inertia")  # size: the box's, for the inertia and where it is held
    expected_fields = ("mass",)  # the planned wrench: -m (g + a) / 2
    motion_fields = ("offset",)

    def model_params(self) -> ObjectParams:
        m = self.model
        return ObjectParams(m.mass, np.asarray(m.com, float), np.asarray(m.size, float), None, None)

    def check_physics(self) -> None:
        """First the model's grasp points on the actual box and its actual CoM inside."""
        a = self.cfg.actual
        if a.size is not None or a.com is not None:
            size_field = "object.actual.size" if a.size is not None else "object.model"
            check_box(size_field, "object.actual.com" if a.com is not None else size_field, self.model.grasp_points,
                      self.actual.com, self.actual.size)
        super().check_physics()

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
