"""The cart (lomanip.objects.cart) and the floor it slides on: the effective friction it feels, friction changes at
run time, the references that follow it."""

import math

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant, ExternallyAppliedSpatialForce, MultibodyPlantConfig
from pydrake.multibody.math import SpatialForce
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource
from pydrake.common.value import Value

from lomanip.config import ConfigError, FloorConfig, FloorRegionConfig, load_scenario, resolve_scenario_path
from lomanip.diagram import build_closed_loop, scenario_setup
from lomanip.dynamics import GRAVITY
from lomanip.footsteps import FootstepPlanError, StepLimits, relative_pose
from lomanip.objects import make_object
from lomanip.objects.floor import (ContactSpec, add_regions, check_regions, combined_friction, region_friction,
                                   set_region_friction)
from lomanip.objects.planning import WaypointTrajectory, follow_footsteps, follow_midpoint, yaw_of_deg
from lomanip.overrides import apply_overrides

CART = "object: {kind: cart, waypoints: [[2, 0.0, 0, 30.0], [10, 1.0, 0.5, 30.0]]}"


class Handles:
    def __init__(self, body, regions, source_id):
        self.body, self.regions, self.source_id = body, regions, source_id


def pushed_cart(effective: float, push: float):
    """The cart alone on one region, pushed horizontally at its CoM; returns (simulator, plant, cart, scene graph,
    the cart object)."""
    cart_obj = make_object(load_scenario(data=CART))
    b = DiagramBuilder()
    plant, sg = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001, discrete_contact_approximation="sap"), b)
    handles = cart_obj.add_to_plant(plant)
    regions = add_regions(plant, [FloorRegionConfig(name="r", center=[0, 0], size=[20, 4], friction=effective)],
                          cart_obj.floor_contact())
    plant.Finalize()
    plant.SetDefaultFloatingBaseBodyPose(handles.body, RigidTransform([0.0, 0.0, 0.0]))
    cart = Handles(handles.body, regions, plant.get_source_id())
    model = cart_obj.model
    f = ExternallyAppliedSpatialForce()
    f.body_index = cart.body.index()
    f.p_BoBq_B = np.asarray(model.com)
    f.F_Bq_W = SpatialForce(np.zeros(3), [push, 0.0, 0.0])
    src = b.AddSystem(ConstantValueSource(Value([f])))
    b.Connect(src.get_output_port(), plant.get_applied_spatial_force_input_port())
    sim = Simulator(b.Build())
    sim.Initialize()
    return sim, plant, cart, sg, cart_obj


def sliding_friction(sim, plant, cart, t0, t1):
    """Mean friction force over [t0, t1] from the cart's acceleration: F_push - m a."""
    ctx = plant.GetMyContextFromRoot(sim.get_mutable_context())
    sim.AdvanceTo(t0)
    v0 = plant.EvalBodySpatialVelocityInWorld(ctx, cart.body).translational()[0]
    sim.AdvanceTo(t1)
    v1 = plant.EvalBodySpatialVelocityInWorld(ctx, cart.body).translational()[0]
    return (v1 - v0) / (t1 - t0)


@pytest.mark.parametrize("effective", [0.05, 0.25, 0.5])
def test_the_cart_feels_the_effective_friction(effective):
    model = make_object(load_scenario(data=CART)).model
    push = (effective + 0.03) * model.mass * GRAVITY  # accelerates at 0.3 m/s^2, to ~0.6 m/s by 2 s
    sim, plant, cart, sg, cart_obj = pushed_cart(effective, push)
    a = sliding_friction(sim, plant, cart, 0.5, 1.5)
    friction = push - model.mass * a
    assert friction == pytest.approx(effective * model.mass * GRAVITY, rel=0.02)
    # it slides without hopping (at these speeds): the four pads stay on the floor
    ctx = plant.GetMyContextFromRoot(sim.get_mutable_context())
    heights, lost = [], 0
    for t in np.arange(1.51, 2.0, 0.01):
        sim.AdvanceTo(t)
        heights.append(plant.EvalBodyPoseInWorld(ctx, cart.body).translation()[2])
        lost += plant.get_contact_results_output_port().Eval(ctx).num_point_pair_contacts() < 4
    assert np.ptp(heights) < 5e-4
    assert lost == 0
    # the region's own coefficient combines with the pads' into the effective one
    assert combined_friction(region_friction(effective, model.pad_friction), model.pad_friction) == pytest.approx(effective)


def test_friction_changes_at_run_time():
    cart_obj = make_object(load_scenario(data=CART))
    model = cart_obj.model
    push = 0.6 * model.mass * GRAVITY
    sim, plant, cart, sg, cart_obj = pushed_cart(0.1, push)
    a_before = sliding_friction(sim, plant, cart, 0.3, 1.0)
    set_region_friction(sg, sg.GetMyMutableContextFromRoot(sim.get_mutable_context()), cart.source_id,
                        cart.regions["r"], 0.4, cart_obj.floor_contact())
    a_after = sliding_friction(sim, plant, cart, 1.2, 1.9)
    assert push - model.mass * a_before == pytest.approx(0.1 * model.mass * GRAVITY, rel=0.03)
    assert push - model.mass * a_after == pytest.approx(0.4 * model.mass * GRAVITY, rel=0.03)


