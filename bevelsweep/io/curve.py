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

While a curve is being followed its finished steps are kept in ``<file>.steps/`` (:class:`CurveSteps`): the
start, one file per accepted step of each direction, and one per direction that ended; the same command
resumes from them, and they are removed once the curve file is written.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from ..runtime.signals import deferred

from ..version import __version__
from ..config import STATE_NAMES
from ..errors import BevelsweepError
from .files import STR, dataset, group_values, new_file, stored_config

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..analysis.curves import Curve, CurveEnd, CurvePoint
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


PHYSICAL_UNITS = {"length_scale_um": "µm", "mesh_stiffness_N_per_m": "N/m"}  # the scales QUANTITIES leaves out


def _parameter_units(name):
    """(units, description) of a curve parameter: a [parameters] key (dimensionless) or a physical input."""
    section, _, key = name.rpartition(".")
    if section != "physical":
        return "1", f"the parameter {name} ([parameters], dimensionless)"
    from ..gear.physical import QUANTITIES

    units = {k: u for k, _, u, *_ in QUANTITIES}.get(key) or PHYSICAL_UNITS.get(key, "")
    return units, f"the physical input {key} ([physical], {units})"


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
        units, description = _parameter_units(name)
        d = dataset(g, name, np.array([p.p1 if name == curve.first else p.p2 for p in pts]), units=units,
                    description=description, scales=(point,))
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


# --- the finished steps of a curve being followed ----------------------------------------------------------

STEPS_SUFFIX = ".steps"
_STEP_NAME = re.compile(r"(special|start|(up|down)_(\d{6}|end))\.h5(\.\w+\.partial)?")
_POINT_ARRAYS = ("z", "sections", "multipliers", "tangent", "signature")
_POINT_SCALARS = ("critical", "condition", "residual", "iterations", "others")


def steps_dir(path: str | Path) -> Path:
    """The folder of the finished steps of the curve file ``path``."""
    path = Path(path)
    return path.with_name(path.name + STEPS_SUFFIX)


def _put_point(g, point):
    for name in _POINT_ARRAYS:
        g.create_dataset(name, data=np.asarray(getattr(point, name)))
    for name in _POINT_SCALARS:
        g.create_dataset(name, data=getattr(point, name))


def _get_point(g):
    from ..analysis.curves import CurvePoint

    values = {name: g[name][()] for name in _POINT_ARRAYS + _POINT_SCALARS}
    values["signature"] = tuple(int(v) for v in values["signature"])
    values["critical"] = complex(values["critical"])
    for name, kind in (("condition", float), ("residual", float), ("iterations", int), ("others", int)):
        values[name] = kind(values[name])
    return CurvePoint(**values)


