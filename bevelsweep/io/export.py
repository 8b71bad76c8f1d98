"""Tidy tables of a sweep or orbit file: one row per point, one row per section point; CSV or Parquet.

``points``: the swept parameter, the direction (when both were run), label, n, p, q, motion class, status,
TLE and its uncertainty, |μ_max|, the stability margin, the kind of the critical multiplier, the drive-side
and back-side impacts recorded, the transient length and where the start came from.
``sections``: the row of the point, the parameter, the direction, the section (``time`` for Γn, ``drive``
for Γp, ``back`` for Γq), the time and the 14 state variables.

CSV needs nothing beyond the standard library; Parquet needs ``pyarrow`` (``pip install bevelsweep[data]``).
"""

import csv
import math
from pathlib import Path

import numpy as np

from ..analysis.classify import KIND_NAMES, MOTION_NAMES, START_NAMES
from ..config import STATE_NAMES
from ..errors import BevelsweepError, Status
from .read import read_sweep

EXPORT_FORMATS = ("csv", "parquet")
DATA_HINT = "pip install bevelsweep[data]"  # what Parquet and xarray need
_DIRECTIONS = {1: "up", -1: "down"}


def _names(codes, table, missing=""):
    return [table.get(int(c), missing) for c in codes]


def point_table(f):
    """{column: values} with one row per point of the file ``f`` (a :class:`~bevelsweep.io.read.SweepFile`)."""
    done = f.done
    drive = np.bincount(f.sections["drive"].point, minlength=f.points) if f.sections else np.zeros(f.points, int)
    back = np.bincount(f.sections["back"].point, minlength=f.points) if f.sections else np.zeros(f.points, int)
    columns = {f.parameter: f.value}
    if f.direction is not None:
        columns["direction"] = _names(f.direction, _DIRECTIONS)
    columns.update({
        "computed": done,
        "label": f.label,
        "n": f.n, "p": f.p, "q": f.q,
        "motion": _names(f.motion, {int(k): v for k, v in MOTION_NAMES.items()}, "not computed"),
        "status": [Status(int(s)).name.lower() for s in f.status],
        "tle": f.tle, "tle_error": f.tle_error,
        "floquet_modulus": f.floquet_modulus, "margin": f.margin,
        "critical": _names(f.critical, KIND_NAMES),
        "impacts_drive": np.where(done, drive, 0), "impacts_back": np.where(done, back, 0),
        "transient": f.transient,
        "start": _names(f.start, START_NAMES, "not computed"),
    })
    return columns


def section_table(f):
    """{column: values} with one row per section point of ``f``, the sections one after the other."""
    rows, t, states, names = [], [], [], []
    for name in ("time", "drive", "back"):
        sec = f.sections[name]
        rows.append(sec.point)
        t.append(sec.t)
        states.append(sec.state)
        names += [name] * sec.point.size
    row = np.concatenate(rows)
    state = np.concatenate(states)
    columns = {"row": row, f.parameter: f.value[row]}
    if f.direction is not None:
        columns["direction"] = _names(f.direction[row], _DIRECTIONS)
    columns["section"] = names
    columns["t"] = np.concatenate(t)
    for i, name in enumerate(STATE_NAMES):
        columns[name] = state[:, i]
    return columns


def _cell(v):
    if isinstance(v, (float, np.floating)):
        return "" if math.isnan(v) else repr(float(v))
    if isinstance(v, (np.integer, np.bool_)):
        return str(v.item())
    return str(v)


def write_table(columns, path, fmt):
    """Write ``columns`` ({name: values of one length}) to ``path`` as CSV or Parquet."""
    path = Path(path)
    if fmt == "csv":
        names = list(columns)
        with open(path, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(names)
            for values in zip(*(columns[n] for n in names)):
                w.writerow([_cell(v) for v in values])
        return path
    if fmt == "parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise BevelsweepError(f"Parquet export needs pyarrow: {DATA_HINT}") from None
        pq.write_table(pa.table({n: list(v) if isinstance(v, list) else np.asarray(v) for n, v in columns.items()}),
                       path)
        return path
    raise BevelsweepError(f"format {fmt!r}: must be one of {', '.join(EXPORT_FORMATS)}")


def export(path, out_dir=None, *, fmt="csv", sections=True):
    """Write the tables of the sweep or orbit file ``path``: ``<stem>_points.<fmt>`` (and ``<stem>_sections.<fmt>``).

    Parameters
    ----------
    path : a sweep or orbit file
    out_dir : directory of the tables (default: next to the file), created if needed
    fmt : "csv" or "parquet"
    sections : also write the table of section points

    Returns
    -------
    list of Path
    """
    if fmt not in EXPORT_FORMATS:
        raise BevelsweepError(f"format {fmt!r}: must be one of {', '.join(EXPORT_FORMATS)}")
    f = read_sweep(path, sections=True)
    path = Path(path)
    out = Path(out_dir) if out_dir is not None else path.parent
    out.mkdir(parents=True, exist_ok=True)
    written = [write_table(point_table(f), out / f"{path.stem}_points.{fmt}", fmt)]
    if sections:
        written.append(write_table(section_table(f), out / f"{path.stem}_sections.{fmt}", fmt))
    return written


__all__ = ["export", "point_table", "section_table", "write_table", "EXPORT_FORMATS", "DATA_HINT"]
