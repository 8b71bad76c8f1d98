"""The part files of a sweep being computed, in ``<file>.parts/``: one per finished piece, and one per repair.

``rows_S_E.h5`` holds rows S to E − 1 as a chunk's speculative run computed them; ``repair_S_E.h5`` those of a
chunk recomputed from its predecessor's final state, which replace them: the chunk that starts at S is then
*validated*.  Each holds its rows' final states for resuming, a checksum of its data and the digest of the
configuration that wrote it, so that a tampered or foreign part is refused, not merged.  Readers merge the parts of
a sweep still running or interrupted (:func:`sources`); the complete file is rebuilt from them
(:mod:`bevelsweep.io.sweep`).
"""

from __future__ import annotations

import errno
import hashlib
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from ..config import STATE_NAMES
from ..errors import BevelsweepError
from ..runtime.signals import deferred
from .files import PARTS_SUFFIX, STR, new_file
from .kinds import KINDS as FILE_KINDS

if TYPE_CHECKING:
    from collections.abc import Mapping

KINDS = ("rows", "repair")  # part files: speculative (or final) rows of a chunk, and the repairs that validate chunks
PART_FORMAT = 3  # a part file's attribute "format": its rows packed (:func:`pack`), with a checksum and digest
_PART_NAME = re.compile(r"(rows|repair)_\d+_\d+\.h5(\.\w+\.partial)?")  # a part, or one being written
_PART_DATASETS = ("sweep/status", "sweep/label", "sweep/motion", "sweep/n", "resume/final_state",
                  *(f"sections/{name}/{column}" for name in ("time", "drive", "back") for column in ("state", "point")))


def parts_dir(path: str | Path) -> Path:
    path = Path(path)
    return path.with_name(path.name + PARTS_SUFFIX)


def part_path(path: str | Path, start: int, stop: int, kind: str = "rows") -> Path:
    """The part file of kind ``kind`` holding rows ``start`` to ``stop - 1`` of the sweep file ``path``."""
    return parts_dir(path) / f"{kind}_{start:09d}_{stop:09d}.h5"


def _rows_of(part):
    """(start, stop) from a part file's name."""
    start, stop = (int(x) for x in Path(part).stem.split("_")[1:])
    return start, stop


def remove_parts(path: str | Path, *, strict: bool = True) -> None:
    """Remove the part files of the sweep file ``path`` and their folder; anything else there stays.

    Raises BevelsweepError, removing nothing, when ``<file>.parts`` is not a folder or (``strict``) holds other
    files; without ``strict`` the part files go and the folder stays with the rest.
    """
    folder = parts_dir(path)
    if not folder.exists() and not folder.is_symlink():
        return
    if folder.is_symlink() or not folder.is_dir():
        raise BevelsweepError(f"{folder} is not the folder of the part files of {path}: move it away")
    own = [p for p in folder.iterdir() if _PART_NAME.fullmatch(p.name) and p.is_file() and not p.is_symlink()]
    foreign = sorted({p.name for p in folder.iterdir()} - {p.name for p in own})
    if foreign and strict:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise BevelsweepError(f"{folder} holds files that are not part files ({shown}): bevelsweep removes only its "
                              "own; move them away")
    for part in own:
        part.unlink(missing_ok=True)
    if not foreign:
        folder.rmdir()


def parts(path: str | Path, kind: str = "rows") -> dict[tuple[int, int], Path]:
    """The part files of ``path`` of kind ``kind``: {(start, stop): file}, from their names."""
    found = {}
    if parts_dir(path).is_dir():
        for part in parts_dir(path).glob(f"{kind}_*_*.h5"):
            try:
                found[_rows_of(part)] = part
            except ValueError:
                continue
    return found


def tiling(found: Mapping[tuple[int, int], Path]) -> list[tuple[int, int, Path]]:
    """Non-overlapping part files in row order, [(start, stop, file)], the longest first at a start."""
    out, covered = [], 0
    for (start, stop), part in sorted(found.items(), key=lambda item: (item[0][0], -item[0][1])):
        if start >= covered:
            out.append((start, stop, part))
            covered = stop
    return out