class CurveSteps:
    """The finished steps of the curve file ``path`` while it is followed, in ``<file>.steps/`` (a
    :class:`bevelsweep.analysis.curves.CurveJournal`).

    Each file is written whole or not at all (:func:`bevelsweep.io.files.new_file`, a signal deferred until
    it is on disk), so a run stopped in any way keeps every step it finished.  ``special.h5`` holds what the
    curve is (``identity``: the run's configuration, its ``[curve]`` section, how the special point was
    chosen) and the special point it starts from; ``start.h5`` the first curve point; ``<direction>_<i>.h5``
    the i-th accepted step of a direction with the step length that follows it; ``<direction>_end.h5`` the
    points a direction added at its end and why it ended.  Every value is stored exactly (float64,
    complex128), so a resumed curve goes on bit for bit as the run that was stopped.
    """

    def __init__(self, path: str | Path, identity: dict[str, str]):
        self.path, self.folder = Path(path), steps_dir(path)
        self.identity = {k: str(v) for k, v in identity.items()}
        self._count = {}

    def exists(self) -> bool:
        return (self.folder / "special.h5").is_file()

    def check(self) -> None:
        """Refuse steps of another curve (another configuration, [curve] section or special point)."""
        with h5py.File(self.folder / "special.h5", "r") as f:
            stored = {k: str(v) for k, v in f.attrs.items()}
        for key, value in self.identity.items():
            if stored.get(key) != value:
                raise BevelsweepError(f"{self.folder} holds the steps of another curve (its {key} differs): use "
                                      "--overwrite to start afresh, or -o for another file")

    def remove(self) -> None:
        """Remove the step files and their folder; a folder holding other files is refused (nothing removed)."""
        if not self.folder.exists() and not self.folder.is_symlink():
            return
        if self.folder.is_symlink() or not self.folder.is_dir():
            raise BevelsweepError(f"{self.folder} is not the folder of the steps of {self.path}: move it away")
        names = list(self.folder.iterdir())
        foreign = sorted(p.name for p in names if not _STEP_NAME.fullmatch(p.name) or not p.is_file())
        if foreign:
            raise BevelsweepError(f"{self.folder} holds files that are not curve steps ({', '.join(foreign[:3])}): "
                                  "bevelsweep removes only its own; move them away")
        for p in names:
            p.unlink(missing_ok=True)
        self.folder.rmdir()

    def _write(self, name, fill):
        self.folder.mkdir(exist_ok=True)
        with deferred(), new_file(self.folder / name) as f:
            fill(f)

    def keep_special(self, special: dict) -> None:
        """Keep the special point the curve starts from (arrays, numbers and strings) with the identity."""
        def fill(f):
            f.attrs.update(self.identity)
            for key, value in special.items():
                f.create_dataset(key, data=value)
        self._write("special.h5", fill)

    def special(self) -> dict:
        """The special point of :meth:`keep_special`, read back (strings as str)."""
        with h5py.File(self.folder / "special.h5", "r") as f:
            return {k: (f[k].asstr()[()] if f[k].dtype.kind in "OS" else f[k][()]) for k in f}

    def first(self) -> CurvePoint | None:
        if not (self.folder / "start.h5").is_file():
            return None
        with h5py.File(self.folder / "start.h5", "r") as f:
            return _get_point(f["point"])

    def begin(self, start: CurvePoint) -> None:
        self._write("start.h5", lambda f: _put_point(f.create_group("point"), start))

    def direction(self, name: str) -> tuple[list[CurvePoint], float | None, CurveEnd | None]:
        from ..analysis.curves import CurveEnd

        points, ds = [], None
        while (self.folder / f"{name}_{len(points):06d}.h5").is_file():
            with h5py.File(self.folder / f"{name}_{len(points):06d}.h5", "r") as f:
                points.append(_get_point(f["point"]))
                ds = float(f["ds"][()])
        self._count[name] = len(points)
        end = None
        if (self.folder / f"{name}_end.h5").is_file():
            with h5py.File(self.folder / f"{name}_end.h5", "r") as f:
                p1, p2, bracket = (float(v) for v in f["where"][()])
                end = CurveEnd(str(f.attrs["code"]), str(f.attrs["text"]), p1, p2, bracket, bool(f.attrs["located"]))
                points += [_get_point(f[f"point_{i}"]) for i in range(sum(k.startswith("point_") for k in f))]
        return points, ds, end

    def step(self, name: str, point: CurvePoint, ds: float) -> None:
        index = self._count.get(name, 0)

        def fill(f):
            _put_point(f.create_group("point"), point)
            f.create_dataset("ds", data=float(ds))
        self._write(f"{name}_{index:06d}.h5", fill)
        self._count[name] = index + 1

    def end(self, name: str, points: list[CurvePoint], end: CurveEnd) -> None:
        tail = points[self._count.get(name, 0):]

        def fill(f):
            f.attrs.update(code=end.code, text=end.text, located=int(end.located))
            f.create_dataset("where", data=np.array([end.p1, end.p2, end.bracket]))
            for i, p in enumerate(tail):
                _put_point(f.create_group(f"point_{i}"), p)
        self._write(f"{name}_end.h5", fill)


__all__ = ["KIND", "POINT_FIELDS", "CurveData", "CurveFile", "CurveSteps", "read_curves", "steps_dir",
           "write_curves"]
