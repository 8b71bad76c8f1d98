"""Curve files (``kind = "curve"``, ``bevelsweep curve``): curves of special points in two parameters.

netCDF-style, like the branch files: every axis is an HDF5 dimension scale with a name, every dataset
has ``units`` and ``description``, so ``xarray.open_dataset(path, group="curves/0", engine="h5netcdf")``
opens a curve::

    /                   attrs: bevelsweep_version, kind = "curve", config_toml, curve_toml, first, second,
                               branch_file, start
    /curves/<c>         attrs: kind (fold, period-doubling, neimark-sacker, grazing), period, surface (+1 drive,
                               -1 back, 0), origin, end_<direction> (why it ended, for people),
                               end_code_<direction> (box, turn, grazing, multiplier, resonance, failure, points),
                               end_located_<direction> (1, or 0 for a degenerate end not located to the tolerance),
                               end_point_<direction> (the end's (first, second))
        point, section, variable, multiplier    the axes (dimension scales)
        <first>, <second>   (point)                     the two parameters (coordinates)
        sections            (point, section, variable)  the section points x_0 .. x_(n-1)
        multiplier_real/_imag (point, multiplier)       Floquet multipliers, largest modulus first
        critical_real/_imag (point)     the multiplier of the defining condition (NaN for a grazing)
        condition, others, n, p, q, c, label, residual, iterations, arclength   (point)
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
from .files import STR, dataset, group_values, new_file, stored_config

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..analysis.curves import Curve
    from ..config import Config

KIND = "curve"

POINT_FIELDS = {  # name: (units, description, value of a CurvePoint); arclength is computed
    "condition": ("1", "the defining condition at the point: mu - 1 (fold), mu + 1 (period doubling), |mu| - 1 "
                  "(Neimark-Sacker), x_e - s D (grazing: the extremum of x_n nearest the surface)",
                  lambda p: p.condition),
    "critical_real": ("1", "real part of the critical multiplier (NaN for a grazing)", lambda p: p.critical.real),
    "critical_imag": ("1", "imaginary part of the critical multiplier", lambda p: p.critical.imag),
    "others": ("1", "multipliers outside the unit circle, the critical one(s) excepted", lambda p: p.others),
    "n": ("1", "period n of the orbit, mesh periods", lambda p: p.signature[0]),
    "p": ("1", "drive-side impacts in n periods", lambda p: p.signature[1]),
    "q": ("1", "back-side impacts in n periods", lambda p: p.signature[2]),
    "c": ("1", "crossings of the bearing-clearance surfaces in n periods", lambda p: p.signature[3]),
    "residual": ("1", "|P(x_i) - x_(i+1)|_inf / (1 + |x|_inf) of the corrected orbit", lambda p: p.residual),
    "iterations": ("1", "Newton steps of the correction", lambda p: p.iterations),
}


def _axis(g, name, data, units, description):
    d = dataset(g, name, data, units=units, description=description)
    d.make_scale(name)
    return d


def _write_curve(g, curve):
    pts = curve.points
    g.attrs.update(kind=curve.kind, period=curve.period, surface=curve.surface, origin=curve.origin,
                   description=f"curve of {curve.kind} points of period-{curve.period} orbits in "
                               f"({curve.first}, {curve.second})")
    for d, end in curve.ends.items():
        g.attrs.update(**{f"end_{d}": end.text, f"end_code_{d}": end.code, f"end_located_{d}": int(end.located),
                          f"end_point_{d}": np.array([end.p1, end.p2])})
    point = _axis(g, "point", np.arange(len(pts)), "1", "curve point, in arclength order")
    section = _axis(g, "section", np.arange(curve.period), "1", "section i: the state at t = i T, T = 2 pi / omega")
    variable = _axis(g, "variable", np.array(STATE_NAMES, dtype=object), None, "state variable")
    k = pts[0].multipliers.size
    mult = _axis(g, "multiplier", np.arange(k), "1", "index of a Floquet multiplier, largest modulus first")
    coords = {"coordinates": f"{curve.first} {curve.second}"}
    for name in (curve.first, curve.second):
        d = dataset(g, name, np.array([p.p1 if name == curve.first else p.p2 for p in pts]), units="1",
                    description=f"the parameter {name} ([parameters], dimensionless)", scales=(point,))
        d.attrs["long_name"] = name
    z = np.array([p.z for p in pts])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(z, axis=0), axis=1))])
    dataset(g, "arclength", arc, units="1", description="arclength from the first point, in (state, parameters)",
            scales=(point,)).attrs.update(coords)
    dataset(g, "sections", np.array([p.sections for p in pts]), units="1",
            description="the section points x_0 .. x_(n-1) of each orbit",
            scales=(point, section, variable)).attrs.update(coords)
    mu = np.array([p.multipliers for p in pts])
    for part, values in (("real", mu.real), ("imag", mu.imag)):
        dataset(g, f"multiplier_{part}", values, units="1", description=f"{part} parts of the Floquet multipliers",
                scales=(point, mult)).attrs.update(coords)
    for name, (units, description, value) in POINT_FIELDS.items():
        dataset(g, name, np.array([value(p) for p in pts]), units=units, description=description,
                scales=(point,)).attrs.update(coords)
    dataset(g, "label", np.array([p.label for p in pts], dtype=object), units=None, dtype=STR,
            description="n-p-q signature of the orbit", scales=(point,)).attrs.update(coords)


def write_curves(path: str | Path, cfg: Config, curve_toml: str, curves: Sequence[Curve], *, branch_file: str = "",
                 start: str = "", overwrite: bool = False) -> None:
    """Write a curve file, atomically: one group per curve.

    Parameters
    ----------
    path : path
    cfg : Config (its ``[continuation] parameter`` is the first parameter)
    curve_toml : str, the ``[curve]`` section as TOML text
    curves : list of bevelsweep.analysis.curves.Curve
    branch_file : str, the branch file the start came from ("" if located on the fly)
    start : str, the start for people
    overwrite : bool, replace an existing file (else refused)
    """
    from .output import claim, config_file

    path = Path(path)
    first, second = curves[0].first, curves[0].second
    with claim(path, overwrite=overwrite, protect=(config_file(cfg),)), new_file(path) as f:
        f.attrs.update(bevelsweep_version=__version__, kind=KIND, config_toml=cfg.to_toml(), curve_toml=curve_toml,
                       first=first, second=second, branch_file=str(branch_file), start=start)
        top = f.create_group("curves")
        top.attrs["description"] = "curves of special points in two parameters"
        for i, c in enumerate(curves):
            _write_curve(top.create_group(str(i)), c)


@dataclass
class CurveData:
    """One curve as read: its attributes and every dataset of its group."""

    name: str
    kind: str
    period: int
    surface: int
    origin: str
    ends: dict                # direction -> why it ended, for people
    end_codes: dict           # direction -> one of bevelsweep.analysis.curves.ENDS
    end_points: dict          # direction -> (first, second) at the end
    data: dict = field(default_factory=dict)


@dataclass
class CurveFile:
    path: Path
    version: str
    first: str
    second: str
    config_toml: str
    curve_toml: str
    config: object
    config_error: str
    branch_file: str
    start: str
    curves: list


def read_curves(path: str | Path) -> CurveFile:
    """Read a curve file.

    Raises
    ------
    BevelsweepError
        For a missing file or one that is not a bevelsweep curve file.
    """
    path = Path(path)
    if not path.exists():
        raise BevelsweepError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise BevelsweepError(f"{path} is not an HDF5 file") from None
    with f:
        if f.attrs.get("kind") != KIND:
            raise BevelsweepError(f"{path} is not a curve file (bevelsweep curve)")
        toml, cfg, error = stored_config(f, path)
        curves = []
        for name in sorted(f["curves"], key=int):
            g = f["curves"][name]
            ends = {k[len("end_"):]: str(v) for k, v in g.attrs.items()
                    if k.startswith("end_") and not k.startswith(("end_code_", "end_located_", "end_point_"))}
            codes = {d: str(g.attrs[f"end_code_{d}"]) for d in ends}
            points = {d: tuple(float(v) for v in g.attrs[f"end_point_{d}"]) for d in ends}
            data = group_values(g)
            curves.append(CurveData(name=name, kind=str(g.attrs["kind"]), period=int(g.attrs["period"]),
                                    surface=int(g.attrs["surface"]), origin=str(g.attrs["origin"]), ends=ends,
                                    end_codes=codes, end_points=points, data=data))
        return CurveFile(path=path, version=str(f.attrs["bevelsweep_version"]), first=str(f.attrs["first"]),
                         second=str(f.attrs["second"]), config_toml=toml, curve_toml=str(f.attrs["curve_toml"]),
                         config=cfg, config_error=error, branch_file=str(f.attrs["branch_file"]),
                         start=str(f.attrs["start"]), curves=curves)


__all__ = ["KIND", "POINT_FIELDS", "CurveData", "CurveFile", "read_curves", "write_curves"]
