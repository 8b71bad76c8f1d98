"""``bevelsweep.read``: any bevelsweep file as an :class:`xarray.DataTree` (needs the ``data`` extra).

A complete file is what ``xarray.open_datatree(path, engine="h5netcdf")`` reads, loaded into memory.  A
sweep, plane or basin map still being computed (or stopped) keeps its finished points in part files
beside it; its tree is the file as it will be, with those points merged in and the points not
computed yet at their fill values (``status`` "not_run", NaN, -1), built in memory: the files on disk
are not touched.
"""

import io
from pathlib import Path

import h5py
import numpy as np

from ..errors import BevelsweepError
from .files import file_kind
from .layout import FIELDS, SECTIONS, label_axes

_LAYOUT_KINDS = ("sweep", "plane", "basins")


def read(path):
    """The bevelsweep file at ``path`` as an xarray DataTree, loaded (docs/hdf5.md has the layout).

    Returns
    -------
    xarray.DataTree
        One node per group: ``tree["sweep"].to_dataset()`` is the per-point table, ``tree["grid"]`` a sweep's
        points on (direction, parameter), ``tree["sections/time"]`` the stroboscopic points, ...

    Raises
    ------
    BevelsweepError
        For a file that is not a bevelsweep file, or when xarray or h5netcdf is not installed.
    """
    try:
        import xarray as xr
        import h5netcdf  # noqa: F401
    except ImportError as exc:
        raise BevelsweepError(f"reading {path} as xarray objects needs xarray and h5netcdf ({exc.name} is not "
                              "installed): pip install 'bevelsweep[data]'") from None
    path = Path(path)
    kind = file_kind(path)
    if kind is None:
        raise BevelsweepError(f"{path} is not a bevelsweep file")
    if kind in _LAYOUT_KINDS and not _complete(path):
        source = _merged_image(path, kind)
    else:
        source = path
    with xr.open_datatree(source, engine="h5netcdf") as tree:
        return tree.load()


def _complete(path):
    with h5py.File(path, "r") as f:
        return bool(f["chunks"].attrs["complete"])


def _merged_image(path, kind):
    """An in-memory copy of the file with the finished points of its part files written in."""
    from .grid import write_grid
    from .plane import fill_plane
    from .read import read_sweep

    table = read_sweep(path, sections=True, what=kind)
    image = io.BytesIO(path.read_bytes())
    with h5py.File(image, "r+") as f:
        sw = f["sweep"]
        for name in FIELDS:
            if name in sw:
                sw[name][...] = getattr(table, name)
        for name in SECTIONS:
            g, sec = f["sections"][name], table.sections[name]
            for column in ("state", "t", "point"):
                data = getattr(sec, column)
                g[column].resize(data.shape[0], axis=0)
                g[column][...] = data
        if "lyapunov" in f and table.lyapunov_history is not None:
            h = table.lyapunov_history
            for column, data in (("history", h.state), ("point", h.point)):
                f["lyapunov"][column].resize(np.shape(data)[0], axis=0)
                f["lyapunov"][column][...] = data
        f["chunks/done"][...] = table.chunk_done
        if kind == "plane":
            fill_plane(f)
        elif kind == "sweep":
            write_grid(f)
        label_axes(f)
    image.seek(0)
    return image


__all__ = ["read"]
