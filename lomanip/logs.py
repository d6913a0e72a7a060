"""Run logs: named channels sampled at the controller period, saved as one ``log.npz``.

A log holds ``time`` (N,) and channels ``name -> (N, width)`` arrays, named ``block.signal`` (``est.zmp``,
``ref.left_foot_pose``), plus ``meta`` (the resolved config as YAML, package versions). ``lomanip plot`` works from a
saved log alone.

Read a channel by block and signal, ``log.est.zmp`` (any block's, a user's too; ``log["est.zmp"]`` is the same
array), and the packed or per-limb channels through the structured accessors, in the limb order of
``lomanip.layouts``: ``hand_wrenches()`` (measured, unpacked), ``planned_hand_wrenches()``, ``foot_poses()``,
``sole_poses()``, ``hand_poses()``.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np

from lomanip.config.schema import ConfigError
from lomanip.layouts import FEET, HANDS, unpack_hand_wrenches


class LogBlock:
    """The signals of one block of a log, by attribute: ``log.est`` is a LogBlock, ``log.est.zmp`` its ``est.zmp``
    array. A signal the block does not have is an AttributeError naming those it has (a signal named ``signals`` is
    ``log["BLOCK.signals"]``)."""

    __slots__ = ("_log", "_name")

    def __init__(self, log: "Log", name: str):
        self._log = log
        self._name = name

    @property
    def signals(self) -> list[str]:
        """The block's signal names (the part of its channel names after ``block.``), sorted."""
        return _names_under(self._log.channels, self._name)

    def __getattr__(self, signal: str):
        if signal.startswith("__") or signal in LogBlock.__slots__:
            raise AttributeError(signal)
        return _lookup(self._log, f"{self._name}.{signal}",
                       lambda: f"log block {self._name!r} has no signal {signal!r}; its signals: {self.signals}")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.signals))

    def __repr__(self) -> str:
        return f"<log block {self._name!r}: {self.signals}>"


def _names_under(channels: dict, prefix: str) -> list[str]:
    """The distinct next name components under ``prefix`` ("" for the top level) in the channel names."""
    start = f"{prefix}." if prefix else ""
    return sorted({k[len(start):].split(".", 1)[0] for k in channels if k.startswith(start)})


def _lookup(log: "Log", name: str, message):
    """The channel ``name``, or the block of the channels under it; else AttributeError(``message()``)."""
    channels = log.channels
    if name in channels:
        return channels[name]
    if any(k.startswith(name + ".") for k in channels):
        return LogBlock(log, name)
    raise AttributeError(message())


