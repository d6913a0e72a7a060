"""The pushed cart (kind 'cart', models/cart.yaml): a box body with a handle bar and four sliding pads.

The cart follows ``object.waypoints`` (a clamped cubic spline); the feet follow ``object.follow_distance`` behind
it; the grippers hold the handle's grasp points from the start. The planned hand wrenches are the *expected*
friction, mu m g along the cart's heading split over the hands, acting on the robot (so pointing backward), ramped
in when the cart starts and out when it stops. The pads slide on the floor regions.
"""


from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Sphere
from pydrake.math import RigidTransform

from lomanip.config.schema import Section, join, num, rows, vector
from lomanip.dynamics import GRAVITY
from lomanip.objects.registry import register
from lomanip.layouts import HANDS
from lomanip.objects.base import GRASP_SURFACE_TOLERANCE, FollowedObject, ObjectParams, PlantHandles, require_inside
from lomanip.objects.floor import ContactSpec, contact_properties, friction_over_time, region_index
from lomanip.objects.planning import ramp_window


@dataclass
class CartModel(Section):
    """models/cart.yaml. Cart frame: origin on the floor at the rear-bottom edge centre, x forward, z up."""

    description: str = ""
    mass: float = num(10.0, 0.0, 1000.0, "kg", lo_open=True)
    com: list[float] = vector([0.0, 0.0, 0.0], -10.0, 10.0, "m")
    box_size: list[float] = vector([0.85, 0.8, 0.65], 0.0, 10.0, "m", lo_open=True)
    box_center: list[float] = vector([0.0, 0.0, 0.0], -10.0, 10.0, "m")
    handle_center: list[float] = vector([0.0, 0.0, 0.0], -10.0, 10.0, "m")
    handle_length: float = num(0.8, 0.0, 10.0, "m", lo_open=True)
    handle_radius: float = num(0.015, 0.0, 0.5, "m", lo_open=True)
    grasp_points: list[list[float]] = rows([], 3, -10.0, 10.0, "m", min_rows=2, max_rows=2)  # left, right
    pad_points: list[list[float]] = rows([], 2, -10.0, 10.0, "m", min_rows=3, max_rows=100)  # x, y on the floor
    pad_radius: float = num(0.01, 0.0, 0.5, "m", lo_open=True)
    pad_friction: float = num(1.0, 0.0, 10.0, lo_open=True)  # the pads' own coefficient
    # N/m, point-contact stiffness of pads and regions (series-combined: half per pad)
    pad_stiffness: float = num(1.0e5, 0.0, 1.0e9, "N/m", lo_open=True)
    pad_relaxation_time: float = num(0.0, 0.0, 10.0, "s")  # SAP dissipation; larger values make the sliding cart hop
    floor_friction: float = num(0.1, 0.0, 2.0, lo_open=True, hi_open=True)  # the effective coefficient it is made for

    def check(self, path: str) -> None:
        """The grasp points on the handle bar (within GRASP_SURFACE_TOLERANCE), the CoM inside the box."""
        bar = [2 * self.handle_radius, self.handle_length, 2 * self.handle_radius]
        require_inside(join(path, "grasp_points"), self.grasp_points, self.handle_center, bar,
                       "must be on the handle bar (handle_center, handle_length, handle_radius)",
                       GRASP_SURFACE_TOLERANCE)
        require_inside(join(path, "com"), [self.com], self.box_center, self.box_size,
                       "must lie inside the cart's box (box_center, box_size)")