def test_footsteps_follow_the_cart_within_the_step_limits():
    traj = WaypointTrajectory(yaw_of_deg([[2.0, 0.65, 0, 0], [4.0, 0.78, 0, 0], [17.0, 2.52, 0, 0], [19.0, 2.65, 0, 0]]))
    limits = StepLimits()
    plan = follow_footsteps(traj, 0.65, 1.0, 1.0, 0.2, 0.05, limits, 0.02)
    feet = plan.feet_before_step()
    for st in plan.steps:  # each foot lands beside the midpoint 0.65 m behind where the cart will be at touchdown
        if st.end < traj.end:
            target = follow_midpoint(traj.pose(st.end)[0], 0.65)
            side = 1.0 if st.foot == "left" else -1.0
            np.testing.assert_allclose(relative_pose(target, st.pose), [0.0, side * limits.nominal_width / 2, 0.0],
                                       atol=1e-9)
    final = feet[-1]
    np.testing.assert_allclose(0.5 * (final["left"] + final["right"])[:2], [2.0, 0.0], atol=1e-9)
    # the velocity is monotone: the cart never moves backward
    v = traj.velocity(np.linspace(2.0, 19.0, 2000))[:, 0]
    assert v.min() >= -1e-9


def test_planned_hand_forces_are_the_expected_friction_split_over_the_hands():
    """From the *expected* friction and mass: changing the true ones changes the plant, not the plan."""
    cfg = load_scenario(data=CART[:-1] + ", expected: {friction: 0.25}, actual: {mass: 20.0, friction: 0.6}}")
    cart = make_object(cfg)
    assert cart.actual.mass == 20.0 and cart.expected.mass == 20.0 and cart.expected.friction == 0.25
    t = np.array([1.0, 6.0])
    f, moment = cart.planned_hand_wrenches(t, cart.planned_pose(t, None))["left"]
    np.testing.assert_allclose(f[0], 0.0)
    mag = 0.25 * 20.0 * GRAVITY / 2
    np.testing.assert_allclose(f[1], [-mag * math.cos(math.radians(30)), -mag * math.sin(math.radians(30)), 0.0])
    assert not moment.any()


CART_YAML = "object: {kind: cart, waypoints: [[1, 0.65, 0, 0], [4, 1.0, 0, 0]]}\n"


@pytest.mark.parametrize("yaml,match", [
    (CART_YAML + "floor: {regions: [{name: a, friction: 0}]}",
     r"floor\.regions\[0\]\.friction: must be a finite number in \(0, 2\)"),
    (CART_YAML + "floor: {regions: [{name: a}, {name: a}]}", r"floor\.regions\[1\]\.name: must be a unique"),
    (CART_YAML + "floor: {regions: [{name: a}], friction_changes: [{time: 3, region: b}]}",
     r"floor\.friction_changes\[0\]\.region"),
    (CART_YAML + "floor: {regions: [{name: a, size: [1, 0]}]}",
     r"floor\.regions\[0\]\.size\[1\]: must be a finite number in \(0, 2000\] m"),
    ("object: {kind: cart, follow_distance: 0}", r"object\.follow_distance: must be a finite number in \(0, 5\] m"),
    ("object: {kind: cart, grasp: {force_stiffness: -1}}",
     r"object\.grasp\.force_stiffness: must be a finite number in \[0, 1e6\] N/m"),
    ("object: {kind: cart, actual: {mass: 0}}", r"object\.actual\.mass: must be a finite number in \(0, 1000\] kg"),
    ("object: {kind: cart-2}", r"object\.kind: must be a kind's name"),
    ("object: {kind: cart, model: ../cart}", r"object\.model: must name a model file"),
])
def test_bad_object_configs_name_the_field(yaml, match):
    with pytest.raises(ConfigError, match=match):
        load_scenario(data=yaml)


@pytest.mark.parametrize("yaml,match", [
    ("object: {kind: crate}", r"object\.kind: must be one of \['none', 'bobbin', 'box', 'cart'"),
    ("object: {kind: cart}", r"object\.waypoints: a cart needs at least 2 waypoints"),
    ("object: {kind: cart, waypoints: [[1, 0.65, 0, 0], [4, 1.0, 0, 0]], params: {wheels: 4}}",
     r"object\.params: a cart object takes no params"),
])
def test_object_errors_found_at_setup_name_the_field(yaml, match):
    with pytest.raises(ConfigError, match=match):
        build_closed_loop(load_scenario(data=yaml))


def test_a_handle_out_of_reach_is_a_clear_error():
    cfg = load_scenario(resolve_scenario_path("cart_pushing"))
    setup = scenario_setup(cfg)  # the shipped distance: the grippers reach the handle
    np.testing.assert_allclose(setup.object_pose0[:3], [0.65, 0.0, 0.0])
    with pytest.raises(ConfigError, match=r"object\.follow_distance: the left grasp point .* out of the left hand's "
                                          r"reach"):
        scenario_setup(apply_overrides(cfg, ["object.follow_distance=1.2"]))


