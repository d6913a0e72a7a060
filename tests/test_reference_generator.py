"""ReferenceGenerator LeafSystem: outputs for a known plan."""

import numpy as np
import pytest

from lomanip.config import load_scenario
from lomanip.dynamics import GRAVITY
from lomanip.plan import ReferencePlan
from lomanip.resolve import resolve
from lomanip.systems.reference import ReferenceGenerator

MASS = 62.4
YAML = """
duration: 6.0
controller: {period: 0.005}
pg: {horizon: 1.0}
plan:
  footsteps: {kind: in_place, num_steps: 4, start_time: 1.0, step_duration: 0.8, first_foot: right}
  left_hand:
    contact: true
    position: [0.3, 0.25, 0.85]
    reference: {levels: [{time: 0.5, ramp: 1.0, force: [-30, 0, 60], moment: [0, 1, 0]}]}
  right_hand:
    contact: false
    position: [0.3, -0.25, 0.85]
    reference: {levels: [{time: 0.5, ramp: 1.0, force: [-30, 0, 0]}]}
"""


@pytest.fixture(scope="module")
def system():
    cfg = resolve(load_scenario(data=YAML + f"robot: {{mass: {MASS}}}\n"))
    plan = ReferencePlan.from_config(cfg)
    sys = ReferenceGenerator(plan)
    return sys, sys.CreateDefaultContext(), plan


def out(sys, ctx, name, t):
    ctx.SetTime(t)
    return sys.GetOutputPort(name).Eval(ctx)


def test_current_values_and_hand_wrench_convention(system):
    sys, ctx, plan = system
    # after the ramp (t >= 1.5 s) the left hand's planned wrench is constant; the right hand is not in contact
    w = out(sys, ctx, "left_hand_wrench", 2.0)
    np.testing.assert_allclose(w, [0, 1, 0, -30, 0, 60])  # Drake spatial-force order: moment, force
    np.testing.assert_allclose(out(sys, ctx, "right_hand_wrench", 2.0), np.zeros(6))
    kappa = out(sys, ctx, "kappa", 2.0)[0]
    gamma = out(sys, ctx, "gamma", 2.0)
    zeta = MASS * GRAVITY
    assert kappa == pytest.approx(1 - 60 / zeta)
    np.testing.assert_allclose(gamma, [(0.85 * -30 - 0.3 * 60 + 1.0) / zeta, (-0.25 * 60) / zeta], rtol=1e-12)
    zmp = out(sys, ctx, "zmp_ref", 2.0)
    np.testing.assert_allclose(out(sys, ctx, "ext_zmp_ref", 2.0), kappa * zmp - gamma, atol=1e-15)
    # halfway through the ramp the wrench is half-way (cubic smoothstep)
    np.testing.assert_allclose(out(sys, ctx, "left_hand_wrench", 1.0)[3:], [-15, 0, 30], atol=1e-9)
    np.testing.assert_allclose(out(sys, ctx, "left_hand_pose", 1.0), [0.3, 0.25, 0.85, 0, 0, 0])


def test_contact_phase_and_swing(system):
    sys, ctx, plan = system
    # first step: right foot swings during [1.05, 1.75)
    np.testing.assert_array_equal(out(sys, ctx, "contact_phase", 0.5), [1.0, 1.0])
    np.testing.assert_array_equal(out(sys, ctx, "contact_phase", 1.4), [1.0, 0.0])
    right = out(sys, ctx, "right_foot_pose", 1.4)
    assert right[2] == pytest.approx(0.05)  # apex of the swing, half-way
    np.testing.assert_allclose(out(sys, ctx, "left_foot_pose", 1.4), [0, 0.105, 0, 0, 0, 0])
    vz = out(sys, ctx, "right_foot_velocity", 1.2)[2]
    assert vz > 0.0  # rising
    # ZMP on the left (support) foot during the right swing, 2 cm inwards
    np.testing.assert_allclose(out(sys, ctx, "zmp_ref", 1.4), [0.0, 0.085], atol=1e-12)
    # time left in the swing (the TouchdownDetector's window): 1.75 - t for the right foot, 0 for the support foot
    for t in (1.06, 1.4, 1.7):
        np.testing.assert_allclose(out(sys, ctx, "swing_remaining", t), [0.0, 1.75 - t], atol=1e-9)
    np.testing.assert_array_equal(out(sys, ctx, "swing_remaining", 0.5), [0.0, 0.0])


def test_horizons_are_the_next_samples(system):
    sys, ctx, plan = system
    n_h = plan.horizon_steps
    assert n_h == 200
    t = 1.234
    k = int(np.floor(t / plan.dt + 1e-6))
    zh = out(sys, ctx, "zmp_ref_horizon", t).reshape(-1, 2)
    kh = out(sys, ctx, "kappa_horizon", t)
    gh = out(sys, ctx, "gamma_horizon", t).reshape(-1, 2)
    assert zh.shape == (n_h + 1, 2) and kh.shape == (n_h + 1,)
    np.testing.assert_array_equal(zh, plan.zmp[k : k + n_h + 1])
    np.testing.assert_array_equal(kh, plan.kappa[k : k + n_h + 1])
    np.testing.assert_array_equal(gh, plan.gamma[k : k + n_h + 1])
    np.testing.assert_array_equal(zh[0], out(sys, ctx, "zmp_ref", t))
    # past the end of the plan the outputs hold, and a full horizon is still available
    far = out(sys, ctx, "zmp_ref_horizon", 100.0).reshape(-1, 2)
    assert far.shape == (n_h + 1, 2)
    np.testing.assert_allclose(far, np.zeros_like(far), atol=1e-12)
