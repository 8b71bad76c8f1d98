"""The part files of a sweep being computed: ``<file>.parts/rows_S_E.h5``, one per finished piece.

Each finished piece of a chunk is written to its own part file (rows S to E − 1, with their final
states for resuming); when the last piece lands the sweep file is rebuilt from the parts
(:func:`bevelsweep.io.sweep.finish_sweep`) and the parts are removed.  Readers merge the parts of a
sweep still running or interrupted.
"""

from pathlib import Path

import h5py
import numpy as np

from ..config import STATE_NAMES
from .files import STR, new_file

PARTS_SUFFIX = ".parts"  # the folder of the finished chunks of a sweep not yet complete


def parts_dir(path):
    path = Path(path)
    return path.with_name(path.name + PARTS_SUFFIX)


def part_path(path, start, stop):
    """The part file holding rows ``start`` to ``stop - 1`` of the sweep file ``path``."""
    return parts_dir(path) / f"rows_{start:09d}_{stop:09d}.h5"


def parts(path):
    """The part files of ``path``: {(start, stop): file}, from their names."""
    found = {}
    folder = parts_dir(path)
    if folder.is_dir():
        for part in folder.glob("rows_*_*.h5"):
            try:
                start, stop = (int(x) for x in part.stem.split("_")[1:])
            except ValueError:
                continue
            found[(start, stop)] = part
    return found


def tiling(parts):
    """Non-overlapping part files in row order, [(start, stop, file)], the longest first at a start."""
    out, covered = [], 0
    for (start, stop), part in sorted(parts.items(), key=lambda item: (item[0][0], -item[0][1])):
        if start >= covered:
            out.append((start, stop, part))
            covered = stop
    return out


def rows_done(path, rows):
    """Which of the ``rows`` rows of the sweep file ``path`` are in part files (a sweep not complete)."""
    done = np.zeros(rows, dtype=bool)
    for start, stop in parts(path):
        done[start:stop] = True
    return done


def final_state(path, row):
    """(status, final state) of point ``row`` of a sweep still running, from the part file ending at it.

    A sweep with continuation starts the point after ``row`` from this state; returns None if no part
    file ends at ``row``.
    """
    for (start, stop), part in parts(path).items():
        if stop == row + 1:
            with h5py.File(part, "r") as g:
                return int(g["sweep/status"][-1]), g["resume/final_state"][-1]
    return None


def write_part(path, start, rows, states):
    """The part file of finished consecutive points: their rows and final states, written atomically."""
    stop = start + len(states)
    part = part_path(path, start, stop)
    part.parent.mkdir(exist_ok=True)
    with new_file(part) as g:
        g.attrs["start"] = start
        for key, data in rows.items():
            g.create_dataset(key, data=data, dtype=STR if data.dtype == object else data.dtype)
        g.create_dataset("resume/final_state", data=np.asarray(states, dtype=np.float64).reshape(-1, len(STATE_NAMES)))


def read_part(part):
    """(first row, {dataset path: rows}) of a part file (the rows that go into the sweep file)."""
    with h5py.File(part, "r") as g:
        rows = {}
        g.visititems(lambda key, obj: rows.__setitem__(
            key, obj.asstr()[()] if h5py.check_string_dtype(obj.dtype) else obj[()])
            if isinstance(obj, h5py.Dataset) and not key.startswith("resume/") else None)
        return int(g.attrs["start"]), rows


def chunks_covered(row_done, chunk_start, chunk_stop):
    """Which chunks have every row done."""
    return np.array([bool(np.all(row_done[a:b])) for a, b in zip(chunk_start, chunk_stop)], dtype=bool)
