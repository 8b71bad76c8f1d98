"""Files of attractors along a parameter (``kind = "attractors"``, ``bevelsweep attractors``; layout in docs/hdf5.md).

The file is written whole (:func:`bevelsweep.io.files.new_file`) each time a parameter value or a seed round is
finished, so that a stopped run keeps every finished value and a reader sees a complete file at any moment; the
root attribute ``complete`` says whether every value and every seed round is in.  What it holds::

    /along/value        (value,)          the parameter values: dimension scale
    /along/done         (value,)          1: the value's sampled starts are in
    /along/variable     (variable,)       the state variables of the box of starts
    /along/box          (start, variable) each start's place in that box (the same at every value)
    /along/attractor    (value, start)    the identity each sampled start reaches (−1: not computed)
    /along/local        (value, start)    the same, as the index of the value's attractor (a row of /found)
    /along/drive_side, /along/back_side  (value, start)  1: drive-side / back-side impacts in the start's record
    /along/drive_share, back_share, impact_share (+ _se)  (value,)  the share of starts with such impacts
    /along/scale_length_um, scale_force_N  (value,)  the physical units b and m_e b ω_n² (NaN: dimensionless)
    /identities/*       (identity,)       each attractor identity: its first label, where it exists
    /identities/fraction, exists          (value, identity)
    /found/*            (row,)            one row per value and attractor: basin fraction (with its standard error
                                          and Wilson interval), label, exponent, engineering outputs (also in
                                          µm and N with physical inputs), Γn points

The identities are recomputed from the values' attractors on every write
(:func:`bevelsweep.analysis.along.identities`), so an interrupted run's file shows the matching of the values done.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from ..analysis.along import (SAMPLED, Found, StartRecord, ValueAttractors, binomial, coexistence, identities, runs)
from ..analysis.attractors import FAILED, UNBOUNDED, Attractor, Signature
from ..analysis.classify import MOTION_NAMES, Motion
from ..analysis.outputs import NAMES as OUTPUT_NAMES
from ..config import STATE_NAMES
from ..errors import MESSAGES, BevelsweepError, Status
from ..version import __version__
from .files import STR, dataset, flags, group_values, known_kind, new_file, stored_config
from .layout import PHYSICAL_FIELDS, names_scale

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..config import Config

KIND = "attractors"
GROUPS = ("along", "identities", "found")
OUTCOMES = (UNBOUNDED, FAILED)


@dataclass(frozen=True, eq=False)
class Layout:
    """What does not change during a run: the parameter, its values, the box of starts and the state columns."""

    parameter: str
    values: np.ndarray       # (V,)
    variables: tuple         # names of the box variables
    box: np.ndarray          # (S, k) the starts in the box
    columns: tuple           # the model's active state columns (the matching compares these)
    dimensionless: np.ndarray | None = None  # (V,) the [parameters] value a physical value maps to
    scale_length_um: np.ndarray | None = None  # (V,) the length unit b of each value's physical inputs (µm)
    scale_force_N: np.ndarray | None = None    # (V,) the force unit m_e b ω_n² of each value's physical inputs (N)

    def scale(self, name: str) -> np.ndarray:
        """The (V,) scale ``scale_length_um`` or ``scale_force_N``; NaN without physical inputs."""
        value = getattr(self, name)
        return np.full(self.values.size, np.nan) if value is None else np.asarray(value, dtype=np.float64)


SCALE_OF_UNIT = {"um": "scale_length_um", "N": "scale_force_N"}  # what an output in that unit is multiplied by


def physical_output(name: str) -> tuple[str, str, str]:
    """(dimensionless output, scale, unit) of a name of PHYSICAL_FIELDS: ``dte_rms_um`` is ``dte_rms`` x
    ``scale_length_um`` in um."""
    output, _, unit = name.rpartition("_")
    return output, SCALE_OF_UNIT[unit], unit


def _rows(values: Sequence[ValueAttractors | None], ids: Sequence[np.ndarray], layout: Layout) -> dict:
    """The columns of /found: one row per value and attractor, in value order, then local order."""
    starts = layout.box.shape[0]
    rows = [(v, j, f, int(ids[v][j])) for v, va in enumerate(values) if va is not None
            for j, f in enumerate(va.found)]
    count = np.array([f.attractor.count for _, _, f, _ in rows], dtype=np.int64)
    frac, se, lo, hi = binomial(count, starts)
    rec = [f.record for _, _, f, _ in rows]
    col = {
        "value_index": np.array([r[0] for r in rows], dtype=np.int64),
        "local": np.array([r[1] for r in rows], dtype=np.int64),
        "identity": np.array([r[3] for r in rows], dtype=np.int64),
        "label": np.array([f.label for _, _, f, _ in rows], dtype=object),
        "n": np.array([r.n for r in rec], dtype=np.int32), "p": np.array([r.p for r in rec], dtype=np.int32),
        "q": np.array([r.q for r in rec], dtype=np.int32),
        "motion": np.array([r.motion for r in rec], dtype=np.int8),
        "status": np.array([r.status for r in rec], dtype=np.int8),
        "tle": np.array([r.tle for r in rec], dtype=np.float64),
        "count": count, "fraction": frac, "fraction_se": se, "fraction_low": lo, "fraction_high": hi,
        "first_start": np.array([f.attractor.first for _, _, f, _ in rows], dtype=np.int64),
        "round": np.array([f.round for _, _, f, _ in rows], dtype=np.int32),
        "source_value": np.array([f.source[0] for _, _, f, _ in rows], dtype=np.int64),
        "source_local": np.array([f.source[1] for _, _, f, _ in rows], dtype=np.int64),
        "drive_side": np.array([r.impacts[0] for r in rec], dtype=np.int8),
        "back_side": np.array([r.impacts[1] for r in rec], dtype=np.int8),
    }
    for name in OUTPUT_NAMES:
        col[name] = np.array([r.outputs.get(name, np.nan) for r in rec], dtype=np.float64)
    for name in PHYSICAL_FIELDS:
        output, scale, _ = physical_output(name)
        col[name] = col[output] * layout.scale(scale)[col["value_index"]]
    col["_points"] = [r.points for r in rec]
    col["_signature"] = [(f.attractor.signature, f.outcome) for _, _, f, _ in rows]
    return col


_ROW_TEXT = {
    "value_index": ("1", "the index of the parameter value (a row of /along/value)"),
    "local": ("1", "the attractor's index at its value (by decreasing basin; seeds' finds last)"),
    "identity": ("1", "the identity the attractor keeps along the parameter (a row of /identities)"),
    "label": (None, "n-p-q label or motion class; unbounded or failed for starts that reach none"),
    "n": ("1", "period n (0: none)"), "p": ("1", "drive-side impacts per n periods"),
    "q": ("1", "back-side impacts per n periods"), "motion": ("1", "Motion class; attr names"),
    "status": ("1", "Status code; attr names"),
    "tle": ("1", "top Lyapunov exponent of the run standing for it, per unit of dimensionless time"),
    "count": ("1", "sampled starts that reach it"),
    "fraction": ("1", "basin fraction: count / sampled starts"),
    "fraction_se": ("1", "the binomial standard error of the fraction, sqrt(f (1 - f) / starts)"),
    "fraction_low": ("1", "the lower end of the 95 % Wilson interval of the fraction"),
    "fraction_high": ("1", "the upper end of the 95 % Wilson interval of the fraction"),
    "first_start": ("1", "the first sampled start that reaches it (-1: found by a seed only)"),
    "round": ("1", "0: reached by a sampled start; r: found by a seed of round r"),
    "source_value": ("1", "a seed's find: the value index the seed came from (-1: sampled)"),
    "source_local": ("1", "a seed's find: the attractor there it started on (-1: sampled)"),
    "drive_side": ("1", "1: drive-side impacts in the record of the run standing for it"),
    "back_side": ("1", "1: back-side impacts in the record of the run standing for it"),
}


def _padded(arrays, width=len(STATE_NAMES)):
    k = max([a.shape[0] for a in arrays], default=0)
    out = np.full((len(arrays), k, width), np.nan)
    for i, a in enumerate(arrays):
        out[i, :a.shape[0]] = a
    return out, np.array([a.shape[0] for a in arrays], dtype=np.int64)


def _signature_rows(sigs, columns):
    """Each attractor's signature points on the full state (NaN off the active columns), and their kind."""
    arrays = []
    for sig, _ in sigs:
        full = np.full((sig.points.shape[0], len(STATE_NAMES)), np.nan)
        full[:, list(columns)] = sig.points
        arrays.append(full)
    return _padded(arrays)


