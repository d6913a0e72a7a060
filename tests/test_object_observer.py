"""ObjectObserver: a free body's pose (xyz rpy) and velocity (linear, angular) from its model instance's state."""

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia

from lomanip.systems.block import as_block
from lomanip.systems.object_observer import ObjectObserver


def test_pose_and_velocity_of_a_free_body_match_the_plant():
    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("box", SpatialInertia.SolidBoxWithMass(2.0, 0.3, 0.2, 0.1))
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    rpy = [0.1, -0.2, 2.5]
    plant.SetFreeBodyPose(ctx, body, RigidTransform(RollPitchYaw(rpy), [1.0, -2.0, 0.3]))
    from pydrake.multibody.math import SpatialVelocity

    plant.SetFreeBodySpatialVelocity(ctx, body, SpatialVelocity([0.4, 0.5, 0.6], [0.1, 0.2, 0.3]))
    obs = as_block("object", ObjectObserver())
    octx = obs.CreateDefaultContext()
    obs.get_input_port().FixValue(octx, plant.GetPositionsAndVelocities(ctx))
    np.testing.assert_allclose(obs.GetOutputPort("pose").Eval(octx), [1.0, -2.0, 0.3, *rpy], atol=1e-12)
    np.testing.assert_allclose(obs.GetOutputPort("velocity").Eval(octx), [0.1, 0.2, 0.3, 0.4, 0.5, 0.6], atol=1e-12)
