"""The floor an object slides or rolls on: rectangular regions, each a box whose top is the floor plane, with the
friction coefficient that Drake's combination rule 2 m1 m2 / (m1 + m2) turns, with the object's own contact
coefficient, into the scenario's *effective* object-floor coefficient. Regions can change friction during a run
(a SceneGraph context role update). The robot's soles never touch the regions, nor the object the robot's floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import AddContactMaterial, Box, ProximityProperties, RoleAssign
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction

from lomanip.config.objects import DEFAULT_REGION, FloorConfig, FloorRegionConfig
from lomanip.config.schema import ConfigError
from lomanip.spatial import rotation_rpy

DEFAULT_REGION_SIZE = 200.0  # m: the one region of a floor with no regions given


@dataclass(frozen=True)
class ContactSpec:
    """The contact material of an object's floor contacts (and of the regions under them): its own friction
    coefficient, point-contact stiffness and SAP relaxation time."""

    friction: float
    stiffness: float
    relaxation_time: float


def region_friction(effective: float, other: float) -> float:
    """The coefficient a region needs so that Drake's combination with ``other`` (the object's) gives ``effective``."""
    if not 0.0 < effective < 2.0 * other:
        raise ValueError(f"an effective friction {effective} needs an object friction above {effective / 2}, got {other}")
    return effective * other / (2.0 * other - effective)


def combined_friction(a: float, b: float) -> float:
    """Drake's combination rule of two friction coefficients."""
    return 2.0 * a * b / (a + b) if a + b > 0.0 else 0.0


def regions_of(floor: FloorConfig, default_friction: float, override: float | None = None) -> list[FloorRegionConfig]:
    """The regions with the friction the object feels: the scenario's (``override``, when given, on every one), or
    one region under the whole scene."""
    if not floor.regions:
        return [FloorRegionConfig(name=DEFAULT_REGION, center=[0.0, 0.0],
                                  size=[DEFAULT_REGION_SIZE, DEFAULT_REGION_SIZE],
                                  friction=override if override is not None else default_friction)]
    if override is None:
        return list(floor.regions)
    return [FloorRegionConfig(name=r.name, center=list(r.center), size=list(r.size), friction=override)
            for r in floor.regions]


def check_regions(regions: list[FloorRegionConfig], floor: FloorConfig, contact: ContactSpec, where: str) -> None:
    """Every effective coefficient must be reachable with the object's contact coefficient."""
    limit = 2.0 * contact.friction
    for r in regions:
        if not r.friction < limit:
            raise ConfigError(f"{where}: region {r.name!r} asks for an effective friction {r.friction:g}; with the "
                              f"object's contact coefficient {contact.friction:g} it must be < {limit:g}")
    for i, ch in enumerate(floor.friction_changes):
        if not ch.friction < limit:
            raise ConfigError(f"floor.friction_changes[{i}].friction: must be < {limit:g} (twice the object's contact "
                              f"coefficient), got {ch.friction:g}")


def contact_properties(contact: ContactSpec, friction: float):
    """Proximity properties of an object's contact or of a floor region with coefficient ``friction``."""
    props = ProximityProperties()
    AddContactMaterial(dissipation=None, point_stiffness=contact.stiffness,
                       friction=CoulombFriction(friction, friction), properties=props)
    props.AddProperty("material", "relaxation_time", contact.relaxation_time)
    return props


def add_regions(plant, regions: list[FloorRegionConfig], contact: ContactSpec) -> dict:
    """The regions as world geometry (before Finalize); returns region name -> GeometryId."""
    ids = {}
    for region in regions:
        props = contact_properties(contact, region_friction(region.friction, contact.friction))
        X = RigidTransform([region.center[0], region.center[1], -0.05])
        ids[region.name] = plant.RegisterCollisionGeometry(
            plant.world_body(), X, Box(region.size[0], region.size[1], 0.1), f"region_{region.name}", props
        )
    return ids


def set_region_friction(scene_graph, sg_context, source_id, geometry_id, effective: float, contact: ContactSpec):
    """Change a region's effective friction in a running simulation (SceneGraph context role update)."""
    scene_graph.AssignRole(sg_context, source_id, geometry_id,
                           contact_properties(contact, region_friction(effective, contact.friction)),
                           RoleAssign.kReplace)