def sources(path: str | Path) -> list[tuple[Path, int, int]]:
    """Where each done row of ``path`` is read from, in row order: [(file, first row, row after)]; a repair
    replaces the speculative rows it covers."""
    repairs = tiling(parts(path, "repair"))
    repaired = np.zeros(max([b for _, b, _ in repairs], default=0), dtype=bool)
    for a, b, _ in repairs:
        repaired[a:b] = True
    out = [(f, a, b) for a, b, f in repairs]
    for a, b, f in tiling(parts(path, "rows")):
        keep = np.ones(b - a, dtype=bool)
        keep[:max(0, repaired.size - a)] = ~repaired[a:b]
        edges = np.flatnonzero(np.diff(np.r_[False, keep, False].astype(np.int8)))  # the runs no repair replaces
        out += [(f, a + int(lo), a + int(hi)) for lo, hi in zip(edges[::2], edges[1::2])]
    return sorted(out, key=lambda s: s[1])


def rows_done(path: str | Path, rows: int, kind: str | None = None) -> np.ndarray:
    """Which of the ``rows`` rows of the sweep file ``path`` are in part files (of ``kind``, default any)."""
    done = np.zeros(rows, dtype=bool)
    for k in (KINDS if kind is None else (kind,)):
        for start, stop in parts(path, k):
            done[start:stop] = True
    return done


def validated(path: str | Path, chunk_start: np.ndarray) -> np.ndarray:
    """Which chunks (by their first rows ``chunk_start``) have a repair file starting at their first row."""
    starts = {start for start, _ in parts(path, "repair")}
    return np.array([int(s) in starts for s in chunk_start], dtype=bool)


def config_digest(path: str | Path) -> str:
    """The digest of the configuration stored in the sweep file ``path``, which its part files carry."""
    with h5py.File(path, "r") as f:
        return hashlib.sha256(str(f.attrs["config_toml"]).encode()).hexdigest()


def _checksum(g):
    """sha256 of every dataset of an open part file: its path, dtype, shape, attributes and values."""
    h = hashlib.sha256()

    def visit(name, d):
        if isinstance(d, h5py.Dataset):
            h.update(f"{name} {d.dtype.str} {d.shape} {sorted((k, repr(v)) for k, v in d.attrs.items())}".encode())
            text = h5py.check_string_dtype(d.dtype)
            values = np.asarray(d.asstr()[()] if text else d[()], dtype=object if text else None)
            h.update("\0".join(values.ravel()).encode() if text else np.ascontiguousarray(values).tobytes())

    g.visititems(visit)
    return h.hexdigest()


def write_part(path: str | Path, start: int, rows: Mapping[str, np.ndarray], states: np.ndarray,
               kind: str = "rows", *, digest: str = "") -> None:
    """Write atomically the part file of finished consecutive points: their rows (the datasets of
    :func:`bevelsweep.io.layout.point_rows`, packed by :func:`pack`), final states, checksum and ``digest``
    (:func:`config_digest`)."""
    part = part_path(path, start, start + len(states), kind)
    part.parent.mkdir(exist_ok=True)
    packed = pack(rows)
    with deferred(), new_file(part) as g:  # Ctrl-C waits for the piece to be on disk: nothing finished is lost
        g.attrs.update(start=start, format=PART_FORMAT, config_digest=digest)
        for key, (data, attrs) in packed.items():
            d = g.create_dataset(key, data=data, dtype=STR if data.dtype == object else data.dtype)
            d.attrs.update(attrs)
        g.create_dataset("resume/final_state", data=np.asarray(states, dtype=np.float64).reshape(-1, len(STATE_NAMES)))
        g.attrs["checksum"] = _checksum(g)


def pack(rows: Mapping[str, np.ndarray]) -> dict[str, tuple[np.ndarray, dict]]:
    """The datasets of a part file, {path: (data, attrs)}: few, as a dataset costs more to make and open than to
    fill.  The ``sweep/<field>`` columns of one dtype go side by side in ``sweep/<dtype>`` (attributes ``columns``
    and ``widths``, 0 for one value per point); the sections' state and t in ``sections/rows`` (attributes
    ``sections`` and ``counts``) with their points in ``sections/point``; the rest as it is.  :func:`unpack`
    inverts it."""
    out, groups, sections = {}, {}, []
    for key, data in rows.items():
        data = np.asarray(data)
        if key.startswith("sweep/"):
            groups.setdefault("str" if data.dtype == object else data.dtype.name, []).append((key[6:], data))
        elif key.startswith("sections/") and key.endswith("/state"):
            sections.append(key.split("/")[1])
        elif not key.startswith("sections/"):
            out[key] = (data, {})
    for dtype, fields in groups.items():
        n = fields[0][1].shape[0]
        out[f"sweep/{dtype}"] = (
            np.concatenate([d.reshape(n, -1) for _, d in fields], axis=1),
            {"columns": [name for name, _ in fields], "widths": [d.shape[1] if d.ndim > 1 else 0 for _, d in fields]})
    if sections:
        state = [np.column_stack([rows[f"sections/{name}/state"], rows[f"sections/{name}/t"]]) for name in sections]
        out["sections/rows"] = (np.concatenate(state).reshape(-1, len(STATE_NAMES) + 1),
                                {"sections": sections, "counts": [len(x) for x in state]})
        out["sections/point"] = (np.concatenate([rows[f"sections/{s}/point"] for s in sections]).astype(np.int64), {})
    return out


