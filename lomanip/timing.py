"""Per-block timing of a closed loop: exclusive wall time of each block's Python callbacks, per controller tick.

``BlockTimer`` wraps the callback methods of the block classes *before* the diagram is built (Drake keeps the bound
methods it was given at declaration), attributes each call's exclusive time (nested evaluations of upstream blocks are
subtracted from the caller) to the tick floor(t / dt), and restores the classes on exit.

``ReplayCallbacks`` wraps the same callbacks so that each computes once and then replays its first result (an output
copies it, an update does nothing): the closed loop's cost with free Python blocks, i.e. what the diagram, the
events, the callbacks' crossings into Python and the plant cost on their own (the robot then holds its first
commands: it stands).
"""

from __future__ import annotations

import time
from collections import defaultdict

import numpy as np

from lomanip.systems.contact import TouchdownDetector
from lomanip.systems.diff_ik import DifferentialIK
from lomanip.systems.estimator import StateEstimator
from lomanip.systems.foot_damping import FootDampingControl
from lomanip.systems.hand_impedance import HandImpedanceControl
from lomanip.systems.loads import WrenchLoads
from lomanip.systems.logger import TickLogger
from lomanip.systems.object_observer import ObjectObserver
from lomanip.systems.pattern_generator import PreviewControlPG
from lomanip.systems.reference import ReferenceGenerator
from lomanip.systems.sensors import ForceTorqueSensor
from lomanip.systems.servo import ServoTargetInterpolator
from lomanip.systems.stabilizer import DcmFeedback, ForceErrorFilter, NetFootWrench
from lomanip.systems.wrench_qp import WrenchDistributionQP

BLOCKS = {  # by block name (lomanip.diagram): the classes and callbacks that are its Python cost per tick
    "ref": (ReferenceGenerator, ("_calc_horizons", "_calc_now")),
    "pg": (PreviewControlPG, ("_update", "_calc_bundle")),
    "st": None,  # the sum of its subsystems below
    "st.force_error": (ForceErrorFilter, ("_update", "_calc_bundle")),
    "st.dcm_feedback": (DcmFeedback, ("_update", "_calc_bundle")),
    "st.net_wrench": (NetFootWrench, ("_calc",)),
    "qp": (WrenchDistributionQP, ("_calc_bundle",)),
    "damping": (FootDampingControl, ("_update", "_calc_bundle")),
    "ik": (DifferentialIK, ("_update", "_calc_desired", "_calc_q", "_calc_com_cmd", "_calc_err", "_calc_anchor",
                            "_calc_ff")),
    "servo": (ServoTargetInterpolator, ("_calc",)),
    "est": (StateEstimator, ("_calc",)),
    "ft": (ForceTorqueSensor, ("_calc",)),
    "contact": (TouchdownDetector, ("_calc",)),
    "impedance": (HandImpedanceControl, ("_update", "_calc_bundle")),
    "object": (ObjectObserver, ("_calc",)),
    "loads": (WrenchLoads, ("_calc",)),
    "logger": (TickLogger, ("_record",)),
}


class _Patched:
    """Replaces the BLOCKS callbacks by ``self._wrap(block, fn)`` while active (before the diagram is built)."""

    def __init__(self):
        self._saved: list[tuple[type, str, object]] = []

    def __enter__(self):
        for block, spec in BLOCKS.items():
            if spec is None:
                continue
            cls, methods = spec
            for m in methods:
                fn = cls.__dict__[m]
                self._saved.append((cls, m, fn))
                setattr(cls, m, self._wrap(block, fn))
        return self

    def __exit__(self, *exc):
        for cls, m, fn in reversed(self._saved):
            setattr(cls, m, fn)
        self._saved.clear()


class ReplayCallbacks(_Patched):
    """Each block callback computes once per system (and output size), then replays that result."""

    def _wrap(self, block: str, fn):
        done: dict = {}

        def replay(obj, context, out, *args, **kwargs):
            if fn.__name__ in ("_update", "_record"):  # an update event: the state keeps its value
                if id(obj) not in done:
                    done[id(obj)] = fn(obj, context, out, *args, **kwargs)
                return None
            key = (id(obj), out.size())
            if key not in done:
                fn(obj, context, out, *args, **kwargs)
                done[key] = out.get_value().copy()
            else:
                out.get_mutable_value()[:] = done[key]
            return None

        return replay


class BlockTimer(_Patched):
    def __init__(self, dt: float):
        super().__init__()
        self.dt = dt
        self.samples: dict[str, dict[int, float]] = defaultdict(lambda: defaultdict(float))
        self.calls: dict[str, int] = defaultdict(int)
        self._stack: list[float] = []

    def _wrap(self, block: str, fn):
        timer = self

        def wrapped(obj, context, *args, **kwargs):
            timer._stack.append(0.0)
            t0 = time.perf_counter()
            try:
                return fn(obj, context, *args, **kwargs)
            finally:
                elapsed = time.perf_counter() - t0
                child = timer._stack.pop()
                if timer._stack:
                    timer._stack[-1] += elapsed
                tick = int(context.get_time() / timer.dt + 1e-6)
                timer.samples[block][tick] += elapsed - child
                timer.calls[block] += 1

        return wrapped

    def medians_us(self, ticks: int) -> dict[str, float]:
        """Median over ``ticks`` controller ticks of each block's exclusive time per tick [us] (0 for idle ticks)."""
        out = {}
        for block in BLOCKS:
            if block == "st":
                continue
            per_tick = np.zeros(ticks)
            for k, v in self.samples.get(block, {}).items():
                if 0 <= k < ticks:
                    per_tick[k] = v
            out[block] = float(np.median(per_tick) * 1e6)
        out["st"] = sum(v for k, v in out.items() if k.startswith("st."))
        return out
