"""The ``bearing-crosscheck`` command line: ``parser`` (the sub-commands and their flags),
``commands`` (what each does), ``inputs`` (the checks of flags and files before anything runs).

Exit codes: 0 success, 1 a run failed or a check did not pass, 2 bad input (one line
on stderr, no traceback).

May import: everything in `comparisons`; nothing imports it.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import sys
from typing import Sequence

from .parser import build_parser


def main(argv: Sequence[str] | None = None) -> int:
    """Parse `argv` (default: the command line), run the command and return its exit code."""
    args = build_parser().parse_args(argv)
    from analytic.errors import BearingError, SimulationError  # after parsing: --help stays light

    try:
        return args.func(args)
    except SimulationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except BearingError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`| head`): stop quietly, as other command-line tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as exc:  # an output that could not be written after the checks (a full disk, a folder gone)
        return _unwritable(exc)


def _unwritable(exc: OSError) -> int:
    """One line on stderr (if stderr itself can be written) for an output that failed; exit code 2."""
    with contextlib.suppress(OSError):
        os.write(2, f"error: could not write {exc.filename or 'the output'}: {exc.strerror or exc}; "
                    "free space or choose another output folder\n".encode())
    return 2


def run() -> None:
    """The console script (``bearing-crosscheck``, ``python -m comparisons.cli``): `main`, then the exit
    handlers and a flush of stdout and stderr, then the exit itself without the interpreter's teardown of
    every module (numba's, matplotlib's and pint's take about 0.4 s after a report); every file is closed
    and written by then (each one atomically)."""
    try:
        code = main()
    except SystemExit as exc:  # --help, --version, a usage error: argparse has written its text, to be flushed
        code = 0 if exc.code is None else exc.code if isinstance(exc.code, int) else 1
    except OSError as exc:  # --version on a full disk (argparse itself ignores a failed --help)
        code = _unwritable(exc)
    atexit._run_exitfuncs()  # what a normal exit runs first: logging's flush, multiprocessing's clean-up
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (BrokenPipeError, ValueError):  # a reader gone away, a stream closed by the command
            code = code or 141
        except OSError as exc:  # e.g. stdout on a full disk
            code = _unwritable(exc) if code != 2 else code
    os._exit(code)
