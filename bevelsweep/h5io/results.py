"""Sweep and orbit files (``kind = "sweep"`` / ``"orbit"``): the only module that writes or reads them.

Layout (docs/hdf5.md, "Sweep files" and "Orbit files")::

    /                      attrs: bevelsweep_version, kind, config_toml, parameter
    /sweep/<field>         one row per point: value (dimension scale), n, p, q, tle, status, motion, label,
                           direction (both directions only), steps, rejected, events, rhs_evaluations, wall_time
    /sections/<name>       name in time, drive, back: state (rows, 14), point, t; rows grouped by point
    /lyapunov              history, point: the running TLE of every point (store_lyapunov_history)
    /chunks                start, stop, done: the contiguous blocks of rows and which are on disk
    /trajectory            orbit files only: t, state, F_m, contact, L1, L2, F1, F2

Safety: a file is never modified in place.  A sweep file is created with every point "not run";
each finished piece of a chunk is written to its own part file, ``<file>.parts/rows_S_E.h5``, and
when the last piece lands the file is rebuilt from the parts with its rows in point order, and the
parts are removed.  Every file appears with :func:`os.replace` once it is closed and synced
(``<file>.partial`` until then), so a reader, or a run killed at any moment, only ever sees complete
files; :func:`read_sweep` merges the parts of a sweep still running or interrupted.  Each point is
written once and read once, whatever the number of points or chunks.
"""

import dataclasses
import os
import shutil
import tomllib
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from .. import __version__
from ..classify import MOTION_NAMES, Motion
from ..config import STATE_NAMES, loads_config
from ..errors import MESSAGES, BevelsweepError, ConfigError, Status

KINDS = ("sweep", "orbit")  # the kinds this module reads
SECTIONS = ("time", "drive", "back")  # /sections groups: Γn, Γp, Γq
SECTION_ROWS = 4096  # HDF5 chunk length of the growing section datasets
PARTIAL_SUFFIX = ".partial"  # the file being written, next to its final name
PARTS_SUFFIX = ".parts"  # the folder of the finished chunks of a sweep not yet complete
VOLATILE = ("sweep/wall_time",)  # datasets that differ between two runs of the same sweep
NOT_COMPUTED = -1  # fill of the integer /sweep fields of a point not on disk yet
IGNORED_OUTPUT_KEYS = ("file", "trajectory_samples_per_period")  # keys that do not change a sweep file

