"""DcmStabilizer on reduced models: the closed-loop DCM error dynamics (23), force-error compensation (section V-B4),
the net foot wrench (28)."""

import numpy as np
import pytest
import scipy.linalg

from lomanip import dcm_control as dc
from lomanip.config import StConfig
from lomanip.diagram import build_reduced_loop
from lomanip.dynamics import GRAVITY, omega, wrench_zmp, zmp_scale_offset_arrays
from lomanip.layouts import pack_hand_wrenches
from lomanip.systems.block import as_block
from lomanip.systems.stabilizer import DcmStabilizer, NetFootWrench

M, H = 62.4, 0.825
W = omega(H)
RHO = 20.0


def vertical_hand_load(kappa):
    """Both hands pulled vertically at the CoM's x, y: scale kappa, zero offset."""
    fz = (1.0 - kappa) * M * GRAVITY / 2
    p = np.array([[0.0, 0.0, 0.9], [0.0, 0.0, 0.9]])
    f = np.array([[0.0, 0.0, fz], [0.0, 0.0, fz]])
    return lambda t: (p, np.zeros((2, 3)), f)


def closed_form_23(kappa, k_tilde, x0, times):
    ki, kp, kd = k_tilde
    A = np.array(
        [[0, 1, 0], [0, 0, 1], [-kappa * RHO * W * ki, RHO * W * (1 - kappa * kp), W - RHO - kappa * RHO * W * kd]]
    )  # eq. (23)
    return np.array([scipy.linalg.expm(A * t) @ x0 for t in times])


def dcm_response(kappa, dt, scale=True, duration=2.0):
    st = StConfig(k_p=2.0, k_i=1.0, k_d=0.2, zmp_lag_rho=RHO, integral_limit=10.0, scale_gains_by_kappa=scale)
    xi0 = 0.01  # initial DCM error, ZMP on its desired value
    loop = build_reduced_loop(st, dt, M, H, RHO, vertical_hand_load(kappa), kappa_desired=kappa, com_vel0=(xi0 * W, 0))
    log = loop.simulate(duration)
    return st, log, np.array([0.0, xi0, W * xi0])


@pytest.mark.parametrize("kappa", [0.6, 1.0, 1.4])
def test_dcm_error_follows_closed_form_23(kappa):
    st, log, x0 = dcm_response(kappa, dt=0.0005)
    k_tilde = np.array([st.k_i, st.k_p, st.k_d]) / kappa  # (25)
    cf = closed_form_23(kappa, k_tilde, x0, log.time)
    xi = log["plant.dcm"][:, 0]
    assert np.abs(xi - cf[:, 1]).max() / np.abs(cf[:, 1]).max() < 1e-3
    np.testing.assert_allclose(log["st.dcm_error"][:, 0], xi, atol=1e-12)  # the ST sees xi_bar' = xi^a - xi^d


def test_response_depends_on_kappa_only_through_k_tilde():
    """With the gains (25) the three responses coincide; with unscaled gains they do not."""
    scaled = [dcm_response(k, dt=0.002)[1]["plant.dcm"][:, 0] for k in (0.6, 1.0, 1.4)]
    unscaled = [dcm_response(k, dt=0.002, scale=False)[1]["plant.dcm"][:, 0] for k in (0.6, 1.0, 1.4)]
    peak = np.abs(scaled[1]).max()
    assert max(np.abs(s - scaled[1]).max() for s in scaled) < 1e-9 * peak
    assert min(np.abs(unscaled[i] - unscaled[1]).max() for i in (0, 2)) > 0.05 * peak
    # at the controller's 2 ms period the sampled loop is still within 0.3 % of the continuous closed form
    st, log, x0 = dcm_response(1.0, dt=0.002)
    cf = closed_form_23(1.0, np.array([st.k_i, st.k_p, st.k_d]), x0, log.time)[:, 1]
    assert np.abs(scaled[1] - cf).max() / np.abs(cf).max() < 3e-3