def write_along(path: str | Path, cfg: Config, layout: Layout, values: Sequence[ValueAttractors | None], *,
                rounds: int, complete: bool, limit: float = 0.0) -> None:
    """Write the file of a run: its layout, the attractors of the values done, their identities (atomically).

    Parameters
    ----------
    path : the file
    cfg : the run's configuration (stored as ``config_toml``)
    layout : Layout
    values : per value its ValueAttractors, None where not done
    rounds : the seed rounds done
    complete : every value and seed round is in
    limit : the matching's distance limit (0: none)
    """
    V, S = layout.values.size, layout.box.shape[0]
    ids = identities(values, layout.columns, limit)
    col = _rows(values, ids, layout)
    A = int(max([int(i.max()) + 1 for i in ids if i.size], default=0))
    with new_file(path) as f:
        f.attrs.update(bevelsweep_version=__version__, kind=KIND, config_toml=cfg.to_toml(),
                       parameter=layout.parameter, complete=bool(complete), seed_rounds=int(rounds))
        g = f.create_group("along")
        g.attrs["description"] = ("the parameter values, the starts (the same box at every value) and the attractor "
                                  "identity each start reaches")
        value = dataset(g, "value", layout.values.astype(np.float64), units="1",
                        description=f"the values of {layout.parameter}", long_name=layout.parameter)
        value.make_scale("value")
        if layout.dimensionless is not None:
            dataset(g, "dimensionless", layout.dimensionless, units="1", scales=(value,),
                    description="the [parameters] value each physical value maps to")
        for name, units, text in (("scale_length_um", "um", "the length unit b of the value's physical inputs"),
                                  ("scale_force_N", "N", "the force unit m_e b omega_n^2 of the value's physical "
                                                         "inputs")):
            dataset(g, name, layout.scale(name), units=units, scales=(value,),
                    description=f"{text} (NaN: dimensionless inputs)")
        done = np.array([v is not None for v in values], dtype=np.int8)
        dataset(g, "done", done, units="1", scales=(value,), description="1: the value's sampled starts are in")
        var = dataset(g, "variable", np.array(layout.variables, dtype=object), dtype=STR, units=None,
                      description="the state variables of the box of starts")
        var.make_scale("variable")
        start = dataset(g, "start", np.arange(S, dtype=np.int64), units="1", description="start index")
        start.make_scale("start")
        dataset(g, "box", layout.box.astype(np.float64), units="1", scales=(start, var),
                description="each start's initial value of the box variables (the others at [initial])")
        local = np.full((V, S), -1, dtype=np.int32)
        ident = np.full((V, S), -1, dtype=np.int32)
        flags_ = np.zeros((2, V, S), dtype=np.int8)
        for v, va in enumerate(values):
            if va is not None:
                local[v] = va.ids
                ident[v] = ids[v][va.ids]
                flags_[:, v] = va.impacts.T
        for name, data, text in (
                ("attractor", ident, "the identity each start reaches (a row of /identities; -1: not computed)"),
                ("local", local, "the attractor each start reaches at its value (/found local; -1: not computed)"),
                ("drive_side", flags_[0], "1: drive-side impacts in the start's record"),
                ("back_side", flags_[1], "1: back-side impacts in the start's record")):
            dataset(g, name, data, units="1", scales=(value, start), description=text)
        for name, mask in (("drive_share", flags_[0]), ("back_share", flags_[1]),
                           ("impact_share", flags_[0] | flags_[1])):
            share, se, _, _ = binomial(mask.sum(axis=1), S)
            share = np.where(done > 0, share, np.nan)
            what = {"drive_share": "drive-side", "back_share": "back-side", "impact_share": "any"}[name]
            dataset(g, name, share, units="1", scales=(value,),
                    description=f"the share of the starts whose motion has {what} impacts")
            dataset(g, f"{name}_se", np.where(done > 0, se, np.nan), units="1", scales=(value,),
                    description=f"the binomial standard error of {name}")
        _write_identities(f, layout, col, A, done)
        _write_found(f, col, layout.columns)


