"""Writing a sweep file: created with every point "not run", finished pieces into part files, rebuilt when complete.

Each point is written once and read once, whatever the number of points or chunks.  A plane
(:mod:`.plane`) and a basin map (:mod:`.basins`) are files of the same layout with groups of their own,
made with the file and filled when it is rebuilt complete (:data:`KIND_GROUPS`).
"""

from pathlib import Path

import h5py
import numpy as np

from ..errors import BevelsweepError
from . import basins, plane
from .files import new_file
from .grid import write_grid
from .layout import APPENDED, VALUE_AXIS, append, create_layout, label_axes, point_rows, value_dataset
from .parts import KINDS, chunk_chains, chunks_final, parts, read_part, remove_parts, rows_done, sources, write_part

# the groups a kind adds to the sweep layout: (create(f, grid), grid_of(f), fill(f) when the file is complete)
KIND_GROUPS = {"plane": (plane.create_plane, plane.grid_of, plane.fill_plane),
               "basins": (basins.create_basins, basins.grid_of, basins.fill_basins)}


FLUSH_BYTES = 4 * 2**20  # the section and history rows the rebuild holds before it writes them


def create_sweep(path, *, kind="sweep", grid=None, **layout):
    """Write a new sweep (plane, basins) file with every point not computed yet (replaces any file at ``path``).

    ``layout`` are the arguments of :func:`bevelsweep.io.layout.create_layout` (``validate``: every chunk
    that does not open its chain is complete only when validated by a repair part file); ``grid`` the
    plane's or basin map's grid.
    """
    with new_file(path) as f:
        create_layout(f, kind=kind, **layout)
        if kind in KIND_GROUPS:
            KIND_GROUPS[kind][0](f, grid)


def discard_unstarted(path):
    """Remove the sweep file ``path`` if it holds no computed point (its run stopped before the first piece).

    Returns
    -------
    bool
        True when the file was removed.
    """
    path = Path(path)
    if not path.is_file() or any(parts(path, kind) for kind in KINDS):
        return False
    with h5py.File(path, "r") as f:
        if f.attrs.get("kind") not in ("sweep", *KIND_GROUPS) or f["chunks"].attrs["complete"]:
            return False
    path.unlink()
    remove_parts(path, strict=False)
    return True


def _progress(path, rows, chunk_start, chunk_chain, validate):
    """(row done, chunk done, complete) of a sweep still being computed, from its part files."""
    done = rows_done(path, rows)
    chunk_ok = chunks_final(path, done, chunk_start, np.r_[chunk_start[1:], rows], chunk_chain, validate)
    return done, chunk_ok, bool(np.all(done) and np.all(chunk_ok))


def write_points(path, start, points, omegas, *, repair=False):
    """Write consecutive points, rows ``start``.., to their part file; complete the file if all are done.

    Parameters
    ----------
    path : path of a sweep file made by :func:`prepare_sweep`
    start : int, row of the first point
    points : list of PointResult, in row order
    omegas : sequence of float, ω of each point (for the stroboscopic times)
    repair : bool, the points recompute the first rows of a chunk from its predecessor's state and
        validate it (a ``repair`` part file, which replaces the speculative rows it covers)

    Returns
    -------
    bool
        True when every point is now on disk (the file is complete).
    """
    path = Path(path)
    with h5py.File(path, "r") as f:
        if f["chunks"].attrs["complete"]:
            return True
        rows = value_dataset(f).shape[0]
        history = "lyapunov" in f
        chunk_start, chunk_chain = f["chunks/start"][()], chunk_chains(f)
        validate = bool(f["chunks"].attrs.get("validate", False))
    if not 0 <= start <= start + len(points) <= rows:
        raise ValueError(f"rows {start}..{start + len(points) - 1} are not rows of {path}")
    kind = "repair" if repair else "rows"
    if repair or not np.all(rows_done(path, rows, "rows")[start:start + len(points)]):
        write_part(path, start, point_rows(start, points, omegas, history), [r.final_state for r in points], kind)
    complete = _progress(path, rows, chunk_start, chunk_chain, validate)[2]
    if complete:
        finish_sweep(path)
    return complete


def write_chunk(path, index, points, omegas):
    """Write the points of chunk ``index`` (see :func:`write_points`); True when the file is complete."""
    with h5py.File(path, "r") as f:
        start, stop = int(f["chunks/start"][index]), int(f["chunks/stop"][index])
    if len(points) != stop - start:
        raise ValueError(f"chunk {index} has {stop - start} points, got {len(points)}")
    return write_points(path, start, points, omegas)


def finish_sweep(path):
    """Rebuild a sweep file whose rows are all in part files (and whose chunks are validated), in row order.

    The sources of the rows (:func:`bevelsweep.io.parts.sources`: a repair before the speculative rows
    it replaces) are read one at a time, in row order, so the result does not depend on the order they
    finished in; the part files are removed once the file is complete.
    """
    path = Path(path)
    with h5py.File(path, "r") as src:
        if src["chunks"].attrs["complete"]:
            remove_parts(path, strict=False)
            return
        sw = src["sweep"]
        kind = str(src.attrs["kind"])
        units, description = VALUE_AXIS.get(kind, (None, None))
        layout = dict(kind=kind, config_toml=src.attrs["config_toml"], parameter=src.attrs["parameter"],
                      values=value_dataset(src)[()], direction=sw["direction"][()] if "direction" in sw else None,
                      chunk_start=src["chunks/start"][()], chunk_stop=src["chunks/stop"][()],
                      chunk_chain=chunk_chains(src), store_history="lyapunov" in src,
                      version=src.attrs["bevelsweep_version"],
                      validate=bool(src["chunks"].attrs.get("validate", False)),
                      value_units=units, value_description=description)
        grid = KIND_GROUPS[kind][1](src) if kind in KIND_GROUPS else None
    rows = layout["values"].size
    done, chunk_ok, complete = _progress(path, rows, layout["chunk_start"], layout["chunk_chain"], layout["validate"])
    if not complete:
        raise BevelsweepError(f"{path}: not every point is done" if not np.all(done) else
                              f"{path}: not every chunk is validated")
    cover = sources(path)
    if [c[1] for c in cover] != [0] + [c[2] for c in cover[:-1]] or cover[-1][2] != rows:
        raise BevelsweepError(f"{path}: its part files do not tile the rows; run with --overwrite")
    with new_file(path) as dst:
        create_layout(dst, **layout)
        if kind in KIND_GROUPS:
            KIND_GROUPS[kind][0](dst, grid)
        columns, pending, held = {}, {}, 0  # /sweep columns; appended rows not yet written, and their bytes

        def flush():
            for key, pieces in pending.items():
                append(dst[key], np.concatenate(pieces))
            pending.clear()

        for part, lo, hi in cover:  # row order: the sources are contiguous, so each column is their rows end to end
            _, data_rows = read_part(part, lo, hi)
            for key, data in data_rows.items():
                if key in APPENDED:
                    if key in dst:
                        pending.setdefault(key, []).append(data)
                        held += data.nbytes
                else:
                    columns.setdefault(key, []).append(data)
            if held > FLUSH_BYTES:
                flush()
                held = 0
        flush()
        for key, pieces in columns.items():
            dst[key][...] = np.concatenate(pieces)
        dst["chunks/done"][...] = True
        dst["chunks"].attrs["complete"] = True
        if kind in KIND_GROUPS:
            KIND_GROUPS[kind][2](dst)
        elif kind == "sweep":
            write_grid(dst)
        label_axes(dst)
    remove_parts(path, strict=False)