def test_sampled_loop_converges_to_the_closed_form_at_first_order_in_the_period():
    """The deviation of the sampled loop from the continuous closed form (23) halves with the controller period:
    the discretisation is the only difference."""
    errs = []
    for dt in (0.0005, 0.001, 0.002):
        st, log, x0 = dcm_response(1.0, dt=dt)
        cf = closed_form_23(1.0, np.array([st.k_i, st.k_p, st.k_d]), x0, log.time)[:, 1]
        errs.append(np.abs(log["plant.dcm"][:, 0] - cf).max() / np.abs(cf).max())
    assert errs[1] / errs[0] == pytest.approx(2.0, rel=0.1), errs
    assert errs[2] / errs[1] == pytest.approx(2.0, rel=0.1), errs


# ------------------------------------------------------------------------------------------ force-error compensation
PERIODS = (2.0, 5.0, 10.0)
CYCLES = (3, 2, 2)
T0 = 1.0


def windows():
    out, t = [], T0
    for period, n in zip(PERIODS, CYCLES):
        out.append((period, t, t + n * period))
        t += n * period
    return out


def sinusoid_disturbance(amplitude=30.0, height=0.9):
    """+-30 N per hand along x at 0.9 m height: gamma_bar^a = +-2 * 0.9 * 30 / (m g) = +-8.8 cm."""
    win = windows()
    p = np.array([[0.3, 0.25, height], [0.3, -0.25, height]])

    def fn(t):
        fx = 0.0
        for period, t0, t1 in win:
            if t0 <= t < t1:
                fx = amplitude * np.sin(2 * np.pi * (t - t0) / period)
        return p, np.zeros((2, 3)), np.array([[fx, 0, 0], [fx, 0, 0]])

    return fn


def fitted_amplitude(t, y, period):
    basis = np.stack([np.sin(2 * np.pi * t / period), np.cos(2 * np.pi * t / period), np.ones_like(t)], axis=1)
    c = np.linalg.lstsq(basis, y, rcond=None)[0]
    return float(np.hypot(c[0], c[1]))


@pytest.fixture(scope="module")
def compensation_runs():
    duration = windows()[-1][2]
    runs = {}
    for on in (True, False):
        st = StConfig(zmp_lag_rho=RHO, force_error_compensation=on)  # the paper's gains: k_p = 1.25, k_i = k_d = 0
        loop = build_reduced_loop(st, 0.002, M, H, RHO, sinusoid_disturbance())
        runs[on] = loop.simulate(duration)
    return runs


@pytest.mark.parametrize("period", PERIODS)
def test_force_error_compensation_reduces_dcm_and_com_errors(compensation_runs, period):
    rms = {}
    for on, log in compensation_runs.items():
        _, t0, t1 = next(w for w in windows() if w[0] == period)
        m = (log.time >= t0) & (log.time < t1)
        xi_err = log["plant.dcm"][m, 0] - 0.0  # against the PG's DCM (0), not the modified one
        c_err = log["plant.com"][m, 0] - 0.0
        rms[on] = (np.sqrt(np.mean(xi_err**2)), np.sqrt(np.mean(c_err**2)))
    assert rms[False][0] >= 3.0 * rms[True][0], rms
    assert rms[False][1] >= 3.0 * rms[True][1], rms


def test_gamma_split_goes_to_com_strategy_slow_and_zmp_strategy_fast(compensation_runs):
    log = compensation_runs[True]
    share = {}
    for period, t0, t1 in windows():
        m = (log.time >= t0 + period) & (log.time < t1)  # skip the first cycle's transient
        t = log.time[m]
        amp = fitted_amplitude(t, log["st.gamma_error"][m, 0], period)
        share[period] = (
            fitted_amplitude(t, log["st.gamma_error_low"][m, 0], period) / amp,
            fitted_amplitude(t, log["st.gamma_error_high"][m, 0], period) / amp,
        )
        assert amp == pytest.approx(2 * 0.9 * 30 / (M * GRAVITY), rel=0.05)
    assert share[10.0][0] >= 0.8, share
    assert share[2.0][1] >= 0.8, share
    # each share is the first-order split's gain at the disturbance's frequency (T = gamma_split_period = 1 s):
    # low 1 / |1 + j w T|, high w T / |1 + j w T| (10 s: 0.847 / 0.531, 5 s: 0.623 / 0.782, 2 s: 0.303 / 0.953)
    T = StConfig().gamma_split_period
    for period, (low, high) in share.items():
        wt = 2 * np.pi / period * T
        assert low == pytest.approx(1 / np.hypot(1, wt), rel=0.03), (period, share)
        assert high == pytest.approx(wt / np.hypot(1, wt), rel=0.03), (period, share)


