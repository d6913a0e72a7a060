"""A large bobbin (kind 'bobbin', models/bobbin.yaml), rolled and turned as in the paper's Fig. 11.

Two flanges and a core, standing on the flange rims (point contact of the flange cylinders on the floor regions: no
rolling resistance, a yaw that must slide the rims). The hands hold a light yoke that turns on the bobbin's axle
(a revolute joint: the bearing), so the flanges roll under the hands while the hands push, pull and steer; the wrist
F/T measure what the hands exert on the yoke. The object frame is the yoke's: at the axle's centre, x along the
heading, level; the robot follows it ``object.follow_distance`` behind.

The planned hand wrenches come from the planned motion and the *expected* model:

- the inertial force, (M + I_axle / R^2) along the heading (the flanges' spin) and M across it, and the yaw
  inertia;
- Coulomb friction at the two rim contacts (normal force M g / 2 each, effective coefficient ``expected.friction``),
  opposing each contact's slip: rolling at the centre's speed, a yaw rate Omega slides the rims by -+Omega w / 2
  along the heading, a sideways motion slides both across it. Turning in place needs the yaw torque mu M g w / 2;
- the total, split over the two handles: equal sideways forces, and along the heading the sum plus the couple the
  remaining yaw torque needs. A turn about the point w^2 / (4 d) ahead of the axle (d: the handles' distance behind
  it) balances the rims' sideways friction with the yaw torque of sideways hand forces alone.
"""

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Cylinder
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.tree import RevoluteJoint, RotationalInertia, SpatialInertia

from lomanip.config.schema import Section, join, num, require, rows
from lomanip.dynamics import GRAVITY
from lomanip.layouts import HANDS
from lomanip.metrics import zmp_in_support_ratio
from lomanip.objects.base import FollowedObject, ObjectParams, PlantHandles, params_from_model
from lomanip.objects.floor import ContactSpec, contact_properties
from lomanip.objects.registry import register
from lomanip.spatial import rotation_rpy

SLIP_REGULARIZATION = 1e-3  # m/s: Coulomb friction's sign smoothed below this slip speed in the plan


@dataclass
class BobbinModel(Section):
    """models/bobbin.yaml. Bobbin frame: at the axle's centre, y along the axle."""

    description: str = ""
    mass: float = num(60.0, 0.0, 1000.0, "kg", lo_open=True)
    flange_radius: float = num(0.55, 0.05, 2.0, "m")
    flange_thickness: float = num(0.04, 0.005, 0.5, "m")
    flange_spacing: float = num(0.5, 0.05, 3.0, "m")  # centre to centre
    core_radius: float = num(0.15, 0.01, 2.0, "m")
    flange_mass_fraction: float = num(0.35, 0.0, 0.5, lo_open=True)  # each flange's share of the mass
    contact_friction: float = num(1.0, 0.0, 10.0, lo_open=True)  # the rims' own coefficient
    contact_stiffness: float = num(1.0e5, 0.0, 1.0e9, "N/m", lo_open=True)
    contact_relaxation_time: float = num(0.0, 0.0, 10.0, "s")
    floor_friction: float = num(0.25, 0.0, 2.0, lo_open=True, hi_open=True)  # effective rim-floor coefficient
    yoke_mass: float = num(4.0, 0.1, 100.0, "kg")  # the handle frame on the axle, its CoM on the axle
    # its radius of gyration; the grasp bushings act on it explicitly, so its inertia bounds their stable damping
    yoke_gyration_radius: float = num(0.5, 0.05, 2.0, "m")
    handle_points: list[list[float]] = rows([[-0.6, 0.25, 0.45], [-0.6, -0.25, 0.45]], 3, -5.0, 5.0, "m",
                                            min_rows=2, max_rows=2)  # left, right, in the yoke frame

    def check(self, path: str) -> None:
        """A bobbin that can be built: the core inside its flanges, the flanges apart, the yoke's handles beyond the
        rims (the hands hold the yoke around the flanges, not inside them)."""
        R = self.flange_radius
        require(self.core_radius < R, join(path, "core_radius"), f"must be less than flange_radius {R:g} m (the core "
                "lies inside its flanges)", self.core_radius)
        require(self.flange_thickness < self.flange_spacing, join(path, "flange_thickness"), "must be less than "
                f"flange_spacing {self.flange_spacing:g} m (centre to centre: the flanges would overlap)",
                self.flange_thickness)
        reach = min(float(np.hypot(p[0], p[2])) for p in self.handle_points)
        require(R < reach, join(path, "flange_radius"), f"must be less than the handles' distance {reach:.3f} m from "
                "the axle (handle_points: the yoke holds them beyond the rims)", R)


