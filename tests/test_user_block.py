"""A block defined in this test file alone, added to the closed loop through the public builder and logged under its
name (as tests/test_objects.py does for an object kind): what a user's block needs is the block contract
(lomanip.systems.block.Block) and a BlockSpec, nothing in the package."""

import math

import numpy as np
import pytest

from lomanip.dcm_control import low_pass_floats, low_pass_gain
from lomanip.diagram import BlockSpec, build_closed_loop
from lomanip.resolve import load_resolved
from lomanip.systems.block import Block
from lomanip.timing import BlockTimer

PERIOD = 0.1  # s: the filter's time constant


class ZmpLowPass(Block):
    """The measured ZMP through a first-order low-pass T dy/dt = z - y, exact over the tick: y += a (z - y),
    a = 1 - exp(-dt / T). Its output is this tick's step (no tick of delay), which the update keeps."""

    LOGGED = ("zmp_filtered",)

    def __init__(self, dt: float, period: float):
        super().__init__()
        self._a = low_pass_gain(dt, period)
        self.declare(inputs={"zmp": 2}, outputs={"zmp_filtered": 2}, state={"filtered": 2}, period=dt)

    def update(self, context, u, x, x_next):
        x_next.filtered = self.outputs_of(context).zmp_filtered

    def calc(self, context, u, x, y):
        y.zmp_filtered = low_pass_floats(x.filtered, u.zmp, self._a)


@pytest.fixture(scope="module")
def runs():
    cfg = load_resolved("step_in_place", duration=1.2)
    dt = cfg.controller.period
    plain_log, _ = build_closed_loop(cfg).simulate()
    with BlockTimer(dt) as timer:  # while the blocks are made: they bind its wrapped callbacks
        loop = build_closed_loop(cfg, [BlockSpec("zmp_lp", ZmpLowPass(dt, PERIOD), {"zmp": "est.zmp"})])
        log, info = loop.simulate()
    return cfg, plain_log, log, info, timer, loop


@pytest.mark.slow
def test_a_users_block_runs_in_the_loop_and_is_logged_under_its_name(runs):
    cfg, plain_log, log, info, _, _ = runs
    assert not info["fell"]
    filtered = log["zmp_lp.zmp_filtered"]
    assert filtered.shape == (log.time.size, 2)
    # the filter applied to the logged measured ZMP, tick by tick: the block saw exactly the loop's signal
    a = 1.0 - math.exp(-cfg.controller.period / PERIOD)
    y, expected = np.zeros(2), []
    for z in log["est.zmp"]:
        y = y + a * (z - y)
        expected.append(y)
    np.testing.assert_allclose(filtered, np.array(expected), rtol=0, atol=1e-12)
    # a low-pass of the stepping ZMP: smoother (smaller tick-to-tick steps), and behind it by at most T max|dz/dt|
    # (e' = z' - e / T for e = z - y)
    zmp = log["est.zmp"]
    assert np.abs(np.diff(filtered, axis=0)).max() < 0.2 * np.abs(np.diff(zmp, axis=0)).max()
    rate = np.abs(np.diff(zmp, axis=0)).max(axis=0) / cfg.controller.period
    assert np.all(np.abs(filtered - zmp).max(axis=0) <= PERIOD * rate)
    # it only observes: every other signal of the loop is the one without it, to the bit
    for name, values in plain_log.channels.items():
        np.testing.assert_array_equal(log[name], values, err_msg=name)


@pytest.mark.slow
def test_timing_and_the_picture_know_a_users_block_by_its_name(runs):
    cfg, _, log, _, timer, loop = runs
    calls = timer.calls_by_block()
    ticks = log.time.size
    assert ticks <= calls["zmp_lp"] <= 2 * ticks + 2  # its output once a tick and its update once a tick
    assert "zmp_lp" in timer.medians_us(ticks)
    picture = loop.diagram.GetGraphvizString(max_depth=1)
    assert "zmp_lp" in picture and "zmp_filtered" in picture
    context = loop.diagram.CreateDefaultContext()  # its signal in a simulation's context: a z from y = 0
    a = 1.0 - math.exp(-cfg.controller.period / PERIOD)
    np.testing.assert_allclose(loop.signal(context, "zmp_lp", "zmp_filtered"), a * loop.signal(context, "est", "zmp"),
                               rtol=1e-12)


class ConstantOffset(Block):
    """A constant 2-vector, ``offset``."""

    def __init__(self, value):
        super().__init__()
        self._value = list(value)
        self.declare(outputs={"offset": 2}, depends=())

    def calc(self, context, u, x, y):
        y.offset = self._value


def test_a_users_block_feeds_an_input_of_the_loop_in_place_of_what_fed_it(runs):
    """``feeds``: the stabilizer's command-ZMP offset from a user's block instead of the builder's zero source: the
    command ZMP moves by exactly that offset at the first tick (nothing else has acted yet)."""
    cfg, plain_log, *_ = runs
    short = load_resolved("step_in_place", duration=0.004)
    spec = BlockSpec("shift", ConstantOffset((0.01, -0.02)), feeds={"st.zmp_command_offset": "offset"})
    log, _ = build_closed_loop(short, [spec]).simulate()
    np.testing.assert_allclose(log["st.zmp_command"][0] - plain_log["st.zmp_command"][0], [0.01, -0.02], atol=1e-15)
    with pytest.raises(ValueError, match=r"shift: feeds 'nowhere\.x': no block 'nowhere'"):
        build_closed_loop(short, [BlockSpec("shift", ConstantOffset((0.0, 0.0)), feeds={"nowhere.x": "offset"})])
    with pytest.raises(ValueError, match=r"inputs that nothing feeds: \['zmp_lp\.zmp'\]"):
        build_closed_loop(short, [BlockSpec("zmp_lp", ZmpLowPass(short.controller.period, PERIOD))])
    with pytest.raises(ValueError, match=r"a block's name must be .* got 'logger'"):
        build_closed_loop(short, [BlockSpec("logger", ConstantOffset((0.0, 0.0)))])
