"""The error contract of the command line, shared by the test files that try bad input on it: a bad input exits 2
with one ``lomanip: error:`` line naming the field or the file, no traceback, and nothing created or changed on disk.
Each such file lists its cases as ``CASES = [(id, argv, what the line must name), ...]``; ``CASE_FILES`` are the
files counted together by ``test_cli_errors.test_there_are_enough_distinct_cases``."""

import os
from pathlib import Path

from lomanip.cli import main

CASE_FILES = ("test_cli_errors", "test_cli_errors_models", "test_cli_errors_studies", "test_cli_errors_objects",
              "test_cli_errors_divergence")


def write_files(folder: Path, files: dict[str, str]) -> Path:
    """The files ``{name: text}`` of a case file's fixture written into ``folder`` (made if absent)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (folder / name).write_text(text)
    return folder


def snapshot(root: Path) -> dict:
    """Every path under ``root`` with whether it is a folder, its size and its modification time."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = p.lstat()
            out[str(p.relative_to(root))] = (p.is_dir(), st.st_size, st.st_mtime_ns)
    return out


def assert_refused(root: Path, argv: list[str], names: str, capfd, code: int = 2) -> str:
    """``lomanip ARGV`` run in ``root`` exits ``code`` with one error line containing ``names``, no traceback, and
    ``root``'s tree unchanged; the line."""
    before = snapshot(root)
    cwd = os.getcwd()
    os.chdir(root)
    try:
        rc = main(argv)
    finally:
        os.chdir(cwd)
    out, err = capfd.readouterr()
    assert rc == code, (rc, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lomanip: error: "), err
    assert names in lines[0], lines[0]
    assert "Traceback" not in out + err
    assert snapshot(root) == before
    return lines[0]
