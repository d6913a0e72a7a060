"""Where a command's files go, so that no run's data is lost or mixed with another's.

A run (or a plan) writes into a fresh hidden directory beside its target and, when every file is written, replaces the
target with it: a finished directory holds exactly that run's files, and a run that fails leaves the target as it
was. The target is checked before anything is computed: it may be absent, an empty directory, or a previous lomanip
output of the same command (a directory holding ``log.npz`` and ``config.yaml`` and no sub-directory; which command
wrote it, its log says: a plan never replaces a run, nor a run a plan); anything else is refused.

The staged directory ``.TARGET.partial-PID-HOST-XXXXXXXX`` (and, while the target is replaced, the previous output's
``.TARGET.old-PID-HOST-XXXXXXXX``) names the process that owns it. A process killed while writing (SIGKILL, a power
cut) leaves it behind: the next command that stages into the same parent removes every such directory whose owner is
gone (its host is this one and no process has its pid), restoring a previous output that was being replaced when its
target is missing. Another live process's staging is never touched.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import socket
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from lomanip.config.schema import ConfigError

OUTPUT_MARKERS = ("log.npz", "config.yaml")
LOG_KINDS = {"closed_loop": "run", "planner": "plan"}  # a log's meta kind -> the command whose output it is
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
# a staged directory's name: .TARGET.STAGE-PID-HOST- and mkdtemp's random part (HOST: 8 hex digits of the host name's
# hash, so that a directory another host's process owns on a shared file system is never judged by its pid here)
STAGED_NAME = re.compile(r"^\.(?P<target>.+)\.(?P<stage>partial|old)-(?P<pid>\d+)-(?P<host>[0-9a-f]{8})-[^/]+$")


def _host_tag() -> str:
    return hashlib.sha1(socket.gethostname().encode()).hexdigest()[:8]


def staging_prefix(target: Path, stage: str) -> str:
    """The name prefix of a directory this process stages ``target``'s files in (``stage``: 'partial' while they
    are written, 'old' for the previous output while the target is replaced)."""
    return f".{target.name}.{stage}-{os.getpid()}-{_host_tag()}-"


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def clean_stale_staging(parent: Path) -> list[Path]:
    """Remove the staged directories in ``parent`` whose owning process is gone (``STAGED_NAME``: this host, no
    process with its pid); a previous output that was being replaced goes back to its target when the target is
    missing. The directories removed."""
    host, removed = _host_tag(), []
    try:
        entries = list(parent.iterdir())
    except OSError:  # an unreadable parent: nothing of ours to clean
        return removed
    for entry in entries:
        match = STAGED_NAME.match(entry.name)
        if match is None or match["host"] != host or not entry.is_dir() or entry.is_symlink() \
                or _process_alive(int(match["pid"])):
            continue
        previous, target = entry / "run", parent / match["target"]
        if match["stage"] == "old" and previous.is_dir() and not (target.exists() or target.is_symlink()):
            os.replace(previous, target)
        shutil.rmtree(entry, ignore_errors=True)
        removed.append(entry)
    return removed


def _writable_ancestor(path: Path, flag: str) -> None:
    """The nearest existing ancestor of ``path`` must be a writable directory (the rest is created)."""
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ConfigError(f"{flag} {path}: {parent} is a file, not a directory")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise ConfigError(f"{flag} {path}: the directory {parent} is not writable")
            return


def is_output_dir(path: Path) -> bool:
    """Whether ``path`` is a directory a lomanip command wrote (its files, no sub-directory)."""
    entries = list(path.iterdir())
    names = {e.name for e in entries}
    return all(m in names for m in OUTPUT_MARKERS) and not any(e.is_dir() for e in entries)


def output_kind(path: Path) -> str | None:
    """Which command wrote the lomanip output ``path``, as its log's meta says: "run" (a closed loop's) or "plan";
    None when its log cannot be read (a damaged output: any command may replace it)."""
    try:
        with np.load(path / "log.npz", allow_pickle=False) as z:
            kind = json.loads(str(z["meta"])).get("kind")
    except (OSError, ValueError, KeyError, EOFError, AttributeError, zipfile.BadZipFile, json.JSONDecodeError):
        return None
    return LOG_KINDS.get(kind)


def check_output_dir(path: str | Path, flag: str = "--out", kind: str | None = None) -> Path:
    """``path`` as a target a command may replace; ConfigError (naming ``flag``) if it may not. ``kind`` ("run" or
    "plan"): what will be written there, which may replace only an output of its own kind."""
    path = Path(path)
    if path.exists() or path.is_symlink():
        if not path.is_dir() or path.is_symlink():
            raise ConfigError(f"{flag} {path}: exists and is not a directory; choose another {flag}")
        if any(path.iterdir()) and not is_output_dir(path):
            raise ConfigError(f"{flag} {path}: a non-empty directory that is not a lomanip output (no "
                              f"{' and '.join(OUTPUT_MARKERS)}, or sub-directories); choose another {flag} or empty it")
        held = output_kind(path) if kind is not None and any(path.iterdir()) else None
        if held is not None and held != kind:
            raise ConfigError(f"{flag} {path}: holds a {held}'s output, which a {kind} does not replace; choose "
                              f"another {flag}")
        if not os.access(path.parent if str(path.parent) else Path("."), os.W_OK | os.X_OK):
            raise ConfigError(f"{flag} {path}: its directory {path.parent} is not writable")
        return path
    _writable_ancestor(path, flag)
    return path


def check_writable_folder(path: str | Path, flag: str = "--out") -> Path:
    """``path`` as a folder a command adds its files to (each replaced on its own, ``replace_file``): a writable
    directory, or absent under a writable one."""
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise ConfigError(f"{flag} {path}: exists and is not a directory")
        if not os.access(path, os.W_OK | os.X_OK):
            raise ConfigError(f"{flag} {path}: the directory is not writable")
        return path
    _writable_ancestor(path, flag)
    return path


def check_output_file(path: str | Path, flag: str = "--out") -> Path:
    """``path`` as a figure file a command may write (or replace)."""
    path = Path(path)
    if path.suffix.lower() not in FIGURE_SUFFIXES:
        raise ConfigError(f"{flag} {path}: must end in one of {list(FIGURE_SUFFIXES)}")
    if path.exists() and not path.is_file():
        raise ConfigError(f"{flag} {path}: exists and is not a file")
    if path.exists() and not os.access(path, os.W_OK):
        raise ConfigError(f"{flag} {path}: exists and is not writable")
    _writable_ancestor(path, flag)
    return path


class OutputDir:
    """Stage a command's files and put them in place at ``commit()``::

        with OutputDir(target) as out:
            log.save(out.path / "log.npz")
            ...
            out.commit()

    Leaving the block without ``commit()`` (an exception) removes the staged files and leaves the target untouched.
    ``kind`` ("run" or "plan"; None: either) is what the command writes: it replaces only an output of its kind.
    """

    def __init__(self, target: str | Path, kind: str | None = None):
        self.kind = kind
        self.target = check_output_dir(target, kind=kind)
        self.path: Path | None = None
        self._committed = False

    def __enter__(self) -> "OutputDir":
        parent = self.target.absolute().parent
        with creating(self.target):
            parent.mkdir(parents=True, exist_ok=True)
            clean_stale_staging(parent)
            self.path = Path(tempfile.mkdtemp(prefix=staging_prefix(self.target, "partial"), dir=parent))
        return self

    def commit(self) -> Path:
        """Replace the target with the staged directory (the previous output, if any, is removed)."""
        target = self.target.absolute()
        old = None
        if target.exists():
            check_output_dir(self.target, kind=self.kind)  # still replaceable (nothing else appeared there meanwhile)
            old = Path(tempfile.mkdtemp(prefix=staging_prefix(target, "old"), dir=target.parent))
            os.replace(target, old / "run")
        os.replace(self.path, target)
        os.chmod(target, 0o777 & ~_umask())
        self._committed = True
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return self.target

    def __exit__(self, exc_type, exc, tb) -> None:
        if not self._committed and self.path is not None:
            shutil.rmtree(self.path, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def creating(path: Path, flag: str = "--out"):
    """Creating the folders and the staged file or folder of the output ``path``: an OSError there (a file system
    that refuses what its permissions allow, e.g. /proc) is the output's, a ConfigError naming it."""
    try:
        yield
    except OSError as e:
        raise ConfigError(f"{flag} {path}: cannot be written there ({e.strerror or type(e).__name__})") from None


def replace_file(write, path: str | Path) -> Path:
    """``write(tmp_path)`` to a temporary file beside ``path``, then move it to ``path`` in one step."""
    path = Path(path)
    with creating(path):
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