def _write_identities(f, layout, col, A, done):
    V = layout.values.size
    g = f.create_group("identities")
    g.attrs["description"] = ("each attractor identity along the parameter: matched from value to value by the "
                              "distance of its stroboscopic points (docs/model.md §19)")
    ident = dataset(g, "identity", np.arange(A, dtype=np.int32), units="1", description="attractor identity")
    ident.make_scale("identity")
    fraction = np.zeros((V, A))
    exists = np.zeros((V, A), dtype=np.int8)
    vi, ii = col["value_index"], col["identity"]
    fraction[vi, ii] = col["fraction"]
    exists[vi, ii] = 1
    label = np.array([""] * A, dtype=object)
    for r in range(vi.size - 1, -1, -1):
        label[ii[r]] = col["label"][r]
    first = np.array([int(np.flatnonzero(exists[:, i])[0]) for i in range(A)], dtype=np.int64)
    last = np.array([int(np.flatnonzero(exists[:, i])[-1]) for i in range(A)], dtype=np.int64)
    value = dataset(g, "value", layout.values.astype(np.float64), units="1",
                    description=f"the values of {layout.parameter} (as /along/value)", long_name=layout.parameter)
    value.make_scale("value")
    dataset(g, "label", label, dtype=STR, units=None, scales=(ident,), description="its label where it first exists")
    dataset(g, "outcome", np.array([lab in OUTCOMES for lab in label], dtype=np.int8), units="1", scales=(ident,),
            description="1: the class of starts that diverge or fail, not an attractor")
    labels = [sorted({str(col["label"][r]) for r in np.flatnonzero(ii == i)}) for i in range(A)]
    dataset(g, "labels", np.array([", ".join(s) for s in labels], dtype=object), dtype=STR, units=None,
            scales=(ident,), description="every label it has along the parameter")
    dataset(g, "first_index", first, units="1", scales=(ident,), description="the first value index where it exists")
    dataset(g, "last_index", last, units="1", scales=(ident,), description="the last value index where it exists")
    dataset(g, "first_value", layout.values[first] if A else np.zeros(0), units="1", scales=(ident,),
            description="the first parameter value where it exists")
    dataset(g, "last_value", layout.values[last] if A else np.zeros(0), units="1", scales=(ident,),
            description="the last parameter value where it exists")
    dataset(g, "fraction", fraction, units="1", scales=(value, ident),
            description="its basin fraction at each value (0 where it does not exist)")
    dataset(g, "exists", exists, units="1", scales=(value, ident), description="1: it exists at the value")


