"""The micro-element tables of a gear pair, kept on disk between runs.

Tabulating k(t) and the meshing-state functions of a gear pair (:func:`bevelsweep.gear.tables.build_tables`)
takes most of a second; every command on the same pair needs the same tables.  They are kept in
``$BEVELSWEEP_CACHE_DIR/tables`` (default ``$XDG_CACHE_HOME/bevelsweep``, else ``~/.cache/bevelsweep``),
one file per key, where the key is a digest of everything the tables depend on: the ``[gear]`` section,
the friction coefficients and reading, the bevelsweep and numpy versions and the source of the
gear modules (a changed formula is a new key).

A cache file is data, never code: an ``.npz`` archive of plain arrays read with ``allow_pickle=False``,
the scalar fields as one JSON text, and the key the file was written for, which must equal the key
asked for.  A file that cannot be read or fails a check is built again and replaced; a cache that
cannot be written is skipped.  Each file is written to a temporary name created exclusively in the
folder and renamed, so concurrent runs never read half a file.  At most :data:`KEEP` files are kept
(the oldest go).  ``BEVELSWEEP_CACHE_DIR=`` (empty) turns the cache off.
"""

import dataclasses
import hashlib
import json
import os
import tempfile
import zipfile
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import TypeVar

import numpy as np

from ..version import __version__

T = TypeVar("T")  # what a cache entry holds
KEEP = 256  # table files kept; a sweep of a friction coefficient makes one per point
SUFFIX = ".npz"  # a table file: an archive of plain arrays and one JSON text
_SOURCES = Path(__file__).resolve().parent


def cache_folder() -> Path | None:
    """The folder of the table files, or None when the cache is off."""
    root = os.environ.get("BEVELSWEEP_CACHE_DIR")
    if root is None:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(base, "bevelsweep")
    return Path(root) / "tables" if root else None


@lru_cache(maxsize=1)
def _source_digest():
    h = hashlib.sha256()
    for path in sorted(_SOURCES.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def table_key(*inputs: object) -> str:
    """The digest naming the table file of ``inputs`` (reprs of the gear config and the friction settings)."""
    h = hashlib.sha256()
    for part in (__version__, np.__version__, _source_digest(), *map(repr, inputs)):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:32]


def _encode(obj: object) -> tuple[dict, str]:
    """The arrays of a cache file for the dataclass ``obj``: its arrays as they are, the rest as JSON."""
    arrays, scalars = {}, {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, np.ndarray):
            arrays[f.name] = v
        else:
            scalars[f.name] = v
    return arrays, json.dumps(scalars, allow_nan=True)


def _tuples(value):
    """JSON lists back to the tuples they were (dicts of tuples included)."""
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    if isinstance(value, dict):
        return {k: _tuples(v) for k, v in value.items()}
    return value


def _decode(data, kind, key):
    """The ``kind`` instance held by the opened archive ``data``, or None if it is not one written for ``key``."""
    if "key" not in data.files or "fields" not in data.files or str(data["key"][()]) != key:
        return None
    scalars = json.loads(str(data["fields"][()]))
    if not isinstance(scalars, dict):
        return None
    values = {}
    for f in dataclasses.fields(kind):
        if f.name in data.files:
            arr = data[f.name]
            if arr.dtype.kind not in "fiu":
                return None
            values[f.name] = np.ascontiguousarray(arr)
        elif f.name in scalars:
            values[f.name] = _tuples(scalars[f.name])
        else:
            return None
    return kind(**values)


def cached(build: Callable[[], T], kind: type, *inputs: object) -> T:
    """``build()``, or the ``kind`` dataclass kept for ``inputs`` by an earlier call."""
    folder = cache_folder()
    if folder is None:
        return build()
    key = table_key(*inputs)
    path = folder / f"{key}{SUFFIX}"
    try:
        if path.is_file() and not path.is_symlink():
            with np.load(path, allow_pickle=False) as data:
                obj = _decode(data, kind, key)
            if obj is not None:
                return obj
    except (OSError, ValueError, TypeError, KeyError, zipfile.BadZipFile, json.JSONDecodeError):
        pass  # absent, truncated, foreign or from another layout: build it again
    obj = build()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        arrays, scalars = _encode(obj)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tables-", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, key=np.array(key), fields=np.array(scalars), **arrays)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        _prune(folder)
    except OSError:  # a read-only home, a full disk: run without the cache
        pass
    return obj


def _prune(folder):
    files = sorted(folder.glob(f"*{SUFFIX}"), key=lambda p: p.stat().st_mtime)
    for old in files[:-KEEP]:
        try:
            old.unlink()
        except OSError:
            pass


__all__ = ["cached", "cache_folder", "table_key", "KEEP", "SUFFIX"]
