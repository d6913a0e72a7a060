"""HandImpedanceControl: a step in force error gives the steady offset K_f e / K with the specified second-order
(plus wrench filter) response, in the hand frame; moments do not move the hands (K_f = 0); inactive hands hold."""

import math

import numpy as np
import pytest
import scipy.signal
from pydrake.systems.analysis import Simulator

from lomanip.config import ConfigError, HandImpedanceConfig
from lomanip.spatial import orientation_error, rotation_rpy
from lomanip.systems.block import as_block
from lomanip.systems.hand_impedance import HandImpedanceControl

DT = 0.002


def hand_system(cfg=None, yaw=0.0, measured_force=(0.0, 0.0, 0.0), measured_moment=(0.0, 0.0, 0.0), planned=None,
                active=(1.0, 1.0)):
    """The block alone with fixed inputs: both hands at yaw ``yaw``, the left hand measuring the given wrench."""
    sys = as_block("impedance", HandImpedanceControl(cfg or HandImpedanceConfig(), DT))
    ctx = sys.CreateDefaultContext()
    poses = {"left": [0.3, 0.2, 1.0, 0.0, 0.0, yaw], "right": [0.3, -0.2, 1.0, 0.0, 0.0, yaw]}
    for h in ("left", "right"):
        sys.GetInputPort(f"{h}_hand_pose").FixValue(ctx, poses[h])
        sys.GetInputPort(f"{h}_hand_wrench").FixValue(ctx, np.zeros(6) if planned is None else planned)
    meas = np.zeros(18)
    meas[0:3] = poses["left"][:3]
    meas[3:6] = measured_moment
    meas[6:9] = measured_force
    meas[9:12] = poses["right"][:3]
    sys.GetInputPort("hand_wrenches").FixValue(ctx, meas)
    sys.GetInputPort("hands_active").FixValue(ctx, list(active))
    sim = Simulator(sys, ctx)
    sim.Initialize()
    return sys, sim, np.array(poses["left"])


def command(sys, sim, hand="left"):
    return sys.GetOutputPort(f"{hand}_hand_pose_command").Eval(sim.get_context()).copy()


def test_step_force_error_gives_steady_offset_kf_over_k_along_the_error():
    cfg = HandImpedanceConfig()
    e = np.array([-12.0, 5.0, 0.0])  # measured minus planned, world: pushed back harder and to the left
    sys, sim, ref = hand_system(cfg, yaw=math.radians(30.0), measured_force=e)
    sim.AdvanceTo(15.0)  # the slow pole of M s^2 + D s + K is -1.01 /s
    moved = command(sys, sim)[:3] - ref[:3]
    expected = np.asarray(cfg.wrench_gain[3:]) / np.asarray(cfg.spring[3:]) * e  # K_f e / K (isotropic gains)
    np.testing.assert_allclose(moved, expected, atol=1e-6)
    np.testing.assert_allclose(command(sys, sim)[3:], ref[3:], atol=1e-12)  # orientation unchanged
    # the offsets output is in the (yawed) hand frame
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    offsets = sys.GetOutputPort("offsets").Eval(sim.get_context())
    np.testing.assert_allclose(offsets[3:6], R.T @ expected, atol=1e-6)
    # the right hand, measuring what it planned, does not move
    np.testing.assert_allclose(command(sys, sim, "right")[:3], [0.3, -0.2, 1.0], atol=1e-12)


