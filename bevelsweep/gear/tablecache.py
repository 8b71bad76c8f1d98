"""The micro-element tables of a gear pair, kept on disk between runs.

Tabulating k(t) and the meshing-state functions of a gear pair (:func:`bevelsweep.gear.tables.build_tables`)
takes most of a second; every command on the same pair needs the same tables.  They are kept in
``$BEVELSWEEP_CACHE_DIR/tables`` (default ``$XDG_CACHE_HOME/bevelsweep``, else ``~/.cache/bevelsweep``),
one file per key, where the key is a digest of everything the tables depend on: the ``[gear]`` section,
the friction coefficients and reading, the bevelsweep and numpy versions and the source of the
gear modules (a changed formula is a new key).  A file that cannot be read is built again and
replaced; a cache that cannot be written is skipped.  Each file is written to a temporary name and
renamed, so concurrent runs never read half a file.  At most :data:`KEEP` files are kept (the oldest go).
``BEVELSWEEP_CACHE_DIR=`` (empty) turns the cache off.
"""

import hashlib
import os
import pickle
import tempfile
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import TypeVar

import numpy as np

from ..version import __version__

T = TypeVar("T")  # what a cache entry holds
KEEP = 256  # table files kept; a sweep of a friction coefficient makes one per point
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


def cached(build: Callable[[], T], kind: type, *inputs: object) -> T:
    """``build()``, or the object kept for ``inputs`` by an earlier call (a ``kind`` instance)."""
    folder = cache_folder()
    if folder is None:
        return build()
    path = folder / f"{table_key(*inputs)}.pickle"
    try:
        with open(path, "rb") as fh:
            obj = pickle.load(fh)
        if isinstance(obj, kind):
            return obj
    except Exception:  # absent, truncated, from another layout: build it again
        pass
    obj = build()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tables-", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                pickle.dump(obj, fh, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        _prune(folder)
    except OSError:  # a read-only home, a full disk: run without the cache
        pass
    return obj


def _prune(folder):
    files = sorted(folder.glob("*.pickle"), key=lambda p: p.stat().st_mtime)
    for old in files[:-KEEP]:
        try:
            old.unlink()
        except OSError:
            pass


__all__ = ["cached", "cache_folder", "table_key", "KEEP"]
