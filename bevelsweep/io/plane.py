"""Plane files (``kind = "plane"``): the sweep layout over every point, plus the grid view ``/plane``.

A plane's points are the rows of ``/sweep`` (and their sections), written, merged and resumed exactly
as a sweep's, with ``/sweep/outer`` the outer parameter's value of each row.  ``/plane`` holds the
same per-point results on the grid, netCDF-style, so that
``xarray.open_dataset(path, group="plane", engine="h5netcdf")`` reads it as a labelled dataset::

    /plane/direction   (direction,)          +1 up, −1 down: dimension scale
    /plane/<outer>     (<outer>,)            the outer grid, e.g. /plane/F: dimension scale
    /plane/<inner>     (<inner>,)            the [sweep] grid in its given order, e.g. /plane/omega
    /plane/row         (direction, <outer>, <inner>)  the /sweep row of each grid point (its sections)
    /plane/<field>     (direction, <outer>, <inner>)  label, n, p, q, motion, status, tle, ...

The grid view is written when the file is complete (:func:`fill_plane`); until then its fields hold
"not computed" and :func:`read_plane` builds them from the merged rows.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from .files import dataset
from .layout import DIRECTION_DESCRIPTION, empty_field, field_dataset, read_field, value_dataset
from .read import TableFile, read_sweep

if TYPE_CHECKING:
    from .read import SweepFile

GROUP = "plane"
# the /sweep fields shown on the grid
PLANE_FIELDS = ("label", "n", "p", "q", "motion", "status", "tle", "tle_error", "margin", "drive_impacts",
                "back_impacts", "recorded", "x_n_max", "x_n_min", "transient", "start")


@dataclass(frozen=True, eq=False)
class Grid:
    """Where each point of a plane lies (as :class:`bevelsweep.sweeps.plan.PlaneGrid`)."""

    outer_parameter: str
    inner_parameter: str
    outer: np.ndarray       # (O,)
    inner: np.ndarray       # (I,)
    directions: np.ndarray  # (D,) int8
    row: np.ndarray         # (D, O, I) int64

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.row.shape


def create_plane(f: h5py.File, grid: Grid) -> None:
    """Add ``/sweep/outer`` and the ``/plane`` group (fields not computed) to a new file of the sweep layout.

    ``grid`` has ``outer_parameter``, ``outer``, ``inner``, ``directions`` and ``row`` (a PlaneGrid).
    """
    outer_name, inner_parameter = grid.outer_parameter, str(f.attrs["parameter"])
    f.attrs["outer_parameter"] = outer_name
    value = value_dataset(f)
    rows = value.shape[0]
    row = np.asarray(grid.row, dtype=np.int64)
    per_row = np.zeros(rows)
    for d in range(row.shape[0]):
        per_row[row[d]] = np.asarray(grid.outer, dtype=np.float64)[:, None]
    out = dataset(f["sweep"], "outer", per_row, units="1", long_name=f"{outer_name} (dimensionless, [parameters] "
                  f"{outer_name})", description=f"value of the outer parameter {outer_name} at each point",
                  scales=(f["sweep/point"],))
    out.attrs["parameter"] = outer_name
    g = f.create_group(GROUP)
    g.attrs["description"] = (f"the points on the grid of {outer_name} (outer, the rows) and {inner_parameter} "
                              "(inner, the sweep of each row), per sweep direction")
    d = dataset(g, "direction", np.asarray(grid.directions, dtype=np.int8), units="1",
                description=DIRECTION_DESCRIPTION)
    d.make_scale("direction")
    o = dataset(g, outer_name, np.asarray(grid.outer, dtype=np.float64), units="1",
                description=f"the outer parameter {outer_name} ([plane] grid), one value per row of the plane")
    o.make_scale(outer_name)
    i = dataset(g, inner_parameter, np.asarray(grid.inner, dtype=np.float64), units="1",
                description=f"the inner parameter {inner_parameter} ([sweep] grid, in its given order)")
    i.make_scale(inner_parameter)
    scales = (d, o, i)
    dataset(g, "row", row, units="1", scales=scales,
            description="the row of /sweep holding the grid point (its sections: /sections/*/point)")
    for name in PLANE_FIELDS:
        field_dataset(g, name, empty_field(name, row.size).reshape(row.shape), scales=scales)


def grid_of(f: h5py.File) -> Grid:
    """The :class:`Grid` of an open plane file."""
    g = f[GROUP]
    outer, inner = str(f.attrs["outer_parameter"]), str(f.attrs["parameter"])
    return Grid(outer_parameter=outer, inner_parameter=inner, outer=g[outer][()], inner=g[inner][()],
                directions=g["direction"][()], row=g["row"][()])


def fill_plane(f: h5py.File) -> None:
    """Write the grid view of a complete plane file from its ``/sweep`` rows (when the file is rebuilt)."""
    g = f[GROUP]
    row = g["row"][()]
    for name in PLANE_FIELDS:
        g[name][...] = read_field(f["sweep"], name)[row]


@dataclass
class PlaneFile(TableFile):
    """A plane file: its rows as a sweep file (``table``, :class:`bevelsweep.io.read.SweepFile`) and its grid."""

    grid: Grid = None
    outer_value: np.ndarray = None  # (rows,) the outer parameter's value of each row

    def on_grid(self, name: str) -> np.ndarray:
        """Field ``name`` of ``/sweep`` (or ``done``) on the grid, (direction, outer, inner)."""
        values = self.table.done if name == "done" else getattr(self.table, name)
        return np.asarray(values)[self.grid.row]


def read_plane(path: str | Path, *, sections: bool = False) -> PlaneFile:
    """Read a plane file (merging the part files of an incomplete run).

    Parameters
    ----------
    path : path
    sections : bool, also read the section rows (all of them; :func:`read_plane_row` reads those of one row)

    Returns
    -------
    PlaneFile
    """
    table = read_sweep(path, sections=sections, what="plane")
    with h5py.File(Path(path), "r") as f:
        grid = grid_of(f)
        outer_value = f["sweep/outer"][()]
    return PlaneFile(table=table, grid=grid, outer_value=outer_value)


def read_plane_row(path: str | Path, value: float) -> tuple[float, SweepFile]:
    """The outer row of a plane file nearest ``value``, as a sweep file of its own (with its sections).

    Returns
    -------
    (float, SweepFile)
        The outer value of the row, and its points (both directions for ``"both"``), renumbered 0 ...
    """
    from .read import subset

    with h5py.File(Path(path), "r") as f:
        grid = grid_of(f)
    index = int(np.argmin(np.abs(grid.outer - value)))
    rows = np.sort(grid.row[:, index, :].ravel())
    return float(grid.outer[index]), subset(read_sweep(path, what="plane", rows=rows), rows)