def world_points(pose: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World x and y (N, K) of the points (K, 2 in the object frame) for each pose row (x, y, z, roll, pitch, yaw;
    level)."""
    c, s = np.cos(pose[:, 5]), np.sin(pose[:, 5])
    px = pose[:, 0:1] + c[:, None] * points[None, :, 0] - s[:, None] * points[None, :, 1]
    py = pose[:, 1:2] + s[:, None] * points[None, :, 0] + c[:, None] * points[None, :, 1]
    return px, py


def _in_region(region: FloorRegionConfig, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    half = 0.5 * np.asarray(region.size, float)
    return (np.abs(px - region.center[0]) <= half[0]) & (np.abs(py - region.center[1]) <= half[1])


def region_index(pose: np.ndarray, points: np.ndarray, regions: list[FloorRegionConfig]) -> np.ndarray:
    """For each pose row (x, y, z, roll, pitch, yaw), the index of the region that holds all the contact ``points``
    (K, 2 in the object frame), or -1 (over several regions, or off them)."""
    px, py = world_points(pose, points)
    out = np.full(pose.shape[0], -1)
    for i, r in enumerate(regions):
        out[(out < 0) & _in_region(r, px, py).all(axis=1)] = i
    return out


def supported(pose: np.ndarray, points: np.ndarray, regions: list[FloorRegionConfig], terrain) -> np.ndarray:
    """(N, K) bool: whether each contact point (K, 2 in the object frame) is over a floor region or a terrain piece
    at each pose row; the object's contacts touch nothing else (they fall through the robot's floor)."""
    px, py = world_points(pose, points)
    out = np.zeros(px.shape, dtype=bool)
    for r in regions:
        out |= _in_region(r, px, py)
    for piece in terrain:
        for k in np.argwhere(~out):
            out[tuple(k)] = _terrain_local(piece, (px[tuple(k)], py[tuple(k)]))[1]
    return out


def friction_over_time(times: np.ndarray, region: FloorRegionConfig, floor: FloorConfig) -> np.ndarray:
    """A region's effective friction over ``times``, with the scenario's friction changes."""
    mu = np.full(times.size, float(region.friction))
    for change in sorted(floor.friction_changes, key=lambda c: c.time):
        if change.region == region.name:
            mu[times >= change.time] = change.friction
    return mu


TERRAIN_THICKNESS = 0.2  # m: the slab a terrain piece is made of (its low end sinks under the floor)


def terrain_pose(piece) -> tuple[np.ndarray, np.ndarray]:
    """The rotation (3x3) and centre (3) of a terrain piece's slab: its top through ``height`` above ``center``,
    rising by ``slope_deg`` along ``direction_deg``."""
    yaw, slope = np.radians(piece.direction_deg), np.radians(piece.slope_deg)
    R = rotation_rpy((0.0, 0.0, yaw)) @ rotation_rpy((0.0, -slope, 0.0))  # +x of the slab rises by slope
    top = np.array([piece.center[0], piece.center[1], piece.height])
    return R, top - R @ np.array([0.0, 0.0, TERRAIN_THICKNESS / 2])


def _terrain_local(piece, xy) -> tuple[tuple[np.ndarray, np.ndarray], bool]:
    """A terrain piece's slab pose (rotation, centre) and whether the vertical through ``xy`` meets its footprint."""
    R, centre = terrain_pose(piece)
    local = R.T @ (np.array([xy[0], xy[1], 0.0]) - centre)
    return (R, centre), bool(abs(local[0]) <= piece.size[0] / 2 and abs(local[1]) <= piece.size[1] / 2)


def terrain_height(pieces, xy) -> float:
    """The height of the floor at ``xy`` (the terrain's highest top above it, 0 on the flat floor)."""
    z = 0.0
    for piece in pieces:
        (R, centre), over = _terrain_local(piece, xy)
        if over:
            normal = R[:, 2]
            top = centre + R @ np.array([0.0, 0.0, TERRAIN_THICKNESS / 2])
            z = max(z, top[2] - (normal[0] * (xy[0] - top[0]) + normal[1] * (xy[1] - top[1])) / normal[2])
    return z


def add_terrain_piece(plant, piece, name: str, props):
    """One slab of a terrain piece with ``props`` (before Finalize); returns its GeometryId."""
    R, centre = terrain_pose(piece)
    return plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(RotationMatrix(R), centre),
                                           Box(piece.size[0], piece.size[1], TERRAIN_THICKNESS), name, props)
