"""ServoTargetInterpolator: the held IK targets moved along their velocities to the end of each plant step, and what
it is for: without it the PD torque alternates between the two plant steps of a tick and the F/T readings the
controller samples once per tick are biased while walking."""

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import PdControllerGains, RevoluteJoint, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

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


class _RampTargets(LeafSystem):
    """A stand-in for the IK: every DT it holds the ramp q(t) = V t at the end of its tick, q(t_k + DT), and V."""

    V = 1.0

    def __init__(self):
        super().__init__()
        self._x = self.DeclareDiscreteState(BasicVector([0.0, 0.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(DT, 0.0, self._update)
        self.DeclareStateOutputPort("desired_state", self._x)

    def _update(self, context, state):
        state.get_mutable_vector(0).SetFromVector([self.V * (context.get_time() + DT), self.V])


def _ramp_run(interpolate: bool, kp: float = 1e4, kd: float = 100.0) -> tuple[np.ndarray, np.ndarray]:
    """One PD-actuated revolute joint (SAP, H) following the ramp, once the start-up transient has died out (no gravity,
    no load: following the ramp needs no torque): its net actuation at 20 consecutive plant steps, and how far it lags
    the ramp at the end of each step."""
    b = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=H, discrete_contact_approximation="sap"), b)
    body = plant.AddRigidBody("link", SpatialInertia.SolidSphereWithMass(1.0, 0.1))
    joint = plant.AddJoint(RevoluteJoint("joint", plant.world_frame(), body.body_frame(), [0.0, 0.0, 1.0]))
    plant.AddJointActuator("motor", joint).set_controller_gains(PdControllerGains(p=kp, d=kd))
    plant.Finalize()
    ramp = b.AddSystem(_RampTargets())
    instance = body.model_instance()
    if interpolate:
        servo = b.AddSystem(ServoTargetInterpolator(1, DT, H))
        b.Connect(ramp.get_output_port(), servo.get_input_port())
        b.Connect(servo.get_output_port(), plant.get_desired_state_input_port(instance))
    else:
        b.Connect(ramp.get_output_port(), plant.get_desired_state_input_port(instance))
    diagram = b.Build()
    sim = Simulator(diagram)
    pc = plant.GetMyContextFromRoot(sim.get_mutable_context())
    plant.get_actuation_input_port(instance).FixValue(pc, [0.0])
    sim.Initialize()
    torques, lag = [], []
    for n in range(1, 221):  # whole plant steps (event times are n H)
        sim.AdvanceTo(n * H)
        if n > 200:
            torques.append(plant.get_net_actuation_output_port().Eval(pc)[0])
            lag.append(_RampTargets.V * n * H - plant.GetPositions(pc)[0])
    return np.array(torques), np.array(lag)


def test_on_a_constant_velocity_ramp_the_interpolated_targets_are_followed_without_torque_or_lag():
    """Pins the phase: Drake's discrete solver applies the PD law at the end of the step, so the target must be the
    configuration at the end of the step. Held, the targets alternate between one step late and on time, and the
    joint's torque alternates in sign from one plant step to the next."""
    held, _ = _ramp_run(False)
    assert np.all(np.abs(held) > 0.1) and np.all(held[1:] * held[:-1] < 0.0)
    torque, lag = _ramp_run(True)
    assert np.abs(torque).max() < 1e-3 * np.abs(held).mean()
    # on time: at the end of every step the joint is on the ramp (a target late by one step would lag by V H = 1 mrad)
    assert np.abs(lag).max() < 1e-3 * _RampTargets.V * H


def test_invalid_periods_raise():
    with pytest.raises(ValueError, match="must be > 0"):
        ServoTargetInterpolator(1, 0.0, H)
    with pytest.raises(ValueError, match="must divide"):
        ServoTargetInterpolator(1, 0.002, 0.0015)
    with pytest.raises(ValueError, match="must divide"):
        ServoTargetInterpolator(1, 0.002, 0.004)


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
        world = loop.plant.world_body().index()
        for i in range(cr.num_point_pair_contacts()):
            info = cr.point_pair_contact_info(i)  # contact_force() acts on body B: the robot's is -it if B is the floor
            force = -info.contact_force() if info.bodyB_index() == world else info.contact_force()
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
