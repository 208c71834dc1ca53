"""``python -m vibroimpact``: the command line (see :mod:`vibroimpact.cli`)."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
