"""WrenchLoads: profiled world-frame wrenches on bodies, applied by the plant where the profile says."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from lomanip.profiles import Level, Sinusoid, WrenchProfile
from lomanip.systems.loads import WrenchLoads

MASS = 2.0


def free_box(builder, time_step=1e-3):
    plant = builder.AddSystem(MultibodyPlant(time_step))
    body = plant.AddRigidBody("box", SpatialInertia.SolidBoxWithMass(MASS, 0.2, 0.2, 0.2))
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    return plant, body


def test_samples_follow_the_profile_and_profiles_add():
    ramp = WrenchProfile(levels=(Level(0.5, 1.0, np.array([10.0, 0.0, -4.0]), np.array([0.0, 1.0, 0.0])),))
    wave = WrenchProfile(sinusoids=(Sinusoid(1.0, 2.0, 1.0, np.array([3.0, 0.0, 0.0]), np.zeros(3)),))
    b = DiagramBuilder()
    plant, body = free_box(b)
    loads = WrenchLoads([(body, np.zeros(3), [ramp, wave])], 1e-3, 4.0)
    for t in (0.0, 0.7, 1.5, 2.0, 3.9):
        f, m = loads.wrench_at(t)[0]
        rf, rm = ramp.evaluate([t])
        wf, wm = wave.evaluate([t])
        np.testing.assert_allclose(f, rf[0] + wf[0], atol=1e-9)
        np.testing.assert_allclose(m, rm[0] + wm[0], atol=1e-9)
    # past the sampled duration the last sample holds (no index error)
    np.testing.assert_allclose(loads.wrench_at(100.0)[0][0], [10.0, 0.0, -4.0], atol=1e-9)


def test_a_constant_force_at_an_offset_point_accelerates_and_spins_the_body():
    """Newton and Euler: a = F / m at the CoM; a force at an offset point r also gives the moment r x F."""
    force = np.array([4.0, 0.0, 0.0])
    r = np.array([0.0, 0.1, 0.0])  # in the body frame (= world: the box starts unrotated)
    profile = WrenchProfile(levels=(Level(0.0, 0.0, force, np.zeros(3)),))
    b = DiagramBuilder()
    plant, body = free_box(b)
    loads = b.AddSystem(WrenchLoads([(body, r, profile)], 1e-3, 1.0))
    b.Connect(loads.get_output_port(), plant.get_applied_spatial_force_input_port())
    sim = Simulator(b.Build())
    sim.AdvanceTo(0.02)  # short: the offset point barely turns (6 mrad)
    ctx = plant.GetMyContextFromRoot(sim.get_context())
    V = plant.EvalBodySpatialVelocityInWorld(ctx, body)
    np.testing.assert_allclose(V.translational(), force / MASS * 0.02, rtol=1e-6, atol=1e-9)
    inertia = MASS * (0.2**2 + 0.2**2) / 12.0  # about z
    wz = V.rotational()[2]
    assert wz == pytest.approx(np.cross(r, force)[2] / inertia * 0.02, rel=1e-3)  # -0.4 N m: spins clockwise
    assert wz < 0.0