def unpack(g: h5py.Group) -> dict[str, np.ndarray]:
    """{key: rows} of an open part file (the keys of ``point_rows`` and ``resume/*``); KeyError or ValueError for
    packed datasets that are missing or do not fit together."""
    def value(d):
        if not isinstance(d, h5py.Dataset):
            raise ValueError(f"{d.name} is not a dataset")
        return d.asstr()[()] if h5py.check_string_dtype(d.dtype) else d[()]

    rows = {}
    if g.attrs.get("format") != PART_FORMAT:  # no rows that this version writes (load_part: what is missing)
        return rows
    for name, d in g.items():
        if not isinstance(d, h5py.Group):
            raise ValueError(f"it holds the dataset {name} at its root")
        if name == "sweep":
            for packed in d.values():
                columns, names, widths = value(packed), packed.attrs["columns"], packed.attrs["widths"]
                edges = np.cumsum([0] + [max(int(w), 1) for w in widths])
                if columns.ndim != 2 or columns.shape[1] != edges[-1]:
                    raise ValueError(f"{packed.name} has {columns.shape[-1]} columns, its fields {edges[-1]}")
                for field, w, a, b in zip(names, widths, edges[:-1], edges[1:]):
                    rows[f"sweep/{field}"] = columns[:, a:b] if w else columns[:, a]
        elif name == "sections":
            state, point, counts = d["rows"][()], d["point"][()], [int(c) for c in d["rows"].attrs["counts"]]
            if sum(counts) != state.shape[0] or point.shape[0] != state.shape[0]:
                raise ValueError("its section rows do not add up")
            for section, a, b in zip(d["rows"].attrs["sections"], np.cumsum([0] + counts)[:-1], np.cumsum(counts)):
                rows[f"sections/{section}/state"] = state[a:b, :len(STATE_NAMES)]
                rows[f"sections/{section}/t"] = state[a:b, len(STATE_NAMES)]
                rows[f"sections/{section}/point"] = point[a:b]
        else:
            rows.update({f"{name}/{key}": value(obj) for key, obj in d.items()})
    return rows


def damaged(part: Path, detail: str) -> BevelsweepError:
    """The error for a part file that cannot be read: it names the file, its rows, and the command to run again
    (the one that writes its sweep file, "the same command" when that file cannot tell)."""
    folder, command, rows = Path(part).parent, "the same command", ""
    try:
        with h5py.File(folder.with_name(folder.name[:-len(PARTS_SUFFIX)]), "r") as f:
            command = f"the same bevelsweep {FILE_KINDS[str(f.attrs['kind'])].command.split()[0]} command"
    except (OSError, KeyError):
        pass
    try:
        start, stop = _rows_of(part)
        rows = f" (rows {start} to {stop - 1})"
    except ValueError:
        pass
    return BevelsweepError(f"{part} is damaged ({detail}): delete it, then run {command} again to "
                           f"recompute its points{rows}; the other points are kept")


class PartGone(BevelsweepError):
    """A part file vanished as it was to be read: the run writing the sweep finished and removed it."""