def test_a_region_friction_the_objects_contacts_cannot_reach_is_a_config_error():
    """Drake's combination rule caps the effective coefficient below twice the object's own."""
    regions = [FloorRegionConfig(name="a", friction=0.5)]
    check_regions(regions, FloorConfig(regions=regions), ContactSpec(0.3, 1e5, 0.0), "floor.regions")
    with pytest.raises(ConfigError, match=r"floor\.regions: region 'a' asks for an effective friction 0\.5; .* < 0\.4"):
        check_regions(regions, FloorConfig(regions=regions), ContactSpec(0.2, 1e5, 0.0), "floor.regions")



def test_whole_turns_are_turns_and_a_turn_too_fast_for_the_feet_is_refused():
    """Waypoint yaws are taken as given: 0 -> 720 deg is two turns (it once wrapped to none), a start at 380 deg is
    20 deg (the feet start there), and the feet, sampled once a step, cannot alias a whole turn into none."""
    traj = WaypointTrajectory(yaw_of_deg([[0.0, 0.0, 0.0, 0.0], [200.0, 0.0, 0.0, 720.0]]))
    np.testing.assert_allclose(traj.pose([100.0, 200.0])[:, 2], [2 * np.pi, 4 * np.pi])
    np.testing.assert_allclose(yaw_of_deg([[0, 0, 0, 380.0], [1, 0, 0, 400.0]])[:, 3], np.radians([20.0, 40.0]))
    np.testing.assert_allclose(yaw_of_deg([[0, 0, 0, -190.0], [1, 0, 0, 170.0]])[:, 3], np.radians([170.0, 530.0]))
    # two turns in 200 s: the feet turn twice, in steps within the limits (the lateral ones loosened: turning in
    # place around the cart swings the feet sideways)
    loose = StepLimits(max_lateral=1.0, min_width=-10.0)
    plan = follow_footsteps(traj, 0.65, 1.0, 1.0, 0.2, 0.05, loose, 0.02)
    feet = plan.feet_before_step()
    for foot in ("left", "right"):  # each foot, step by step
        turned = sum(relative_pose(a[foot], b[foot])[2] for a, b in zip(feet, feet[1:]))
        assert turned == pytest.approx(4 * np.pi, abs=1e-6)
    # two turns in 2 s: a step would turn the feet a whole turn, which the wrapped check saw as none
    fast = WaypointTrajectory(yaw_of_deg([[2.0, 0.65, 0.0, 0.0], [4.0, 0.65, 0.0, 720.0]]))
    with pytest.raises(FootstepPlanError, match=r"footstep 1 .*the feet would turn 360\.0 deg in one step") as e:
        follow_footsteps(fast, 0.65, 1.0, 1.0, 0.2, 0.05, loose, 0.02)
    assert e.value.quantity == "yaw"


def test_waypoints_all_at_one_pose_hold_it():
    """A cart that rests throughout stays at its waypoint (it was planned, and placed, at the origin)."""
    traj = WaypointTrajectory(yaw_of_deg([[2.0, 0.65, 0.1, 30.0], [4.0, 0.65, 0.1, 30.0]]))
    np.testing.assert_allclose(traj.pose([0.0, 3.0, 9.0]), [[0.65, 0.1, np.radians(30.0)]] * 3)
    assert not traj.velocity([0.0, 3.0]).any() and not traj.acceleration([3.0]).any()
    rest = "object: {kind: cart, waypoints: [[2, 0.65, 0.1, 30], [4, 0.65, 0.1, 30]]}"
    cart = make_object(load_scenario(data=rest))
    np.testing.assert_allclose(cart.start_midpoint()[:2], [0.65 - 0.65 * math.cos(math.radians(30)),
                                                           0.1 - 0.65 * math.sin(math.radians(30))])


def test_a_cart_needs_a_floor_region_or_terrain_under_its_pads_all_the_way():
    regions = "floor: {regions: [{name: a, center: [1.0, 0.0], size: [2.0, 2.0], friction: 0.1}]"
    ok = f"object: {{kind: cart, waypoints: [[2, 0.1, 0, 0], [6, 1.0, 0, 0]]}}\n{regions}}}"
    assert make_object(load_scenario(data=ok)) is not None  # the pads reach x = 1.82 <= 2
    off = ok.replace("[6, 1.0, 0, 0]", "[6, 1.5, 0, 0]")  # the front pads leave the region at x > 2
    with pytest.raises(ConfigError, match=r"floor\.regions: no floor region or terrain under the cart's floor "
                                          r"contact 2 at \[2\.0\d*, 0\.37\] m"):
        make_object(load_scenario(data=off))
    # a terrain piece under the front pads' way is floor too
    terrain = off.replace("}]}", "}], terrain: [{name: ramp, center: [2.5, 0.0], size: [1.0, 2.0], height: 0.01}]}")
    assert make_object(load_scenario(data=terrain)) is not None