@register
class Cart(FollowedObject):
    kind = "cart"
    model_schema = CartModel
    default_model = "cart"
    rests_on_floor = True
    actual_fields = ("mass", "com", "size", "inertia", "friction")  # size: its box's, for the inertia
    expected_fields = ("mass", "friction")  # the planned push: mu m g
    motion_fields = (*FollowedObject.motion_fields, "force_ramp")

    def model_params(self) -> ObjectParams:
        m = self.model
        return ObjectParams(m.mass, np.asarray(m.com, float), np.asarray(m.box_size, float), None, m.floor_friction)

    def check_physics(self) -> None:
        """First the actual CoM inside the actual box."""
        if self.cfg.actual.com is not None or self.cfg.actual.size is not None:
            require_inside("object.actual.com" if self.cfg.actual.com is not None else "object.actual.size",
                           [self.actual.com], self.model.box_center, self.actual.size,
                           "the CoM must lie inside the cart's box (the model's box_center, the size)")
        super().check_physics()

    def floor_points(self) -> np.ndarray:
        return np.asarray(self.model.pad_points, float)

    # ------------------------------------------------------------------ planning
    def grasp_points(self):
        return {h: np.asarray(p, float) for h, p in zip(HANDS, self.model.grasp_points)}

    def planned_hand_wrenches(self, times, pose):
        """-mu m g / 2 per hand along the cart's heading (expected mu and m), ramped with the cart's motion."""
        traj = self.trajectory
        mag = (self.expected.friction * self.expected.mass * GRAVITY / len(HANDS)
               * ramp_window(traj.start, traj.end, self.cfg.force_ramp, times))
        yaw = pose[:, 5]
        f = np.zeros((times.size, 3))
        f[:, 0] = -mag * np.cos(yaw)
        f[:, 1] = -mag * np.sin(yaw)
        return {h: (f, np.zeros_like(f)) for h in HANDS}

    # ------------------------------------------------------------------ the plant
    def floor_contact(self) -> ContactSpec:
        m = self.model
        return ContactSpec(m.pad_friction, m.pad_stiffness, m.pad_relaxation_time)

    def add_to_plant(self, plant) -> PlantHandles:
        instance = plant.AddModelInstance(self.kind)
        body = plant.AddRigidBody(self.kind, instance, self.spatial_inertia(self.actual))
        contact = self.floor_contact()
        props = contact_properties(contact, contact.friction)
        r = self.model.pad_radius
        pads = [plant.RegisterCollisionGeometry(body, RigidTransform([x, y, r]), Sphere(r), f"{self.kind}_pad_{i}",
                                                props)
                for i, (x, y) in enumerate(self.model.pad_points)]
        return PlantHandles(instance, body, pads)

    # ------------------------------------------------------------------ results
    def metrics(self, log, inputs: dict | None = None, min_speed: float = 0.03) -> dict:
        """``regions``: in each floor region, over the samples where all pads are on it and the cart slides faster
        than ``min_speed``, the mean pushing force along the motion (minus the measured hand forces on the robot)
        against the cart's own dynamics mu N + m a, N = m g plus what the hands press down (the sensor chain
        check)."""
        floor = self.scenario.floor
        regions = self.floor_regions()
        pose, t = log.object.pose, log.time
        _, _, hands = log.hand_wrenches()
        vel = log.object.velocity[:, :2]
        speed = np.linalg.norm(vel, axis=1)
        acc = np.gradient(vel, t, axis=0) if t.size > 1 else np.zeros_like(vel)
        direction = vel / np.maximum(speed, 1e-9)[:, None]
        push = -np.sum(hands[:, :, :2], axis=1)  # on the cart, world xy
        which = region_index(pose, np.asarray(self.model.pad_points, float), regions)
        mass = self.actual.mass
        out = {}
        for i, r in enumerate(regions):
            m = (which == i) & (speed > min_speed)
            if not m.any():
                continue
            mu = friction_over_time(t[m], r, floor)
            normal = mass * GRAVITY + np.sum(hands[m, :, 2], axis=1)  # the hands press the cart down (or lift it)
            friction = float(np.mean(mu * normal))
            inertial = float(np.mean(mass * np.sum(acc[m] * direction[m], axis=1)))
            measured = float(np.mean(np.sum(push[m] * direction[m], axis=1)))
            expected = friction + inertial
            out[r.name] = {
                "friction": float(np.mean(mu)),
                "duration": float(np.count_nonzero(m) * (t[1] - t[0])) if t.size > 1 else 0.0,
                "push_mean": measured,
                "normal_force": float(np.mean(normal)),
                "friction_part": friction,
                "inertial_part": inertial,
                "expected_push": expected,
                "push_rel_error": (measured - expected) / expected if expected > 0 else float("nan"),
            }
        return {"regions": out}

