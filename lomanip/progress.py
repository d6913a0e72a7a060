"""Progress of a simulation on stderr: a bar on a terminal, a plain status line now and then otherwise.

Both show the simulated time against the total, the real-time factor (simulated seconds per wall-clock second) and
the estimated time left.
"""

from __future__ import annotations

import sys
import time

BAR_WIDTH = 24
BAR_REFRESH = 0.2  # s of wall time between redraws of the bar
LINE_INTERVAL = 15.0  # s of wall time between status lines


def _clock(seconds: float) -> str:
    s = int(round(max(seconds, 0.0)))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class Progress:
    """``start()`` when the simulation starts, ``update(t)`` as it advances, ``close(t)`` at its end. ``mode``: 'bar',
    'lines' or 'off' ('auto': a bar if ``stream`` is a terminal, lines otherwise)."""

    def __init__(self, total: float, label: str = "", mode: str = "auto", stream=None):
        self.stream = stream if stream is not None else sys.stderr
        if mode == "auto":
            mode = "bar" if getattr(self.stream, "isatty", lambda: False)() else "lines"
        if mode not in ("bar", "lines", "off"):
            raise ValueError(f"progress mode must be 'auto', 'bar', 'lines' or 'off', got {mode!r}")
        self.mode, self.total, self.label = mode, float(total), label
        self._start, self._last, self._started = time.perf_counter(), -float("inf"), False

    def start(self) -> None:
        """The simulation starts now (the clock of the real-time factor; in 'lines' mode, the first line)."""
        self._start = time.perf_counter()
        self._last = -float("inf") if self.mode == "bar" else self._start
        if self.mode == "lines" and not self._started:
            self._write(f"{self.label}: simulating {self.total:.1f} s\n")
        self._started = True

    def status(self, t: float) -> str:
        """'12.3/23.0 s simulated, 0.78x real time, ETA 0:14'."""
        wall = time.perf_counter() - self._start
        rate = t / wall if wall > 0.0 else 0.0
        eta = _clock((self.total - t) / rate) if rate > 0.0 else "?"
        return f"{t:.1f}/{self.total:.1f} s simulated, {rate:.2f}x real time, ETA {eta}"

    def update(self, t: float) -> None:
        if self.mode == "off":
            return
        now = time.perf_counter()
        if now - self._last < (BAR_REFRESH if self.mode == "bar" else LINE_INTERVAL):
            return
        self._last = now
        if self.mode == "bar":
            filled = int(round(BAR_WIDTH * min(max(t / self.total, 0.0), 1.0))) if self.total > 0 else BAR_WIDTH
            self._write(f"\r{self.label} [{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {self.status(t)} \033[K")
        else:
            self._write(f"{self.label}: {self.status(t)}\n")

    def close(self, t: float, outcome: str = "") -> None:
        """The last line: where the simulation ended and why (``outcome``, e.g. 'fell at 3.2 s')."""
        if self.mode == "off":
            return
        wall = time.perf_counter() - self._start
        end = f"{self.label}: {t:.1f} s simulated in {_clock(wall)} ({t / wall if wall > 0 else 0.0:.2f}x real time)"
        end += f", {outcome}" if outcome else ""
        self._write(("\r\033[K" if self.mode == "bar" else "") + end + "\n")

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):  # a closed or broken stream: progress is not worth failing a run for
            self.mode = "off"
