"""The bobbin (lomanip.objects.bobbin): its model alone against the physics it claims (rolling under a known force,
turning against the rims' friction), then rolled 1.5 m and turned 45 deg by the robot (the paper's Fig. 11)."""

import numpy as np
import pytest
from pydrake.common.value import Value
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import AddMultibodyPlant, ExternallyAppliedSpatialForce, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource

from lomanip.config import load_scenario, resolve_scenario_path
from lomanip.objects import make_object
from lomanip.overrides import apply_overrides
from lomanip.objects.floor import add_regions, regions_of


def bobbin_alone(force=(0.0, 0.0, 0.0), torque=(0.0, 0.0, 0.0), sets=()):
    """The bobbin and its yoke on the floor, a constant wrench on the yoke at the axle's centre (``sets``: --set
    assignments on the bobbin_rolling scenario)."""
    cfg = apply_overrides(load_scenario(resolve_scenario_path("bobbin_rolling")), list(sets))
    bobbin = make_object(cfg)
    b = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001, discrete_contact_approximation="sap"), b)
    handles = bobbin.add_to_plant(plant)
    add_regions(plant, regions_of(cfg.floor, bobbin.actual.friction), bobbin.floor_contact())
    plant.Finalize()
    plant.SetDefaultFloatingBaseBodyPose(handles.body, RigidTransform([0.0, 0.0, bobbin.model.flange_radius]))
    f = ExternallyAppliedSpatialForce()
    f.body_index = handles.body.index()
    f.p_BoBq_B = np.zeros(3)
    f.F_Bq_W = SpatialForce(np.asarray(torque, float), np.asarray(force, float))
    src = b.AddSystem(ConstantValueSource(Value([f])))
    b.Connect(src.get_output_port(), plant.get_applied_spatial_force_input_port())
    sim = Simulator(b.Build())
    sim.Initialize()
    return bobbin, sim, plant, handles.body


def rate(sim, plant, body, t0, t1, which):
    ctx = plant.GetMyContextFromRoot(sim.get_mutable_context())
    sim.AdvanceTo(t0)
    v0 = which(plant.EvalBodySpatialVelocityInWorld(ctx, body))
    sim.AdvanceTo(t1)
    return (which(plant.EvalBodySpatialVelocityInWorld(ctx, body)) - v0) / (t1 - t0)


def test_a_pushed_bobbin_rolls_with_the_acceleration_its_inertia_predicts():
    bobbin, sim, plant, yoke = bobbin_alone(force=(20.0, 0.0, 0.0))
    a = rate(sim, plant, yoke, 0.5, 2.5, lambda V: V.translational()[0])
    assert a == pytest.approx(bobbin.rolling_acceleration(20.0), rel=0.05)  # no rolling resistance to speak of


def test_turning_the_bobbin_in_place_takes_the_torque_the_rims_friction_predicts():
    """A yaw torque above mu M g w / 2: what it does not spend on the rims' friction accelerates the yaw."""
    bobbin, _, _, _ = bobbin_alone()
    needed = bobbin.turning_torque()
    axle, across = bobbin.inertia(bobbin.actual.mass)
    inertia = across + bobbin.model.yoke_mass * bobbin.model.yoke_gyration_radius**2
    applied = 1.5 * needed
    _, sim, plant, yoke = bobbin_alone(torque=(0.0, 0.0, applied))
    alpha = rate(sim, plant, yoke, 0.3, 1.3, lambda V: V.rotational()[2])
    assert applied - inertia * alpha == pytest.approx(needed, rel=0.10)
    assert needed == pytest.approx(0.25 * 64.0 * 9.80665 * 0.5 / 2, rel=1e-9)  # 39 N m for the shipped model


@pytest.mark.parametrize("radius", [0.55, 0.7])
def test_the_flange_radius_set_in_params_is_the_plans_and_the_plants(radius):
    """``object.params.flange_radius``: the planned axle and handles rise with it, and the plant's bobbin rolls
    2 pi R per turn, with the acceleration its new inertia gives."""
    sets = [f"object.params={{flange_radius: {radius}}}"]
    bobbin, sim, plant, yoke = bobbin_alone(force=(20.0, 0.0, 0.0), sets=sets)
    assert bobbin.model.flange_radius == radius and bobbin.height == radius
    t = np.array([0.0, 10.0])
    pose = bobbin.planned_pose(t, None)
    np.testing.assert_allclose(pose[:, 2], radius)  # the axle's height
    handle = pose[0, :3] + bobbin.grasp_points()["left"]
    assert handle[2] == pytest.approx(radius + 0.45)  # the yoke's handles, 0.45 m above the axle
    ctx = plant.GetMyContextFromRoot(sim.get_mutable_context())
    axle = plant.GetJointByName("axle")
    sim.AdvanceTo(0.3)
    x0, a0 = plant.EvalBodyPoseInWorld(ctx, yoke).translation()[0], axle.get_angle(ctx)
    sim.AdvanceTo(2.3)
    (x1, _, z), a1 = plant.EvalBodyPoseInWorld(ctx, yoke).translation(), axle.get_angle(ctx)
    assert x1 - x0 > 0.3
    assert z == pytest.approx(radius, abs=0.01)  # on its rims, sunk by the contact's compliance (6 mm)
    assert (x1 - x0) / (a1 - a0) == pytest.approx(z, rel=0.003)  # rolled, not slid: the axle height per radian
    accel = rate(sim, plant, yoke, 2.3, 3.3, lambda V: V.translational()[0])
    assert accel == pytest.approx(bobbin.rolling_acceleration(20.0), rel=0.05)


@pytest.mark.slow
def test_rolls_then_turns_the_bobbin_with_sideways_hand_forces(scenario_run):
    log, m = scenario_run("bobbin_rolling")
    assert not m["fell"] and m["max_base_tilt_deg"] <= 5.0
    assert m["object_final_error_m"] <= 0.10 and m["object_final_yaw_error_deg"] <= 5.0
    assert m["rim_slip_straight_m"] <= 0.02  # it rolls on the straight part
    assert m["turn_lateral_force_ratio"] >= 0.7  # the sideways hand force the turn needs, at least 70 % of the plan's
    assert 25.0 <= m["turn_lateral_force_planned_n"] <= 40.0  # per hand
    assert m["turn_zmp_in_support_ratio"] >= 0.99