@dataclass
class Log:
    time: np.ndarray
    channels: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(f"log has no channel {name!r}; channels: {sorted(self.channels)}") from None

    def __contains__(self, name: str) -> bool:
        return name in self.channels

    def __getattr__(self, name: str):
        """``log.BLOCK``: the LogBlock of the channels ``BLOCK.*`` (only reached for names that are not attributes of
        Log: a block named like one, e.g. ``time``, is ``log.block("time")``)."""
        if name.startswith("__") or "channels" not in self.__dict__:  # dunders; copy/pickle before the fields exist
            raise AttributeError(name)
        return _lookup(self, name, lambda: f"log has no block {name!r}; its blocks: {self.blocks}")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.blocks))

    @property
    def blocks(self) -> list[str]:
        """The names of the blocks the channels come from (the part before the first dot), sorted."""
        return _names_under(self.channels, "")

    def block(self, name: str) -> LogBlock:
        """The channels ``name.*`` as a LogBlock (``log.block("est")`` is ``log.est``); AttributeError naming the
        log's blocks when there is none."""
        block = _lookup(self, name, lambda: f"log has no block {name!r}; its blocks: {self.blocks}")
        if not isinstance(block, LogBlock):
            raise AttributeError(f"log: {name!r} is a channel, not a block")
        return block

    # ------------------------------------------------------------------ the packed and per-limb channels
    def hand_wrenches(self, block: str = "est") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The measured hand wrenches (``est.hand_wrenches``, on the robot, world frame) as (positions, moments,
        forces), each (N, len(HANDS), 3) in HANDS order (lomanip.layouts.unpack_hand_wrenches)."""
        return unpack_hand_wrenches(self.block(block).hand_wrenches)

    def planned_hand_wrenches(self, block: str = "ref") -> tuple[np.ndarray, np.ndarray]:
        """The planned hand wrenches (``ref.{left,right}_hand_wrench``, spatial forces on the robot, world frame) as
        (moments, forces), each (N, len(HANDS), 3) in HANDS order."""
        w = self._per_limb(block, HANDS, "hand_wrench")
        return w[:, :, :3], w[:, :, 3:]

    def foot_poses(self, block: str = "ref") -> np.ndarray:
        """(N, len(FEET), 6) the feet's poses ``{block}.{foot}_foot_pose`` [x, y, z, roll, pitch, yaw], FEET order
        (the plan's by default)."""
        return self._per_limb(block, FEET, "foot_pose")

    def sole_poses(self, block: str = "est") -> np.ndarray:
        """(N, len(FEET), 6) the soles' measured poses ``{block}.{foot}_sole_pose``, FEET order."""
        return self._per_limb(block, FEET, "sole_pose")

    def hand_poses(self, block: str = "ref") -> np.ndarray:
        """(N, len(HANDS), 6) the hands' planned poses ``{block}.{hand}_hand_pose``, HANDS order."""
        return self._per_limb(block, HANDS, "hand_pose")

    def _per_limb(self, block: str, limbs: tuple[str, ...], signal: str) -> np.ndarray:
        b = self.block(block)
        return np.stack([getattr(b, f"{limb}_{signal}") for limb in limbs], axis=1)

    def head(self, rows: int) -> "Log":
        """The log of its first ``rows`` rows (copies; the same meta)."""
        return Log(time=self.time[:rows].copy(), channels={k: v[:rows].copy() for k, v in self.channels.items()},
                   meta=self.meta)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {f"ch/{k}": v for k, v in self.channels.items()}
        # each channel's width, so that a file whose channel was changed later is refused on load, not misread
        meta = self.meta | {"widths": {k: int(v.shape[1]) for k, v in self.channels.items()}}
        np.savez_compressed(path, time=self.time, meta=np.array(json.dumps(meta)), **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Log":
        """A saved log (``path`` or ``path``/log.npz). A missing, truncated or foreign file is a ConfigError naming
        it."""
        path = Path(path)
        if path.is_dir():
            path = path / "log.npz"
        if not path.is_file():
            raise ConfigError(f"{path}: no such log (a run directory holds log.npz)")
        try:
            with np.load(path, allow_pickle=False) as z:
                files = set(z.files)
                if not {"time", "meta"} <= files:
                    raise ConfigError(f"{path}: not a lomanip log (no time or meta)")
                channels = {k[3:]: z[k] for k in z.files if k.startswith("ch/")}
                time, meta = z["time"], json.loads(str(z["meta"]))
        except ConfigError:
            raise
        except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, json.JSONDecodeError) as e:
            raise ConfigError(f"{path}: not a readable lomanip log ({' '.join(str(e).split()) or type(e).__name__})") from e
        if time.ndim != 1 or not isinstance(meta, dict):
            raise ConfigError(f"{path}: not a lomanip log (malformed time or meta)")
        widths = meta.get("widths", {}) if isinstance(meta.get("widths"), dict) else {}
        for name, values in channels.items():
            if values.ndim != 2 or values.shape[0] != time.size:
                raise ConfigError(f"{path}: channel {name!r} has shape {values.shape}, expected ({time.size}, n)")
            if name in widths and values.shape[1] != widths[name]:
                raise ConfigError(f"{path}: channel {name!r} has {values.shape[1]} columns, but {widths[name]} when "
                                  "the log was written (the file was changed)")
        return cls(time=time, channels=channels, meta=meta)

    def require(self, names, what: str, path: str | Path = "log") -> None:
        """ConfigError unless the log has every channel of ``names`` (``what``: what needs them)."""
        missing = [n for n in names if n not in self.channels]
        if missing:
            raise ConfigError(f"{path}: {what} needs the channels {missing}, which this "
                              f"{self.meta.get('kind', 'unknown')} log does not have")


def versions(robot_distribution: str | None = None) -> dict:
    """Versions of the packages a result depends on (with the one the robot's URDF comes from)."""
    out = {}
    for pkg in ("lomanip", "drake", "osqp", "numpy", "scipy") + ((robot_distribution,) if robot_distribution else ()):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out
