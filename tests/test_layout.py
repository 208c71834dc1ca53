"""The architecture rules of docs/architecture.md that import-linter does not check.

- no module under src/ is longer than 700 lines (a file holds one job);
- no module imports the package face (``vibroimpact/__init__.py``);
- no private name (``_x``) is imported across modules, except a private module of the same
  package (``simulate/_kernels.py`` from ``simulate/simulate.py``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "vibroimpact"
MAX_LINES = 700
MODULES = sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)


def _dotted(path: Path) -> list[str]:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def _package(path: Path) -> list[str]:
    parts = _dotted(path)
    return parts if path.name == "__init__.py" else parts[:-1]


def _target(path: Path, node: ast.ImportFrom) -> list[str] | None:
    """The absolute dotted module of ``from X import ...`` inside the package, else None."""
    if node.level == 0:
        mod = (node.module or "").split(".")
        return mod if mod[0] == "vibroimpact" else None
    base = _package(path)
    base = base[: len(base) - (node.level - 1)]
    return base + (node.module.split(".") if node.module else [])


def _is_module(parts: list[str]) -> bool:
    p = SRC.parent.joinpath(*parts)
    return p.with_suffix(".py").exists() or (p / "__init__.py").exists()


def _imports():
    for path in MODULES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                target = _target(path, node)
                if target is not None:
                    yield path, node, target
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name == "vibroimpact":
                        yield path, node, ["vibroimpact"]


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(SRC)))
def test_module_length(path):
    n = len(path.read_text().splitlines())
    assert n <= MAX_LINES, f"{path.relative_to(SRC)} has {n} lines (limit {MAX_LINES})"


def test_no_module_imports_the_package_face():
    bad = []
    for path, node, target in _imports():
        if path.name == "__init__.py" and _dotted(path) == ["vibroimpact"]:
            continue
        if target == ["vibroimpact"]:
            names = [a.name for a in getattr(node, "names", [])]
            if isinstance(node, ast.Import) or not all(_is_module(target + [n])
                                                        for n in names):
                bad.append(f"{path.relative_to(SRC)}:{node.lineno}")
    assert not bad, "modules importing the package face: " + ", ".join(bad)


def test_no_private_name_crosses_modules():
    bad = []
    for path, node, target in _imports():
        if not isinstance(node, ast.ImportFrom):
            continue
        for a in node.names:
            if not a.name.startswith("_") or a.name.startswith("__"):
                continue
            own_package = target == _package(path)
            if own_package and _is_module(target + [a.name]):
                continue  # a private module of the same package
            bad.append(f"{path.relative_to(SRC)}:{node.lineno} imports {a.name} from "
                       f"{'.'.join(target)}")
        mod_private = [t for t in target[1:] if t.startswith("_") and not t.startswith("__")]
        if mod_private and target[:-1] != _package(path) and target[0] == "vibroimpact" \
                and target[1:] not in (["_json"], ["_version"]):
            bad.append(f"{path.relative_to(SRC)}:{node.lineno} imports the private module "
                       f"{'.'.join(target)}")
    assert not bad, "private names across modules:\n" + "\n".join(bad)


def test_no_path_of_a_development_machine_in_the_product():
    """Code, docs, examples and package data cite the paper by its reference, never by a path of
    the machine they were written on."""
    import re

    root = SRC.parents[1]
    pattern = re.compile(r"(/work/|/root/|/home/\w|shared/paper|READING-NOTES)")
    places = [*SRC.rglob("*.py"), *SRC.rglob("*.md"), *(root / "docs").rglob("*.md"),
              *(root / "examples").rglob("*"), *(root / "benchmarks").rglob("*.py"),
              root / "README.md", root / "CHANGELOG.md", root / "pyproject.toml"]
    bad = [f"{p.relative_to(root)}:{i}" for p in places if p.is_file()
           for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1)
           if pattern.search(line)]
    assert not bad, "machine paths: " + ", ".join(bad)
