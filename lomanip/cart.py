"""The pushed cart and the floor regions it slides on (our models/cart.yaml), as Drake bodies and geometries.

The cart is a free body (box inertia, CoM from the model) sliding on four sphere pads; the robot's grippers hold its
handle through LinearBushingRollPitchYaw couplings created at the start with the hands on the handle. The floor under
the cart is made of rectangular regions, each a box whose top is the floor plane, with the friction coefficient that
Drake's combination rule turns into the scenario's *effective* cart-floor coefficient. Collision filters keep the
robot's soles on the robot's floor and the cart's pads on the regions.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from lomanip.config.models import CartModel
from lomanip.config.objects import CartConfig
from lomanip.config.loading import load_model
from lomanip.object_plan import region_friction


@functools.lru_cache(maxsize=None)
def load_cart_model(name: str = "cart") -> CartModel:
    """models/<name>.yaml, validated (ConfigError naming the file and the field)."""
    return load_model(CartModel, name)


@dataclass
class CartHandles:
    instance: object
    body: object
    pad_ids: list
    region_ids: dict  # region name -> GeometryId
    bushings: list
    source_id: object


def box_inertia(mass: float, size, com) -> object:
    """Spatial inertia about the body origin of a solid box of ``size`` whose CoM is at ``com``."""
    from pydrake.multibody.tree import RotationalInertia, SpatialInertia

    x, y, z = size
    central = RotationalInertia(mass / 12 * (y * y + z * z), mass / 12 * (x * x + z * z), mass / 12 * (x * x + y * y))
    return SpatialInertia.MakeFromCentralInertia(mass, np.asarray(com, float), central)


def add_cart(plant, model: CartModel, cfg: CartConfig, name: str = "cart") -> CartHandles:
    """The cart body, its pads and the floor regions (before Finalize). Bushings are added by ``add_grasp``."""
    from pydrake.geometry import Box, Sphere
    from pydrake.math import RigidTransform

    instance = plant.AddModelInstance(name)
    inertia = box_inertia(model.mass, model.box_size, model.com)
    body = plant.AddRigidBody(name, instance, inertia)
    pad_props = pad_contact_properties(model, model.pad_friction)
    r = model.pad_radius
    pad_ids = [
        plant.RegisterCollisionGeometry(body, RigidTransform([x, y, r]), Sphere(r), f"{name}_pad_{i}", pad_props)
        for i, (x, y) in enumerate(model.pad_points)
    ]
    region_ids = {}
    for region in cfg.regions:
        props = pad_contact_properties(model, region_friction(region.friction, model.pad_friction))
        X = RigidTransform([region.center[0], region.center[1], -0.05])
        region_ids[region.name] = plant.RegisterCollisionGeometry(
            plant.world_body(), X, Box(region.size[0], region.size[1], 0.1), f"region_{region.name}", props
        )
    return CartHandles(instance, body, pad_ids, region_ids, [], plant.get_source_id())


def pad_contact_properties(model: CartModel, friction: float):
    """Proximity properties of a pad or a floor region: the model's contact stiffness and SAP relaxation time."""
    from pydrake.geometry import AddContactMaterial, ProximityProperties
    from pydrake.multibody.plant import CoulombFriction

    props = ProximityProperties()
    AddContactMaterial(dissipation=None, point_stiffness=model.pad_stiffness, friction=CoulombFriction(friction, friction),
                       properties=props)
    props.AddProperty("material", "relaxation_time", model.pad_relaxation_time)
    return props


def add_grasp(plant, robot, cart: CartHandles, model: CartModel, grasp, grasp_rotations) -> None:
    """A LinearBushingRollPitchYaw between each gripper frame and its grasp point on the handle, the grasp frame
    oriented as the gripper is at the start (so the couplings start unstretched)."""
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.tree import FixedOffsetFrame, LinearBushingRollPitchYaw

    for side, point, R in zip(("left", "right"), model.grasp_points, grasp_rotations):
        frame_c = plant.AddFrame(
            FixedOffsetFrame(f"{side}_grasp", cart.body.body_frame(),
                             RigidTransform(RotationMatrix(np.asarray(R, float)), np.asarray(point, float)))
        )
        bushing = plant.AddForceElement(
            LinearBushingRollPitchYaw(
                robot.gripper_frames[side], frame_c,
                [grasp.torque_stiffness] * 3, [grasp.torque_damping] * 3,
                [grasp.force_stiffness] * 3, [grasp.force_damping] * 3,
            )
        )
        cart.bushings.append(bushing)


def filter_collisions(scene_graph, robot_floor_ids, sole_ids, cart: CartHandles) -> None:
    """Soles touch only the robot's floor, cart pads only the regions."""
    from pydrake.geometry import CollisionFilterDeclaration, GeometrySet

    manager = scene_graph.collision_filter_manager()
    manager.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(list(cart.region_ids.values())),
                                                               GeometrySet(list(sole_ids))))
    manager.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(cart.pad_ids),
                                                               GeometrySet(list(robot_floor_ids))))


def set_region_friction(scene_graph, sg_context, cart: CartHandles, region: str, effective: float,
                        model: CartModel) -> None:
    """Change a region's friction in a running simulation (SceneGraph context role update)."""
    from pydrake.geometry import RoleAssign

    scene_graph.AssignRole(sg_context, cart.source_id, cart.region_ids[region],
                           pad_contact_properties(model, region_friction(effective, model.pad_friction)),
                           RoleAssign.kReplace)
