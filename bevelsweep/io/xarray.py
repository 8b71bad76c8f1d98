"""``bevelsweep.read``: any bevelsweep file as an :class:`xarray.DataTree` (needs the ``data`` extra).

A complete file is what ``xarray.open_datatree(path, engine="h5netcdf")`` reads, loaded into memory.  A
sweep, plane or basin map still being computed (or stopped) keeps its finished points in part files
beside it; its tree is the file as it will be, with those points merged in and the points not
computed yet at their fill values (``status`` "not_run", NaN, -1), built in memory: the files on disk
are not touched.
"""

import io
import os
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..errors import BevelsweepError
from .files import known_kind
from .kinds import KINDS, FileKind
from .layout import FIELDS, SECTIONS, label_axes

READ_ATTEMPTS = 3  # reads of a file whose run finishes meanwhile (the next one finds it complete)


def read(path: str | os.PathLike) -> Any:
    """The bevelsweep file at ``path`` as an xarray DataTree, loaded (docs/hdf5.md has the layout).

    A run may finish while its file is read (the complete file replaces the one with part files): the tree is
    then that of the complete file, never a mixture.

    Returns
    -------
    xarray.DataTree
        One node per group: ``tree["sweep"].to_dataset()`` is the per-point table, ``tree["grid"]`` a sweep's
        points on (direction, parameter), ``tree["sections/time"]`` the stroboscopic points, ...

    Raises
    ------
    BevelsweepError
        For a file that is not a bevelsweep file (or lacks the groups of its kind), or when xarray or h5netcdf
        is not installed.
    """
    try:
        import xarray as xr
        import h5netcdf  # noqa: F401
    except ImportError as exc:
        raise BevelsweepError(f"reading {path} as xarray objects needs xarray and h5netcdf ({exc.name} is not "
                              "installed): pip install 'bevelsweep[data]'") from None
    path = Path(path)
    kind = KINDS[known_kind(path, "bevelsweep.read reads")]
    for _ in range(READ_ATTEMPTS):
        source = _merged_image(path, kind) if kind.layout and not _complete(path) else path
        if source is not None:
            with xr.open_datatree(source, engine="h5netcdf") as tree:
                return tree.load()
    raise BevelsweepError(f"{path}: its run kept finishing pieces while it was read: read it again")


def _complete(source: Any) -> bool:
    with h5py.File(source, "r") as f:
        return bool(f["chunks"].attrs["complete"])


def _merged_image(path: Path, kind: FileKind) -> io.BytesIO | None:
    """An in-memory copy of the incomplete file with the finished points of its part files written in: the file
    as it is at one moment (it is replaced when complete, never changed in place), then its parts.  The copy
    itself when it is complete already; None when the run completed after the copy was taken (read again)."""
    from . import read as reading

    image = io.BytesIO(path.read_bytes())
    if _complete(image):
        image.seek(0)
        return image
    table = reading.read_sweep(path, sections=True, what=kind.name)
    if table.complete:  # the run finished after the copy: the parts are gone, the complete file is in place
        return None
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
        if kind.image is not None:
            kind.image(f)
        label_axes(f)
    image.seek(0)
    return image


__all__ = ["read"]