# /sweep fields: dtype, fill value for points not computed, units, description
_STR = h5py.string_dtype("utf-8")
FIELDS = {
    "n": (np.int32, NOT_COMPUTED, "1", "period n: distinct stroboscopic points (0: no period found)"),
    "p": (np.int32, NOT_COMPUTED, "1", "drive-side impacts in the last n periods (whole record if n = 0)"),
    "q": (np.int32, NOT_COMPUTED, "1", "back-side impacts in the last n periods (whole record if n = 0)"),
    "tle": (np.float64, np.nan, "1 / dimensionless time", "top Lyapunov exponent (NaN: not computed)"),
    "status": (np.int8, int(Status.NOT_RUN), "1", "Status code of the point; attrs names, messages"),
    "motion": (np.int8, NOT_COMPUTED, "1", "Motion class of the point; attr names (-1: not computed)"),
    "label": (_STR, "", "", "n-p-q label, or the motion class when no period was found"),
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


# --- writing -----------------------------------------------------------------------------------


def _dataset(group, name, data=None, *, units, description, **kw):
    d = group.create_dataset(name, data=data, **kw)
    d.attrs["units"] = units
    d.attrs["description"] = description
    return d


def _fsync(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _partial(path):
    return path.with_name(path.name + PARTIAL_SUFFIX)


@contextmanager
def _new_file(path):
    """An h5py file that appears at ``path`` complete, or not at all (a failed session leaves ``path`` as it was)."""
    path = Path(path)
    tmp = _partial(path)
    try:
        with h5py.File(tmp, "w") as f:
            yield f
        _fsync(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _parts_dir(path):
    path = Path(path)
    return path.with_name(path.name + PARTS_SUFFIX)


def _part_path(path, start, stop):
    """The part file holding rows ``start`` to ``stop - 1`` of the sweep file ``path``."""
    return _parts_dir(path) / f"rows_{start:09d}_{stop:09d}.h5"


def _parts(path):
    """The part files of ``path``: {(start, stop): file}, from their names."""
    found = {}
    folder = _parts_dir(path)
    if folder.is_dir():
        for part in folder.glob("rows_*_*.h5"):
            try:
                start, stop = (int(x) for x in part.stem.split("_")[1:])
            except ValueError:
                continue
            found[(start, stop)] = part
    return found


def _tiling(parts):
    """Non-overlapping part files in row order, [(start, stop, file)], the longest first at a start."""
    out, covered = [], 0
    for (start, stop), part in sorted(parts.items(), key=lambda item: (item[0][0], -item[0][1])):
        if start >= covered:
            out.append((start, stop, part))
            covered = stop
    return out


def rows_done(path, rows):
    """Which of the ``rows`` rows of the sweep file ``path`` are in part files (a sweep not complete)."""
    done = np.zeros(rows, dtype=bool)
    for start, stop in _parts(path):
        done[start:stop] = True
    return done


def final_state(path, row):
    """(status, final state) of point ``row`` of a sweep still running, from the part file ending at it.

    A sweep with continuation starts the point after ``row`` from this state; returns None if no part
    file ends at ``row``.
    """
    for (start, stop), part in _parts(path).items():
        if stop == row + 1:
            with h5py.File(part, "r") as g:
                return int(g["sweep/status"][-1]), g["resume/final_state"][-1]
    return None


def _create_layout(f, *, kind, config_toml, parameter, values, direction, chunk_start, chunk_stop,
                   store_history, version=__version__):
    """Root attributes and every group and dataset, with the rows of points not yet computed."""
    rows = len(values)
    f.attrs.update(bevelsweep_version=version, kind=kind, config_toml=config_toml, parameter=parameter)
    sw = f.create_group("sweep")
    v = _dataset(sw, "value", np.asarray(values, dtype=np.float64), units="as [parameters] " + parameter,
                 description=f"value of the swept parameter {parameter} at each point, in sweep order")
    v.make_scale(parameter)
    scaled = []
    if direction is not None:
        scaled.append(_dataset(sw, "direction", np.asarray(direction, dtype=np.int8), units="1",
                               description="+1: the up sweep (grid order), -1: the down sweep (reversed)"))
    for name, (dtype, fill, units, description) in FIELDS.items():
        data = np.full(rows, fill, dtype=object if dtype is _STR else dtype)
        scaled.append(_dataset(sw, name, data, units=units, description=description, dtype=dtype))
    sw["status"].attrs.update(names=[s.name.lower() for s in Status], messages=[MESSAGES[s] for s in Status])
    sw["motion"].attrs["names"] = [MOTION_NAMES[m] for m in Motion]
    for d in scaled:
        d.dims[0].attach_scale(v)
    sec = f.create_group("sections")
    for name in SECTIONS:
        g = sec.create_group(name)
        g.attrs["description"] = _SECTION_DESCRIPTION[name]
        st = _dataset(g, "state", shape=(0, len(STATE_NAMES)), maxshape=(None, len(STATE_NAMES)),
                      chunks=(SECTION_ROWS, len(STATE_NAMES)), dtype=np.float64, units="1",
                      description="full state at each section point; columns in attr columns")
        st.attrs["columns"] = list(STATE_NAMES)
        _dataset(g, "point", shape=(0,), maxshape=(None,), chunks=(SECTION_ROWS,), dtype=np.int64, units="1",
                 description="row of /sweep this section point belongs to")
        _dataset(g, "t", shape=(0,), maxshape=(None,), chunks=(SECTION_ROWS,), dtype=np.float64,
                 units="1 (dimensionless time)", description="time of the section point, from the start of its point")
    if store_history:
        ly = f.create_group("lyapunov")
        _dataset(ly, "history", shape=(0,), maxshape=(None,), chunks=(SECTION_ROWS,), dtype=np.float64,
                 units="1 / dimensionless time", description="running TLE estimate after each renormalisation")
        _dataset(ly, "point", shape=(0,), maxshape=(None,), chunks=(SECTION_ROWS,), dtype=np.int64, units="1",
                 description="row of /sweep each history value belongs to")
    ch = f.create_group("chunks")
    _dataset(ch, "start", np.asarray(chunk_start, dtype=np.int64), units="1", description="first row of each chunk")
    _dataset(ch, "stop", np.asarray(chunk_stop, dtype=np.int64), units="1", description="row after the last")
    _dataset(ch, "done", np.zeros(len(chunk_start), dtype=bool), units="",
             description="chunk computed and written")
    ch.attrs["complete"] = False


def _append(ds, data):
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


def _point_rows(start, points, omegas, history):
    """What consecutive points starting at row ``start`` add to a file: {dataset path: rows}.

    ``sweep/<field>`` hold one row per point; the ``sections/*`` and ``lyapunov/*`` rows are
    appended in point order, their ``point`` column giving the row of /sweep.
    """
    out = {}
    for name, (dtype, _, _, _) in FIELDS.items():
        out[f"sweep/{name}"] = np.array([getattr(r, name) for r in points], dtype=object if dtype is _STR else dtype)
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


_APPENDED = tuple(f"sections/{name}/{column}" for name in SECTIONS for column in ("state", "t", "point")) + (
    "lyapunov/history", "lyapunov/point")  # datasets whose rows are appended point after point


def _put_rows(f, start, rows):
    """Write the rows of :func:`_point_rows` into a file of the full layout."""
    for key, data in rows.items():
        if key.startswith("sweep/"):
            f[key][start:start + len(data)] = data
        else:
            _append(f[key], data)


def _write_part(path, start, rows, states):
    """The part file of finished consecutive points: their rows and final states, written atomically."""
    stop = start + len(states)
    part = _part_path(path, start, stop)
    part.parent.mkdir(exist_ok=True)
    with _new_file(part) as g:
        g.attrs["start"] = start
        for key, data in rows.items():
            g.create_dataset(key, data=data, dtype=_STR if data.dtype == object else data.dtype)
        g.create_dataset("resume/final_state", data=np.asarray(states, dtype=np.float64).reshape(-1, len(STATE_NAMES)))


def _read_part(part):
    """(first row, {dataset path: rows}) of a part file (the rows that go into the sweep file)."""
    with h5py.File(part, "r") as g:
        rows = {}
        g.visititems(lambda key, obj: rows.__setitem__(
            key, obj.asstr()[()] if h5py.check_string_dtype(obj.dtype) else obj[()])
            if isinstance(obj, h5py.Dataset) and not key.startswith("resume/") else None)
        return int(g.attrs["start"]), rows


def _chunks_covered(row_done, chunk_start, chunk_stop):
    """Which chunks have every row done."""
    return np.array([bool(np.all(row_done[a:b])) for a, b in zip(chunk_start, chunk_stop)], dtype=bool)


def _keys_added(stored_toml, config):
    """``section.key`` names that ``config``, read from ``stored_toml``, writes and the stored text does not set:
    the keys added since the file was written, which took today's defaults when it was read back."""
    stored, now = tomllib.loads(stored_toml), tomllib.loads(config.to_toml())
    return [f"{s}.{k}" for s, keys in now.items() if isinstance(keys, dict) for k in keys if k not in stored.get(s, {})]


def create_sweep(path, *, config_toml, parameter, values, direction, chunk_start, chunk_stop, store_history):
    """Write a new sweep file with every point not computed yet (replaces any file at ``path``)."""
    with _new_file(path) as f:
        _create_layout(f, kind="sweep", config_toml=config_toml, parameter=parameter, values=values,
                       direction=direction, chunk_start=chunk_start, chunk_stop=chunk_stop,
                       store_history=store_history)


def prepare_sweep(path, cfg, *, values, direction, chunk_start, chunk_stop, overwrite=False):
    """Open the sweep file of ``cfg`` for a run: a new file, or the one to resume.

    Returns
    -------
    done : ndarray of bool, shape (chunks,)
        The chunks already on disk (all False for a new file).

    Raises
    ------
    BevelsweepError
        When ``path`` exists, is not a sweep file of the same configuration, and not ``overwrite``.
    """
    path = Path(path)
    if path.exists() and not overwrite:
        hint = "use --overwrite to replace it, or -o for another file"
        old = read_sweep(path, sections=False, what="sweep")
        if old.config is None:
            raise BevelsweepError(f"{path}: its configuration does not load ({old.config_error}); {hint}")
        missing = _keys_added(old.config_toml, old.config)
        if missing:
            raise BevelsweepError(f"{path} was written by an older bevelsweep, without {', '.join(missing)}: its points "
                                  f"follow other model defaults; {hint}")
        difference = config_difference(old.config, cfg)
        if difference:
            raise BevelsweepError(f"{path} holds a sweep of a different configuration ({difference}); {hint}")
        if not (np.array_equal(old.value, values) and np.array_equal(old.chunk_start, chunk_start)
                and np.array_equal(old.chunk_stop, chunk_stop)):
            raise BevelsweepError(f"{path}: its grid or chunks do not follow from its configuration; {hint}")
        return old.chunk_done.copy()
    shutil.rmtree(_parts_dir(path), ignore_errors=True)  # parts of an older sweep at this path
    create_sweep(path, config_toml=cfg.to_toml(), parameter=cfg.sweep.parameter, values=values,
                 direction=direction, chunk_start=chunk_start, chunk_stop=chunk_stop,
                 store_history=cfg.output.store_lyapunov_history)
    return np.zeros(len(chunk_start), dtype=bool)


def config_difference(old, new):
    """The first key whose value differs between two configs, as text ("" when they match).

    ``[output] file`` and ``trajectory_samples_per_period`` are not compared: they do not change
    what a sweep file holds.
    """
    for section in dataclasses.fields(old):
        if section.name == "source":
            continue
        a, b = getattr(old, section.name), getattr(new, section.name)
        for key in dataclasses.fields(a):
            if section.name == "output" and key.name in IGNORED_OUTPUT_KEYS:
                continue
            va, vb = getattr(a, key.name), getattr(b, key.name)
            if va != vb:
                return f"[{section.name}] {key.name} = {va!r} in the file, {vb!r} here"
    return ""


def write_points(path, start, points, omegas):
    """Write consecutive points, rows ``start``.., to their part file; complete the file if all are done.

    Parameters
    ----------
    path : path of a sweep file made by :func:`prepare_sweep`
    start : int, row of the first point
    points : list of PointResult, in row order
    omegas : sequence of float, ω of each point (for the stroboscopic times)

    Returns
    -------
    bool
        True when every point is now on disk (the file is complete).
    """
    path = Path(path)
    with h5py.File(path, "r") as f:
        if f["chunks"].attrs["complete"]:
            return True
        rows = f["sweep/value"].shape[0]
        history = "lyapunov" in f
    if not 0 <= start <= start + len(points) <= rows:
        raise ValueError(f"rows {start}..{start + len(points) - 1} are not rows of {path}")
    done = rows_done(path, rows)
    if not np.all(done[start:start + len(points)]):
        _write_part(path, start, _point_rows(start, points, omegas, history), [r.final_state for r in points])
        done[start:start + len(points)] = True
    complete = bool(np.all(done))
    if complete:
        finish_sweep(path)
    return complete


def write_chunk(path, index, points, omegas):
    """Write the points of chunk ``index`` (see :func:`write_points`); True when the file is complete."""
    with h5py.File(path, "r") as f:
        start, stop = int(f["chunks/start"][index]), int(f["chunks/stop"][index])
    if len(points) != stop - start:
        raise ValueError(f"chunk {index} has {stop - start} points, got {len(points)}")
    return write_points(path, start, points, omegas)


def finish_sweep(path):
    """Rebuild a sweep file whose chunks are all in part files, with its rows in point order.

    The chunks are read one at a time (memory is one chunk), in row order, so the result does not
    depend on the order they finished in; the part files are removed once the file is complete.
    """
    path = Path(path)
    with h5py.File(path, "r") as src:
        if src["chunks"].attrs["complete"]:
            shutil.rmtree(_parts_dir(path), ignore_errors=True)
            return
        sw = src["sweep"]
        layout = dict(kind=src.attrs["kind"], config_toml=src.attrs["config_toml"], parameter=src.attrs["parameter"],
                      values=sw["value"][()], direction=sw["direction"][()] if "direction" in sw else None,
                      chunk_start=src["chunks/start"][()], chunk_stop=src["chunks/stop"][()],
                      store_history="lyapunov" in src, version=src.attrs["bevelsweep_version"])
    if not np.all(rows_done(path, layout["values"].size)):
        raise BevelsweepError(f"{path}: not every point is done")
    tiling = _tiling(_parts(path))
    if [t[0] for t in tiling] != [0] + [t[1] for t in tiling[:-1]] or tiling[-1][1] != layout["values"].size:
        raise BevelsweepError(f"{path}: its part files do not tile the rows; run with --overwrite")
    # the appended datasets get their final length at once, and each /sweep column is written once
    totals = {}
    for _, _, part in tiling:
        with h5py.File(part, "r") as g:
            for key in _APPENDED:
                if key in g:
                    totals[key] = totals.get(key, 0) + g[key].shape[0]
    with _new_file(path) as dst:
        _create_layout(dst, **layout)
        for key, n in totals.items():
            dst[key].resize(n, axis=0)
        offset = dict.fromkeys(totals, 0)
        columns = {}
        for _, _, part in tiling:  # row order: the tiling is contiguous, so each column is its parts end to end
            _, rows = _read_part(part)
            for key, data in rows.items():
                if key in offset:
                    dst[key][offset[key]:offset[key] + len(data)] = data
                    offset[key] += len(data)
                else:
                    columns.setdefault(key, []).append(data)
        for key, pieces in columns.items():
            dst[key][...] = np.concatenate(pieces)
        dst["chunks/done"][...] = True
        dst["chunks"].attrs["complete"] = True
    shutil.rmtree(_parts_dir(path), ignore_errors=True)


def write_orbit(path, cfg, result, *, value, tables):
    """Write the orbit file of one point: the sweep layout with one row, plus ``/trajectory``.

    An existing orbit file is replaced; any other existing file is refused.

    Parameters
    ----------
    path : path
    cfg : Config, the point
    result : PointResult, from ``simulate_point(cfg, trajectory=True)``
    value : float, the value of ``[sweep] parameter`` at the point
    tables : MeshTables, the tables of the point (for the load shares L1, L2)
    """
    path = Path(path)
    if path.exists():
        kind = file_kind(path)
        if kind != "orbit":
            what = f"a {kind} file" if kind else "not a bevelsweep orbit file"
            raise BevelsweepError(f"{path} exists and is {what}; choose another output file")
    with _new_file(path) as f:
        _create_layout(f, kind="orbit", config_toml=cfg.to_toml(), parameter=cfg.sweep.parameter,
                       values=[value], direction=None, chunk_start=[0], chunk_stop=[1],
                       store_history=cfg.output.store_lyapunov_history)
        _put_rows(f, 0, _point_rows(0, [result], [cfg.parameters.omega], cfg.output.store_lyapunov_history))
        f["chunks/done"][0] = True
        f["chunks"].attrs["complete"] = True
        _write_trajectory(f.create_group("trajectory"), result.trajectory, cfg.parameters.omega, tables)


def pair_loads(tables, t, contact, omega):
    """Load shares (L1, L2) of the entering and leaving pair at times ``t``.

    Read from the tables at the mesh phase φ = ωt/2π mod 1, on the back side (1) in back-side
    contact and on the drive side (0) otherwise.
    """
    phi = np.mod(omega * np.asarray(t) / (2.0 * np.pi), 1.0)
    back = np.asarray(contact) < 0
    out = []
    for q in ("L1", "L2"):
        drive_side, back_side = tables.evaluate(0, phi)[q], tables.evaluate(1, phi)[q]
        out.append(np.where(back, back_side, drive_side))
    return out


def _write_trajectory(g, traj, omega, tables):
    g.attrs["description"] = "dense samples of the recorded periods"
    t = np.asarray(traj.get("t", np.zeros(0)), dtype=np.float64)
    state = np.asarray(traj.get("state", np.zeros((0, len(STATE_NAMES)))), dtype=np.float64)
    F_m = np.asarray(traj.get("F_m", np.zeros(0)), dtype=np.float64)
    contact = np.asarray(traj.get("contact", np.zeros(0)), dtype=np.int8)
    L1, L2 = pair_loads(tables, t, contact, omega) if t.size else (np.zeros(0), np.zeros(0))
    ts = _dataset(g, "t", t, units="1 (dimensionless time)", description="sample times, from the start of the run")
    ts.make_scale("t")
    st = _dataset(g, "state", state, units="1", description="full state; columns in attr columns")
    st.attrs["columns"] = list(STATE_NAMES)
    data = [st,
            _dataset(g, "F_m", F_m, units="1", description="total normal mesh force F_m"),
            _dataset(g, "contact", contact, units="1",
                     description="contact state: +1 drive side, -1 back side, 0 no force"),
            _dataset(g, "L1", L1, units="1", description="load share of the entering pair (tables at the phase)"),
            _dataset(g, "L2", L2, units="1", description="load share of the leaving pair"),
            _dataset(g, "F1", L1 * F_m, units="1", description="normal force of the entering pair, L1 F_m"),
            _dataset(g, "F2", L2 * F_m, units="1", description="normal force of the leaving pair, L2 F_m")]
    for d in data:
        d.dims[0].attach_scale(ts)


# --- reading -----------------------------------------------------------------------------------


@dataclass
class Section:
    """Rows of one section, grouped by point (in time order within a point)."""

    state: np.ndarray  # (rows, 14), columns STATE_NAMES
    point: np.ndarray  # (rows,) row of /sweep
    t: np.ndarray      # (rows,) time from the start of the point

    def of(self, i):
        """(state, t) of the rows of point ``i``."""
        mask = self.point == i
        return self.state[mask], self.t[mask]


@dataclass
class SweepFile:
    """What a sweep or orbit file holds; arrays along the sweep axis have one entry per row of /sweep."""

    path: Path
    kind: str
    version: str
    parameter: str
    config_toml: str
    config: object            # Config, or None when the stored text no longer loads (see config_error)
    config_error: str
    value: np.ndarray
    direction: np.ndarray | None
    n: np.ndarray
    p: np.ndarray
    q: np.ndarray
    tle: np.ndarray
    status: np.ndarray
    motion: np.ndarray
    label: np.ndarray         # str objects
    steps: np.ndarray
    rejected: np.ndarray
    events: np.ndarray
    rhs_evaluations: np.ndarray
    wall_time: np.ndarray
    chunk_start: np.ndarray
    chunk_stop: np.ndarray
    chunk_done: np.ndarray
    complete: bool
    row_done: np.ndarray = None                   # bool per row: the point is on disk (see `done`)
    sections: dict = field(default_factory=dict)  # name -> Section (when read with sections=True)
    lyapunov_history: Section | None = None       # state holds the values (1-D); t is empty
    trajectory: dict | None = None                # orbit files: t, state, F_m, contact, L1, L2, F1, F2

    @property
    def points(self):
        return self.value.size

    @property
    def done(self):
        """Bool per row: the point is on disk (a chunk of a running sweep may be part-way)."""
        if self.row_done is not None:
            return self.row_done
        done = np.zeros(self.points, dtype=bool)
        for start, stop, d in zip(self.chunk_start, self.chunk_stop, self.chunk_done):
            done[start:stop] = d
        return done


def file_kind(path):
    """The ``kind`` attribute of a bevelsweep file, None for another HDF5 file."""
    try:
        with h5py.File(path, "r") as f:
            if "bevelsweep_version" not in f.attrs:
                return None
            return str(f.attrs.get("kind", ""))
    except OSError as exc:
        raise BevelsweepError(f"{path} is not a readable HDF5 file ({exc})") from None


def read_sweep(path, *, sections=True, what=None):
    """Read a sweep or orbit file.

    Parameters
    ----------
    path : path
    sections : bool, also read the section rows, the Lyapunov history and the trajectory
    what : "sweep" or "orbit", optional, the kind required (default: either)

    Returns
    -------
    SweepFile

    Raises
    ------
    BevelsweepError
        For a missing file, a file that is not HDF5, or not a bevelsweep sweep/orbit file.
    """
    path = Path(path)
    if not path.exists():
        raise BevelsweepError(f"{path}: no such file")
    wanted = (what,) if what else KINDS
    named = " or ".join(f"{k} file" for k in wanted)
    kind = file_kind(path)
    if kind not in wanted:
        made = f"a bevelsweep {kind} file" if kind else "not a bevelsweep file"
        raise BevelsweepError(f"{path} is {made}, not a {named}")
    with h5py.File(path, "r") as f:
        try:
            return _read(path, f, kind, sections)
        except KeyError as exc:
            raise BevelsweepError(f"{path}: not a complete bevelsweep {kind} file ({exc})") from None


def _read(path, f, kind, sections):
    toml = str(f.attrs["config_toml"])
    try:
        cfg, error = loads_config(toml, source=str(path)), ""
    except ConfigError as exc:
        cfg, error = None, str(exc)
    sw = f["sweep"]
    arrays = {name: (sw[name].asstr()[()] if FIELDS[name][0] is _STR else sw[name][()]) for name in FIELDS}
    complete = bool(f["chunks"].attrs["complete"])
    chunk_done = f["chunks/done"][()]
    row_done = None
    rows = {}  # section and history rows: from the file, then from the parts of an incomplete sweep
    if sections:
        for name in SECTIONS:
            for col in ("state", "point", "t"):
                rows[f"sections/{name}/{col}"] = [f["sections"][name][col][()]]
        if "lyapunov" in f:
            rows["lyapunov/history"] = [f["lyapunov/history"][()]]
            rows["lyapunov/point"] = [f["lyapunov/point"][()]]
    if kind == "sweep" and not complete:
        row_done = rows_done(path, sw["value"].shape[0])
        chunk_done = _chunks_covered(row_done, f["chunks/start"][()], f["chunks/stop"][()])
        for _, _, part_file in _tiling(_parts(path)):
            start, part = _read_part(part_file)
            for key, data in part.items():
                if key.startswith("sweep/"):
                    arrays[key[len("sweep/"):]][start:start + len(data)] = data
                elif key in rows:
                    rows[key].append(data)
    out = SweepFile(
        path=path, kind=kind, version=str(f.attrs["bevelsweep_version"]), parameter=str(f.attrs["parameter"]),
        config_toml=toml, config=cfg, config_error=error, value=sw["value"][()],
        direction=sw["direction"][()] if "direction" in sw else None, **arrays,
        chunk_start=f["chunks/start"][()], chunk_stop=f["chunks/stop"][()], chunk_done=chunk_done,
        complete=complete, row_done=row_done,
    )
    if not sections:
        return out
    joined = {key: np.concatenate(parts) for key, parts in rows.items()}
    for name in SECTIONS:
        out.sections[name] = _sorted(Section(state=joined[f"sections/{name}/state"],
                                             point=joined[f"sections/{name}/point"], t=joined[f"sections/{name}/t"]))
    if "lyapunov" in f:
        out.lyapunov_history = _sorted(Section(state=joined["lyapunov/history"], point=joined["lyapunov/point"],
                                               t=np.zeros(0)))
    if "trajectory" in f:
        out.trajectory = {name: f["trajectory"][name][()] for name in f["trajectory"]}
    return out


def _sorted(section):
    """Rows in point order (a file still being written holds them in the order chunks finished)."""
    order = np.argsort(section.point, kind="stable")
    if np.all(order == np.arange(order.size)):
        return section
    return Section(state=section.state[order], point=section.point[order],
                   t=section.t[order] if section.t.size else section.t)
