"""What every command shares: exit codes, the usage error, argument types, MODEL and --set."""

from __future__ import annotations

import argparse

PROG = "vibroimpact"
EXIT_OK, EXIT_ERROR, EXIT_USAGE = 0, 1, 2


class UsageError(Exception):
    """A bad command line (unknown option, malformed value); exit code 2."""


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