def _write_found(f, col, columns):
    g = f.create_group("found")
    g.attrs["description"] = "one row per parameter value and attractor there"
    R = col["value_index"].size
    row = dataset(g, "row", np.arange(R, dtype=np.int64), units="1", description="row index")
    row.make_scale("row")
    for name, (units, text) in _ROW_TEXT.items():
        data = col[name]
        dtype = STR if data.dtype == object else data.dtype
        dataset(g, name, data, dtype=dtype, units=units, scales=(row,), description=text)
    flags(g["motion"], [MOTION_NAMES[m] for m in Motion])
    flags(g["status"], [s.name.lower() for s in Status], messages=[MESSAGES[s] for s in Status])
    for name in OUTPUT_NAMES:
        dataset(g, name, col[name], units="1", scales=(row,),
                description=f"engineering output {name} of the run standing for it (dimensionless)")
    for name in PHYSICAL_FIELDS:
        output, scale, unit = physical_output(name)
        dataset(g, name, col[name], units=unit, scales=(row,),
                description=f"{output} in {unit}: {output} x /along/{scale} of its value (NaN: dimensionless "
                            "inputs)")
    points, count = _padded(col["_points"])
    sample = dataset(g, "sample", np.arange(points.shape[1], dtype=np.int32), units="1",
                     description="index of a stroboscopic point")
    sample.make_scale("sample")
    state = names_scale(g, "variable", "state variable, in the paper's order")
    dataset(g, "points", points, units="1", scales=(row, sample, state),
            description="its stroboscopic points: one period of a periodic orbit, else the last of its record "
                        "(NaN beyond point_count)")
    dataset(g, "point_count", count, units="1", scales=(row,), description="how many of points are real")
    sig, sig_count = _signature_rows(col["_signature"], columns)
    bound = dataset(g, "signature_point", np.arange(sig.shape[1], dtype=np.int32), units="1",
                    description="index of a point of a signature")
    bound.make_scale("signature_point")
    dataset(g, "signature", sig, units="1", scales=(row, bound, state),
            description="what a new start is compared with (docs/model.md §12): a periodic orbit's points, else "
                        "the union of its starts' stroboscopic boxes (low, high); NaN off the model's variables")
    dataset(g, "signature_count", sig_count, units="1", scales=(row,),
            description="how many rows of signature are real")


