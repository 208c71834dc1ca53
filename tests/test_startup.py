"""Start-up: ``import vibroimpact`` and the CLI's parser import none of the science.

Each check runs in a fresh interpreter and reads ``sys.modules``; nothing here is timed (the
times are measured by ``benchmarks/bench_startup.py``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

HEAVY = ("sympy", "numba", "matplotlib", "pandas", "dask", "scipy", "numpy")


def _python(code: str, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code), *args],
                          capture_output=True, text=True, timeout=timeout, env=os.environ)


def _imported_after(code: str) -> list[str]:
    res = _python(textwrap.dedent(code) + textwrap.dedent(f"""
        import json, sys
        print(json.dumps(sorted(m for m in {HEAVY!r} if m in sys.modules)))
        """))
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.splitlines()[-1])


def test_import_vibroimpact_imports_no_science():
    assert _imported_after("import vibroimpact") == []


def test_public_names_are_all_there_and_load_on_first_use():
    res = _python("""
        import sys, vibroimpact as vi
        assert "sympy" not in sys.modules
        assert sorted(dir(vi)) == sorted(set(dir(vi)))
        missing = [n for n in vi.__all__ if n not in dir(vi)]
        assert not missing, missing
        for n in vi.__all__:
            assert getattr(vi, n) is not None, n
        from vibroimpact import *  # noqa: F403
        # a submodule of the same name as a public function does not replace the function
        import vibroimpact.model, vibroimpact.simulate, vibroimpact.transform, vibroimpact.sweep
        assert callable(vi.model) and vi.model.__module__ == "vibroimpact.catalog"
        assert vi.simulate.__module__ == "vibroimpact.simulate.simulate"
        assert vi.transform.__module__ == "vibroimpact.transform.chain"
        assert vi.sweep.__name__ == "vibroimpact.sweep" and callable(vi.sweep.sweep)
        assert sys.modules["vibroimpact.simulate"].__name__ == "vibroimpact.simulate"
        try:
            vi.no_such_name
        except AttributeError as exc:
            assert "no_such_name" in str(exc)
        else:
            raise AssertionError("no AttributeError")
        print("ok")
        """)
    assert res.returncode == 0 and res.stdout.strip() == "ok", res.stderr


def test_help_in_subprocess():
    res = subprocess.run([sys.executable, "-m", "vibroimpact", "--help"], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    for command in ("models", "simulate", "average", "stationary", "sweep", "response",
                    "reproduce"):
        assert command in res.stdout


def test_models_listing_needs_no_model_built():
    # the catalogue's descriptions and parameter tables are data: listing them builds nothing
    code = """
        from vibroimpact.catalog import entry, is_model_name, names
        assert is_model_name("oscillator-stop") and not is_model_name("x") and len(names()) == 6
        data = entry("oscillator-stop").to_dict()
        assert data["equation"] == "s'' = -2*beta*v - s"
        """
    assert "sympy" not in _imported_after(code)


def test_parser_imports_no_science():
    assert _imported_after("from vibroimpact.cli import build_parser; build_parser()") == []
