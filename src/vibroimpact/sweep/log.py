"""The resumable CSV log of a sweep: one row per finished point, appended as it finishes.

Layout: line 1 is ``# vibroimpact-sweep {json}``, the sweep's identity (task, model and its
signature, varied names, fixed values, options, and a fingerprint of the grid); line 2 the
column header; then one row per point. The header grows (the file is rewritten, atomically)
when a point brings a new column. A last line cut by an interrupted write is dropped.

While a sweep runs it holds an advisory lock (``fcntl.flock``) on the file: a second sweep
writing the same file is refused at once. A file that cannot be trusted on resume -- not
text, another sweep's, its header removed or damaged, a line with the wrong number of fields,
a bad index, a row in conflict with the grid or the fixed values, a point twice -- is refused
with its line number and left as it is.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SweepError
from .grid import Grid, value_key

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no locking
    fcntl = None

__all__ = ["CsvLog", "META_PREFIX", "fmt", "parse", "normalize", "grid_fingerprint"]

META_PREFIX = "# vibroimpact-sweep "
STRING_COLUMNS = ("status", "message", "worker")
#: the identity keys a resumed file must share with the sweep
IDENTITY = ("task", "model", "model_signature", "varied", "fixed", "options")


def fmt(v) -> str:
    """A value as written in the CSV (floats by ``repr``: they read back exactly)."""
    if v is None:
        return ""
    if isinstance(v, bool | np.bool_):
        return "True" if v else "False"
    if isinstance(v, float | np.floating):
        return repr(float(v))
    if isinstance(v, int | np.integer):
        return str(int(v))
    return str(v)


def parse(text: str, column: str):
    """A CSV field back as a value: text for the status and message columns, else a bool,
    int or float where it reads as one."""
    if text == "":
        return None
    if column in STRING_COLUMNS or column.endswith(("_status", "_message")):
        return text
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def normalize(row: Mapping[str, Any]) -> dict[str, Any]:
    """A row as it reads back from the CSV (so resumed and computed rows are alike)."""
    return {k: parse(fmt(v), k) for k, v in row.items()}


def grid_fingerprint(grid: Grid) -> str:
    """A digest of the grid's axes: tells a resume over the same grid from one over another."""
    text = json.dumps({k: [fmt(v) for v in vals] for k, vals in grid.axes.items()})
    return hashlib.sha256(text.encode()).hexdigest()[:16]


