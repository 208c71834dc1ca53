"""What every command shares: exit codes, the usage error, argument types, MODEL and --set."""

from __future__ import annotations

import argparse

from ..errors import UsageError

PROG = "vibroimpact"
EXIT_OK, EXIT_ERROR, EXIT_USAGE = 0, 1, 2


class Parser(argparse.ArgumentParser):
    """An ArgumentParser that raises instead of printing usage and exiting."""

    def error(self, message):  # noqa: D401 - argparse API
        raise UsageError(f"{message} (see '{self.prog} --help')")


def assignment(text: str) -> tuple[str, float]:
    """``NAME=VALUE`` -> (name, float); argparse type of ``--set``."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE (e.g. beta=0.01), got {text!r}")
    try:
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"value of {name} must be a number, got {value.strip()!r} in {text!r}") from None


def number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None


def add_model_arguments(p: argparse.ArgumentParser, *, example: str = "beta=0.01",
                        verb: str = "set") -> None:
    """MODEL (a catalogue name or a TOML model file) and the repeatable --set NAME=VALUE,
    shared by every command that takes a model."""
    p.add_argument("model", help="catalogue name (see 'vibroimpact models') or path of a TOML "
                   "model file (see examples/duffing_stop.toml)")
    p.add_argument("--set", dest="params", action="append", type=assignment, default=[],
                   metavar="NAME=VALUE",
                   help=f"{verb} a parameter (repeatable), e.g. --set {example}")


def check_output(path: str | None, what: str, *, plot: bool = False) -> None:
    """Check an output path before any work is done, so that no result is lost at the end.

    The parent directory is created when missing (as ``reproduce --out`` does); a path that is a
    directory, an unwritable directory or, with ``plot=True``, a format matplotlib cannot write
    is refused with a one-line :class:`~vibroimpact.errors.InputError` (exit code 2) naming ``what``
    (the option, e.g. ``"--plot"``).
    """
    import os
    from pathlib import Path

    from ..errors import InputError

    if path is None:
        return
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{what} {str(path)!r} is a directory; give a file name")
    parent = p.parent if str(p.parent) else Path(".")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{what} {str(path)!r}: cannot create the directory "
                               f"{str(parent)!r} ({exc.strerror or exc})") from None
    if not os.access(parent, os.W_OK):
        raise InputError(f"{what} {str(path)!r}: the directory {str(parent)!r} is not "
                               "writable")
    if plot:
        from matplotlib.figure import Figure

        supported = Figure().canvas.get_supported_filetypes()
        suffix = p.suffix.lower().lstrip(".")
        if suffix not in supported:
            raise InputError(
                f"{what} {str(path)!r}: unsupported format "
                f"{('.' + suffix) if suffix else '(no suffix)'}; use one of "
                + ", ".join("." + k for k in sorted(supported)))
