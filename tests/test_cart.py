"""The cart model: the effective friction the cart feels, friction changes at run time, object-driven references."""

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

from lomanip.cart import add_cart, load_cart_model, set_region_friction
from lomanip.config import CartConfig, FloorRegionConfig
from lomanip.dynamics import GRAVITY
from lomanip.footsteps import StepLimits, relative_pose
from lomanip.object_plan import (CartTrajectory, cart_footsteps, cart_hand_forces, combined_friction, follow_midpoint,
                                 region_friction, yaw_of_deg)


def pushed_cart(effective: float, push: float):
    """The cart alone on one region, pushed horizontally at its CoM; returns (simulator, plant, cart, scene graph)."""
    model = load_cart_model()
    cfg = CartConfig(enabled=True, regions=[FloorRegionConfig(name="r", center=[0, 0], size=[20, 4], friction=effective)])
    b = DiagramBuilder()
    plant, sg = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001, discrete_contact_approximation="sap"), b)
    cart = add_cart(plant, model, cfg)
    plant.Finalize()
    plant.SetDefaultFloatingBaseBodyPose(cart.body, RigidTransform([0.0, 0.0, 0.0]))
    f = ExternallyAppliedSpatialForce()
    f.body_index = cart.body.index()
    f.p_BoBq_B = np.asarray(model.com)
    f.F_Bq_W = SpatialForce(np.zeros(3), [push, 0.0, 0.0])
    src = b.AddSystem(ConstantValueSource(Value([f])))
    b.Connect(src.get_output_port(), plant.get_applied_spatial_force_input_port())
    sim = Simulator(b.Build())
    sim.Initialize()
    return sim, plant, cart, sg, model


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
    model = load_cart_model()
    push = (effective + 0.03) * model.mass * GRAVITY  # accelerates at 0.3 m/s^2, to ~0.6 m/s by 2 s
    sim, plant, cart, sg, model = pushed_cart(effective, push)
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
    model = load_cart_model()
    push = 0.6 * model.mass * GRAVITY
    sim, plant, cart, sg, model = pushed_cart(0.1, push)
    a_before = sliding_friction(sim, plant, cart, 0.3, 1.0)
    set_region_friction(sg, sg.GetMyMutableContextFromRoot(sim.get_mutable_context()), cart, "r", 0.4, model)
    a_after = sliding_friction(sim, plant, cart, 1.2, 1.9)
    assert push - model.mass * a_before == pytest.approx(0.1 * model.mass * GRAVITY, rel=0.03)
    assert push - model.mass * a_after == pytest.approx(0.4 * model.mass * GRAVITY, rel=0.03)


def test_footsteps_follow_the_cart_within_the_step_limits():
    traj = CartTrajectory(yaw_of_deg([[2.0, 0.65, 0, 0], [4.0, 0.78, 0, 0], [17.0, 2.52, 0, 0], [19.0, 2.65, 0, 0]]))
    limits = StepLimits()
    plan = cart_footsteps(traj, 0.65, 1.0, 1.0, 0.2, 0.05, limits, 0.02)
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
    traj = CartTrajectory(yaw_of_deg([[2.0, 0.0, 0, 30.0], [10.0, 1.0, 0.5, 30.0]]))
    t = np.array([1.0, 6.0])
    f = cart_hand_forces(traj, 0.25, 10.0, 1.0, t)
    np.testing.assert_allclose(f[0], 0.0)
    mag = 0.25 * 10.0 * GRAVITY / 2
    np.testing.assert_allclose(f[1], [-mag * math.cos(math.radians(30)), -mag * math.sin(math.radians(30)), 0.0])


CART = "cart: {enabled: true, waypoints: [[1, 0.65, 0, 0], [3, 1.0, 0, 0]], "


@pytest.mark.parametrize("extra,match", [
    ("regions: [{name: a, friction: 0}]}", r"cart\.regions\[0\]\.friction: must be a finite number in \(0, 2\)"),
    ("regions: [{name: a}, {name: a}]}", r"cart\.regions\[1\]\.name: must be a unique"),
    ("regions: [{name: a}], friction_changes: [{time: 3, region: b}]}", r"cart\.friction_changes\[0\]\.region"),
    ("regions: [{name: a, size: [1, 0]}]}", r"cart\.regions\[0\]\.size\[1\]: must be a finite number in \(0, 2000\] m"),
    ("follow_distance: 0}", r"cart\.follow_distance: must be a finite number in \(0, 5\] m"),
    ("grasp: {force_stiffness: -1}}", r"cart\.grasp\.force_stiffness: must be a finite number in \[0, 1e6\] N/m"),
])
def test_bad_cart_configs_name_the_field(extra, match):
    from lomanip.config import ConfigError, load_scenario

    with pytest.raises(ConfigError, match=match):
        load_scenario(data=CART + extra)


def test_a_handle_out_of_reach_is_a_clear_error():
    from lomanip.config import ConfigError, load_scenario, resolve_scenario_path
    from lomanip.diagram import grasp_setup
    from lomanip.overrides import apply_overrides
    from lomanip.robot import control_robot

    cfg = load_scenario(resolve_scenario_path("cart_pushing"))
    ctrl = control_robot()
    plan, q, X0 = grasp_setup(cfg, ctrl)  # the shipped distance: the grippers reach the handle
    np.testing.assert_allclose(X0.translation(), [0.65, 0.0, 0.0])
    with pytest.raises(ConfigError, match=r"cart\.follow_distance: the left grasp point .* out of the left hand's reach"):
        grasp_setup(apply_overrides(cfg, ["cart.follow_distance=1.2"]), ctrl)