def test_compensation_off_leaves_steady_error_of_the_uncompensated_loop(compensation_runs):
    """Without compensation, a slow disturbance gamma_bar gives the DCM error gamma_bar / (k_p - 1) (k_p = 1.25: 4x)."""
    log = compensation_runs[False]
    period, t0, t1 = windows()[-1]
    m = (log.time >= t0 + period) & (log.time < t1)
    ratio = fitted_amplitude(log.time[m], log["plant.dcm"][m, 0], period) / fitted_amplitude(
        log.time[m], log["st.gamma_error"][m, 0], period
    )
    s = 2j * np.pi / period  # DCM error / gamma_bar transfer function of the loop (14), (15), (26)
    expected = abs(W * (s + RHO) / (s**2 + (RHO - W) * s + W * RHO * (1.25 - 1.0)))
    assert ratio == pytest.approx(expected, rel=0.05)


# ------------------------------------------------------------------------------------------ net foot wrench (28)
def net_wrench(zmp_c, com, p, n, f):
    """NetFootWrench alone, fed kappa^a, gamma^a of the hand wrenches as the ForceErrorFilter computes them."""
    kappa, gamma = zmp_scale_offset_arrays(M, p, f, n, 0.0)
    sys = as_block("net_wrench", NetFootWrench(M, W))
    ctx = sys.CreateDefaultContext()
    sys.GetInputPort("zmp_command").FixValue(ctx, zmp_c)
    sys.GetInputPort("com").FixValue(ctx, com)
    sys.GetInputPort("hand_wrenches").FixValue(ctx, pack_hand_wrenches(p, n, f))
    sys.GetInputPort("kappa_measured").FixValue(ctx, [kappa])
    sys.GetInputPort("gamma_measured").FixValue(ctx, gamma)
    return sys.GetOutputPort("net_wrench").Eval(ctx), kappa, gamma


def test_net_wrench_without_hand_forces():
    com = np.array([0.03, -0.02, H])
    zero = np.zeros((2, 3))
    # command ZMP below the CoM: ddc = 0, f = m g, CoP below the CoM
    w, _, _ = net_wrench(com[:2], com, zero, zero, zero)
    np.testing.assert_allclose(w[3:], [0, 0, M * GRAVITY], rtol=1e-12)
    np.testing.assert_allclose(wrench_zmp(w[:3], w[3:]), com[:2], atol=1e-12)
    # a command ZMP behind the CoM accelerates it forward: f_x = m omega^2 (c - z)
    w, _, _ = net_wrench(com[:2] - [0.02, 0.0], com, zero, zero, zero)
    assert w[3] == pytest.approx(M * W**2 * 0.02, rel=1e-12)


def test_net_wrench_saturates_a_vanishing_measured_kappa():
    """Hands carrying (almost) the robot's weight drive kappa^a to 0, where (4) divides by nothing: the block uses
    KAPPA_MIN instead and stays finite, with the CoM acceleration of kappa = KAPPA_MIN."""
    from lomanip.dynamics import KAPPA_MIN

    com = np.array([0.0, 0.0, H])
    sys = as_block("net_wrench", NetFootWrench(M, W))
    ctx = sys.CreateDefaultContext()
    z_c = np.array([0.02, 0.0])
    sys.GetInputPort("zmp_command").FixValue(ctx, z_c)
    sys.GetInputPort("com").FixValue(ctx, com)
    sys.GetInputPort("hand_wrenches").FixValue(ctx, np.zeros(18))
    sys.GetInputPort("gamma_measured").FixValue(ctx, [0.0, 0.0])
    for kappa in (0.0, -0.2, KAPPA_MIN):
        sys.GetInputPort("kappa_measured").FixValue(ctx, [kappa])
        w = sys.GetOutputPort("net_wrench").Eval(ctx)
        assert np.all(np.isfinite(w))
        # (4) at kappa = KAPPA_MIN: ddc_x = omega^2 (c_x - KAPPA_MIN z_x)
        assert w[3] == pytest.approx(M * W**2 * (0.0 - KAPPA_MIN * z_c[0]), rel=1e-12)