def test_step_response_is_the_specified_second_order_system_behind_the_wrench_filter():
    cfg = HandImpedanceConfig()
    e = 20.0
    sys, sim, ref = hand_system(cfg, measured_force=(e, 0.0, 0.0))
    M, D, K, Kf, T = cfg.mass[3], cfg.damper[3], cfg.spring[3], cfg.wrench_gain[3], cfg.wrench_filter_period
    model = scipy.signal.lti([Kf], np.polymul([T, 1.0], [M, D, K]))
    times = np.arange(0.0, 1.5, 0.01)
    _, y_model = scipy.signal.step(model, T=times)
    y = []
    for t in times:
        sim.AdvanceTo(t)
        y.append(command(sys, sim)[0] - ref[0])
    y = np.array(y)
    final = Kf * e / K
    # within 1 % of the continuous model (the 2 ms discretisation is the difference): tight enough that a wrench
    # filter of 0.02 s instead of 0.05 s fails it
    assert np.max(np.abs(y - e * y_model)) < 0.01 * final
    # overdamped (zeta = D / 2 sqrt(K M) = 5): no overshoot; 63 % of the way after roughly D / K + T s
    assert y.max() <= final * (1 + 1e-6)
    t63 = times[np.argmax(y >= 0.632 * final)]
    assert t63 == pytest.approx(D / K + T, rel=0.15)


def test_moments_do_not_move_the_hands_and_inactive_hands_hold():
    sys, sim, ref = hand_system(measured_moment=(3.0, -2.0, 1.0))
    sim.AdvanceTo(1.0)
    np.testing.assert_allclose(command(sys, sim), ref, atol=1e-12)  # angular K_f = 0
    sys, sim, ref = hand_system(measured_force=(-30.0, 0.0, 0.0), active=(0.0, 1.0))
    sim.AdvanceTo(1.0)
    np.testing.assert_allclose(command(sys, sim), ref, atol=1e-12)
    np.testing.assert_allclose(sys.GetOutputPort("offsets").Eval(sim.get_context()), 0.0)


def test_planned_wrench_is_not_an_error_and_offsets_are_capped():
    planned = np.array([0.0, 0.0, 0.0, -25.0, 0.0, 0.0])
    sys, sim, ref = hand_system(measured_force=(-25.0, 0.0, 0.0), planned=planned)
    sim.AdvanceTo(10.0)  # (after the wrench filter's start from zero has died out: slow pole K / D = 1 s)
    np.testing.assert_allclose(command(sys, sim), ref, atol=1e-5)
    cfg = HandImpedanceConfig(max_offset=0.02)
    sys, sim, ref = hand_system(cfg, measured_force=(-500.0, 0.0, 0.0))
    sim.AdvanceTo(2.0)
    assert command(sys, sim)[0] - ref[0] == pytest.approx(-0.02, abs=1e-9)


@pytest.mark.parametrize("field,value,match", [("mass", [0.0] * 6, "hand_impedance.mass"),
                                               ("spring", [1.0] * 5, "hand_impedance.spring"),
                                               ("max_offset", 0.0, "hand_impedance.max_offset")])
def test_bad_config_names_the_field(field, value, match):
    with pytest.raises(ConfigError, match=match):
        HandImpedanceControl(HandImpedanceConfig(**{field: value}), DT)


def test_with_an_angular_gain_a_moment_error_turns_the_hand_by_kf_over_k():
    """The rotation path: angular K_f = 1 and a yaw-moment error of 4 N m give the steady yaw offset n / K about the
    hand's own z axis (here the world's: the hand is yawed 30 deg, which R^T e and R exp(p) must respect)."""
    cfg = HandImpedanceConfig(wrench_gain=[1.0] * 6)
    sys, sim, ref = hand_system(cfg, yaw=math.radians(30.0), measured_moment=(0.0, 0.0, 4.0))
    sim.AdvanceTo(15.0)
    expected = 4.0 / cfg.spring[2]
    np.testing.assert_allclose(command(sys, sim)[3:], [0.0, 0.0, math.radians(30.0) + expected], atol=1e-6)
    np.testing.assert_allclose(command(sys, sim)[:3], ref[:3], atol=1e-12)  # no force error: no translation
    # a roll-moment error in world x, for the 30 deg yawed hand, is a rotation about world x as well
    sys, sim, ref = hand_system(cfg, yaw=math.radians(30.0), measured_moment=(2.0, 0.0, 0.0))
    sim.AdvanceTo(15.0)
    turned = orientation_error(command(sys, sim)[3:], rotation_rpy(ref[3:]))  # world-frame rotation from ref
    np.testing.assert_allclose(turned, [2.0 / cfg.spring[0], 0.0, 0.0], atol=1e-6)
