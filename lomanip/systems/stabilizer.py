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
``gamma_error_high`` 2, ``gamma_error_high_rate`` 2, ``gamma_error_low_unclamped`` 2 (the split's filter state),
``hand_wrenches_filtered`` 18.

Parameters: ``st`` (its gains, filter periods and switches; not its ``zmp_lag_rho``, whose 0 means "the robot
model's" in a scenario), the controller period, the mass the controller plans with, omega, and ``zmp_lag_rho``: rho
of (15) [rad/s], the resolved scenario's.
"""

from __future__ import annotations

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, DiscreteDerivative, Multiplexer

from lomanip import dcm_control as dc
from lomanip.config.controller import StConfig
from lomanip.dynamics import KAPPA_MIN, zmp_scale_offset_floats
from lomanip.layouts import hand_wrench_triples
from lomanip.systems.block import Block, as_block
from lomanip.systems.filters import DiscreteLowPass


class ForceErrorFilter(Block):
    """gamma^a, kappa^a of the measured hand wrenches, gamma_bar^a and its split (17).

    The paper takes kappa^a = kappa^d for (14); its gamma_bar = gamma^a - gamma^d then depends on where the world
    origin is (gamma holds -p_x f_z / zeta). We keep the first-order kappa error at the desired ZMP,
    gamma_bar^a = (gamma^a - gamma^d) - (kappa^a - kappa^d) z^d, the same offset expressed about z^d: it does not
    depend on the world origin (test_force_error_does_not_depend_on_the_world_origin) and is the paper's when
    kappa^a = kappa^d. State: the split's low-pass (unclamped: mc_rtc clamps the outputs, not the filter); the outputs
    are this tick's step, which the update keeps."""

    OUTPUTS = {"gamma_measured": 2, "kappa_measured": 1, "gamma_error": 2, "gamma_error_low": 2,
               "gamma_error_high": 2, "gamma_error_low_unclamped": 2}

    def __init__(self, mass: float, dt: float, split_period: float, limit: float):
        super().__init__()
        self._mass, self._limit = mass, limit
        self._a = dc.low_pass_gain(dt, split_period)
        self.declare(inputs={"hand_wrenches": 18, "gamma_desired": 2, "kappa_desired": 1, "zmp_desired": 2},
                     outputs=self.OUTPUTS, state={"low": 2}, period=dt, update_reads=())

    def update(self, context, u, x, x_next):
        x_next.low = self.outputs_of(context).gamma_error_low_unclamped

    def calc(self, context, u, x, y):
        kappa, gx, gy = zmp_scale_offset_floats(self._mass, hand_wrench_triples(u.hand_wrenches))  # (3d)-(3f)
        gdx, gdy = u.gamma_desired
        zdx, zdy = u.zmp_desired
        ke = kappa - u.kappa_desired
        ex, ey = gx - gdx - ke * zdx, gy - gdy - ke * zdy
        # the low-pass of the split (17), exact over the tick
        lx, ly = dc.low_pass_floats(x.low, (ex, ey), self._a)
        lim = self._limit
        y.gamma_measured = (gx, gy)
        y.kappa_measured = kappa
        y.gamma_error = (ex, ey)
        y.gamma_error_low = (min(max(lx, -lim), lim), min(max(ly, -lim), lim))  # gamma_bar_L
        # gamma_bar_H = gamma_bar - gamma_bar_L, (17)
        y.gamma_error_high = (min(max(ex - lx, -lim), lim), min(max(ey - ly, -lim), lim))
        y.gamma_error_low_unclamped = (lx, ly)


class DcmFeedback(Block):
    """DCM feedback with external-force error compensation: (18)-(19), (25), (26), (27). ``zmp_lag_rho``: rho of
    (15) [rad/s]. State: the DCM error's integral (with anti-windup)."""

    OUTPUTS = {"zmp_command": 2, "dcm_error": 2, "dcm_error_integral": 2, "dcm_target": 2, "com_target": 3,
               "com_vel_target": 3, "com_acc_command": 3}

    def __init__(self, st: StConfig, dt: float, omega: float, zmp_lag_rho: float):
        super().__init__()
        st.validate("st")
        if not zmp_lag_rho > 0.0:
            raise ValueError(f"DcmFeedback: zmp_lag_rho must be > 0 rad/s, got {zmp_lag_rho}")
        self.st = st
        self._dt, self._omega, self._rho = dt, omega, zmp_lag_rho
        self.declare(inputs={"com_desired": 3, "com_vel_desired": 3, "com_acc_desired": 3, "zmp_desired": 2,
                             "kappa_desired": 1, "gamma_desired": 2, "com": 3, "com_vel": 3, "zmp": 2,
                             "gamma_error": 2, "gamma_error_low": 2, "gamma_error_high": 2,
                             "gamma_error_high_rate": 2, "zmp_command_offset": 2},
                     outputs=self.OUTPUTS, state={"integral": 2}, period=dt, update_reads=("state",))

    def update(self, context, u, x, x_next):
        st = self.st
        integral = x.integral
        err = self.outputs_of(context).dcm_error
        if st.integral_leak_period > 0.0:  # d/dt I = err - I / T, exact over the tick (err held)
            a = dc.decay_factor(self._dt, st.integral_leak_period)
            new = [a * i + (1.0 - a) * st.integral_leak_period * e for i, e in zip(integral, err)]
        else:
            new = [i + self._dt * e for i, e in zip(integral, err)]
        lim = st.integral_limit
        x_next.integral = [min(max(v, -lim), lim) for v in new]  # anti-windup

    def calc(self, context, u, x, y):
        st, w = self.st, self._omega
        kappa, gd, zd = u.kappa_desired, u.gamma_desired, u.zmp_desired
        cd, dcd = u.com_desired, u.com_vel_desired
        if st.force_error_compensation:
            gl, gh, gr = u.gamma_error_low, u.gamma_error_high, u.gamma_error_high_rate
        else:  # ablation: gamma_bar_H = gamma_bar_L = 0
            gl = gh = gr = (0.0, 0.0)
        gains = dc.feedback_gains(st.k_p, st.k_i, st.k_d, kappa, st.scale_gains_by_kappa)  # (25)
        c, v, z, ge, o, integral = u.com, u.com_vel, u.zmp, u.gamma_error, u.zmp_command_offset, x.integral
        zmp_c, dcm_error, dcm_target, com_target, acc = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0, cd[2]], \
            [0.0, 0.0, u.com_acc_desired[2]]
        for k in range(2):
            dcm_d = cd[k] + dcd[k] / w  # (6)
            dcm_a = c[k] + v[k] / w
            dcm_target[k] = dcm_d - gl[k]  # (19a)
            dcm_error[k] = dcm_a - dcm_target[k]  # (19b)
            # d/dt xi_bar' ~ d/dt xi_bar (dgamma_bar_L ~ 0, as (19)) from (14) with the measured ZMP
            rate = dc.dcm_error_rate(dcm_a - dcm_d, z[k] - zd[k], ge[k], kappa, w)
            z_c = dc.zmp_command(zd[k], dcm_error[k], integral[k], rate, gh[k], gr[k], kappa, self._rho, gains)  # (26)
            zmp_c[k] = z_c + o[k]  # an excitation for identification (0 in normal runs)
            com_target[k] = cd[k] - gl[k]  # (18)
            acc[k] = dc.com_acc_command(cd[k], zmp_c[k], kappa, gd[k], w)  # (27)
        y.zmp_command = zmp_c
        y.dcm_error = dcm_error
        y.dcm_error_integral = integral
        y.dcm_target = dcm_target
        y.com_target = com_target
        y.com_vel_target = dcd  # (19), dgamma_bar_L ~ 0
        y.com_acc_command = acc


class NetFootWrench(Block):
    """Net foot wrench (28) whose CoP is the command ZMP z^c: the CoM acceleration (4) at the measured CoM with the
    measured hand wrenches' kappa^a, gamma^a, and (28) with moments about the measured CoM."""

    def __init__(self, mass: float, omega: float):
        super().__init__()
        self._mass, self._omega = mass, omega
        self.declare(inputs={"zmp_command": 2, "com": 3, "hand_wrenches": 18, "kappa_measured": 1,
                             "gamma_measured": 2},
                     outputs={"net_wrench": 6}, depends=("inputs",))

    def calc(self, context, u, x, y):
        com = u.com
        kappa = max(u.kappa_measured, KAPPA_MIN)
        acc = dc.realised_com_acc(com, u.zmp_command, kappa, u.gamma_measured, self._omega)  # (4) at the measured CoM
        n_o, force = dc.net_foot_wrench(self._mass, com, acc, hand_wrench_triples(u.hand_wrenches))  # (28)
        y.net_wrench = n_o + force


class DcmStabilizer(Diagram):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("zmp_command", "dcm_error", "com_target", "gamma_error", "gamma_error_low", "gamma_error_high")
    LOGGED_FULL = ("dcm_target", "com_acc_command", "net_wrench", "gamma_measured", "kappa_measured",
                   "gamma_error_high_rate")

    def __init__(self, st: StConfig, dt: float, mass: float, omega: float, zmp_lag_rho: float):
        super().__init__()
        st.validate("st")
        self.st = st
        b = DiagramBuilder()
        hand = b.AddNamedSystem("hand_filter", DiscreteLowPass(18, dt, st.hand_wrench_filter_period))
        force = b.AddSystem(as_block("force_error", ForceErrorFilter(mass, dt, st.gamma_split_period,
                                                                     st.gamma_limit)))
        rate = b.AddNamedSystem("gamma_high_rate", DiscreteDerivative(2, dt))
        fb = b.AddSystem(as_block("dcm_feedback", DcmFeedback(st, dt, omega, zmp_lag_rho)))
        net = b.AddSystem(as_block("net_wrench", NetFootWrench(mass, omega)))

        b.Connect(hand.get_output_port(0), force.GetInputPort("hand_wrenches"))
        b.Connect(hand.get_output_port(0), net.GetInputPort("hand_wrenches"))
        b.Connect(force.GetOutputPort("gamma_error_high"), rate.get_input_port())
        for name in ("gamma_error", "gamma_error_low", "gamma_error_high"):
            b.Connect(force.GetOutputPort(name), fb.GetInputPort(name))
        b.Connect(rate.get_output_port(), fb.GetInputPort("gamma_error_high_rate"))
        b.Connect(fb.GetOutputPort("zmp_command"), net.GetInputPort("zmp_command"))
        b.Connect(force.GetOutputPort("kappa_measured"), net.GetInputPort("kappa_measured"))
        b.Connect(force.GetOutputPort("gamma_measured"), net.GetInputPort("gamma_measured"))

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

        for name in DcmFeedback.OUTPUTS:
            b.ExportOutput(fb.GetOutputPort(name), name)
        b.ExportOutput(net.GetOutputPort("net_wrench"), "net_wrench")
        for name in ForceErrorFilter.OUTPUTS:
            b.ExportOutput(force.GetOutputPort(name), name)
        b.ExportOutput(rate.get_output_port(), "gamma_error_high_rate")
        b.ExportOutput(hand.get_output_port(0), "hand_wrenches_filtered")
        b.BuildInto(self)