def test_net_wrench_with_hand_forces_balances_newton_euler():
    rng = np.random.default_rng(7)
    for _ in range(50):
        com = np.array([*rng.uniform(-0.1, 0.1, 2), H])
        zmp_c = rng.uniform(-0.1, 0.1, 2)
        p = rng.uniform([0.1, -0.4, 0.7], [0.5, 0.4, 1.1], (2, 3))
        n = rng.uniform(-5, 5, (2, 3))
        f = rng.uniform(-60, 60, (2, 3))
        w, kappa, gamma = net_wrench(zmp_c, com, p, n, f)
        acc = np.asarray(dc.realised_com_acc(com, zmp_c, kappa, gamma, W))
        # feet + hands reproduce m (ddc + g) ...
        total = w[3:] + f.sum(axis=0)
        np.testing.assert_allclose(total, M * (acc + [0, 0, GRAVITY]), rtol=1e-9, atol=1e-9)
        # ... with zero angular momentum rate about the measured CoM
        moment_c = (w[:3] - np.cross(com, w[3:])) + (np.cross(p - com, f) + n).sum(axis=0)
        assert np.abs(moment_c).max() < 1e-9 * M * GRAVITY
        # and the feet's CoP is the command ZMP
        np.testing.assert_allclose(wrench_zmp(w[:3], w[3:]), zmp_c, atol=1e-9)


def test_stabilizer_diagram_wires_the_net_wrench_to_its_command_zmp():
    """Through the whole DcmStabilizer: the CoP of its net wrench is its own command ZMP."""
    st = StConfig(hand_wrench_filter_period=0.0, zmp_lag_rho=RHO)
    sys = DcmStabilizer(st, 0.002, M, W, RHO)
    ctx = sys.CreateDefaultContext()
    p = np.array([[0.3, 0.25, 0.9], [0.3, -0.25, 0.9]])
    f = np.array([[-30.0, 0, 20], [-30.0, 0, 20]])
    values = {"com_desired": [0.05, 0, H], "com_vel_desired": [0, 0, 0], "com_acc_desired": [0, 0, 0],
              "kappa_desired": [1], "gamma_desired": [0, 0], "com": [0.06, 0.01, H], "com_vel": [0.02, 0, 0],
              "zmp": [0.01, 0], "zmp_desired": [0.0, 0.0], "hand_wrenches": pack_hand_wrenches(p, np.zeros((2, 3)), f),
              "zmp_command_offset": [0.0, 0.0]}
    for k, v in values.items():
        sys.GetInputPort(k).FixValue(ctx, v)
    w = sys.GetOutputPort("net_wrench").Eval(ctx)
    z_c = sys.GetOutputPort("zmp_command").Eval(ctx)
    np.testing.assert_allclose(wrench_zmp(w[:3], w[3:]), z_c, atol=1e-12)
    np.testing.assert_allclose(w[3:] + f.sum(axis=0), M * (np.asarray(dc.realised_com_acc(
        np.array(values["com"]), z_c, *zmp_scale_offset_arrays(M, p, f, np.zeros((2, 3)), 0.0), W)) + [0, 0, GRAVITY]))


