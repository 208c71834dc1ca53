"""Command line: ``vibroimpact COMMAND ...``, one module per command in :mod:`vibroimpact.commands`.

A thin layer over the library: parse, call one library function, print. Every
:class:`~vibroimpact.VibroImpactError` and every bad command-line value ends as one line
``vibroimpact: error: ...`` on stderr, with exit code 1 (domain error) or 2 (usage error).
Nothing happens at import; :func:`main` is the entry point (``python -m vibroimpact`` too).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Sequence

from .commands.common import (
    EXIT_ERROR,
    EXIT_OK,
    EXIT_USAGE,
    PROG,
    Parser,
    UsageError,
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (built on demand, never at import)."""
    from ._version import __version__

    parser = Parser(prog=PROG, description="Near-elastic vibro-impact analysis after "
                     "Thomsen & Fidlin (2008): catalogue models, simulation, paper figures.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    for _name, mod in _plugins():
        mod.add_parser(sub)
    return parser


#: Sub-commands that live in their own module ``vibroimpact.commands.<name>``; each module
#: defines ``add_parser(subparsers)`` and ``run(args) -> int``. Listed here, loaded when present.
PLUGINS = ("models", "simulate", "reproduce", "average", "stationary", "sweep", "response")


def _plugins():
    import importlib
    import importlib.util

    for name in PLUGINS:
        if importlib.util.find_spec(f"vibroimpact.commands.{name}") is not None:
            yield name, importlib.import_module(f"vibroimpact.commands.{name}")


def _error(message: str, code: int) -> int:
    print(f"{PROG}: error: {' '.join(str(message).split())}", file=sys.stderr)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    from .errors import VibroImpactError

    try:
        args = build_parser().parse_args(argv)
    except UsageError as exc:
        return _error(str(exc), EXIT_USAGE)
    except SystemExit as exc:  # --help, --version
        return exc.code if isinstance(exc.code, int) else EXIT_OK
    if args.command is None:
        names = [n for n, _ in _plugins()]
        return _error(f"a command is required: {', '.join(names)} (see '{PROG} --help')",
                      EXIT_USAGE)
    try:
        run = dict(_plugins())[args.command].run
        return run(args)
    except VibroImpactError as exc:
        return _error(str(exc), EXIT_ERROR)
    except BrokenPipeError:  # stdout closed early (| head): stop quietly, as Unix tools do
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return EXIT_ERROR
    except OSError as exc:  # unwritable --out / --plot path, full disk, ...
        what = exc.strerror or str(exc)
        return _error(f"{exc.filename}: {what}" if exc.filename else what, EXIT_ERROR)
    except KeyboardInterrupt as exc:  # e.g. vibroimpact.sweep.SweepInterrupted: what was kept
        if argv is None:
            # the program itself (not an in-process call): it ends now, and a second ^C (a
            # terminal or timeout(1) send more than one) must not turn its exit into a traceback
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        return _error(f"interrupted: {exc}" if str(exc) else "interrupted", 130)
