"""CLI sub-commands, one module each (listed in ``vibroimpact.cli.command_modules``).

Each module defines ``add_parser(subparsers)`` and ``run(args) -> int``. Its top level imports
only light modules (argparse, :mod:`.common`, :mod:`vibroimpact._json`); the science is imported
inside ``run``, so that building the parser (``vibroimpact --help``) imports none of it.
"""