def test_a_planned_wrench_ramp_the_hands_follow_exactly_is_no_force_error():
    """The measured wrenches are low-passed (0.05 s) before gamma^a is formed; the PG's gamma^d, kappa^d go through
    the same filter, so hands that follow a planned ramp exactly give gamma_bar = 0 (with gamma^d unfiltered the
    filter's lag would read as an error of about -T dgamma^d/dt)."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer, LogVectorOutput, TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    dt = 0.002
    p = np.array([[0.3, 0.25, 0.9], [0.3, -0.25, 0.9]])
    z_d = np.array([0.04, 0.01])
    times = np.array([0.0, 0.5, 1.5, 3.0])  # no load, a 1 s ramp to -30 N x and +40 N z per hand, hold
    scale = np.array([0.0, 0.0, 1.0, 1.0])
    f_full = np.array([[-30.0, 0, 40], [-30.0, 0, 40]])
    wrench = np.stack([pack_hand_wrenches(p, np.zeros((2, 3)), a * f_full) for a in scale], axis=1)
    kg = [zmp_scale_offset_arrays(M, p, a * f_full, np.zeros((2, 3)), 0.0) for a in scale]  # linear in the force
    desired = np.array([[g[0], g[1], k] for k, g in kg]).T
    b = DiagramBuilder()
    st_sys = b.AddSystem(DcmStabilizer(StConfig(zmp_lag_rho=RHO), dt, M, W, RHO))
    hw = b.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, wrench)))
    des = b.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, desired)))
    split = b.AddSystem(Demultiplexer([2, 1]))
    b.Connect(hw.get_output_port(), st_sys.GetInputPort("hand_wrenches"))
    b.Connect(des.get_output_port(), split.get_input_port(0))
    b.Connect(split.get_output_port(0), st_sys.GetInputPort("gamma_desired"))
    b.Connect(split.get_output_port(1), st_sys.GetInputPort("kappa_desired"))
    fixed = {"com_desired": [0.05, 0, H], "com_vel_desired": [0, 0, 0], "com_acc_desired": [0, 0, 0], "com": [0.05, 0, H],
             "com_vel": [0, 0, 0], "zmp": z_d, "zmp_desired": z_d, "zmp_command_offset": [0, 0]}
    for name, value in fixed.items():
        b.Connect(b.AddSystem(ConstantVectorSource(np.asarray(value, float))).get_output_port(),
                  st_sys.GetInputPort(name))
    err_log = LogVectorOutput(st_sys.GetOutputPort("gamma_error"), b, dt)
    gam_log = LogVectorOutput(st_sys.GetOutputPort("gamma_measured"), b, dt)
    diagram = b.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(2.5)
    ctx = sim.get_context()
    err = err_log.FindLog(ctx).data()
    gamma = gam_log.FindLog(ctx).data()
    # the load is real: gamma^a_x moves by 2 (0.9 x 30 + 0.3 x 40) / (M g) = 12.7 cm over the 1 s ramp
    assert abs(gamma[0, -1] - kg[-1][1][0]) < 1e-9 and abs(kg[-1][1][0]) > 0.12
    assert np.abs(err).max() < 1e-6, np.abs(err).max()  # both sides lag alike: no error during the ramp


# ------------------------------------------------------------------------------------------ subsystems alone
def test_force_error_filter_step_response_and_clamp():
    from lomanip.systems.stabilizer import ForceErrorFilter

    dt, T = 0.002, 1.0
    sys = as_block("force_error", ForceErrorFilter(M, dt, T, limit=0.1))
    ctx = sys.CreateDefaultContext()
    # 40 N backward per hand at 0.9 m: gamma^a_x = 2 * 0.9 * -40 / (m g), planned gamma^d_x = -0.05
    p = np.array([[0.3, 0.2, 0.9], [0.3, -0.2, 0.9]])
    f = np.array([[-40.0, 0, 0], [-40.0, 0, 0]])
    sys.GetInputPort("hand_wrenches").FixValue(ctx, pack_hand_wrenches(p, np.zeros((2, 3)), f))
    sys.GetInputPort("gamma_desired").FixValue(ctx, [-0.05, 0.0])
    sys.GetInputPort("kappa_desired").FixValue(ctx, [1.0])
    sys.GetInputPort("zmp_desired").FixValue(ctx, [0.3, -0.1])  # irrelevant while kappa^a = kappa^d
    gamma_a = 2 * 0.9 * -40 / (M * GRAVITY)
    err = gamma_a + 0.05
    np.testing.assert_allclose(sys.GetOutputPort("gamma_measured").Eval(ctx), [gamma_a, 0], rtol=1e-12)
    assert sys.GetOutputPort("kappa_measured").Eval(ctx)[0] == 1.0
    np.testing.assert_allclose(sys.GetOutputPort("gamma_error").Eval(ctx), [err, 0], rtol=1e-12)
    for k in range(1, 501):  # 1 s
        low = sys.GetOutputPort("gamma_error_low").Eval(ctx)[0]
        high = sys.GetOutputPort("gamma_error_high").Eval(ctx)[0]
        assert low == pytest.approx(err * (1 - np.exp(-k * dt / T)), rel=1e-9)  # T dy/dt = x - y, exact, from 0
        assert low + high == pytest.approx(err, rel=1e-12)  # (17)
        ctx.SetDiscreteState(sys.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value())
    # a large error is clamped to the limit on both parts; the filter itself runs unclamped (as mc_rtc's)
    sys.GetInputPort("gamma_desired").FixValue(ctx, [1.0, 0.0])
    assert sys.GetOutputPort("gamma_error_high").Eval(ctx)[0] == pytest.approx(-0.1)
    for _ in range(500):
        ctx.SetDiscreteState(sys.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value())
    unclamped = sys.GetOutputPort("gamma_error_low_unclamped").Eval(ctx)[0]
    assert unclamped < -0.5  # well past the limit
    assert sys.GetOutputPort("gamma_error_low").Eval(ctx)[0] == -0.1
    assert sys.GetOutputPort("gamma_error_high").Eval(ctx)[0] == -0.1  # err - low_unclamped = -0.4 on its own


def test_dcm_feedback_law_for_known_inputs():
    from lomanip.systems.stabilizer import DcmFeedback

    st = StConfig(k_p=1.5, k_i=0.3, k_d=0.1, zmp_lag_rho=RHO)
    kappa = 0.8
    values = {"com_desired": [0.02, 0.01, H], "com_vel_desired": [0.1, 0.0, 0.0], "com_acc_desired": [0.3, 0.2, 0.0],
              "zmp_desired": [0.01, 0.0], "kappa_desired": [kappa], "gamma_desired": [0.03, 0.0],
              "com": [0.025, 0.012, H], "com_vel": [0.12, -0.01, 0.0], "zmp": [0.015, 0.002],
              "gamma_error": [0.02, 0.01], "gamma_error_low": [0.015, 0.004], "gamma_error_high": [0.005, 0.006],
              "gamma_error_high_rate": [0.02, -0.01], "zmp_command_offset": [0.0, 0.0]}
    # a consistent PG state: ddc^d = omega^2 (c^d - kappa z^d + gamma^d), eq. (4)
    values["com_acc_desired"] = [*(W**2 * (np.array([0.02, 0.01]) - kappa * np.array([0.01, 0.0]) + [0.03, 0.0])), 0]
    v = {k: np.array(x, float) for k, x in values.items()}
    for on in (True, False):
        st.force_error_compensation = on
        sys = as_block("dcm_feedback", DcmFeedback(st, 0.002, W, RHO))
        ctx = sys.CreateDefaultContext()
        ctx.SetDiscreteState([0.004, -0.002])  # integral
        for k, x in values.items():
            sys.GetInputPort(k).FixValue(ctx, x)
        s = 1.0 if on else 0.0
        low, high, rate_h = s * v["gamma_error_low"], s * v["gamma_error_high"], s * v["gamma_error_high_rate"]
        xi_d = v["com_desired"][:2] + v["com_vel_desired"][:2] / W
        xi_a = v["com"][:2] + v["com_vel"][:2] / W
        err = xi_a - (xi_d - low)  # (19b)
        # (14) with the measured ZMP and the ForceErrorFilter's gamma_bar (not gamma^a - gamma^d: origin-free)
        rate = W * ((xi_a - xi_d) - kappa * (v["zmp"] - v["zmp_desired"]) + v["gamma_error"])
        z_c = (v["zmp_desired"] + (1.5 * err + 0.3 * np.array([0.004, -0.002]) + 0.1 * rate) / kappa
               + high / kappa + rate_h / (kappa * RHO))  # (26)
        np.testing.assert_allclose(sys.GetOutputPort("dcm_error").Eval(ctx), err, rtol=1e-12)
        np.testing.assert_allclose(sys.GetOutputPort("zmp_command").Eval(ctx), z_c, rtol=1e-12)
        np.testing.assert_allclose(sys.GetOutputPort("com_target").Eval(ctx), [0.02 - low[0], 0.01 - low[1], H])
        acc = sys.GetOutputPort("com_acc_command").Eval(ctx)
        # (27a) and (27b) agree
        np.testing.assert_allclose(acc[:2], W**2 * (v["com_desired"][:2] - kappa * z_c + v["gamma_desired"]))
        pid = 1.5 * err + 0.3 * np.array([0.004, -0.002]) + 0.1 * rate
        np.testing.assert_allclose(acc[:2], v["com_acc_desired"][:2] - W**2 * pid - W**2 * high - W**2 / RHO * rate_h)
        # integral update: from (0.004, -0.002) it integrates the error; at the limit, anti-windup holds it there
        new = sys.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value()
        np.testing.assert_allclose(new, [0.004, -0.002] + 0.002 * err, rtol=1e-12)
        start = st.integral_limit - 1e-6  # just below the limit, the error pushing outwards
        ctx.SetDiscreteState(np.sign(err) * start)
        new = sys.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value()
        assert start + 0.002 * np.abs(err).min() > st.integral_limit  # the step would overshoot the limit
        np.testing.assert_array_equal(new, np.sign(err) * st.integral_limit)


def test_dcm_error_integral_leaks_towards_zero():
    """With integral_leak_period T the integral follows d/dt I = err - I / T: from I0 with no error it decays as
    exp(-k dt / T) (exactly discretised)."""
    from lomanip.systems.stabilizer import DcmFeedback

    st = StConfig(k_i=0.5, integral_leak_period=0.5, zmp_lag_rho=RHO)
    sys = as_block("dcm_feedback", DcmFeedback(st, 0.002, W, RHO))
    ctx = sys.CreateDefaultContext()
    zeros = {"com_vel_desired": 3, "com_acc_desired": 3, "zmp_desired": 2, "gamma_desired": 2, "com_vel": 3, "zmp": 2,
             "gamma_error": 2, "gamma_error_low": 2, "gamma_error_high": 2, "gamma_error_high_rate": 2,
             "zmp_command_offset": 2}
    for name, n in zeros.items():
        sys.GetInputPort(name).FixValue(ctx, np.zeros(n))
    sys.GetInputPort("com_desired").FixValue(ctx, [0.0, 0.0, H])
    sys.GetInputPort("com").FixValue(ctx, [0.0, 0.0, H])  # on the plan: no DCM error
    sys.GetInputPort("kappa_desired").FixValue(ctx, [1.0])
    ctx.SetDiscreteState([0.02, -0.01])
    for _ in range(250):  # 0.5 s = T
        ctx.SetDiscreteState(sys.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value())
    np.testing.assert_allclose(ctx.get_discrete_state_vector().get_value(),
                               np.array([0.02, -0.01]) * np.exp(-1.0), rtol=1e-9)  # e^-1 after T


def test_force_error_does_not_depend_on_the_world_origin():
    """The same unplanned vertical hand force, with the robot at the origin or 2 m away: the same gamma_bar."""
    from lomanip.systems.stabilizer import ForceErrorFilter

    out = []
    for x0 in (0.0, 2.0):
        sys = as_block("force_error", ForceErrorFilter(M, 0.002, 1.0, limit=1.0))
        ctx = sys.CreateDefaultContext()
        p = np.array([[x0 + 0.3, 0.2, 1.0], [x0 + 0.3, -0.2, 1.0]])
        planned = np.array([[-10.0, 0, 0], [-10.0, 0, 0]])
        measured = planned + [0.0, 0.0, 20.0]  # 20 N more upward than planned on each hand
        sys.GetInputPort("hand_wrenches").FixValue(ctx, pack_hand_wrenches(p, np.zeros((2, 3)), measured))
        kd, gd = zmp_scale_offset_arrays(M, p, planned, np.zeros((2, 3)), 0.0)
        sys.GetInputPort("gamma_desired").FixValue(ctx, gd)
        sys.GetInputPort("kappa_desired").FixValue(ctx, [kd])
        sys.GetInputPort("zmp_desired").FixValue(ctx, [x0, 0.0])
        out.append(sys.GetOutputPort("gamma_error").Eval(ctx).copy())
    np.testing.assert_allclose(out[1], out[0], atol=1e-12)
    assert out[0][0] == pytest.approx(-2 * 0.3 * 20.0 / (M * GRAVITY), rel=1e-9)  # -p_x f_z about the ZMP