def load_part(part: Path, digest: str | None = None) -> tuple[int, dict[str, np.ndarray]]:
    """(first row, {key: rows}) of a part file, every key of :func:`unpack`, its rows checked against its name and
    its checksum, and against ``digest`` (:func:`config_digest`) when given.

    Raises :class:`PartGone` for a file no longer there (its sweep completed meanwhile), the error of
    :func:`damaged` for a file that is not HDF5, lacks a dataset, holds rows other than its name says or data
    other than it was written with, or was written for another configuration.
    """
    try:
        with h5py.File(part, "r") as g:
            start, stop = _rows_of(part)
            if "start" not in g.attrs:
                raise ValueError("the attribute start missing")
            rows = unpack(g)
            first = int(g.attrs["start"])
            if rows and g.attrs.get("checksum") != _checksum(g):
                raise ValueError("its data do not match its checksum")
            if rows and digest is not None and g.attrs.get("config_digest") != digest:
                raise ValueError("it was written for another configuration than its sweep file")
    except OSError as exc:
        if exc.errno == errno.ENOENT or not Path(part).exists():
            raise PartGone(f"{part}: no such part file") from None
        raise damaged(part, os.strerror(exc.errno).lower() if exc.errno else "not a readable HDF5 file") from None
    except KeyError:
        raise damaged(part, "a dataset missing") from None
    except ValueError as exc:
        raise damaged(part, str(exc)) from None
    missing = [key for key in _PART_DATASETS if key not in rows]
    if missing:
        raise damaged(part, f"{', '.join(missing)} missing")
    n = rows["sweep/status"].shape[0]
    if first != start or n != stop - start:
        raise damaged(part, f"it holds {n} rows from row {first}, its name says {stop - start} from row {start}")
    return start, rows


def read_part(part: Path, lo: int | None = None, hi: int | None = None,
              digest: str | None = None) -> tuple[int, dict[str, np.ndarray]]:
    """(first row, {dataset path: rows}) of a part file (:func:`load_part`), the rows that go into the sweep file;
    with ``lo``/``hi`` only points ``lo`` <= row < ``hi``, with their section and history rows."""
    start, rows = load_part(part, digest)
    rows = {key: data for key, data in rows.items() if not key.startswith("resume/")}
    n = len(rows["sweep/status"])
    if lo is None or (max(lo, start), min(hi, start + n)) == (start, start + n):
        return start, rows
    lo, hi = max(lo, start), min(hi, start + n)
    out = {}
    for key, data in rows.items():
        if key.startswith("sweep/"):
            out[key] = data[lo - start:hi - start]
        else:
            point = rows[f"{key.rsplit('/', 1)[0]}/point"]
            out[key] = data[(point >= lo) & (point < hi)]
    return lo, out


@dataclass
class RowRecords:
    """What resuming needs of the rows in part files of one kind (status -1: not there; strobe: row -> Γn points)."""

    status: np.ndarray
    final_state: np.ndarray
    label: np.ndarray
    motion: np.ndarray
    n: np.ndarray
    strobe: dict


def row_records(path: str | Path, rows: int, kind: str, *, strobe: bool = True) -> RowRecords:
    """The :class:`RowRecords` of the part files of ``kind``, each checked against the configuration of ``path``;
    the Γn points only with ``strobe``."""
    digest = config_digest(path)
    out = RowRecords(status=np.full(rows, -1, dtype=np.int64), final_state=np.full((rows, len(STATE_NAMES)), np.nan),
                     label=np.full(rows, "", dtype=object), motion=np.full(rows, -1, dtype=np.int64),
                     n=np.zeros(rows, dtype=np.int64), strobe={})
    for start, stop, part in tiling(parts(path, kind)):
        _, g = load_part(part, digest)
        for field, key in (("status", "sweep/status"), ("final_state", "resume/final_state"),
                           ("label", "sweep/label"), ("motion", "sweep/motion"), ("n", "sweep/n")):
            getattr(out, field)[start:stop] = g[key]
        if strobe:
            point, state = g["sections/time/point"], g["sections/time/state"]
            out.strobe.update((row, state[point == row]) for row in range(start, stop))
    return out


def chunks_final(path: str | Path, row_done: np.ndarray, chunk_start: np.ndarray, chunk_stop: np.ndarray,
                 chunk_chain: np.ndarray, validate: bool) -> np.ndarray:
    """Which chunks are final: every row in a part file and, when ``validate``, a repair for each chunk that
    does not open its chain (its first row ``chunk_start`` is not ``chunk_chain``)."""
    done = np.array([bool(np.all(row_done[a:b])) for a, b in zip(chunk_start, chunk_stop)], dtype=bool)
    if validate:
        need = np.asarray(chunk_start) != np.asarray(chunk_chain)
        done[need] &= validated(path, chunk_start)[need]
    return done


def chunk_chains(f: h5py.File) -> np.ndarray:
    """The first row of the chain of each chunk of an open file (a file without ``/chunks/chain``: one chain)."""
    ch = f["chunks"]
    return ch["chain"][()] if "chain" in ch else np.zeros(ch["start"].shape[0], dtype=np.int64)
