"""The ``lomanip`` command's entry point (and ``python -m lomanip``). The command line's imports (Drake, numpy,
matplotlib) take about a second. A Ctrl-C or SIGTERM during them is noted, not raised (raised inside Drake's
initialisation it surfaces as another error and a traceback), and once they are done the command ends with the code
and the one line of that signal anywhere else: 130 ``lomanip: interrupted``, 143 ``lomanip: terminated``."""

import signal
import sys

ENDED = {signal.SIGINT: (130, "interrupted"), signal.SIGTERM: (143, "terminated")}  # as lomanip.cli ends them


def main() -> int:
    noted: list[int] = []
    previous = {sig: signal.signal(sig, lambda signum, frame: noted.append(signum)) for sig in ENDED}
    try:
        from lomanip.cli import main as command_line
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if noted:
        code, what = ENDED[noted[0]]
        try:
            sys.stderr.write(f"lomanip: {what}\n")
        except (OSError, ValueError, AttributeError):  # no stderr to say it on
            pass
        return code
    return command_line()


if __name__ == "__main__":
    sys.exit(main())
