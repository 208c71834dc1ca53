"""``vibroimpact models [NAME] [--json]``: the catalogue, each model with its parameters."""

from __future__ import annotations

from .._json import dumps
from .common import EXIT_OK


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("models", help="list the catalogue models with their parameters",
                              description="List the catalogue models: name, description, and "
                              "each parameter with its default and valid range.")
    p.add_argument("name", nargs="?", help="describe only this model (equation, stops, ...)")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def run(args) -> int:
    from ..catalog import entry, names

    selected = names() if args.name is None else (args.name,)
    data = {n: entry(n).to_dict() for n in selected}
    if args.json:
        print(dumps(data, indent=2))
        return EXIT_OK
    if args.name is not None:
        print(entry(args.name).build().describe())
        return EXIT_OK
    width = max(len(n) for n in data)
    for i, (n, d) in enumerate(data.items()):
        if i:
            print()
        print(f"{n:<{width}}  {d['description']}")
        pw = max((len(p["name"]) for p in d["parameters"]), default=0)
        for p in d["parameters"]:
            default = f"{p['default']:g}"
            print(f"    {p['name']:<{pw}} = {default:<9} in {p['range']:<14} {p['description']}")
    return EXIT_OK
