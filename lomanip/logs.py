"""Run logs: named channels sampled at the controller period, saved as one ``log.npz``.

A log holds ``time`` (N,) and channels ``name -> (N, width)`` arrays, plus ``meta`` (the resolved config as YAML,
package versions). ``lomanip plot`` works from a saved log alone.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lomanip.config.schema import ConfigError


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

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {f"ch/{k}": v for k, v in self.channels.items()}
        np.savez_compressed(path, time=self.time, meta=np.array(json.dumps(self.meta)), **arrays)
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
        for name, values in channels.items():
            if values.ndim != 2 or values.shape[0] != time.size:
                raise ConfigError(f"{path}: channel {name!r} has shape {values.shape}, expected ({time.size}, n)")
        return cls(time=time, channels=channels, meta=meta)

    def require(self, names, what: str, path: str | Path = "log") -> None:
        """ConfigError unless the log has every channel of ``names`` (``what``: what needs them)."""
        missing = [n for n in names if n not in self.channels]
        if missing:
            raise ConfigError(f"{path}: {what} needs the channels {missing}, which this "
                              f"{self.meta.get('kind', 'unknown')} log does not have")


def versions(robot_distribution: str | None = None) -> dict:
    """Versions of the packages a result depends on (with the one the robot's URDF comes from)."""
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for pkg in ("lomanip", "drake", "osqp", "numpy", "scipy") + ((robot_distribution,) if robot_distribution else ()):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out
