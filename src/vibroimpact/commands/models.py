"""``vibroimpact models [NAME] [--json]``: the catalogue, each model with its parameters."""

from __future__ import annotations

from .._json import dumps
from .common import EXIT_OK


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("models", help="list the catalogue models with their parameters",
                       description="List the catalogue models: name, description, and each "
                       "parameter with its default and valid range.")
    p.add_argument("name", nargs="?", help="describe only this model (equation, stops, ...)")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def _models_data(name: str | None) -> dict:
    from ..catalog import model, models

    names = [name] if name is not None else list(models())
    out = {}
    for n in names:
        m = model(n)
        out[n] = {
            "description": m.description,
            "reference": m.reference,
            "equation": f"s'' = {m.F}",
            "stops": [{"side": st.side, "position": str(st.position), "R": str(st.R)}
                      for st in m.stops],
            "parameters": [{"name": p.name, "default": p.default, "range": p.range_text,
                            "description": p.description} for p in m.parameters],
        }
    return out


def run(args) -> int:
    data = _models_data(args.name)
    if args.json:
        print(dumps(data, indent=2))
        return EXIT_OK
    if args.name is not None:
        from ..catalog import model

        print(model(args.name).describe())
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
