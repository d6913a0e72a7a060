"""The world of a closed loop: the discrete MultibodyPlant with the robot, its floor, the manipulated object with
its grasp, and the floor regions the object touches. Shared by the closed loop and the plant-only benchmark."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import FixedOffsetFrame, LinearBushingRollPitchYaw
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource

from lomanip.config.scenario import ScenarioConfig
from lomanip.diagram.setup import ScenarioSetup, scenario_setup
from lomanip.objects.floor import (add_regions, add_terrain_piece, check_regions, contact_properties, region_friction,
                                   region_index, set_region_friction)
from lomanip.layouts import HANDS
from lomanip.robot.plant import add_floor, add_robot, floor_properties


@dataclass
class World:
    plant: object
    scene_graph: object
    robot: object  # lomanip.robot.Robot in the simulation plant
    object: object = None  # lomanip.objects.PlantHandles of the manipulated object
    bushings: list = field(default_factory=list)
    regions: dict = field(default_factory=dict)  # floor region name -> GeometryId
    events: list = field(default_factory=list)  # (time, fn(root_context)) to run during the simulation


def add_world(builder: DiagramBuilder, setup: ScenarioSetup) -> World:
    """Plant, floor, robot (at its initial configuration) and object; Finalize()d."""
    cfg = setup.cfg
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(
            time_step=cfg.sim.time_step,
            discrete_contact_approximation=cfg.sim.discrete_contact_approximation,
            contact_model="point" if cfg.sim.contact == "point" else "hydroelastic_with_fallback",
        ),
        builder,
    )
    robot = add_robot(plant, setup.model, contact=cfg.sim.contact, friction=cfg.sim.foot_friction,
                     stiffness=cfg.sim.foot_contact_stiffness, dissipation=cfg.sim.foot_contact_dissipation)
    hydroelastic = cfg.sim.contact == "hydroelastic"
    robot_floor = [add_floor(plant, cfg.sim.floor_friction, hydroelastic=hydroelastic)]
    robot_floor += [add_terrain_piece(plant, piece, f"terrain_{piece.name}",
                                      floor_properties(cfg.sim.floor_friction, hydroelastic))
                    for piece in cfg.floor.terrain]
    world = World(plant, scene_graph, robot)
    obj = setup.object
    contact, object_floor = None, []
    if obj is not None:
        world.object = obj.add_to_plant(plant)
        world.bushings = add_grasp(plant, robot, world.object.body, obj, setup.grasp_rotations, cfg.object.grasp)
        if obj.rests_on_floor:
            contact = obj.floor_contact()
            regions = obj.floor_regions()
            check_regions(regions, cfg.floor, contact,
                          "object.actual.friction" if cfg.object.actual.friction is not None else "floor.regions")
            world.regions = add_regions(plant, regions, contact)
            # the terrain again for the object, with the friction of the region under each piece's centre
            for piece in cfg.floor.terrain:
                at = region_index(np.array([[piece.center[0], piece.center[1], 0.0, 0.0, 0.0, 0.0]]),
                                  np.zeros((1, 2)), regions)[0]
                mu = regions[at].friction if at >= 0 else obj.actual.friction
                object_floor.append(add_terrain_piece(plant, piece, f"terrain_{piece.name}_object",
                                                      contact_properties(contact, region_friction(mu, contact.friction))))
    plant.Finalize()
    plant.SetDefaultPositions(robot.instance, setup.q0)
    if obj is not None:
        pose0 = setup.object_pose0
        plant.SetDefaultFloatingBaseBodyPose(world.object.body, RigidTransform(RollPitchYaw(pose0[3:]), pose0[:3]))
        filter_collisions(scene_graph, robot_floor, robot.sole_geometry_ids, world.object.floor_contacts,
                          list(world.regions.values()) + object_floor)
    if world.regions:
        source = plant.get_source_id()
        for change in sorted(cfg.floor.friction_changes, key=lambda c: c.time):
            def event(root, change=change):
                sg_context = scene_graph.GetMyMutableContextFromRoot(root)
                set_region_friction(scene_graph, sg_context, source, world.regions[change.region], change.friction,
                                    contact)

            world.events.append((change.time, event))
    return world


def add_grasp(plant, robot, body, obj, rotations: dict, grasp) -> list:
    """A LinearBushingRollPitchYaw between each holding gripper and its grasp point on ``body``, the grasp frame
    oriented as the gripper is at the start (so the couplings start unstretched)."""
    out = []
    points = obj.grasp_points()
    for side in HANDS:
        if side not in obj.held_hands:
            continue
        frame = plant.AddFrame(FixedOffsetFrame(
            f"{side}_grasp", body.body_frame(),
            RigidTransform(RotationMatrix(np.asarray(rotations[side], float)), np.asarray(points[side], float))))
        out.append(plant.AddForceElement(LinearBushingRollPitchYaw(
            robot.gripper_frames[side], frame,
            [grasp.torque_stiffness] * 3, [grasp.torque_damping] * 3,
            [grasp.force_stiffness] * 3, [grasp.force_damping] * 3,
        )))
    return out


def filter_collisions(scene_graph, robot_floor_ids, sole_ids, object_contacts, region_ids) -> None:
    """Soles touch only the robot's floor, the object's floor contacts only the regions."""
    manager = scene_graph.collision_filter_manager()
    if region_ids:
        manager.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(list(region_ids)),
                                                                   GeometrySet(list(sole_ids))))
    if object_contacts:
        manager.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(list(object_contacts)),
                                                                   GeometrySet(list(robot_floor_ids))))


def build_plant_only(cfg: ScenarioConfig, inputs=None) -> tuple[Diagram, object]:
    """The world of ``build_closed_loop`` (same plant, object and contact) with the robot's PD actuators holding its
    initial posture from a constant desired state: the cost of the physics alone.

    ``inputs``: (desired_state, actuation) Drake trajectories (e.g. zero-order holds of what a closed loop fed its
    plant) played by C++ ``TrajectorySource``s instead: the physics of that motion without the controller."""
    setup = scenario_setup(cfg)
    builder = DiagramBuilder()
    world = add_world(builder, setup)
    plant, robot = world.plant, world.robot
    qj = np.array([setup.q0[plant.GetJointByName(n, robot.instance).position_start()] for n in robot.joint_names])
    if inputs is None:
        src = builder.AddNamedSystem("hold", ConstantVectorSource(np.concatenate([qj, np.zeros(qj.size)])))
    else:
        src = builder.AddNamedSystem("desired_state", TrajectorySource(inputs[0]))
        tau = builder.AddNamedSystem("actuation", TrajectorySource(inputs[1]))
        builder.Connect(tau.get_output_port(), plant.get_actuation_input_port(robot.instance))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(robot.instance))
    return builder.Build(), plant