class CsvLog:
    """The CSV file of a sweep, locked while open; ``rows`` are the valid rows read back that
    are points of ``grid``, by grid index.

    Parameters
    ----------
    path : path
    meta : dict
        The sweep's identity (line 1); a file with another identity is refused.
    grid : Grid
    fixed : mapping
        The fixed values; every row must carry them.
    """

    def __init__(self, path: str | os.PathLike, meta: dict[str, Any], grid: Grid,
                 fixed: Mapping[str, Any]):
        self.path = Path(path)
        self.meta = {**meta, "grid": grid_fingerprint(grid)}
        self.grid = grid
        self.fixed = dict(fixed)
        self.columns: list[str] = []
        self.rows: dict[int, dict[str, Any]] = {}
        self._other: list[dict[str, Any]] = []  # rows of other grids of the same sweep
        self.fd = self._open_locked()
        try:
            data = self._read()
            if data:
                self._load(data)
            else:
                self._rewrite()
        except BaseException:
            self.close()
            raise

    # ---------------------------------------------------------------- lock and I/O
    def _open_locked(self) -> int:
        """A descriptor of the file (created if missing, and its directory) holding its
        exclusive lock."""
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise SweepError(f"{self.path}: cannot create the directory {self.path.parent} "
                             f"({exc.strerror or exc})") from None
        for _ in range(100):
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_APPEND | os.O_CREAT, 0o666)
            except IsADirectoryError:
                raise SweepError(f"{self.path} is a directory; give a file name") from None
            if fcntl is None:  # pragma: no cover
                return fd
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise SweepError(
                    f"{self.path} is being written by another sweep running now (it holds the "
                    "file's lock); wait until that sweep ends, or choose another output "
                    "file") from None
            try:
                current = os.stat(self.path).st_ino
            except FileNotFoundError:
                current = None
            if current == os.fstat(fd).st_ino:
                return fd
            os.close(fd)  # the file was replaced between open and lock: lock the new one
        raise SweepError(f"{self.path} keeps being replaced by another process; choose "
                         "another output file")  # pragma: no cover

    def _read(self) -> bytes:
        chunks = []
        offset = 0
        while True:
            b = os.pread(self.fd, 1 << 20, offset)
            if not b:
                return b"".join(chunks)
            chunks.append(b)
            offset += len(b)

    def close(self) -> None:
        """Release the lock."""
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None

    def _refuse(self, line: int | None, why: str):
        where = f"{self.path}, line {line}" if line is not None else str(self.path)
        raise SweepError(f"{where}: {why}; the file is left as it is: repair or remove it, or "
                         "choose another output file")

    # ------------------------------------------------------------------- reading
    def _load(self, data: bytes) -> None:
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            bad = exc.start
        else:
            bad = None
        if bad is not None:
            self._refuse(data[:bad].count(b"\n") + 1, f"not text (byte {bad} is not UTF-8): "
                         "this is not a vibroimpact sweep file")
        cut = not text.endswith("\n")
        if cut:  # a last line cut by an interrupted write: dropped
            text = text[:text.rfind("\n") + 1]
        lines = text.splitlines(keepends=True)
        if not lines or not lines[0].startswith(META_PREFIX):
            self._refuse(1, f"not a vibroimpact sweep file (its first line should start with "
                         f"{META_PREFIX.strip()!r})")
        why = "the sweep header is not a JSON object"
        try:
            meta = json.loads(lines[0][len(META_PREFIX):])
        except ValueError as exc:
            meta, why = None, f"unreadable sweep header ({exc})"
        if not isinstance(meta, dict):
            self._refuse(1, why)
        for key in IDENTITY:
            if meta.get(key) != self.meta.get(key):
                raise SweepError(
                    f"{self.path} was written by a different sweep ({key} = "
                    f"{meta.get(key)!r}, this sweep has {self.meta.get(key)!r}); resume only "
                    "the same sweep, or choose another out file")
        # the same grid: every row must be one of its points, at its index
        same_grid = meta.get("grid") == self.meta["grid"]
        reader = csv.reader(io.StringIO("".join(lines[1:])))
        header = next(reader, None)
        if header is not None:
            self._check_header(header)
            self.columns = header
        seen: dict[Any, int] = {}
        n = len(self.columns)
        while True:
            try:
                rec = next(reader)
            except StopIteration:
                break
            except csv.Error as exc:
                self._refuse(reader.line_num + 1, f"not a CSV row ({exc})")
            line = reader.line_num + 1
            if len(rec) != n:
                self._refuse(line, f"{len(rec)} fields where the header has {n}: not a row of "
                             "this sweep")
            row = {k: parse(v, k) for k, v in zip(self.columns, rec, strict=True) if v != ""}
            self._check_row(row, line, same_grid, seen)
        if not same_grid and (self.rows or self._other):
            # rows of several grids now: the index no longer identifies a point of one grid
            self.meta["grid"] = None
        if cut or meta.get("grid") != self.meta["grid"]:
            self._rewrite()

    def _check_header(self, header: list[str]) -> None:
        names = self.grid.names
        head = ["index", *names, *[k for k in self.fixed if k not in names], "status",
                "message"]
        if header[:len(head)] != head:
            self._refuse(2, f"the column header should start with {','.join(head)}, found "
                         f"{','.join(header[:len(head)])[:80]!r} (the header line was removed "
                         "or damaged)")
        if len(set(header)) != len(header) or "" in header:
            self._refuse(2, "the column header has an empty or repeated column name")

    def _check_row(self, row: dict[str, Any], line: int, same_grid: bool,
                   seen: dict[Any, int]) -> None:
        index = row.get("index")
        if isinstance(index, bool) or not isinstance(index, int) or index < 0:
            self._refuse(line, f"index {row.get('index')!r} is not a point number "
                         "(a non-negative integer)")
        if not isinstance(row.get("status"), str):
            self._refuse(line, "the row has no status")
        for k, v in self.fixed.items():
            if value_key(row.get(k)) != value_key(parse(fmt(v), k)):
                self._refuse(line, f"{k} = {row.get(k)!r} conflicts with the fixed value "
                             f"{k} = {fmt(v)}")
        try:
            key = tuple(value_key(row[k]) for k in self.grid.names)
        except KeyError as exc:
            self._refuse(line, f"the row has no value of the varied {exc.args[0]!r}")
        if key in seen:
            self._refuse(line, f"the point {self._point_text(row)} is already in line "
                         f"{seen[key]}")
        seen[key] = line
        i = self.grid.index(row)
        if same_grid:
            if index >= self.grid.size:
                self._refuse(line, f"index {index} is out of range: the grid has "
                             f"{self.grid.size} points")
            if i != index:
                where = (f"point {index} of the grid is {self._point_text(self.grid.point(index))}"
                         if i is None else f"it is point {i} of the grid")
                self._refuse(line, f"the row {self._point_text(row)} with index {index} "
                             f"conflicts with the grid ({where})")
        if i is None:
            self._other.append(row)
        else:
            self.rows[i] = row

    def _point_text(self, values: Mapping[str, Any]) -> str:
        return ", ".join(f"{k}={fmt(values.get(k))}" for k in self.grid.names)

    # ------------------------------------------------------------------- writing
    def _all_rows(self) -> Iterable[dict[str, Any]]:
        yield from self._other
        yield from (self.rows[i] for i in sorted(self.rows))

    def _rewrite(self) -> None:
        """The whole file written anew, atomically (a locked temporary file moved over it)."""
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as fh:
            fh.write(META_PREFIX + json.dumps(self.meta) + "\n")
            if self.columns:
                w = csv.DictWriter(fh, fieldnames=self.columns, restval="")
                w.writeheader()
                for r in self._all_rows():
                    w.writerow({k: fmt(v) for k, v in r.items()})
        fd = os.open(tmp, os.O_RDWR | os.O_APPEND)
        if fcntl is not None:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # a new file: nobody else has it
        os.replace(tmp, self.path)
        self.close()
        self.fd = fd

    def discard(self, indices: Iterable[int]) -> None:
        """Remove the rows of these points (recomputed with ``retry_failed``)."""
        indices = [i for i in indices if i in self.rows]
        if indices:
            for i in indices:
                del self.rows[i]
            self._rewrite()

    def append(self, index: int, row: dict[str, Any]) -> None:
        """Add the row of point ``index`` (flushed at once)."""
        self.rows[index] = row
        new = [k for k in row if k not in self.columns]
        if new or not self.columns:
            self.columns += new
            self._rewrite()
            return
        buf = io.StringIO()
        csv.DictWriter(buf, fieldnames=self.columns, restval="").writerow(
            {k: fmt(v) for k, v in row.items()})
        os.write(self.fd, buf.getvalue().encode())
