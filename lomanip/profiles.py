"""Time profiles of hand wrenches: cubic ramps between levels plus windowed sinusoids. Pure numpy.

A profile is the sum of
- levels: starting from zero, the wrench moves to each level's value over [time, time + ramp] by a cubic smoothstep
  (zero rate at both ends) and holds it until the next level;
- sinusoids: amplitude * sin(2 pi (t - start) / period + phase) on [start, start + cycles * period], zero outside.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lomanip.footsteps import smoothstep


@dataclass(frozen=True)
class Level:
    time: float
    ramp: float
    force: np.ndarray
    moment: np.ndarray


@dataclass(frozen=True)
class Sinusoid:
    start: float
    period: float
    cycles: float
    force: np.ndarray
    moment: np.ndarray
    phase: float = 0.0


@dataclass(frozen=True)
class WrenchProfile:
    """Sum of ramped levels and sinusoids. ``evaluate`` returns force (N, 3) and moment (N, 3)."""

    levels: tuple[Level, ...] = ()
    sinusoids: tuple[Sinusoid, ...] = field(default=())

    def __post_init__(self):
        prev = -np.inf
        for i, lv in enumerate(self.levels):
            if lv.ramp < 0.0:
                raise ValueError(f"wrench level {i}: ramp must be >= 0 s, got {lv.ramp}")
            if lv.time < prev - 1e-12:
                raise ValueError(f"wrench level {i}: time {lv.time} s is before the previous level ends ({prev} s)")
            prev = lv.time + lv.ramp
        for i, sn in enumerate(self.sinusoids):
            if sn.period <= 0.0:
                raise ValueError(f"wrench sinusoid {i}: period must be > 0 s, got {sn.period}")
            if sn.cycles < 0.0:
                raise ValueError(f"wrench sinusoid {i}: cycles must be >= 0, got {sn.cycles}")

    def evaluate(self, times) -> tuple[np.ndarray, np.ndarray]:
        t = np.atleast_1d(np.asarray(times, dtype=float))
        w = np.zeros((t.size, 6))
        prev = np.zeros(6)
        for lv in self.levels:
            target = np.concatenate([lv.force, lv.moment])
            if lv.ramp > 0.0:
                s, _ = smoothstep((t - lv.time) / lv.ramp)
            else:
                s = (t >= lv.time).astype(float)
            w += s[:, None] * (target - prev)
            prev = target
        for sn in self.sinusoids:
            amp = np.concatenate([sn.force, sn.moment])
            inside = (t >= sn.start) & (t <= sn.start + sn.cycles * sn.period)
            w[inside] += np.sin(2.0 * np.pi * (t[inside] - sn.start) / sn.period + sn.phase)[:, None] * amp
        return w[:, :3], w[:, 3:]

    @property
    def is_zero(self) -> bool:
        return not any(np.any(lv.force) or np.any(lv.moment) for lv in self.levels) and not any(
            np.any(s.force) or np.any(s.moment) for s in self.sinusoids
        )
