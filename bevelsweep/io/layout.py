"""The layout of sweep and orbit files (``kind = "sweep"`` / ``"orbit"``, docs/hdf5.md): groups, fields, rows.

::

    /                      attrs: bevelsweep_version, kind, config_toml, parameter
    /sweep/<field>         one row per point: value (dimension scale), n, p, q, tle, status, motion, label,
                           direction (both directions only), steps, rejected, events, rhs_evaluations, wall_time
    /sections/<name>       name in time, drive, back: state (rows, 14), point, t; rows grouped by point
    /lyapunov              history, point: the running TLE of every point (store_lyapunov_history)
    /chunks                start, stop, done: the contiguous blocks of rows and which are on disk
    /trajectory            orbit files only: t, state, F_m, contact, L1, L2, F1, F2

:func:`create_layout` writes every group and dataset with the rows of points not yet computed;
:func:`point_rows` turns finished points into the rows they add; :func:`put_rows` writes them.
"""

import numpy as np

from .. import __version__
from ..analysis.classify import MOTION_NAMES, Motion
from ..config import STATE_NAMES
from ..errors import MESSAGES, Status
from .files import STR, dataset

KINDS = ("sweep", "orbit")  # the kinds of this layout
SECTIONS = ("time", "drive", "back")  # /sections groups: Γn, Γp, Γq
SECTION_ROWS = 4096  # HDF5 chunk length of the growing section datasets
VOLATILE = ("sweep/wall_time",)  # datasets that differ between two runs of the same sweep
NOT_COMPUTED = -1  # fill of the integer /sweep fields of a point not on disk yet

# /sweep fields: dtype, fill value for points not computed, units, description
FIELDS = {
    "n": (np.int32, NOT_COMPUTED, "1", "period n: distinct stroboscopic points (0: no period found)"),
    "p": (np.int32, NOT_COMPUTED, "1", "drive-side impacts in the last n periods (whole record if n = 0)"),
    "q": (np.int32, NOT_COMPUTED, "1", "back-side impacts in the last n periods (whole record if n = 0)"),
    "tle": (np.float64, np.nan, "1 / dimensionless time", "top Lyapunov exponent (NaN: not computed)"),
    "status": (np.int8, int(Status.NOT_RUN), "1", "Status code of the point; attrs names, messages"),
    "motion": (np.int8, NOT_COMPUTED, "1", "Motion class of the point; attr names (-1: not computed)"),
    "label": (STR, "", "", "n-p-q label, or the motion class when no period was found"),
    "steps": (np.int64, NOT_COMPUTED, "1", "accepted integration steps"),
    "rejected": (np.int64, NOT_COMPUTED, "1", "rejected integration steps"),
    "events": (np.int64, NOT_COMPUTED, "1", "located events (contact and clearance switches)"),
    "rhs_evaluations": (np.int64, NOT_COMPUTED, "1", "right-hand-side evaluations"),
    "wall_time": (np.float64, np.nan, "s", "wall time of the point (differs between runs)"),
}
_SECTION_DESCRIPTION = {
    "time": "stroboscopic section Γn: the state at t = 2πj/ω, one row per recorded mesh period",
    "drive": "impact section Γp: the state when x_n crosses D upward (drive-side impact)",
    "back": "impact section Γq: the state when x_n crosses -D downward (back-side impact)",
}


