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

from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Demultiplexer, DiscreteDerivative, Multiplexer

from lomanip import dcm_control as dc
from lomanip.config.controller import StConfig
from lomanip.dynamics import KAPPA_MIN, zmp_scale_offset_floats
from lomanip.layouts import hand_wrench_triples
from lomanip.spatial import clamp
from lomanip.systems.bundle import BundleTaps, as_block, declare_bundle, declare_inputs
from lomanip.systems.filters import DiscreteLowPass



class ForceErrorFilter(LeafSystem):
    """gamma^a, kappa^a of the measured hand wrenches, gamma_bar^a and its split (17).

    The paper takes kappa^a = kappa^d for (14); its gamma_bar = gamma^a - gamma^d then depends on where the world
    origin is (gamma holds -p_x f_z / zeta). We keep the first-order kappa error at the desired ZMP,
    gamma_bar^a = (gamma^a - gamma^d) - (kappa^a - kappa^d) z^d, the same offset expressed about z^d: it does not
    depend on the world origin (test_force_error_does_not_depend_on_the_world_origin) and is the paper's when
    kappa^a = kappa^d."""

    INPUTS = {"hand_wrenches": 18, "gamma_desired": 2, "kappa_desired": 1, "zmp_desired": 2}
    SIZES = {"gamma_measured": 2, "kappa_measured": 1, "gamma_error": 2, "gamma_error_low": 2, "gamma_error_high": 2,
             "gamma_error_low_unclamped": 2}

    def __init__(self, mass: float, dt: float, split_period: float, limit: float):
        super().__init__()
        self._mass, self._dt, self._limit = mass, dt, limit
        self._a = dc.low_pass_gain(dt, split_period)
        _, self._inputs = declare_inputs(self, self.INPUTS)
        self._low = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
        self._layout, self._bundle = declare_bundle(
            self, self.SIZES, self._calc_bundle, {self.discrete_state_ticket(self._low), self.all_input_ports_ticket()}
        )

    def _update(self, context, discrete_state):
        low = self._bundle.Eval(context)[self._layout["gamma_error_low_unclamped"]]
        discrete_state.get_mutable_vector(self._low).get_mutable_value()[:] = low

    def _calc_bundle(self, context, output):
        u = self._inputs.Eval(context).tolist()
        kappa, gx, gy = zmp_scale_offset_floats(self._mass, hand_wrench_triples(u[0:18]))  # (3d)-(3f)
        gdx, gdy, kd, zdx, zdy = u[18:23]
        ke = kappa - kd
        ex, ey = gx - gdx - ke * zdx, gy - gdy - ke * zdy
        # the low-pass of the split (17), exact over the tick
        lx, ly = dc.low_pass_floats(context.get_discrete_state(self._low).get_value().tolist(), (ex, ey), self._a)
        lim = self._limit
        output.get_mutable_value()[:] = (
            gx, gy, kappa, ex, ey,
            min(max(lx, -lim), lim), min(max(ly, -lim), lim),  # gamma_bar_L
            min(max(ex - lx, -lim), lim), min(max(ey - ly, -lim), lim),  # gamma_bar_H = gamma_bar - gamma_bar_L, (17)
            lx, ly)  # the filter's state (mc_rtc clamps the outputs, not the filter)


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
        self.st = st
        self._dt, self._omega = dt, omega
        self._in, self._inputs = declare_inputs(self, self.INPUTS)
        self._integral = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
        self._layout, self._bundle = declare_bundle(
            self,
            self.SIZES,
            self._calc_bundle,
            {self.discrete_state_ticket(self._integral), self.all_input_ports_ticket()},
        )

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
        (cdx, cdy, cdz, dcdx, dcdy, dcdz, _, _, ddcdz, zdx, zdy, kappa, gdx, gdy, cx, cy, _, vx, vy, _, zx, zy,
         gex, gey, glx, gly, ghx, ghy, grx, gry, ox, oy) = self._inputs.Eval(context).tolist()
        if not st.force_error_compensation:  # ablation: gamma_bar_H = gamma_bar_L = 0
            glx = gly = ghx = ghy = grx = gry = 0.0
        ix, iy = context.get_discrete_state(self._integral).get_value().tolist()
        gains = dc.feedback_gains(st.k_p, st.k_i, st.k_d, kappa, st.scale_gains_by_kappa)  # (25)
        rho = st.zmp_lag_rho
        out = [0.0] * 2 + [0.0] * 2 + [ix, iy] + [0.0] * 2
        com_target, acc = [0.0, 0.0, cdz], [0.0, 0.0, ddcdz]
        for k, (cd, dcd, zd, gd, c, v, z, ge, gl, gh, gr, o) in enumerate((
                (cdx, dcdx, zdx, gdx, cx, vx, zx, gex, glx, ghx, grx, ox),
                (cdy, dcdy, zdy, gdy, cy, vy, zy, gey, gly, ghy, gry, oy))):
            dcm_d = cd + dcd / w  # (6)
            dcm_a = c + v / w
            dcm_target = dcm_d - gl  # (19a)
            dcm_error = dcm_a - dcm_target  # (19b)
            # d/dt xi_bar' ~ d/dt xi_bar (dgamma_bar_L ~ 0, as (19)) from (14) with the measured ZMP
            rate = dc.dcm_error_rate(dcm_a - dcm_d, z - zd, ge, kappa, w)
            z_c = dc.zmp_command(zd, dcm_error, out[4 + k], rate, gh, gr, kappa, rho, gains)  # (26)
            z_c += o  # an excitation for identification (0 in normal runs)
            out[k], out[2 + k], out[6 + k] = z_c, dcm_error, dcm_target
            com_target[k] = cd - gl  # (18)
            acc[k] = dc.com_acc_command(cd, z_c, kappa, gd, w)  # (27)
        # com_vel_target: (19), dgamma_bar_L ~ 0
        output.get_mutable_value()[:] = out + com_target + [dcdx, dcdy, dcdz] + acc


class NetFootWrench(LeafSystem):
    """Net foot wrench (28) whose CoP is the command ZMP z^c: the CoM acceleration (4) at the measured CoM with the
    measured hand wrenches' kappa^a, gamma^a, and (28) with moments about the measured CoM."""

    INPUTS = {"zmp_command": 2, "com": 3, "hand_wrenches": 18, "kappa_measured": 1, "gamma_measured": 2}

    def __init__(self, mass: float, omega: float):
        super().__init__()
        self._mass, self._omega = mass, omega
        _, self._inputs = declare_inputs(self, self.INPUTS)
        self.DeclareVectorOutputPort("net_wrench", 6, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc(self, context, output):
        u = self._inputs.Eval(context).tolist()
        zx, zy, cx, cy, cz = u[0:5]
        kappa, gx, gy = max(u[23], KAPPA_MIN), u[24], u[25]
        acc = dc.realised_com_acc((cx, cy), (zx, zy), kappa, (gx, gy), self._omega)  # (4) at the measured CoM
        n_o, force = dc.net_foot_wrench(self._mass, (cx, cy, cz), acc, hand_wrench_triples(u[5:23]))  # (28)
        output.get_mutable_value()[:] = n_o + force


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
        force = b.AddSystem(as_block("force_error", ForceErrorFilter(mass, dt, st.gamma_split_period,
                                                                     st.gamma_limit)))
        rate = b.AddNamedSystem("gamma_high_rate", DiscreteDerivative(2, dt))
        fb = b.AddSystem(as_block("dcm_feedback", DcmFeedback(st, dt, omega)))
        net = b.AddSystem(as_block("net_wrench", NetFootWrench(mass, omega)))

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