@register
class Bobbin(FollowedObject):
    """Its geometry (``BobbinParams``) can be set in ``object.params``; ``object.actual`` / ``expected`` set its
    mass and rim-floor friction."""

    kind = "bobbin"
    model_schema = BobbinModel
    default_model = "bobbin"
    params_schema = params_from_model(BobbinModel, "flange_radius", "flange_thickness", "flange_spacing",
                                      "core_radius", "flange_mass_fraction",
                                      doc="The bobbin's geometry in object.params (null: models/bobbin.yaml's).")
    rests_on_floor = True
    actual_fields = ("mass", "friction")  # its inertia follows from the mass and the geometry
    expected_fields = ("mass", "friction")

    def __init__(self, scenario):
        super().__init__(scenario)
        self.height = self.model.flange_radius

    def model_params(self) -> ObjectParams:
        m = self.model
        return ObjectParams(m.mass, np.zeros(3), np.array([2 * m.flange_radius, m.flange_spacing, 2 * m.flange_radius]),
                            None, m.floor_friction)

    def held_inertia(self):
        """The hands hold the yoke (its CoM on the axle)."""
        m = self.model
        return m.yoke_mass, np.zeros(3), m.yoke_mass * m.yoke_gyration_radius**2 * np.eye(3)

    def floor_points(self) -> np.ndarray:
        """The rims' contacts, under the axle at each flange."""
        w = self.model.flange_spacing
        return np.array([[0.0, w / 2], [0.0, -w / 2]])

    # ------------------------------------------------------------------ the model
    def inertia(self, mass: float) -> tuple[float, float]:
        """(I_axle, I_across) of the bobbin about its centre: two flange discs and a solid core."""
        m = self.model
        mf = m.flange_mass_fraction * mass
        mc = mass - 2 * mf
        R, t, w, rc = m.flange_radius, m.flange_thickness, m.flange_spacing, m.core_radius
        axle = 2 * (0.5 * mf * R**2) + 0.5 * mc * rc**2
        across = 2 * (mf * (3 * R**2 + t**2) / 12 + mf * (w / 2) ** 2) + mc * (3 * rc**2 + w**2) / 12
        return axle, across

    def rolling_acceleration(self, force: float) -> float:
        """The acceleration a horizontal force at the axle gives the bobbin and its yoke (actual model; the rims'
        point contact has no rolling resistance)."""
        axle, _ = self.inertia(self.actual.mass)
        return force / (self.actual.mass + self.model.yoke_mass + axle / self.model.flange_radius**2)

    def turning_torque(self) -> float:
        """The yaw torque that slides the rims to turn the bobbin in place: mu M g w / 2 (actual model, M with the
        yoke)."""
        mass = self.actual.mass + self.model.yoke_mass
        return self.actual.friction * mass * GRAVITY * self.model.flange_spacing / 2

    # ------------------------------------------------------------------ planning
    def grasp_points(self):
        return {h: np.asarray(p, float) for h, p in zip(HANDS, self.model.handle_points)}

    def planned_hand_wrenches(self, times, pose):
        """The force each hand exerts on the yoke for the planned motion (module docstring), as the wrench the yoke
        exerts on the robot, in world."""
        m, mass, mu = self.model, self.expected.mass + self.model.yoke_mass, self.expected.friction
        axle, across = self.inertia(self.expected.mass)
        v, a = self.trajectory.velocity(times), self.trajectory.acceleration(times)
        yaw = pose[:, 5]
        c, s = np.cos(yaw), np.sin(yaw)
        # along (f) and across (l) the heading
        v_l = -s * v[:, 0] + c * v[:, 1]
        a_f = c * a[:, 0] + s * a[:, 1]
        a_l = -s * a[:, 0] + c * a[:, 1]
        omega, alpha = v[:, 2], a[:, 2]
        # inertial force and torque
        force_f = (mass + axle / m.flange_radius**2) * a_f
        force_l = mass * a_l
        torque = across * alpha
        # rim friction: each contact at y = +-w/2 slides by (-Omega y, v_l); the hands supply its opposite
        normal = 0.5 * mass * GRAVITY
        for y in (0.5 * m.flange_spacing, -0.5 * m.flange_spacing):
            slip_f, slip_l = -omega * y, v_l
            speed = np.sqrt(slip_f**2 + slip_l**2 + SLIP_REGULARIZATION**2)
            fric_f, fric_l = -mu * normal * slip_f / speed, -mu * normal * slip_l / speed
            force_f -= fric_f
            force_l -= fric_l
            torque -= -y * fric_f  # z-moment of a force (fric_f, fric_l) at (0, y): -y fric_f
        # split over the handles at (x_h, +-h): equal across; along, the sum and the couple for the rest of the torque
        (xl, hl, _), (xr, hr, _) = self.model.handle_points
        h = 0.5 * (hl - hr)
        d = -0.5 * (xl + xr)
        couple = (torque + d * force_l) / (2 * h)  # fx_R - fx_L = 2 couple
        fx = {"left": 0.5 * force_f - couple, "right": 0.5 * force_f + couple}
        out = {}
        for hand in HANDS:
            f = np.zeros((times.size, 3))  # on the robot: minus what the hand exerts, rotated to world
            f[:, 0] = -(c * fx[hand] - s * 0.5 * force_l)
            f[:, 1] = -(s * fx[hand] + c * 0.5 * force_l)
            out[hand] = (f, np.zeros_like(f))
        return out

    # ------------------------------------------------------------------ the plant
    def floor_contact(self) -> ContactSpec:
        m = self.model
        return ContactSpec(m.contact_friction, m.contact_stiffness, m.contact_relaxation_time)

    def add_to_plant(self, plant) -> PlantHandles:
        """The yoke (the floating body the hands hold and whose pose is logged) and the bobbin on its axle."""
        m = self.model
        instance = plant.AddModelInstance(self.kind)
        yoke = plant.AddRigidBody(f"{self.kind}_yoke", instance, SpatialInertia.MakeFromCentralInertia(
            m.yoke_mass, np.zeros(3), RotationalInertia(*([m.yoke_mass * m.yoke_gyration_radius**2] * 3))))
        axle, across = self.inertia(self.actual.mass)
        body = plant.AddRigidBody(self.kind, instance, SpatialInertia.MakeFromCentralInertia(
            self.actual.mass, np.zeros(3), RotationalInertia(across, axle, across)))
        plant.AddJoint(RevoluteJoint("axle", yoke.body_frame(), body.body_frame(), [0.0, 1.0, 0.0]))
        contact = self.floor_contact()
        props = contact_properties(contact, contact.friction)
        to_y = RotationMatrix.MakeXRotation(np.pi / 2)  # a cylinder's axis is z: turn it to the axle
        flanges = [plant.RegisterCollisionGeometry(body, RigidTransform(to_y, [0.0, side * m.flange_spacing / 2, 0.0]),
                                                   Cylinder(m.flange_radius, m.flange_thickness),
                                                   f"{self.kind}_flange_{i}", props)
                   for i, side in enumerate((1.0, -1.0))]
        return PlantHandles(instance, yoke, flanges)

    # ------------------------------------------------------------------ results
    metric_names = ("rim_slip_straight_m", "turn_lateral_force_ratio", "turn_lateral_force_planned_n",
                    "turn_lateral_force_measured_n", "turn_zmp_in_support_ratio")

    def metrics(self, log, inputs: dict | None = None) -> dict:
        """``rim_slip_straight_m``: how far the rims slid over the floor while the plan rolls straight (the axle's
        travel minus the rolled arc, at the rolling radius the logged axle height gives); over the planned turn
        (|yaw rate| above 1 deg/s) ``turn_lateral_force_ratio`` (the mean measured sideways hand force, across the
        planned heading, over the mean planned one) and ``turn_zmp_in_support_ratio``."""
        t = log.time
        pose, vel = log.object.pose, log.object.velocity
        plan = log.ref.object_pose
        spin = log.object.joint_velocities[:, 0]
        yoke_rate = np.array([rotation_rpy(r).T @ w for r, w in zip(pose[:, 3:6], vel[:, 3:6])])[:, 1]
        heading = np.stack([np.cos(plan[:, 5]), np.sin(plan[:, 5])], axis=1)
        forward = np.sum(vel[:, :2] * heading, axis=1)
        planned = self.trajectory.velocity(t)
        v_plan, rate_plan = planned[:, :2], planned[:, 2]
        straight = (np.abs(rate_plan) < np.radians(0.1)) & (np.linalg.norm(v_plan, axis=1) > 0.01)
        dt = t[1] - t[0] if t.size > 1 else 0.0
        slip = np.sum((forward - (spin + yoke_rate) * pose[:, 2])[straight]) * dt
        out = {"rim_slip_straight_m": float(abs(slip))}
        turn = np.abs(rate_plan) > np.radians(1.0)
        if turn.any():
            across = np.stack([-heading[:, 1], heading[:, 0]], axis=1)
            hands = log.hand_wrenches()[2][:, :, :2].sum(axis=1)
            planned = log.planned_hand_wrenches()[1][:, :, :2].sum(axis=1)
            measured_l = np.sum(hands * across, axis=1)[turn]
            planned_l = np.sum(planned * across, axis=1)[turn]
            out["turn_lateral_force_ratio"] = float(np.mean(measured_l) / np.mean(planned_l))
            out["turn_lateral_force_planned_n"] = float(np.mean(planned_l) / 2)  # per hand
            out["turn_lateral_force_measured_n"] = float(np.mean(measured_l) / 2)
            if inputs is not None:
                out["turn_zmp_in_support_ratio"] = zmp_in_support_ratio(log, inputs["sole_points"], turn)
        return out
