"""TouchdownDetector: a swinging foot that lands early (within the window, loaded) counts as in contact; otherwise
the plan's contact phase passes through."""

import numpy as np
import pytest

from lomanip.config import SimConfig
from lomanip.systems.block import as_block
from lomanip.systems.contact import TouchdownDetector


def phase(planned, remaining, forces, **kw):
    det = as_block("contact", TouchdownDetector(**kw))
    ctx = det.CreateDefaultContext()
    det.GetInputPort("contact_phase").FixValue(ctx, np.asarray(planned, float))
    det.GetInputPort("swing_remaining").FixValue(ctx, np.asarray(remaining, float))
    det.GetInputPort("foot_forces").FixValue(ctx, np.asarray(forces, float))
    return det.GetOutputPort("contact_phase").Eval(ctx)


def test_planned_contact_passes_through_whatever_the_force():
    np.testing.assert_array_equal(phase([1, 0], [0.0, 0.5], [0.0, 0.0]), [1.0, 0.0])
    np.testing.assert_array_equal(phase([1, 1], [0.0, 0.0], [600.0, 0.0]), [1.0, 1.0])


def test_a_loaded_foot_near_its_planned_touchdown_has_landed():
    # right foot swinging, 0.05 s before its planned touchdown, already carrying 80 N
    np.testing.assert_array_equal(phase([1, 0], [0.0, 0.05], [520.0, 80.0]), [1.0, 1.0])
    # exactly at the window's edge and just above the force threshold (the defaults are the scenario's: SimConfig)
    window, force = SimConfig().touchdown_window, SimConfig().touchdown_force
    np.testing.assert_array_equal(phase([1, 0], [0.0, window], [520.0, force + 0.5]), [1.0, 1.0])
    np.testing.assert_array_equal(phase([1, 0], [0.0, window], [520.0, force - 0.5]), [1.0, 0.0])


def test_a_swinging_foot_is_not_landed_early_when_far_from_touchdown_or_unloaded():
    # loaded but 0.3 s before touchdown (scuffing mid-swing): the plan rules
    np.testing.assert_array_equal(phase([1, 0], [0.0, 0.3], [520.0, 200.0]), [1.0, 0.0])
    # near touchdown but only 20 N on the sole
    np.testing.assert_array_equal(phase([0, 1], [0.05, 0.0], [20.0, 580.0]), [0.0, 1.0])


def test_thresholds_are_configurable():
    np.testing.assert_array_equal(phase([1, 0], [0.0, 0.25], [500.0, 30.0], window=0.3, min_force=25.0), [1.0, 1.0])


@pytest.mark.parametrize("kw", [{"window": -0.1}, {"min_force": -1.0}])
def test_negative_thresholds_are_refused(kw):
    with pytest.raises(ValueError, match="window and min_force must be >= 0"):
        TouchdownDetector(**kw)
