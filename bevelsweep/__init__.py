"""bevelsweep: multi-state meshing dynamics of straight bevel gear drives.

Reproduces and extends the torsional-bending-axial model of Gou, Li & Zhu,
Mechanism and Machine Theory 171 (2022) 104779.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .version import __version__  # noqa: F401  (the bottom layer holds it)

if TYPE_CHECKING:
    import os
    from typing import Any


def read(path: str | os.PathLike) -> Any:
    """Any bevelsweep file as an ``xarray.DataTree`` (see :func:`bevelsweep.io.xarray.read`)."""
    from .io.xarray import read as _read

    return _read(path)
