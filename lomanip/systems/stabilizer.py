"""DcmStabilizer: the paper's section V (and the Fig. 3 procedure it inherits from Caron et al.) as a Drake Diagram.

Subsystems, all discrete at the controller period dt:

- ``hand_filter`` (DiscreteLowPass, T = 0.05 s): pre-filter of the measured hand wrenches;
- ``desired_filter`` (DiscreteLowPass, the same T): the same filter on the PG's gamma^d, kappa^d, so that the force
  error compares like with like (mc_rtc filters the error itself): with the measured side alone filtered, a planned
  wrench ramp that the hands follow exactly would read as an error of about -T dgamma^d/dt;
- ``force_error`` (ForceErrorFilter): gamma^a from the filtered hand wrenches (3e)-(3f), gamma_bar^a = gamma^a - gamma^d
  (both filtered), split (17) into gamma_bar_L (low-pass, T = 1.0 s) and gamma_bar_H = gamma_bar - gamma_bar_L, each
  clamped;
- ``gamma_high_rate`` (Drake DiscreteDerivative): d/dt gamma_bar_H;
- ``dcm_feedback`` (DcmFeedback): CoM strategy (18)-(19), command ZMP (26) with the gains (25), integral with
  anti-windup, ddc^c by (27);
- ``net_wrench`` (NetFootWrench): the net foot wrench (28) realising z^c, moments about the measured CoM.

Diagram input ports: ``com_desired`` 3, ``com_vel_desired`` 3, ``com_acc_desired`` 3, ``zmp_desired`` 2,
``kappa_desired`` 1, ``gamma_desired`` 2 (the PG's outputs), ``com`` 3, ``com_vel`` 3, ``zmp`` 2 (measured),
``hand_wrenches`` 18 (measured, world; per hand position, moment, force), ``zmp_command_offset`` 2 (added to z^c:
an excitation for identifying the ZMP lag; connect zero otherwise).
Output ports: ``com_target`` c'^d 3, ``com_vel_target`` dc'^d 3, ``dcm_target`` xi'^d 2, ``dcm_error`` xi_bar' 2,
``dcm_error_integral`` 2, ``zmp_command`` z^c 2, ``com_acc_command`` ddc^c 3, ``net_wrench`` 6 (moment about the
world origin, force), ``gamma_measured`` 2, ``kappa_measured`` 1, ``gamma_error`` 2, ``gamma_error_low`` 2,
``gamma_error_high`` 2, ``gamma_error_high_rate`` 2, ``hand_wrenches_filtered`` 18.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Demultiplexer, DiscreteDerivative, Multiplexer

from lomanip import dcm_control as dc
from lomanip.config.controller import StConfig
from lomanip.dynamics import KAPPA_MIN, unpack_hand_wrenches, zmp_scale_offset_arrays
from lomanip.spatial import clamp
from lomanip.systems.bundle import BundleTaps, declare_bundle
from lomanip.systems.filters import DiscreteLowPass



class ForceErrorFilter(LeafSystem):
    """gamma^a, kappa^a of the measured hand wrenches, gamma_bar^a and its split (17).

    The paper takes kappa^a = kappa^d for (14); its gamma_bar = gamma^a - gamma^d then depends on where the world
    origin is (gamma holds -p_x f_z / zeta). We keep the first-order kappa error at the desired ZMP,
    gamma_bar^a = (gamma^a - gamma^d) - (kappa^a - kappa^d) z^d, the same offset expressed about z^d: it does not
    depend on the world origin (test_force_error_does_not_depend_on_the_world_origin) and is the paper's when
    kappa^a = kappa^d."""

    SIZES = {"gamma_measured": 2, "kappa_measured": 1, "gamma_error": 2, "gamma_error_low": 2, "gamma_error_high": 2,
             "gamma_error_low_unclamped": 2}

    def __init__(self, mass: float, dt: float, split_period: float, limit: float):
        super().__init__()
        self._mass, self._dt, self._period, self._limit = mass, dt, split_period, limit
        self._wrench = self.DeclareVectorInputPort("hand_wrenches", 18)
        self._gamma_d = self.DeclareVectorInputPort("gamma_desired", 2)
        self._kappa_d = self.DeclareVectorInputPort("kappa_desired", 1)
        self._zmp_d = self.DeclareVectorInputPort("zmp_desired", 2)
        self._low = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
        self._layout, self._bundle = declare_bundle(
            self, self.SIZES, self._calc_bundle, {self.discrete_state_ticket(self._low), self.all_input_ports_ticket()}
        )

    def _signals(self, context):
        p, n, f = unpack_hand_wrenches(self._wrench.Eval(context))
        kappa, gamma = zmp_scale_offset_arrays(self._mass, p, f, n, 0.0, check=False)  # (3d)-(3f)
        kappa_error = kappa - self._kappa_d.Eval(context)[0]
        err = gamma - self._gamma_d.Eval(context) - kappa_error * self._zmp_d.Eval(context)
        low = dc.low_pass_step(context.get_discrete_state(self._low).get_value(), err, self._dt, self._period)
        return kappa, gamma, err, low

    def _update(self, context, discrete_state):
        low = self._bundle.Eval(context)[self._layout["gamma_error_low_unclamped"]]
        discrete_state.get_mutable_vector(self._low).get_mutable_value()[:] = low

    def _calc_bundle(self, context, output):
        kappa, gamma, err, low = self._signals(context)
        lim = self._limit
        v = output.get_mutable_value()
        v[0:2] = gamma
        v[2] = kappa
        v[3:5] = err
        v[5:7] = clamp(low, -lim, lim)  # gamma_bar_L
        v[7:9] = clamp(err - low, -lim, lim)  # gamma_bar_H = gamma_bar - gamma_bar_L, eq. (17)
        v[9:11] = low  # the filter's state (mc_rtc clamps the outputs, not the filter)


class DcmFeedback(LeafSystem):
    """DCM feedback with external-force error compensation: (18)-(19), (25), (26), (27)."""

    INPUTS = {
        "com_desired": 3,
        "com_vel_desired": 3,
        "com_acc_desired": 3,
        "zmp_desired": 2,
        "kappa_desired": 1,
        "gamma_desired": 2,
        "com": 3,
        "com_vel": 3,
        "zmp": 2,
        "gamma_error": 2,
        "gamma_error_low": 2,
        "gamma_error_high": 2,
        "gamma_error_high_rate": 2,
        "zmp_command_offset": 2,
    }
    SIZES = {
        "zmp_command": 2,
        "dcm_error": 2,
        "dcm_error_integral": 2,
        "dcm_target": 2,
        "com_target": 3,
        "com_vel_target": 3,
        "com_acc_command": 3,
    }

    def __init__(self, st: StConfig, dt: float, omega: float):
        super().__init__()
        st.validate("st")
        if st.zmp_lag_rho <= 0.0:
            raise ValueError("DcmFeedback: st.zmp_lag_rho is 0 (the robot model's): resolve it first, e.g. "
                             "st.zmp_lag_rho = load_robot_model(name).zmp_lag_rho(dt)")
        self.st = st
        self._dt, self._omega = dt, omega
        self._in = {name: self.DeclareVectorInputPort(name, n) for name, n in self.INPUTS.items()}
        self._integral = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
        self._layout, self._bundle = declare_bundle(
            self,
            self.SIZES,
            self._calc_bundle,
            {self.discrete_state_ticket(self._integral), self.all_input_ports_ticket()},
        )

    def _u(self, context, name):
        return self._in[name].Eval(context)

    def _update(self, context, discrete_state):
        st = self.st
        integral = context.get_discrete_state(self._integral).get_value()
        err = self._bundle.Eval(context)[self._layout["dcm_error"]]
        if st.integral_leak_period > 0.0:  # d/dt I = err - I / T, exact over the tick (err held)
            a = dc.decay_factor(self._dt, st.integral_leak_period)
            new = a * integral + (1.0 - a) * st.integral_leak_period * err
        else:
            new = integral + self._dt * err
        new = clamp(new, -st.integral_limit, st.integral_limit)  # anti-windup
        discrete_state.get_mutable_vector(self._integral).get_mutable_value()[:] = new

    def _calc_bundle(self, context, output):
        st, w = self.st, self._omega
        u = lambda name: self._u(context, name)  # noqa: E731
        c_d, dc_d, ddc_d = u("com_desired"), u("com_vel_desired"), u("com_acc_desired")
        kappa = float(u("kappa_desired")[0])
        gamma_d = u("gamma_desired")
        if st.force_error_compensation:
            g_low, g_high, g_high_rate = u("gamma_error_low"), u("gamma_error_high"), u("gamma_error_high_rate")
        else:  # ablation: gamma_bar_H = gamma_bar_L = 0
            g_low = g_high = g_high_rate = np.zeros(2)
        dcm_d = c_d[:2] + dc_d[:2] / w  # (6)
        dcm_a = u("com")[:2] + u("com_vel")[:2] / w
        dcm_target = dcm_d - g_low  # (19a)
        dcm_error = dcm_a - dcm_target  # (19b)
        # d/dt xi_bar' ~ d/dt xi_bar (dgamma_bar_L ~ 0, as (19)) from (14) with the measured ZMP
        rate = dc.dcm_error_rate(dcm_a - dcm_d, u("zmp") - u("zmp_desired"), u("gamma_error"), kappa, w)
        integral = context.get_discrete_state(self._integral).get_value()
        gains = dc.feedback_gains(st.k_p, st.k_i, st.k_d, kappa, st.scale_gains_by_kappa)  # (25)
        z_c = dc.zmp_command(
            u("zmp_desired"), dcm_error, integral, rate, g_high, g_high_rate, kappa, st.zmp_lag_rho, gains
        )  # (26)
        z_c = z_c + u("zmp_command_offset")  # an excitation for identification (0 in normal runs)
        v = output.get_mutable_value()
        lay = self._layout
        v[lay["zmp_command"]] = z_c
        v[lay["dcm_error"]] = dcm_error
        v[lay["dcm_error_integral"]] = integral
        v[lay["dcm_target"]] = dcm_target
        v[lay["com_target"]] = (c_d[0] - g_low[0], c_d[1] - g_low[1], c_d[2])  # (18)
        v[lay["com_vel_target"]] = dc_d  # (19): dgamma_bar_L ~ 0
        acc = v[lay["com_acc_command"]]
        acc[:2] = dc.com_acc_command(c_d[:2], z_c, kappa, gamma_d, w)  # (27)
        acc[2] = ddc_d[2]
        v[lay["com_acc_command"]] = acc


class NetFootWrench(LeafSystem):
    """Net foot wrench (28) whose CoP is the command ZMP z^c: the CoM acceleration (4) at the measured CoM with the
    measured hand wrenches' kappa^a, gamma^a, and (28) with moments about the measured CoM."""

    def __init__(self, mass: float, omega: float):
        super().__init__()
        self._mass, self._omega = mass, omega
        self._zmp_c = self.DeclareVectorInputPort("zmp_command", 2)
        self._com = self.DeclareVectorInputPort("com", 3)
        self._wrench = self.DeclareVectorInputPort("hand_wrenches", 18)
        self._kappa = self.DeclareVectorInputPort("kappa_measured", 1)
        self._gamma = self.DeclareVectorInputPort("gamma_measured", 2)
        self.DeclareVectorOutputPort("net_wrench", 6, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc(self, context, output):
        com = self._com.Eval(context)
        kappa = max(float(self._kappa.Eval(context)[0]), KAPPA_MIN)
        acc = dc.realised_com_acc(com, self._zmp_c.Eval(context), kappa, self._gamma.Eval(context), self._omega)
        p, n, f = unpack_hand_wrenches(self._wrench.Eval(context))
        n_o, force = dc.net_foot_wrench(self._mass, com, acc, p, n, f)  # (28)
        v = output.get_mutable_value()
        v[:3] = n_o
        v[3:] = force


class DcmStabilizer(Diagram):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("zmp_command", "dcm_error", "com_target", "gamma_error", "gamma_error_low", "gamma_error_high")
    LOGGED_FULL = ("dcm_target", "com_acc_command", "net_wrench", "gamma_measured", "kappa_measured",
                   "gamma_error_high_rate")

    def __init__(self, st: StConfig, dt: float, mass: float, omega: float):
        super().__init__()
        st.validate("st")
        self.st = st
        b = DiagramBuilder()
        hand = b.AddNamedSystem("hand_filter", DiscreteLowPass(18, dt, st.hand_wrench_filter_period))
        force = b.AddNamedSystem("force_error", ForceErrorFilter(mass, dt, st.gamma_split_period, st.gamma_limit))
        rate = b.AddNamedSystem("gamma_high_rate", DiscreteDerivative(2, dt))
        fb = b.AddNamedSystem("dcm_feedback", DcmFeedback(st, dt, omega))
        net = b.AddNamedSystem("net_wrench", NetFootWrench(mass, omega))

        tap = BundleTaps(b)
        b.Connect(hand.get_output_port(0), force.GetInputPort("hand_wrenches"))
        b.Connect(hand.get_output_port(0), net.GetInputPort("hand_wrenches"))
        b.Connect(tap(force, "gamma_error_high"), rate.get_input_port())
        for name in ("gamma_error", "gamma_error_low", "gamma_error_high"):
            b.Connect(tap(force, name), fb.GetInputPort(name))
        b.Connect(rate.get_output_port(), fb.GetInputPort("gamma_error_high_rate"))
        b.Connect(tap(fb, "zmp_command"), net.GetInputPort("zmp_command"))
        b.Connect(tap(force, "kappa_measured"), net.GetInputPort("kappa_measured"))
        b.Connect(tap(force, "gamma_measured"), net.GetInputPort("gamma_measured"))

        b.ExportInput(hand.get_input_port(0), "hand_wrenches")
        for name in ("com_desired", "com_vel_desired", "com_acc_desired", "zmp_desired", "kappa_desired", "zmp",
                     "com_vel"):
            b.ExportInput(fb.GetInputPort(name), name)
        b.ExportInput(fb.GetInputPort("gamma_desired"), "gamma_desired")
        # the PG's (gamma^d, kappa^d) through the measured wrenches' filter, from the same "no hand wrench" start
        desired = b.AddNamedSystem("desired_filter", DiscreteLowPass(3, dt, st.hand_wrench_filter_period,
                                                                     initial=[0.0, 0.0, 1.0]))
        mux = b.AddNamedSystem("desired_mux", Multiplexer([2, 1]))
        demux = b.AddNamedSystem("desired_demux", Demultiplexer([2, 1]))
        b.ConnectInput("gamma_desired", mux.get_input_port(0))
        b.ConnectInput("kappa_desired", mux.get_input_port(1))
        b.Connect(mux.get_output_port(0), desired.get_input_port(0))
        b.Connect(desired.get_output_port(0), demux.get_input_port(0))
        b.Connect(demux.get_output_port(0), force.GetInputPort("gamma_desired"))
        b.Connect(demux.get_output_port(1), force.GetInputPort("kappa_desired"))
        b.ConnectInput("zmp_desired", force.GetInputPort("zmp_desired"))
        b.ExportInput(fb.GetInputPort("zmp_command_offset"), "zmp_command_offset")
        b.ExportInput(fb.GetInputPort("com"), "com")
        b.ConnectInput("com", net.GetInputPort("com"))

        for name in DcmFeedback.SIZES:
            b.ExportOutput(tap(fb, name), name)
        b.ExportOutput(net.GetOutputPort("net_wrench"), "net_wrench")
        for name in ForceErrorFilter.SIZES:
            b.ExportOutput(tap(force, name), name)
        b.ExportOutput(rate.get_output_port(), "gamma_error_high_rate")
        b.ExportOutput(hand.get_output_port(0), "hand_wrenches_filtered")
        b.BuildInto(self)
