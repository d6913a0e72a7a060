"""DiscreteLowPass and the reduced LIPM plant."""

import numpy as np
import pytest
import scipy.linalg

from lomanip.dynamics import GRAVITY, omega
from lomanip.layouts import pack_hand_wrenches
from lomanip.systems.filters import DiscreteLowPass
from lomanip.systems.block import as_block
from lomanip.systems.reduced_models import LipmZmpLagPlant


def test_low_pass_first_order_step_without_delay():
    dt, T = 0.002, 0.05
    sys = DiscreteLowPass(3, dt, T)
    ctx = sys.CreateDefaultContext()
    sys.get_input_port(0).FixValue(ctx, [1.0, -2.0, 0.5])
    for k in range(1, 200):
        y = sys.get_output_port(0).Eval(ctx)
        # the output already includes the current input (no tick of delay)
        np.testing.assert_allclose(y, np.array([1.0, -2.0, 0.5]) * (1 - np.exp(-k * dt / T)), rtol=1e-10)
        ctx.SetDiscreteState(sys.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value())
    # after 5 time constants: within 1 %
    assert abs(sys.get_output_port(0).Eval(ctx)[0] - 1.0) < 0.01
    passthrough = DiscreteLowPass(1, dt, 0.0)
    c2 = passthrough.CreateDefaultContext()
    passthrough.get_input_port(0).FixValue(c2, [3.0])
    assert passthrough.get_output_port(0).Eval(c2)[0] == 3.0
    with pytest.raises(ValueError, match="period must be >= 0"):
        DiscreteLowPass(1, dt, -1.0)


def test_lipm_plant_is_the_exact_lipm_with_zmp_lag():
    """One step of the plant equals the matrix exponential of (4)+(15) with z^c and gamma held."""
    M, h, rho, dt = 62.4, 0.825, 20.0, 0.01
    w = omega(h)
    plant = as_block("plant", LipmZmpLagPlant(M, h, rho, dt, com0=(0.01, 0.0), com_vel0=(0.05, 0.0), zmp0=(0.0, 0.0)))
    ctx = plant.CreateDefaultContext()
    p = np.array([[0.3, 0.2, 0.9], [0.3, -0.2, 0.9]])
    f = np.array([[-30.0, 0, 100.0], [-30.0, 0, 100.0]])
    plant.GetInputPort("hand_wrenches").FixValue(ctx, pack_hand_wrenches(p, np.zeros((2, 3)), f))
    plant.GetInputPort("zmp_command").FixValue(ctx, [0.02, 0.0])
    kappa = 1 - 200 / (M * GRAVITY)
    gamma_x = (2 * 0.9 * -30 - 2 * 0.3 * 100) / (M * GRAVITY)
    x1 = plant.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value().reshape(3, 2)[:, 0]
    A = np.array([[0, 1, 0], [w**2, 0, -w**2 * kappa], [0, 0, -rho]])
    Mx = np.zeros((4, 4))
    Mx[:3, :3] = A
    Mx[:3, 3] = [0, w**2 * gamma_x, rho * 0.02]
    expected = (scipy.linalg.expm(Mx * dt) @ np.array([0.01, 0.05, 0.0, 1.0]))[:3]
    np.testing.assert_allclose(x1, expected, rtol=1e-10)
    np.testing.assert_allclose(plant.GetOutputPort("dcm").Eval(ctx), [0.01 + 0.05 / w, 0.0])
