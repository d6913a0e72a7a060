"""The block contract (lomanip.systems.block): named views in the callbacks, one multiplexed input and one output
bundle behind a block's face, outputs that read only what they depend on, state groups and their update, and the
TickLogger behind one Multiplexer: the wiring the closed loop relies on."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Multiplexer

from lomanip.diagram.blocks import Blocks
from lomanip.systems.block import Block, as_block, view_classes
from lomanip.systems.logger import TickLogger


class Summer(Block):
    """first = x + 10 y, total = sum of z, from the inputs x (1), y (1), z (3); floats or arrays."""

    def __init__(self, views="floats"):
        super().__init__()
        self.evals = 0
        self.declare(inputs={"x": 1, "y": 1, "z": 3}, outputs={"first": 1, "total": 1}, depends=("inputs",),
                     views={"inputs": views, "outputs": views})

    def calc(self, context, u, x, y):
        self.evals += 1
        y.first = u.x + 10.0 * u.y
        y.total = float(sum(u.z))


class Counter(Block):
    """State ``ticks`` (1) and ``last`` (2): ticks += 1 and last = the input each period; outputs from the state
    only (no feedthrough)."""

    def __init__(self, period: float):
        super().__init__()
        self.declare(inputs={"value": 2}, outputs={"ticks": 1, "last": 2}, state={"ticks": [0.0], "last": [5.0, 6.0]},
                     period=period, depends=("state",))
        self.seen_inputs = []

    def update(self, context, u, x, x_next):
        x_next.ticks = x.ticks + 1.0  # ``last`` is left as it was: x_next starts as x, then
        if x.ticks >= 2.0:
            x_next.last = u.value

    def calc(self, context, u, x, y):
        self.seen_inputs.append(u)
        y.ticks = x.ticks
        y.last = x.last


@pytest.mark.parametrize("views", ["floats", "array"])
def test_a_block_face_gives_named_inputs_through_one_multiplexer_and_named_outputs(views):
    leaf = Summer(views)
    face = as_block("summer", leaf)
    assert [face.get_input_port(i).get_name() for i in range(face.num_input_ports())] == ["x", "y", "z"]
    assert [face.get_output_port(i).get_name() for i in range(face.num_output_ports())] == ["first", "total"]
    assert leaf.num_input_ports() == 1  # one vector the C++ Multiplexer fills
    ctx = face.CreateDefaultContext()
    face.GetInputPort("x").FixValue(ctx, [1.0])
    face.GetInputPort("y").FixValue(ctx, [2.0])
    face.GetInputPort("z").FixValue(ctx, [3.0, 4.0, 5.0])
    np.testing.assert_array_equal(face.GetOutputPort("first").Eval(ctx), [21.0])
    np.testing.assert_array_equal(face.GetOutputPort("total").Eval(ctx), [12.0])
    assert leaf.evals == 1  # both outputs of the bundle: one Python callback
    # the LeafSystem alone has the named outputs too (for evaluating a block by itself)
    leaf_ctx = leaf.CreateDefaultContext()
    leaf.get_input_port(0).FixValue(leaf_ctx, [1.0, 2.0, 3.0, 4.0, 5.0])
    np.testing.assert_array_equal(leaf.GetOutputPort("total").Eval(leaf_ctx), [12.0])
    assert as_block("plain", TickLogger({"s": 1}, 0.1)).get_name() == "plain"  # nothing to wrap: itself


def test_state_groups_are_updated_by_name_and_outputs_read_only_what_they_depend_on():
    b = DiagramBuilder()
    blocks = Blocks(b)
    blocks.add("value", ConstantVectorSource([1.5, -2.5]))
    counter = blocks.add("counter", Counter(0.01), {"value": "value.y0"})
    blocks.connect()
    logger = b.AddNamedSystem("logger", TickLogger({"ticks": 1, "last": 2}, 0.01))
    mux = b.AddSystem(Multiplexer([1, 2]))
    b.Connect(blocks.out("counter.ticks"), mux.get_input_port(0))
    b.Connect(blocks.out("counter.last"), mux.get_input_port(1))
    b.Connect(mux.get_output_port(0), logger.get_input_port())
    sim = Simulator(b.Build())
    sim.AdvanceTo(0.045)
    _, ch = logger.data()
    np.testing.assert_array_equal(ch["ticks"][:, 0], [0, 1, 2, 3, 4])  # sampled before each tick's update
    np.testing.assert_array_equal(ch["last"], [[5, 6], [5, 6], [5, 6], [1.5, -2.5], [1.5, -2.5]])
    assert counter.seen_inputs and all(u is None for u in counter.seen_inputs)  # state only: inputs not evaluated


def test_views_name_every_signal_and_refuse_a_wrong_size():
    layout = {"a": slice(0, 1), "b": slice(1, 4)}
    floats = view_classes("T", "outputs", layout)["floats"]([0.0] * 4)
    floats.a = 2.0
    floats.b = (1.0, 2.0, 3.0)
    assert floats == [2.0, 1.0, 2.0, 3.0] and floats.a == 2.0 and floats.b == [1.0, 2.0, 3.0]
    with pytest.raises(ValueError, match=r"T\.b: 2 values for a signal of size 3"):
        floats.b = (1.0, 2.0)
    arr = np.zeros(4)
    view = view_classes("T", "outputs", layout)["array"]((arr,))
    view.b = [4.0, 5.0, 6.0]
    view.a = [7.0]
    np.testing.assert_array_equal(arr, [7.0, 4.0, 5.0, 6.0])
    assert type(view.b) is np.ndarray and view.a == 7.0  # plain numpy: no subclass overhead in the arithmetic
    with pytest.raises(ValueError, match=r"T\.b: \(2,\) values for a signal of size 3"):
        view.b = [1.0, 2.0]
    view.b = 0.5  # a number: the whole signal, in either view
    floats.b = 0.5
    floats.a = [9.0]  # a size-1 signal takes a number or one value
    assert list(arr[1:]) == floats.b == [0.5, 0.5, 0.5] and floats.a == 9.0
    with pytest.raises(ValueError, match="taken by the view"):
        view_classes("T", "inputs", {"index": slice(0, 1)})


class Forgetful(Block):
    """Writes ``a`` but forgets ``b``."""

    def __init__(self, views):
        super().__init__()
        self.declare(outputs={"a": 1, "b": 2}, depends=(), views={"outputs": views})

    def calc(self, context, u, x, y):
        y.a = 1.0


@pytest.mark.parametrize("views", ["floats", "array"])
def test_an_output_a_block_forgets_to_write_is_an_error_and_a_contract_without_its_callback_is_refused(views):
    block = Forgetful(views)
    ctx = block.CreateDefaultContext()
    with pytest.raises(ValueError, match=r"Forgetful: its calc left the outputs \['b'\] unwritten"):
        block.GetOutputPort("a").Eval(ctx)

    class NoCalc(Block):
        def __init__(self):
            super().__init__()
            self.declare(outputs={"a": 1})

    with pytest.raises(TypeError, match=r"NoCalc: its contract needs \['calc'\]"):
        NoCalc()


def test_blocks_wire_by_signal_name_and_name_what_is_missing():
    b = DiagramBuilder()
    blocks = Blocks(b)
    blocks.add("summer", Summer(), {"x": "one.y0", "y": "one.y0", "z": "three.y0"})
    blocks.add("one", ConstantVectorSource([1.0]))
    blocks.add("three", ConstantVectorSource([1.0, 1.0, 1.0]))
    blocks.connect()  # sources added after the block that reads them
    diagram = b.Build()
    ctx = diagram.CreateDefaultContext()
    np.testing.assert_array_equal(blocks.faces["summer"].GetOutputPort("first").Eval(
        blocks.faces["summer"].GetMyContextFromRoot(ctx)), [11.0])
    blocks = Blocks(DiagramBuilder())
    blocks.add("summer", Summer(), {"x": "nowhere.y0"})
    with pytest.raises(ValueError, match=r"no signal 'nowhere\.y0'.*blocks: \['summer'\]"):
        blocks.connect()
    blocks = Blocks(DiagramBuilder())
    blocks.add("one", ConstantVectorSource([1.0]))
    blocks.add("summer", Summer(), {"w": "one.y0"})
    with pytest.raises(ValueError, match=r"block 'summer' has no input 'w' \(it has \['x', 'y', 'z'\]\)"):
        blocks.connect()


def test_tick_logger_splits_the_multiplexed_row_into_its_channels():
    b = DiagramBuilder()
    src = b.AddNamedSystem("two", ConstantVectorSource([3.0, 4.0]))
    const = b.AddNamedSystem("const", ConstantVectorSource([7.0, 8.0, 9.0]))
    sizes = {"two": 2, "const": 3}
    mux = b.AddSystem(Multiplexer(list(sizes.values())))
    b.Connect(src.get_output_port(), mux.get_input_port(0))
    b.Connect(const.get_output_port(), mux.get_input_port(1))
    logger = b.AddNamedSystem("logger", TickLogger(sizes, 0.01, capacity=4))  # grows past its capacity
    b.Connect(mux.get_output_port(0), logger.get_input_port())
    sim = Simulator(b.Build())
    sim.AdvanceTo(0.095)
    t, ch = logger.data()
    np.testing.assert_allclose(t, 0.01 * np.arange(10), atol=1e-12)
    np.testing.assert_array_equal(ch["two"], np.tile([3.0, 4.0], (10, 1)))
    np.testing.assert_array_equal(ch["const"], np.tile([7.0, 8.0, 9.0], (10, 1)))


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