# --- reading ------------------------------------------------------------------------------------------------------


@dataclass
class AlongFile:
    """A file of attractors along a parameter, as read (the datasets of each group as plain arrays)."""

    path: Path
    version: str
    config_toml: str
    config: object
    config_error: str
    parameter: str
    complete: bool
    seed_rounds: int
    along: dict       # /along
    identities: dict  # /identities
    found: dict       # /found

    @property
    def values(self) -> np.ndarray:
        return self.along["value"]

    @property
    def done(self) -> np.ndarray:
        return self.along["done"].astype(bool)

    @property
    def physical(self) -> bool:
        """Whether the run had physical inputs, so that /found holds its outputs in physical units too (a file
        written before those datasets has none)."""
        return all(name in self.found for name in PHYSICAL_FIELDS) and bool(
            np.isfinite(self.along.get("scale_length_um", np.nan)).any())

    def points(self, row: int) -> np.ndarray:
        """The (k, 14) stroboscopic points of /found row ``row``."""
        return self.found["points"][row, :int(self.found["point_count"][row])]

    def intervals(self) -> list[dict]:
        """Where each identity exists: its first and last value (and index), its labels, its largest fraction."""
        ids = self.identities
        out = []
        for i in range(ids["identity"].size):
            runs_ = runs(ids["exists"][:, i] > 0)
            out.append({"identity": i, "labels": str(ids["labels"][i]), "outcome": bool(ids["outcome"][i]),
                        "first": float(ids["first_value"][i]), "last": float(ids["last_value"][i]),
                        "values": int(ids["exists"][:, i].sum()), "runs": runs_,
                        "largest_fraction": float(ids["fraction"][:, i].max())})
        return out

    def coexistence(self) -> list[dict]:
        """The stretches of values where two or more attractors exist: first and last value, the identities."""
        ids = self.identities
        real = ids["outcome"] == 0
        return [{"from": float(self.values[a]), "to": float(self.values[b]), "values": b - a + 1,
                 "identities": list(members)}
                for a, b, members in coexistence(ids["exists"] > 0, real)]


def read_along(path: str | Path) -> AlongFile:
    """Read a file of attractors along a parameter.

    Raises
    ------
    BevelsweepError
        For a missing file or one that is not of this kind.
    """
    path = Path(path)
    kind = known_kind(path, "this reads")
    if kind != KIND:
        raise BevelsweepError(f"{path} is a bevelsweep {kind} file, not an attractors file")
    with h5py.File(path, "r") as f:
        toml, cfg, error = stored_config(f, path)
        return AlongFile(path=path, version=str(f.attrs["bevelsweep_version"]), config_toml=toml, config=cfg,
                         config_error=error, parameter=str(f.attrs["parameter"]), complete=bool(f.attrs["complete"]),
                         seed_rounds=int(f.attrs["seed_rounds"]), along=group_values(f["along"]),
                         identities=group_values(f["identities"]), found=group_values(f["found"]))


