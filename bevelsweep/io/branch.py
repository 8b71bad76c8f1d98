"""Branch files (``kind = "branch"``, ``bevelsweep continue``): branches of periodic orbits and their special points.

netCDF-style (docs/hdf5.md): every axis is an HDF5 dimension scale with a name, every dataset has
``units`` and ``description``, so ``xarray.open_dataset(path, group="branches/0", engine="h5netcdf")``
opens a branch and ``group="branches/0/special"`` its special points::

    /                          attrs: bevelsweep_version, kind = "branch", config_toml, parameter, start, sweep_file
    /branches/<b>              attrs: period, origin, stop_<direction>; one group per branch (0: the continued one)
        point, section, state, multiplier      the axes (dimension scales)
        <parameter>            (point)         the continued parameter (a coordinate)
        sections               (point, section, state)   the section points x_0 .. x_{n-1}
        multiplier_real/_imag  (point, multiplier)       Floquet multipliers, largest modulus first
        modulus, stable, unstable, n, p, q, c, label, impact_velocity, approach_drive, approach_back,
        approach_clearance, residual, iterations, arclength   (point)
    /branches/<b>/special      kind, <parameter>, point, bracket, multiplier_real/_imag, note (special);
                               sections (special, section, state)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from ..version import __version__
from ..config import STATE_NAMES
from ..errors import BevelsweepError
from .files import STR, dataset, file_kind, group_values, new_file, stored_config

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..analysis.branch import Branch
    from ..config import Config

KIND = "branch"

# per-point fields: (units, description, value of a BranchPoint)
POINT_FIELDS = {
    "arclength": ("1", "arclength along the branch from its first point, in (state, parameter) units",
                  None),
    "modulus": ("1", "|mu_max|, the largest Floquet multiplier modulus of the n-period map", lambda p: p.modulus),
    "stable": ("1", "1: asymptotically stable (every |mu| < 1), 0: unstable", lambda p: int(p.stable)),
    "unstable": ("1", "number of Floquet multipliers outside the unit circle", lambda p: p.unstable_count),
    "n": ("1", "period n of the orbit, mesh periods", lambda p: p.signature[0]),
    "p": ("1", "drive-side impacts in n periods (x_n crossing D upward)", lambda p: p.signature[1]),
    "q": ("1", "back-side impacts in n periods (x_n crossing -D downward)", lambda p: p.signature[2]),
    "c": ("1", "crossings of the bearing-clearance surfaces q_j = +-d in n periods", lambda p: p.signature[3]),
    "impact_velocity": ("1", "smallest |dx_n/dt| at an impact (NaN: no impact); 0 at a grazing impact",
                        lambda p: p.surfaces.impact_velocity),
    "approach_drive": ("1", "smallest |x_n - D| at a local extremum of x_n (a non-impacting approach to D)",
                       lambda p: p.surfaces.approach_drive),
    "approach_back": ("1", "smallest |x_n + D| at a local extremum of x_n", lambda p: p.surfaces.approach_back),
    "approach_clearance": ("1", "smallest ||q_j| - d| at a local extremum of a bearing coordinate (NaN: torsional "
                           "model or d = 0)", lambda p: p.surfaces.approach_clearance),
    "residual": ("1", "|P(x_i) - x_(i+1)|_inf / (1 + |x|_inf) of the corrected orbit", lambda p: p.residual),
    "iterations": ("1", "Newton steps of the correction", lambda p: p.iterations),
}


def _axis(g, name, data, units, description):
    d = dataset(g, name, data, units=units, description=description)
    d.make_scale(name)
    return d


def _axes(g, n, k, rows, row_name, row_description):
    axes = {row_name: _axis(g, row_name, np.arange(rows), "1", row_description),
            "section": _axis(g, "section", np.arange(n), "1", "section i: the state at t = i T, T = 2 pi / omega"),
            "state": _axis(g, "variable", np.array(STATE_NAMES, dtype=object), None, "state variable")}
    if k is not None:
        axes["multiplier"] = _axis(g, "multiplier", np.arange(k), "1", "index of a Floquet multiplier, "
                                   "largest modulus first")
    return axes


def _write_branch(g, br, parameter):
    pts = br.points
    n = br.period
    k = pts[0].multipliers.size
    g.attrs.update(period=n, origin=br.origin, description=f"branch of period-{n} orbits in {parameter}",
                   **{f"stop_{d}": reason for d, reason in br.stops.items()})
    ax = _axes(g, n, k, len(pts), "point", "branch point, in arclength order")
    by_point = (ax["point"],)
    lam = dataset(g, parameter, np.array([p.parameter for p in pts]), units="1",
                  description=f"the continued parameter {parameter} ([parameters], dimensionless)", scales=by_point)
    lam.attrs["long_name"] = parameter
    coords = {"coordinates": parameter}
    u = np.array([p.u for p in pts])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(u, axis=0), axis=1))])
    d = dataset(g, "sections", np.array([p.sections for p in pts]), units="1",
                description="the section points x_0 .. x_(n-1) of each orbit", scales=(ax["point"], ax["section"],
                                                                                   ax["state"]))
    d.attrs.update(coords)
    mu = np.array([p.multipliers for p in pts])
    for part, values in (("real", mu.real), ("imag", mu.imag)):
        d = dataset(g, f"multiplier_{part}", values, units="1",
                    description=f"{part} parts of the Floquet multipliers", scales=(ax["point"], ax["multiplier"]))
        d.attrs.update(coords)
    for name, (units, description, value) in POINT_FIELDS.items():
        data = arc if value is None else np.array([value(p) for p in pts])
        d = dataset(g, name, data, units=units, description=description, scales=by_point)
        d.attrs.update(coords)
    d = dataset(g, "label", np.array([p.label for p in pts], dtype=object), units=None, dtype=STR,
                description="n-p-q signature of the orbit", scales=by_point)
    d.attrs.update(coords)
    _write_special(g.create_group("special"), br, parameter, n)


def _write_special(g, br, parameter, n):
    sps = br.special
    g.attrs["description"] = "special points of the branch: start, ends, bifurcations and grazings, located"
    ax = _axes(g, n, None, len(sps), "special", "special point, in branch order")
    by = (ax["special"],)
    template = br.points[0].sections

    def column(name, data, units, description, dtype=None):
        return dataset(g, name, data, units=units, description=description, scales=by, dtype=dtype)

    column("kind", np.array([s.kind for s in sps], dtype=object), None,
           "start, end, fold, branch-point, period-doubling, neimark-sacker, grazing or clearance-grazing", STR)
    column(parameter, np.array([s.parameter for s in sps]), "1",
           f"the value of {parameter} at the special point ([parameters], dimensionless)")
    column("point", np.array([s.index for s in sps], dtype=np.int64), "1",
           "the branch point before it: it lies between this point and the next (an end or a grazing end: "
           "this point itself)")
    column("bracket", np.array([s.bracket for s in sps]), "1",
           "arclength bracket of the location (bounds the error in the parameter; NaN: not located)")
    mu = np.array([s.multiplier for s in sps], dtype=complex)
    column("multiplier_real", mu.real, "1", "real part of the critical multiplier (NaN: none)")
    column("multiplier_imag", mu.imag, "1", "imaginary part of the critical multiplier")
    column("note", np.array([s.note for s in sps], dtype=object), None, "the end's reason, a grazing's signatures", STR)
    secs = np.array([s.point.sections if s.point is not None else np.full_like(template, np.nan) for s in sps])
    dataset(g, "sections", secs.reshape(len(sps), n, len(STATE_NAMES)), units="1",
            description="the located orbit (for a grazing: the last of the old signature)",
            scales=(ax["special"], ax["section"], ax["state"]))


def write_branch(path: str | Path, cfg: Config, branches: Sequence[Branch], *, start: str = "", sweep_file: str = "",
                 overwrite: bool = False) -> None:
    """Write a branch file: one group per branch (the continued one first), atomically.

    Parameters
    ----------
    path : path
    cfg : Config
    branches : list of bevelsweep.analysis.branch.Branch
    start : str, where the start came from (for people)
    sweep_file : str, the sweep file the branch started from ("" if none); ``plot`` draws it underneath
    overwrite : bool, replace an existing file (else refused)
    """
    from .output import claim, config_file

    path = Path(path)
    parameter = cfg.continuation.parameter
    with claim(path, overwrite=overwrite, protect=(config_file(cfg),)), new_file(path) as f:
        f.attrs.update(bevelsweep_version=__version__, kind=KIND, config_toml=cfg.to_toml(), parameter=parameter,
                       start=start, sweep_file=str(sweep_file))
        top = f.create_group("branches")
        top.attrs["description"] = "branches of periodic orbits: 0 the continued branch, then those switched to"
        for i, br in enumerate(branches):
            _write_branch(top.create_group(str(i)), br, parameter)


# --- reading ------------------------------------------------------------------------------------------------


@dataclass
class BranchData:
    """One branch as read: every dataset of its group (``data``) and of its special points (``special``)."""

    name: str
    period: int
    origin: str
    stops: dict
    data: dict = field(default_factory=dict)
    special: dict = field(default_factory=dict)


@dataclass
class BranchFile:
    path: Path
    version: str
    parameter: str
    config_toml: str
    config: object
    config_error: str
    start: str
    sweep_file: str
    branches: list


def read_branch(path: str | Path) -> BranchFile:
    """Read a branch file.

    Raises
    ------
    BevelsweepError
        For a missing file or one that is not a bevelsweep branch file.
    """
    path = Path(path)
    if not path.exists():
        raise BevelsweepError(f"{path}: no such file")
    kind = file_kind(path)
    if kind != KIND:
        made = f"a bevelsweep {kind} file" if kind else "not a bevelsweep file"
        raise BevelsweepError(f"{path} is {made}, not a branch file")
    with h5py.File(path, "r") as f:
        toml, cfg, error = stored_config(f, path)
        branches = []
        for name in sorted(f["branches"], key=int):
            g = f["branches"][name]
            stops = {k[len("stop_"):]: str(v) for k, v in g.attrs.items() if k.startswith("stop_")}
            branches.append(BranchData(name=name, period=int(g.attrs["period"]), origin=str(g.attrs["origin"]),
                                       stops=stops, data=group_values(g), special=group_values(g["special"])))
        return BranchFile(path=path, version=str(f.attrs["bevelsweep_version"]), parameter=str(f.attrs["parameter"]),
                          config_toml=toml, config=cfg, config_error=error, start=str(f.attrs.get("start", "")),
                          sweep_file=str(f.attrs.get("sweep_file", "")), branches=branches)


__all__ = ["KIND", "POINT_FIELDS", "BranchData", "BranchFile", "write_branch", "read_branch"]
