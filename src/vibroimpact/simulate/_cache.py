"""Self-repair of numba's on-disk cache of the kernels (no numba imported here).

numba loads a cached compilation at a function's first call; a damaged cache file (a garbage
or truncated ``.nbi`` / ``.nbc``) makes that load raise on every later run. The calls of the
kernels go through :func:`call_repairing_cache`, which removes the cache files of the kernels'
modules and calls again (numba recompiles and writes them anew), with a ``RuntimeWarning``.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path


def _from_numba_cache(exc: BaseException) -> bool:
    """Whether ``exc`` was raised while numba loaded a cached compilation."""
    tb = exc.__traceback__
    tail = os.path.join("numba", "core", "caching.py")
    while tb is not None:
        if tb.tb_frame.f_code.co_filename.endswith(tail):
            return True
        tb = tb.tb_next
    return False


def clear_numba_cache(modules) -> list[str]:
    """Remove the numba cache files (index and data) of every jitted function of ``modules``."""
    removed = []
    for mod in modules:
        for obj in vars(mod).values():
            cf = getattr(getattr(obj, "_cache", None), "_cache_file", None)
            if cf is None:
                continue
            folder = Path(cf._cache_path)
            for f in [Path(cf._index_path),
                      *folder.glob(cf._data_name_pattern.replace("{number}", "*"))]:
                try:
                    f.unlink()
                    removed.append(str(f))
                except FileNotFoundError:
                    pass
    return removed


def call_repairing_cache(fn, modules, *args):
    """``fn(*args)``; if numba fails to load ``fn``'s cached machine code (a damaged cache file),
    clear the cache of ``modules``, warn, and call again (numba then recompiles)."""
    try:
        return fn(*args)
    except Exception as exc:
        if not _from_numba_cache(exc):
            raise
        removed = clear_numba_cache(modules)
        warnings.warn(f"vibroimpact: the numba cache of the simulation kernels was damaged "
                      f"({type(exc).__name__}: {exc}); removed {len(removed)} cache files and "
                      "recompiled", RuntimeWarning, stacklevel=4)
        return fn(*args)