def value_attractors(af: AlongFile, columns: Sequence[int], *, tolerance: float,
                     overlap: float) -> list[ValueAttractors | None]:
    """The attractors of every value done, as the run holds them (what a resumed run continues from); ``columns``:
    the model's active state columns, those the signatures compare."""
    fd, al = af.found, af.along
    out = [None] * af.values.size
    for v in np.flatnonzero(af.done):
        out[v] = ValueAttractors(found=[], ids=al["local"][v].astype(np.int64),
                                 impacts=np.stack([al["drive_side"][v], al["back_side"][v]], axis=1).astype(bool),
                                 tolerance=tolerance, overlap=overlap)
    for r in range(fd["row"].size):
        label = str(fd["label"][r])
        outcome = label if label in OUTCOMES else None
        sig_points = fd["signature"][r, :int(fd["signature_count"][r])][:, list(columns)]
        sig = Signature(status=int(fd["status"][r]), motion=int(fd["motion"][r]), label=label, points=sig_points,
                        impacts=(bool(fd["drive_side"][r]), bool(fd["back_side"][r])))
        record = StartRecord(status=int(fd["status"][r]), motion=int(fd["motion"][r]), label=label,
                             n=int(fd["n"][r]), p=int(fd["p"][r]), q=int(fd["q"][r]), tle=float(fd["tle"][r]),
                             impacts=sig.impacts, outputs={k: float(fd[k][r]) for k in OUTPUT_NAMES},
                             signature=sig, points=af.points(r).copy())
        att = Attractor(signature=sig, first=int(fd["first_start"][r]), count=int(fd["count"][r]), outcome=outcome)
        out[int(fd["value_index"][r])].found.append(
            Found(attractor=att, record=record, round=int(fd["round"][r]),
                  source=(int(fd["source_value"][r]), int(fd["source_local"][r]))))
    return out


def attractors_tables(path: str | Path, sections: bool = True) -> dict[str, dict]:
    """The tables ``export`` writes: ``values`` (one row per parameter value: the attractors there and the shares
    of impacting starts), ``attractors`` (one row per value and attractor: identity, label, basin fraction with
    its standard error and Wilson interval, exponent, impacts, engineering outputs (with physical inputs also in
    physical units: ``dte_rms_um``, ``dte_pp_um``, ``force_rms_N``, ``force_mean_N``, and the scales
    ``scale_length_um``, ``scale_force_N``) and its first stroboscopic point), ``identities`` (one row per
    identity: where it exists) and, with ``sections``, ``points`` (one row per stroboscopic point of each value's
    attractors)."""
    af = read_along(path)
    fd, al, ids = af.found, af.along, af.identities
    parameter = af.parameter
    vi = fd["value_index"]
    values = {parameter: af.values, "done": af.done, "attractors": np.bincount(vi, minlength=af.values.size)}
    for name in ("drive_share", "back_share", "impact_share"):
        values[name], values[f"{name}_se"] = al[name], al[f"{name}_se"]
    status = {int(s_): s_.name.lower() for s_ in Status}
    rows = {parameter: af.values[vi], **{k: fd[k] for k in ("value_index", "identity", "local", "label", "n", "p", "q")},
            "motion": [MOTION_NAMES.get(int(m), "") for m in fd["motion"]],
            "status": [status.get(int(x), "") for x in fd["status"]],
            **{k: fd[k] for k in ("tle", "count", "fraction", "fraction_se", "fraction_low", "fraction_high",
                                  "round", "source_value", "source_local", "drive_side", "back_side", *OUTPUT_NAMES)}}
    if af.physical:  # the outputs in physical units, named with their unit, and the scales of each row's value
        rows.update({name: fd[name] for name in PHYSICAL_FIELDS})
        rows.update({name: al[name][vi] for name in SCALE_OF_UNIT.values()})
    first = np.array([af.points(r)[0] if fd["point_count"][r] else np.full(len(STATE_NAMES), np.nan)
                      for r in range(vi.size)]).reshape(-1, len(STATE_NAMES))
    for c, name in enumerate(STATE_NAMES):
        rows[f"{name}_0"] = first[:, c]
    tables = {"values": values, "attractors": rows,
              "identities": {"identity": ids["identity"], "label": ids["label"], "labels": ids["labels"],
                             "outcome": ids["outcome"], f"first_{parameter}": ids["first_value"],
                             f"last_{parameter}": ids["last_value"],
                             "values": ids["exists"].sum(axis=0) if ids["identity"].size else ids["identity"]}}
    if sections:
        point_rows = [(r, j) for r in range(vi.size) for j in range(int(fd["point_count"][r]))]
        pts = {parameter: [af.values[vi[r]] for r, _ in point_rows], "row": [r for r, _ in point_rows],
               "identity": [fd["identity"][r] for r, _ in point_rows], "sample": [j for _, j in point_rows]}
        for c, name in enumerate(STATE_NAMES):
            pts[name] = [fd["points"][r, j, c] for r, j in point_rows]
        tables["points"] = pts
    return tables


__all__ = ["KIND", "GROUPS", "Layout", "AlongFile", "write_along", "read_along", "value_attractors",
           "attractors_tables", "SAMPLED"]
