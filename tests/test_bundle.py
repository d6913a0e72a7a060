"""Bundles and their C++ taps, and the TickLogger behind one Multiplexer: the wiring the closed loop relies on."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from lomanip.systems.bundle import BundleTaps, declare_bundle
from lomanip.systems.logger import TickLogger


class TwoBundles(LeafSystem):
    """y = [t, 2t] | [3t, 4t, 5t] in two bundles, plus an ordinary port."""

    def __init__(self):
        super().__init__()
        self.calls = 0
        time_only = {self.time_ticket()}
        declare_bundle(self, {"a": 1, "b": 1}, self._first, time_only)
        declare_bundle(self, {"c": 2, "d": 1}, self._second, time_only, bundle="second")
        self.DeclareVectorOutputPort("plain", 1, lambda c, o: o.SetFromVector([-c.get_time()]),
                                     prerequisites_of_calc=time_only)

    def _first(self, context, output):
        self.calls += 1
        t = context.get_time()
        output.SetFromVector([t, 2.0 * t])

    def _second(self, context, output):
        t = context.get_time()
        output.SetFromVector([3.0 * t, 4.0 * t, 5.0 * t])


def test_taps_give_the_named_ports_values_through_one_demultiplexer_per_bundle():
    b = DiagramBuilder()
    sys = b.AddNamedSystem("two", TwoBundles())
    tap = BundleTaps(b)
    ports = {name: tap(sys, name) for name in ("a", "b", "c", "d", "plain")}
    assert ports["plain"].get_system() is sys  # not a bundle slice: the system's own port
    assert tap(sys, "a").get_system() is ports["b"].get_system()  # one demux per bundle, reused
    assert ports["c"].get_system() is not ports["a"].get_system()
    for name, port in ports.items():
        b.ExportOutput(port, name)
    diagram = b.Build()
    ctx = diagram.CreateDefaultContext()
    ctx.SetTime(0.5)
    sub = sys.GetMyContextFromRoot(ctx)
    for i, name in enumerate(("a", "b", "c", "d", "plain")):
        tapped = diagram.get_output_port(i).Eval(ctx)
        np.testing.assert_array_equal(tapped, sys.GetOutputPort(name).Eval(sub))
    np.testing.assert_array_equal(diagram.get_output_port(2).Eval(ctx), [1.5, 2.0])
    sys.calls = 0
    ctx.SetTime(0.7)
    for i in range(2):
        diagram.get_output_port(i).Eval(ctx)
    assert sys.calls == 1  # both slices of a bundle: one computation


def test_tick_logger_splits_the_multiplexed_row_into_its_channels():
    from pydrake.systems.primitives import Multiplexer

    b = DiagramBuilder()
    src = b.AddNamedSystem("two", TwoBundles())
    const = b.AddNamedSystem("const", ConstantVectorSource([7.0, 8.0]))
    tap = BundleTaps(b)
    sizes = {"two.c": 2, "const": 2, "two.plain": 1}
    mux = b.AddSystem(Multiplexer(list(sizes.values())))
    b.Connect(tap(src, "c"), mux.get_input_port(0))
    b.Connect(const.get_output_port(), mux.get_input_port(1))
    b.Connect(tap(src, "plain"), mux.get_input_port(2))
    logger = b.AddNamedSystem("logger", TickLogger(sizes, 0.01, capacity=4))  # grows past its capacity
    b.Connect(mux.get_output_port(0), logger.get_input_port())
    sim = Simulator(b.Build())
    sim.AdvanceTo(0.095)
    t, ch = logger.data()
    np.testing.assert_allclose(t, 0.01 * np.arange(10), atol=1e-12)
    np.testing.assert_allclose(ch["two.c"], np.stack([3.0 * t, 4.0 * t], axis=1))
    np.testing.assert_allclose(ch["const"], np.tile([7.0, 8.0], (10, 1)))
    np.testing.assert_allclose(ch["two.plain"][:, 0], -t)


def test_two_taps_on_one_builder_share_the_demultiplexer():
    b = DiagramBuilder()
    sys = b.AddNamedSystem("two", TwoBundles())
    first, second = BundleTaps(b), BundleTaps(b)
    assert first(sys, "a").get_system() is second(sys, "b").get_system()
    b.ExportOutput(second(sys, "b"), "b")
    diagram = b.Build()  # no duplicate subsystem names
    ctx = diagram.CreateDefaultContext()
    ctx.SetTime(2.0)
    np.testing.assert_array_equal(diagram.get_output_port(0).Eval(ctx), [4.0])


def test_a_second_simulation_of_the_same_diagram_starts_a_new_log():
    b = DiagramBuilder()
    const = b.AddSystem(ConstantVectorSource([1.0]))
    logger = b.AddNamedSystem("logger", TickLogger({"one": 1}, 0.01, capacity=4))
    b.Connect(const.get_output_port(), logger.get_input_port())
    diagram = b.Build()
    Simulator(diagram).AdvanceTo(0.095)
    assert logger.data()[0].size == 10
    Simulator(diagram).AdvanceTo(0.045)  # a fresh context: its tick counter starts at 0 again
    t, ch = logger.data()
    np.testing.assert_allclose(t, 0.01 * np.arange(5), atol=1e-12)
    assert ch["one"].shape == (5, 1)
