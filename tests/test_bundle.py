"""Bundles and their C++ taps, and the TickLogger behind one Multiplexer: the wiring the closed loop relies on."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from lomanip.systems.bundle import BundleTaps, as_block, declare_bundle, declare_inputs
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
    expected = {"a": [0.5], "b": [1.0], "c": [1.5, 2.0], "d": [2.5], "plain": [-0.5]}
    for i, name in enumerate(("a", "b", "c", "d", "plain")):
        np.testing.assert_array_equal(diagram.get_output_port(i).Eval(ctx), expected[name])
    sys.calls = 0
    ctx.SetTime(0.7)
    for i in range(2):
        diagram.get_output_port(i).Eval(ctx)
    assert sys.calls == 1  # both slices of a bundle: one computation


class Summer(LeafSystem):
    """y = [x0 + 10 y0, sum of z] from the multiplexed inputs x (1), y (1), z (3), in one bundle."""

    def __init__(self):
        super().__init__()
        self.evals = 0
        _, self._u = declare_inputs(self, {"x": 1, "y": 1, "z": 3})
        declare_bundle(self, {"first": 1, "total": 1}, self._calc, {self.all_input_ports_ticket()})

    def _calc(self, context, output):
        self.evals += 1
        x, y, *z = self._u.Eval(context)
        output.SetFromVector([x + 10.0 * y, sum(z)])


def test_as_block_gives_named_inputs_through_one_multiplexer_and_named_outputs():
    leaf = Summer()
    block = as_block("summer", leaf)
    assert [block.get_input_port(i).get_name() for i in range(block.num_input_ports())] == ["x", "y", "z"]
    assert leaf.num_input_ports() == 1  # one vector the C++ Multiplexer fills
    ctx = block.CreateDefaultContext()
    block.GetInputPort("x").FixValue(ctx, [1.0])
    block.GetInputPort("y").FixValue(ctx, [2.0])
    block.GetInputPort("z").FixValue(ctx, [3.0, 4.0, 5.0])
    np.testing.assert_array_equal(block.GetOutputPort("first").Eval(ctx), [21.0])
    np.testing.assert_array_equal(block.GetOutputPort("total").Eval(ctx), [12.0])
    assert leaf.evals == 1  # both outputs of the bundle: one Python callback
    assert as_block("plain", TickLogger({"s": 1}, 0.1)).get_name() == "plain"  # nothing to wrap: itself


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
