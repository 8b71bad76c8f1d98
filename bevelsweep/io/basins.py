"""Basin files (``kind = "basins"``): the sweep layout over every start, the start grid and the attractors found.

The starts are the rows of ``/sweep`` (``/sweep/value`` is the index of the start, row i·N₂ + j) and
their sections, written, merged and resumed as a sweep's points.  Two netCDF-style groups, which
``xarray.open_dataset(path, group=..., engine="h5netcdf")`` reads as labelled datasets::

    /basins/<var1>, /basins/<var2>   (N₁,), (N₂,)   the grid axes, e.g. /basins/x_n, /basins/dx_n: dimension scales
    /basins/state                    (state,)      the 14 state variable names: dimension scale
    /basins/base_state               (state,)      the state of every start but for the two grid variables
    /basins/row                      (<var1>, <var2>)  the /sweep row of each start
    /basins/attractor                (<var1>, <var2>)  the attractor id of each start (−1: not computed)

    /attractors/attractor            (attractor,)  ids 0 .. A − 1, by decreasing basin: dimension scale
    /attractors/label, n, p, q, motion, status, tle, count, fraction, first_start
    /attractors/drive_side, back_side   impacts present in the first start's record (the impact signature)
    /attractors/points               (attractor, sample, state)  representative Γn points (NaN-padded)
    /attractors/point_count          (attractor,)  how many of them are real
    /attractors/box                  (attractor, bound, state)  a non-periodic attractor's Γn bounding box

The attractors are identified when the file is complete (:func:`fill_basins`, in row order, with
:func:`bevelsweep.analysis.attractors.identify`); for an incomplete file :func:`read_basins`
identifies those of the starts done so far.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np

from ..analysis.attractors import FAILED, UNBOUNDED, Attractor, AttractorMapper, Signature, identify, signature_of
from ..analysis.classify import MOTION_NAMES, Motion
from ..config import STATE_NAMES, loads_config
from ..errors import MESSAGES, Status
from .files import STR, dataset, flags
from .layout import names_scale
from .read import TableFile, read_sweep

GROUP, ATTRACTORS = "basins", "attractors"
REPRESENTATIVE_POINTS = 256  # most Γn points stored per attractor (those of its first start, the last ones)
BLOCK = 4096  # starts whose sections are read at once when the attractors are identified
ROW_BLOCK = 1 << 20  # section rows whose start index is read at once when the rows of each start are counted


@dataclass(frozen=True, eq=False)
class Grid:
    """The starts of a basin map (as :class:`bevelsweep.sweeps.plan.BasinGrid`)."""

    variables: tuple  # two names of STATE_NAMES
    axes: tuple       # two ndarrays
    base: np.ndarray  # (14,)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.axes[0].size, self.axes[1].size)


def create_basins(f: h5py.File, grid: Grid) -> None:
    """Add the ``/basins`` group (every start not computed) to a new file of the sweep layout."""
    g = f.create_group(GROUP)
    g.attrs["description"] = (f"the starts on the grid of {grid.variables[0]} and {grid.variables[1]}, the other "
                              "state variables at base_state, and the attractor each reaches")
    g.attrs["variables"] = list(grid.variables)
    scales = []
    for k, (name, axis) in enumerate(zip(grid.variables, grid.axes)):
        ds = dataset(g, name, np.asarray(axis, dtype=np.float64), units="1",
                     description=f"initial {name} of the starts ({('first', 'second')[k]} axis of the grid)")
        ds.make_scale(name)
        scales.append(ds)
    state = names_scale(g, "variable", "state variable, in the paper's order")
    dataset(g, "base_state", np.asarray(grid.base, dtype=np.float64), units="1", scales=(state,),
            description="the initial state of every start, but for the two grid variables")
    shape = (len(grid.axes[0]), len(grid.axes[1]))
    dataset(g, "row", np.arange(shape[0] * shape[1], dtype=np.int64).reshape(shape), units="1", scales=scales,
            description="the row of /sweep holding the start (its sections: /sections/*/point)")
    dataset(g, "attractor", np.full(shape, -1, dtype=np.int32), units="1", scales=scales,
            description="the attractor the start reaches: a row of /attractors (-1: not computed)")


def grid_of(f: h5py.File) -> Grid:
    """The :class:`Grid` of an open basin file."""
    g = f[GROUP]
    names = tuple(str(n) for n in g.attrs["variables"])
    return Grid(variables=names, axes=tuple(g[n][()] for n in names), base=g["base_state"][()])


def _columns(cfg):
    from ..analysis.inputs import active_columns

    return active_columns(cfg)


def _offsets(point, rows):
    """Where the section rows of each start begin in a section grouped by start: (rows + 1,), read in blocks."""
    counts = np.zeros(rows, dtype=np.int64)
    for a in range(0, point.shape[0], ROW_BLOCK):
        counts += np.bincount(point[a:a + ROW_BLOCK], minlength=rows)
    return np.r_[0, np.cumsum(counts)]


class _Points:
    """The section rows of each start, read in blocks of starts from a section grouped by start."""

    def __init__(self, section, rows):
        self.state = section["state"]
        self.offsets = _offsets(section["point"], rows)
        self._block, self._first = None, -1

    def of(self, row):
        """The (k, 14) section rows of start ``row``."""
        a = row - row % BLOCK
        if self._first != a:
            b = min(a + BLOCK, self.offsets.size - 1)
            self._block, self._first = self.state[self.offsets[a]:self.offsets[b]], a
        base = self.offsets[a]
        return self._block[self.offsets[row] - base:self.offsets[row + 1] - base]


def _signatures(status, motion, label, n, drive, back, done, strobe, orbit, columns):
    """The Signature of every start in row order (None where not done): a periodic start by its Newton-refined orbit
    (its Γn record while the orbit is still converging can lie 1e-3 from it), any other by its Γn box."""
    for row in range(status.size):
        if not done[row]:
            yield None
            continue
        points = orbit.of(row) if motion[row] == Motion.PERIODIC else np.zeros((0, len(STATE_NAMES)))
        yield signature_of(status[row], motion[row], label[row], n[row], points if points.shape[0] else strobe.of(row),
                           columns, impacts=(drive[row] > 0, back[row] > 0))


def _representative(strobe, orbit, motion):
    """The Γn points that stand for an attractor: its refined orbit, else the last ones of the record."""
    if motion == Motion.PERIODIC and orbit.shape[0]:
        return orbit
    return strobe[-REPRESENTATIVE_POINTS:]


@dataclass
class Attractors:
    """The attractors of a basin map, one entry per attractor id (arrays indexed by id)."""

    label: np.ndarray        # str: n-p-q label, motion class, or "unbounded" / "failed"
    n: np.ndarray
    p: np.ndarray
    q: np.ndarray
    motion: np.ndarray
    status: np.ndarray
    tle: np.ndarray          # of its first start
    count: np.ndarray        # starts that reach it
    fraction: np.ndarray     # count / starts computed
    first_start: np.ndarray  # the /sweep row of the first start (in row order) that reaches it
    points: list             # (k, 14) representative Γn points of each
    impacts: np.ndarray      # (A, 2) bool: drive-side and back-side impacts in its first start's record
    box: np.ndarray          # (A, 2, 14) a non-periodic attractor's Γn box (the union of its starts'), else NaN

    @property
    def size(self) -> int:
        return self.label.size


def _attractors(table, ids, found, strobe, orbit, columns):
    """The :class:`Attractors` of ``found`` (from :func:`identify`) with the rows of ``table`` (a SweepFile)."""
    first = np.array([a.first for a in found], dtype=np.int64)
    count = np.array([a.count for a in found], dtype=np.int64)
    total = max(int(np.count_nonzero(ids >= 0)), 1)
    box = np.full((len(found), 2, len(STATE_NAMES)), np.nan)
    for i, a in enumerate(found):
        if a.outcome is None and a.signature.motion != Motion.PERIODIC and a.signature.points.shape[0] == 2:
            box[i][:, list(columns)] = a.signature.points
    return Attractors(
        label=np.array([a.label for a in found], dtype=object), n=table.n[first], p=table.p[first],
        q=table.q[first], motion=table.motion[first], status=table.status[first], tle=table.tle[first], count=count,
        fraction=count / total, first_start=first,
        points=[_representative(strobe.of(r), orbit.of(r), table.motion[r]) for r in first],
        impacts=np.array([a.signature.impacts or (False, False) for a in found], dtype=bool).reshape(-1, 2), box=box)


def attractor_mapper(b: h5py.File) -> AttractorMapper:
    """An :class:`~bevelsweep.analysis.attractors.AttractorMapper` that knows the attractors of the basin file ``b``.

    ``mapper.match(signature)`` is then the id of the attractor a motion is on (−1: none of them), e.g. for a
    start run on its own (:func:`bevelsweep.analysis.attractors.signature_of_result`).
    """
    cfg = b.table.config
    columns = list(_columns(cfg))
    att = b.attractors
    mapper = AttractorMapper(tolerance=cfg.basins.tolerance, overlap=cfg.basins.box_overlap)
    for i in range(att.size):
        outcome = att.label[i] if att.label[i] in (UNBOUNDED, FAILED) else None
        if att.motion[i] == Motion.PERIODIC:
            points = att.points[i][:, columns]
        else:
            box = att.box[i][:, columns]
            points = box if np.all(np.isfinite(box)) else np.zeros((0, len(columns)))
        sig = Signature(status=int(att.status[i]), motion=int(att.motion[i]), label=str(att.label[i]), points=points,
                        impacts=tuple(bool(x) for x in att.impacts[i]))
        mapper.attractors.append(Attractor(signature=sig, first=int(att.first_start[i]), count=int(att.count[i]),
                                           outcome=outcome))
    return mapper


def fill_basins(f: h5py.File) -> None:
    """Identify the attractors of a complete basin file and write ``/basins/attractor`` and ``/attractors``."""
    cfg = loads_config(str(f.attrs["config_toml"]))
    sw = f["sweep"]
    col = {name: (sw[name].asstr()[()] if name == "label" else sw[name][()])
           for name in ("status", "motion", "label", "n", "p", "q", "tle", "drive_impacts", "back_impacts")}
    rows = col["status"].size
    strobe, orbit = _Points(f["sections/time"], rows), _Points(f["sections/orbit"], rows)
    columns = _columns(cfg)
    sigs = _signatures(col["status"], col["motion"], col["label"], col["n"], col["drive_impacts"],
                       col["back_impacts"], np.ones(rows, dtype=bool), strobe, orbit, columns)
    ids, found = identify(sigs, tolerance=cfg.basins.tolerance, overlap=cfg.basins.box_overlap)
    att = _attractors(SimpleNamespace(**col), ids, found, strobe, orbit, columns)
    g = f[GROUP]
    g["attractor"][...] = ids.reshape(g["attractor"].shape).astype(np.int32)
    write_attractors(f, att)


class _Rerun:
    """Section rows of each start, those of the rerun (:class:`PointResult` field ``field``) where there is one."""

    def __init__(self, points, reruns, field):
        self.points, self.reruns, self.field = points, reruns, field

    def of(self, row):
        r = self.reruns.get(row)
        return self.points.of(row) if r is None else getattr(r, self.field)


def recheck_basins(path: str | Path, reruns: dict, *, rtol: float, atol: float) -> int:
    """Identify the attractors of a complete basin file again with ``reruns`` (row -> the
    :class:`~bevelsweep.analysis.result.PointResult` of that start run again at ``rtol`` and ``atol``) in place of
    those starts' first runs; returns how many of them reached another attractor than in their first run.

    ``/basins/attractor`` and ``/attractors`` are written anew (the rerun's attractor is the one kept);
    ``/basins/rechecked`` marks each start (0: not rerun, 1: rerun, same attractor, 2: rerun, another one) and
    the group's attributes ``recheck_rtol``, ``recheck_atol``, ``rechecked`` and ``recheck_changed`` say at what
    tolerance and how many.  The rows of ``/sweep`` and ``/sections`` keep the first runs.
    """
    from ..analysis.attractors import same_attractor

    with h5py.File(path, "r+") as f:
        cfg = loads_config(str(f.attrs["config_toml"]))
        sw = f["sweep"]
        col = {name: (sw[name].asstr()[()].astype(object) if name == "label" else sw[name][()])
               for name in ("status", "motion", "label", "n", "p", "q", "tle", "drive_impacts", "back_impacts")}
        rows = col["status"].size
        strobe, orbit = _Points(f["sections/time"], rows), _Points(f["sections/orbit"], rows)
        columns = _columns(cfg)
        done = np.ones(rows, dtype=bool)
        first = list(_signatures(col["status"], col["motion"], col["label"], col["n"], col["drive_impacts"],
                                 col["back_impacts"], done, strobe, orbit, columns))
        for row, r in reruns.items():
            for name in ("status", "motion", "label", "n", "p", "q", "tle"):
                col[name][row] = getattr(r, name)
            col["drive_impacts"][row], col["back_impacts"][row] = r.drive.shape[0], r.back.shape[0]
        strobe, orbit = _Rerun(strobe, reruns, "strobe"), _Rerun(orbit, reruns, "orbit")
        sigs = list(_signatures(col["status"], col["motion"], col["label"], col["n"], col["drive_impacts"],
                                col["back_impacts"], done, strobe, orbit, columns))
        tol, overlap = cfg.basins.tolerance, cfg.basins.box_overlap
        mark = np.zeros(rows, dtype=np.int8)
        for row in reruns:
            mark[row] = 1 if same_attractor(first[row], sigs[row], tolerance=tol, overlap=overlap) else 2
        ids, found = identify(sigs, tolerance=tol, overlap=overlap)
        att = _attractors(SimpleNamespace(**col), ids, found, strobe, orbit, columns)
        g = f[GROUP]
        g["attractor"][...] = ids.reshape(g["attractor"].shape).astype(np.int32)
        del f[ATTRACTORS]
        write_attractors(f, att)
        if "rechecked" in g:
            del g["rechecked"]
        scales = [g[name] for name in g.attrs["variables"]]
        dataset(g, "rechecked", mark.reshape(g["attractor"].shape), units="1", scales=scales,
                description="0: the start's first run stands; 1: rerun next to a basin boundary at recheck_rtol, "
                            "same attractor; 2: rerun, another attractor (the one kept)")
        changed = int(np.count_nonzero(mark == 2))
        g.attrs.update(recheck_rtol=rtol, recheck_atol=atol, rechecked=len(reruns), recheck_changed=changed)
    return changed


def basins_rechecked(path: str | Path) -> dict | None:
    """The boundary recheck of a basin file (:func:`recheck_basins`): ``rerun`` starts, ``changed`` of them to
    another attractor, at ``rtol`` and ``atol``; None before it ran."""
    with h5py.File(path, "r") as f:
        a = f[GROUP].attrs
        if "rechecked" not in a:
            return None
        return {"rerun": int(a["rechecked"]), "changed": int(a["recheck_changed"]), "rtol": float(a["recheck_rtol"]),
                "atol": float(a["recheck_atol"])}


def write_attractors(f: h5py.File, att: Attractors) -> None:
    """The ``/attractors`` group of an open file from :class:`Attractors`."""
    g = f.create_group(ATTRACTORS)
    g.attrs["description"] = ("the attractors reached from the starts, by decreasing basin; one entry per id of "
                              "/basins/attractor (docs/model.md §12 for when two starts reach the same one)")
    a = dataset(g, "attractor", np.arange(att.size, dtype=np.int32), units="1", description="attractor id")
    a.make_scale("attractor")
    k = max([p.shape[0] for p in att.points], default=0)
    sample = dataset(g, "sample", np.arange(k, dtype=np.int32), units="1",
                     description="index of a representative stroboscopic point")
    sample.make_scale("sample")
    state = names_scale(g, "variable", "state variable, in the paper's order")
    columns = {
        "label": (att.label, STR, None, "n-p-q label or motion class; unbounded or failed for starts that reach none"),
        "n": (att.n, np.int32, "1", "period n (0: none)"),
        "p": (att.p, np.int32, "1", "drive-side impacts per n periods"),
        "q": (att.q, np.int32, "1", "back-side impacts per n periods"),
        "motion": (att.motion, np.int8, "1", "Motion class; attr names"),
        "status": (att.status, np.int8, "1", "Status code of its starts; attr names"),
        "tle": (att.tle, np.float64, "1", "top Lyapunov exponent of its first start, per unit of dimensionless "
                "time"),
        "count": (att.count, np.int64, "1", "starts that reach it"),
        "fraction": (att.fraction, np.float64, "1", "basin fraction: the share of the computed starts that reach it"),
        "first_start": (att.first_start, np.int64, "1", "the /sweep row of the first start (in row order) reaching it"),
        "point_count": (np.array([p.shape[0] for p in att.points], dtype=np.int64), np.int64, "1",
                        "how many of the representative points are real (the others are NaN)"),
        "drive_side": (att.impacts[:, 0], np.int8, "1", "1: drive-side impacts in the record of its first start"),
        "back_side": (att.impacts[:, 1], np.int8, "1", "1: back-side impacts in the record of its first start"),
    }
    for name, (values, dtype, units, description) in columns.items():
        data = np.asarray(values, dtype=object if dtype is STR else dtype)
        dataset(g, name, data, dtype=dtype, units=units, description=description, scales=(a,))
    flags(g["motion"], [MOTION_NAMES[m] for m in Motion])
    flags(g["status"], [s.name.lower() for s in Status], messages=[MESSAGES[s] for s in Status])
    points = np.full((att.size, k, len(STATE_NAMES)), np.nan)
    for i, p in enumerate(att.points):
        points[i, :p.shape[0]] = p
    bound = dataset(g, "bound", np.array(["low", "high"], dtype=object), dtype=STR, units=None,
                    description="the lower and the upper end of a box")
    bound.make_scale("bound")
    dataset(g, "box", att.box, units="1", scales=(a, bound, state),
            description="a non-periodic attractor's stroboscopic bounding box, the union of its starts' (NaN for a "
                        "periodic one and for the variables the model does not move)")
    dataset(g, "points", points, units="1", scales=(a, sample, state),
            description="representative stroboscopic points: one period of a periodic orbit, else the last "
                        f"{REPRESENTATIVE_POINTS} of its first start's record (NaN beyond point_count)")


def read_attractors(f: h5py.File) -> Attractors:
    """The :class:`Attractors` of an open complete basin file."""
    g = f[ATTRACTORS]
    count = g["point_count"][()]
    points = [g["points"][i, :c] for i, c in enumerate(count)]
    return Attractors(label=g["label"].asstr()[()].astype(object), n=g["n"][()], p=g["p"][()], q=g["q"][()],
                      motion=g["motion"][()], status=g["status"][()], tle=g["tle"][()], count=g["count"][()],
                      fraction=g["fraction"][()], first_start=g["first_start"][()], points=points,
                      impacts=np.stack([g["drive_side"][()], g["back_side"][()]], axis=1).astype(bool),
                      box=g["box"][()])


@dataclass
class BasinsFile(TableFile):
    """A basin file: its starts (``table``, one row each), the start grid, each start's attractor, the attractors."""

    grid: Grid = None
    ids: np.ndarray = None         # grid.shape, attractor id of each start (−1: not computed)
    attractors: Attractors = None


def read_basins(path: str | Path) -> BasinsFile:
    """Read a basin file; for an incomplete one, identify the attractors of the starts done so far."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        complete = bool(f["chunks"].attrs["complete"]) and ATTRACTORS in f
        grid = grid_of(f)
        if complete:
            ids = f[GROUP]["attractor"][()]
            att = read_attractors(f)
    table = read_sweep(path, sections=not complete, what="basins")
    if complete:
        return BasinsFile(table=table, grid=grid, ids=ids, attractors=att)
    sec = table.sections["time"]
    cfg = table.config
    strobe = _Points({"point": sec.point, "state": sec.state}, table.points)
    orb = table.sections["orbit"]
    orbit = _Points({"point": orb.point, "state": orb.state}, table.points)
    sigs = _signatures(table.status, table.motion, table.label, table.n, table.drive_impacts, table.back_impacts,
                       table.done, strobe, orbit, _columns(cfg))
    found_ids, found = identify(sigs, tolerance=cfg.basins.tolerance, overlap=cfg.basins.box_overlap)
    att = _attractors(table, found_ids, found, strobe, orbit, _columns(cfg))
    return BasinsFile(table=table, grid=grid, ids=found_ids.reshape(grid.shape), attractors=att)