def create_layout(f, *, kind, config_toml, parameter, values, direction, chunk_start, chunk_stop,
                   store_history, version=__version__):
    """Root attributes and every group and dataset, with the rows of points not yet computed."""
    rows = len(values)
    f.attrs.update(bevelsweep_version=version, kind=kind, config_toml=config_toml, parameter=parameter)
    sw = f.create_group("sweep")
    v = dataset(sw, "value", np.asarray(values, dtype=np.float64), units="as [parameters] " + parameter,
                 description=f"value of the swept parameter {parameter} at each point, in sweep order")
    v.make_scale(parameter)
    scaled = []
    if direction is not None:
        scaled.append(dataset(sw, "direction", np.asarray(direction, dtype=np.int8), units="1",
                               description="+1: the up sweep (grid order), -1: the down sweep (reversed)"))
    for name, (dtype, fill, units, description) in FIELDS.items():
        data = np.full(rows, fill, dtype=object if dtype is STR else dtype)
        scaled.append(dataset(sw, name, data, units=units, description=description, dtype=dtype))
    sw["status"].attrs.update(names=[s.name.lower() for s in Status], messages=[MESSAGES[s] for s in Status])
    sw["motion"].attrs["names"] = [MOTION_NAMES[m] for m in Motion]
    for d in scaled:
        d.dims[0].attach_scale(v)
    sec = f.create_group("sections")
    for name in SECTIONS:
        g = sec.create_group(name)
        g.attrs["description"] = _SECTION_DESCRIPTION[name]
        st = dataset(g, "state", shape=(0, len(STATE_NAMES)), maxshape=(None, len(STATE_NAMES)),
                      chunks=(SECTION_ROWS, len(STATE_NAMES)), dtype=np.float64, units="1",
                      description="full state at each section point; columns in attr columns")
        st.attrs["columns"] = list(STATE_NAMES)
        dataset(g, "point", shape=(0,), maxshape=(None,), chunks=(SECTION_ROWS,), dtype=np.int64, units="1",
                 description="row of /sweep this section point belongs to")
        dataset(g, "t", shape=(0,), maxshape=(None,), chunks=(SECTION_ROWS,), dtype=np.float64,
                 units="1 (dimensionless time)", description="time of the section point, from the start of its point")
    if store_history:
        ly = f.create_group("lyapunov")
        dataset(ly, "history", shape=(0,), maxshape=(None,), chunks=(SECTION_ROWS,), dtype=np.float64,
                 units="1 / dimensionless time", description="running TLE estimate after each renormalisation")
        dataset(ly, "point", shape=(0,), maxshape=(None,), chunks=(SECTION_ROWS,), dtype=np.int64, units="1",
                 description="row of /sweep each history value belongs to")
    ch = f.create_group("chunks")
    dataset(ch, "start", np.asarray(chunk_start, dtype=np.int64), units="1", description="first row of each chunk")
    dataset(ch, "stop", np.asarray(chunk_stop, dtype=np.int64), units="1", description="row after the last")
    dataset(ch, "done", np.zeros(len(chunk_start), dtype=bool), units="",
             description="chunk computed and written")
    ch.attrs["complete"] = False


def append(ds, data):
    data = np.asarray(data)
    if data.shape[0] == 0:
        return
    n0 = ds.shape[0]
    ds.resize(n0 + data.shape[0], axis=0)
    ds[n0:] = data


def strobe_times(result, omega):
    """Times t = 2πj/ω of the stroboscopic rows of a point, counted from the start of the point."""
    m = result.strobe.shape[0]
    j = np.arange(result.final_period - m + 1, result.final_period + 1)
    return 2.0 * np.pi * j / omega


def _section_rows(result, omega):
    """{section: (state rows, times)} of one point."""
    def rows(state, t):
        return (np.asarray(state, dtype=np.float64).reshape(-1, len(STATE_NAMES)), np.asarray(t, dtype=np.float64))

    return {"time": rows(result.strobe, strobe_times(result, omega)),
            "drive": rows(result.drive, result.drive_t), "back": rows(result.back, result.back_t)}


def point_rows(start, points, omegas, history):
    """What consecutive points starting at row ``start`` add to a file: {dataset path: rows}.

    ``sweep/<field>`` hold one row per point; the ``sections/*`` and ``lyapunov/*`` rows are
    appended in point order, their ``point`` column giving the row of /sweep.
    """
    out = {}
    for name, (dtype, _, _, _) in FIELDS.items():
        out[f"sweep/{name}"] = np.array([getattr(r, name) for r in points], dtype=object if dtype is STR else dtype)
    rows = range(start, start + len(points))
    per_point = [_section_rows(r, omega) for r, omega in zip(points, omegas)]
    for name in SECTIONS:
        out[f"sections/{name}/state"] = np.concatenate([p[name][0] for p in per_point])
        out[f"sections/{name}/t"] = np.concatenate([p[name][1] for p in per_point])
        out[f"sections/{name}/point"] = np.concatenate([np.full(p[name][1].size, row, dtype=np.int64)
                                                       for row, p in zip(rows, per_point)])
    if history:
        tle = [np.asarray(r.tle_history, dtype=np.float64) for r in points]
        out["lyapunov/history"] = np.concatenate(tle)
        out["lyapunov/point"] = np.concatenate([np.full(h.size, row, dtype=np.int64) for row, h in zip(rows, tle)])
    return out


APPENDED = tuple(f"sections/{name}/{column}" for name in SECTIONS for column in ("state", "t", "point")) + (
    "lyapunov/history", "lyapunov/point")  # datasets whose rows are appended point after point


def put_rows(f, start, rows):
    """Write the rows of :func:`_point_rows` into a file of the full layout."""
    for key, data in rows.items():
        if key.startswith("sweep/"):
            f[key][start:start + len(data)] = data
        else:
            append(f[key], data)
