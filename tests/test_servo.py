"""ServoTargetInterpolator: the held IK targets moved along their velocities to the end of each plant step, and what
it is for: without it the PD torque alternates between the two plant steps of a tick and the F/T readings the
controller samples once per tick are biased while walking."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from lomanip.config import load_scenario, resolve_scenario_path
from lomanip.diagram import build_closed_loop
from lomanip.overrides import apply_overrides
from lomanip.systems.servo import ServoTargetInterpolator

DT, H = 0.002, 0.001


def test_target_is_the_held_configuration_moved_to_the_end_of_the_plant_step():
    s = ServoTargetInterpolator(2, DT, H)
    # a step starting on a tick boundary still reads the previous tick's q (the configuration of that instant)
    assert s.lead(0.010) == pytest.approx(H)
    # the next one reads the new q, the configuration of the next boundary, which is where it ends
    assert s.lead(0.011) == pytest.approx(0.0, abs=1e-12)
    four = ServoTargetInterpolator(1, 0.004, H)
    assert [four.lead(0.008 + k * H) for k in range(4)] == pytest.approx([H, -2 * H, -H, 0.0], abs=1e-12)

    ctx = s.CreateDefaultContext()
    q, v = np.array([0.1, -0.2]), np.array([1.0, -3.0])
    s.get_input_port().FixValue(ctx, np.concatenate([q, v]))
    ctx.SetTime(0.010)
    np.testing.assert_allclose(s.get_output_port().Eval(ctx), [*(q + H * v), *v])
    ctx.SetTime(0.011)
    np.testing.assert_allclose(s.get_output_port().Eval(ctx), [*q, *v])


def test_invalid_periods_raise():
    with pytest.raises(ValueError, match="must be > 0"):
        ServoTargetInterpolator(1, 0.0, H)
    with pytest.raises(ValueError, match="must divide"):
        ServoTargetInterpolator(1, 0.002, 0.0015)


def _walk_forces(interpolate: bool):
    """Walking forward (t in [3, 5) s), at every plant step: the robot's total horizontal contact force and the
    contact-results ZMP; the mean momentum rate; at every controller tick the estimator's F/T ZMP minus the true one."""
    cfg = apply_overrides(load_scenario(resolve_scenario_path("walk")), [f"ik.servo_interpolation={interpolate}"])
    loop = build_closed_loop(cfg)
    sim = Simulator(loop.diagram)
    root = sim.get_mutable_context()
    pc = loop.plant.GetMyContextFromRoot(root)
    sim.Initialize()
    sim.AdvanceTo(3.0)
    robot = [loop.robot.instance]
    v0 = loop.plant.CalcCenterOfMassTranslationalVelocityInWorld(pc, robot)[0]
    fx, ztrue, times = [], [], []
    for k in range(1, 2001):
        sim.AdvanceTo(3.0 + k * H)
        cr = loop.plant.get_contact_results_output_port().Eval(pc)
        n, f = np.zeros(3), np.zeros(3)
        for i in range(cr.num_point_pair_contacts()):
            info = cr.point_pair_contact_info(i)
            force = -info.contact_force()  # on the robot: body B is the world (the floor)
            n += np.cross(info.contact_point(), force)
            f += force
        fx.append(f[0])
        ztrue.append(-n[1] / f[2])
        times.append(root.get_time())
    momentum_rate = loop.robot.mass * (loop.plant.CalcCenterOfMassTranslationalVelocityInWorld(pc, robot)[0] - v0) / 2.0
    log = loop.logger.data()
    t_log, zmp = log[0], log[1]["est.zmp"][:, 0]
    times = np.array(times)
    tick = np.isin(np.round(times / H).astype(int) % 2, [0])
    z_ft = np.interp(times[tick], t_log, zmp)
    return np.array(fx), momentum_rate, z_ft - np.array(ztrue)[tick]


@pytest.mark.slow
def test_without_interpolation_the_force_ripple_biases_the_sampled_zmp():
    fx_held, rate_held, zerr_held = _walk_forces(False)
    fx, rate, zerr = _walk_forces(True)
    # the PD torque alternates between the two plant steps of a tick: the horizontal force does too
    ripple_held = abs(fx_held[0::2].mean() - fx_held[1::2].mean())
    ripple = abs(fx[0::2].mean() - fx[1::2].mean())
    assert ripple_held > 4.0 and ripple < 0.25 * ripple_held
    # averaged over both phases the force is the robot's momentum rate (m dv / T) in either case
    assert fx_held.mean() == pytest.approx(rate_held, abs=0.5) and fx.mean() == pytest.approx(rate, abs=0.5)
    # the F/T ZMP the controller samples once per tick: biased forward by the ripple, unbiased with interpolation
    assert zerr_held.mean() > 0.003
    assert abs(zerr.mean()) < 0.001
