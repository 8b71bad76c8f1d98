"""Writing a sweep file: created with every point "not run", finished pieces into part files, rebuilt when complete.

Each point is written once and read once, whatever the number of points or chunks.  A plane and a basin map are
files of the same layout with groups of their own (:data:`KIND_GROUPS`), made with the file and filled when it is
rebuilt complete.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from ..errors import BevelsweepError
from .files import new_file
from .grid import create_grid, fill_grid
from .kinds import kind_groups
from .layout import APPENDED, VALUE_AXIS, append, create_layout, label_axes, point_rows, value_dataset, with_every_field
from .parts import (
    KINDS, chunk_chains, chunks_final, config_digest, parts, read_part, remove_parts, rows_done, sources, write_part,
)

if TYPE_CHECKING:
    from collections.abc import Sequence
    from typing import Any
    from ..analysis.result import PointResult

# the groups a kind adds to the sweep layout: (create(f, grid), grid_of(f), fill(f) when the file is complete)
KIND_GROUPS = kind_groups()


def _create(f, kind, grid, **layout):
    create_layout(f, kind=kind, **layout)
    if kind in KIND_GROUPS:
        KIND_GROUPS[kind][0](f, grid)


def create_sweep(path: str | Path, *, kind: str = "sweep", grid: Any = None, **layout: Any) -> None:
    """Write a new sweep (plane, basins) file at ``path`` with no point computed yet: ``layout`` as
    :func:`bevelsweep.io.layout.create_layout`, ``grid`` the plane's or basin map's."""
    with new_file(path) as f:
        _create(f, kind, grid, **layout)


def discard_unstarted(path: str | Path) -> bool:
    """Remove the sweep file ``path`` if it holds no computed point (its run stopped before the first piece)."""
    path = Path(path)
    if not path.is_file() or any(parts(path, kind) for kind in KINDS):
        return False
    with h5py.File(path, "r") as f:
        if f.attrs.get("kind") not in ("sweep", *KIND_GROUPS) or f["chunks"].attrs["complete"]:
            return False
    path.unlink()
    remove_parts(path, strict=False)
    return True


def is_complete(path: str | Path) -> bool:
    """Whether ``path`` is a sweep (plane, basins) file that holds every point."""
    try:
        with h5py.File(path, "r") as f:
            return bool(f["chunks"].attrs["complete"])
    except (OSError, KeyError):
        return False


def _progress(path):
    """(rows, row done, complete) of a sweep file, complete or not; for one being computed, from its part files."""
    with h5py.File(path, "r") as f:
        rows, chunk_start = value_dataset(f).shape[0], f["chunks/start"][()]
        if f["chunks"].attrs["complete"]:
            return rows, np.ones(rows, dtype=bool), True
        chain, validate = chunk_chains(f), bool(f["chunks"].attrs.get("validate", False))
    done = rows_done(path, rows)
    chunk_ok = chunks_final(path, done, chunk_start, np.r_[chunk_start[1:], rows], chain, validate)
    return rows, done, bool(np.all(done) and np.all(chunk_ok))


def write_points(path: str | Path, start: int, points: Sequence[PointResult], omegas: Sequence[float], *,
                 repair: bool = False) -> bool:
    """Write consecutive points, rows ``start``.., to their part file (``repair``: rows recomputed from the
    predecessor's state, which validate their chunk), and complete the file if every row is final, as read from
    the part files (a run knows it, and writes through :class:`Rebuild`).  Returns whether the file is complete."""
    rows, _, complete = _progress(path)
    if complete:
        return True
    if not 0 <= start <= start + len(points) <= rows:
        raise ValueError(f"rows {start}..{start + len(points) - 1} are not rows of {path}")
    if repair or not np.all(rows_done(path, rows, "rows")[start:start + len(points)]):
        Rebuild(path).write(start, points, omegas, repair)
    complete = _progress(path)[2]
    if complete:
        finish_sweep(path)
    return complete


def finish_sweep(path: str | Path) -> None:
    """Rebuild a sweep file whose rows are all final in part files (see :meth:`Rebuild.finish`)."""
    _, done, complete = _progress(path)
    if not complete:
        raise BevelsweepError(f"{path}: not every point is done" if not np.all(done) else
                              f"{path}: not every chunk is validated")
    Rebuild(path).finish()


class Rebuild:
    """The writer of a run's sweep file: its finished points into part files (:meth:`write`), then the complete
    file rebuilt from them (:meth:`finish`)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._stored = None  # (whether the file stores the TLE history, its config_digest), read once

    def write(self, start: int, points: Sequence[PointResult], omegas: Sequence[float], repair: bool = False) -> None:
        """Write consecutive points, rows ``start``.., to their part file (see :func:`write_points`)."""
        if self._stored is None:
            with h5py.File(self.path, "r") as f:
                history = "lyapunov" in f
            self._stored = history, config_digest(self.path)
        history, digest = self._stored
        write_part(self.path, start, point_rows(start, points, omegas, history), [r.final_state for r in points],
                   "repair" if repair else "rows", digest=digest)

    def finish(self) -> None:
        """Read every row, all final now, from its part file in row order (so that the file depends neither on the
        order they finished in nor on the workers), put the complete file in place and remove the part files.  A
        stop meanwhile leaves the file being computed as it was, and the part files."""
        with h5py.File(self.path, "r") as src:
            complete = bool(src["chunks"].attrs["complete"])
            if not complete:
                sw, kind = src["sweep"], str(src.attrs["kind"])
                units, description = VALUE_AXIS.get(kind, (None, None))
                layout = dict(
                    config_toml=src.attrs["config_toml"], parameter=src.attrs["parameter"],
                    values=value_dataset(src)[()], direction=sw["direction"][()] if "direction" in sw else None,
                    chunk_start=src["chunks/start"][()], chunk_stop=src["chunks/stop"][()],
                    chunk_chain=chunk_chains(src), store_history="lyapunov" in src,
                    version=src.attrs["bevelsweep_version"], validate=bool(src["chunks"].attrs.get("validate", False)),
                    value_units=units, value_description=description)
                grid = KIND_GROUPS[kind][1](src) if kind in KIND_GROUPS else None
        if not complete:  # (complete already: only the part files are left to remove)
            self._rebuild(kind, grid, layout)
        remove_parts(self.path, strict=False)

    def _rebuild(self, kind, grid, layout):
        rows, cover, digest = layout["values"].size, sources(self.path), config_digest(self.path)
        if [c[1] for c in cover] != [0] + [c[2] for c in cover[:-1]] or cover[-1][2] != rows:
            raise BevelsweepError(f"{self.path}: its part files do not tile the rows; run with --overwrite")
        columns = {}
        with new_file(self.path) as dst:  # the file appears at path complete, or not at all
            _create(dst, kind, grid, **layout)
            if kind == "sweep":
                create_grid(dst)
            for part, lo, hi in cover:  # the appended rows (sections, history) a part at a time
                for key, data in with_every_field(read_part(part, lo, hi, digest)[1], hi - lo).items():
                    if key not in APPENDED:
                        columns.setdefault(key, []).append(data)
                    elif key in dst:
                        append(dst[key], data)
            for key, pieces in columns.items():
                dst[key][...] = np.concatenate(pieces)
            dst["chunks/done"][...] = True
            dst["chunks"].attrs["complete"] = True
            if kind in KIND_GROUPS:
                KIND_GROUPS[kind][2](dst)
            elif kind == "sweep":
                fill_grid(dst)
            label_axes(dst)
