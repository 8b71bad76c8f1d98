"""Parameter sweeps: continuation along a chunk, and the run that puts plan, schedule, workers and file together.

:func:`run_sweep` is the one place where the plan (:mod:`.plan`), the schedule (:mod:`.schedule`),
the workers (:mod:`.workers`), the result file (:mod:`bevelsweep.io`) and the progress bar meet;
:func:`run_chunk` is the piece of work a task does (a pure function of the config and its values).

Description
-----------
Inside a chunk, with ``continuation = true``, point i+1 starts from the final state of point i
(at t = 0: the excitation is 2π/ω-periodic and a point ends on a period boundary) and integrates
``[integration] transient_periods`` before recording.  The first point of a chunk, and a point
after a failed one, start from ``[initial]`` (at their own parameter values) with
``[sweep] chunk_transient_periods``.  With ``continuation = false`` every point starts from
``[initial]`` with ``transient_periods``.

Each finished piece of a chunk is written to disk at once, so memory holds one piece per worker
whatever the number of points, and a stopped run loses only the pieces in flight: the same call
again continues every chunk from the state stored with its last finished piece and ends with the
same file as an uninterrupted run.
"""

import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.classify import MOTION_NAMES, Motion
from ..analysis.point import model_tables, simulate_point
from ..errors import Status, WorkerLost
from .plan import plan_sweep, swept_omegas
from .schedule import Cursor, Schedule, point_weights
from .workers import workers


# --- one chunk ---------------------------------------------------------------------------------

TABLE_PARAMETERS = ("mu_d", "mu_k")  # swept parameters that change the mesh tables


def run_chunk(cfg, values, state=None, *, first=True, tables=None):
    """Simulate consecutive points of the sweep of ``cfg`` with continuation.

    Parameters
    ----------
    cfg : Config
    values : ndarray, the values of ``[sweep] parameter`` in run order
    state : ndarray (14,), optional
        The state to continue from (the final state of the point before ``values[0]``); None
        starts from ``[initial]``.
    first : bool
        ``values[0]`` is the first point of its chunk (or follows a failed point): it starts from
        ``[initial]`` with ``[sweep] chunk_transient_periods`` when continuation is on.
    tables : KernelTables, optional
        The kernel's tables of every point (when the swept parameter does not change them); default:
        ``model_tables`` of each point.

    Returns
    -------
    list of PointResult, one per value

    Notes
    -----
    The mesh tables are built once per process (``model_tables`` caches them); they depend on the
    swept value only for mu_d and mu_k, and are then rebuilt at every point.  Running a chunk in
    pieces, each continuing from the final state of the one before, gives the same results as
    running it whole.
    """
    it, sw = cfg.integration, cfg.sweep
    fresh = sw.chunk_transient_periods if sw.continuation else it.transient_periods
    results = []
    if first or not sw.continuation:
        state = None
    for value in values:
        point = cfg.replace_parameter(sw.parameter, float(value))
        transient = it.transient_periods if state is not None else fresh
        r = simulate_point(point, state, tables=tables if tables is not None else model_tables(point),
                           transient=transient, t0_period=0)
        results.append(r)
        state = r.final_state if (sw.continuation and r.status == Status.OK) else None
    return results


def _task(cfg, values, state, first, tables):
    """What a worker returns for consecutive points of a chunk: their results, and ω per point."""
    return run_chunk(cfg, values, state, first=first, tables=tables), swept_omegas(cfg, values)


# --- the sweep ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class SweepReport:
    """What a run did, and what the file now holds."""

    path: Path
    points: int                 # rows of the sweep
    done: int                   # rows on disk
    chunks: int
    chunks_run: int             # chunks computed by this run
    chunks_skipped: int         # chunks already on disk when the run started
    motion: dict                # motion name -> count, over the rows on disk
    status: dict                # status name -> count of failed points (status != ok)

    @property
    def failures(self):
        return sum(self.status.values())

    def summary(self):
        """One line: counts per motion class and failures."""
        classes = ", ".join(f"{n} {name}" for name, n in self.motion.items() if n) or "no points"
        failed = (f"{self.failures} failed (" + ", ".join(f"{n} {s}" for s, n in self.status.items()) + ")"
                  if self.failures else "no failures")
        resumed = f", {self.chunks_skipped} of {self.chunks} chunks were already done" if self.chunks_skipped else ""
        return f"{self.path}: {self.done}/{self.points} points: {classes}; {failed}{resumed}"


def _report(path, plan, ran, skipped):
    from ..io.read import read_sweep

    f = read_sweep(path, sections=False, what="sweep")
    on_disk = f.done
    motion = Counter(int(m) for m in f.motion[on_disk])
    status = Counter(int(s) for s in f.status[on_disk] if s != Status.OK)
    return SweepReport(
        path=Path(path), points=plan.rows, done=int(on_disk.sum()), chunks=len(plan.chunks), chunks_run=ran,
        chunks_skipped=skipped, motion={MOTION_NAMES[m]: motion.get(int(m), 0) for m in Motion},
        status={Status(s).name.lower(): n for s, n in sorted(status.items())},
    )


def run_sweep(cfg, *, path, jobs=-1, backend="loky", scheduler=None, progress=True, overwrite=False,
              on_chunk=None, note=None):
    """Run the sweep of ``cfg`` into the HDF5 file ``path``, resuming it if it exists.

    Parameters
    ----------
    cfg : Config
    path : path of the result file (layout in docs/hdf5.md)
    jobs : int, joblib ``n_jobs`` (-1: every core, or every dask worker); does not change the file
    backend : "loky" or "dask"
    scheduler : str, optional, the dask scheduler address (``backend="dask"``)
    progress : bool, a tqdm bar on stderr (points done, rate, ETA)
    overwrite : bool, replace an existing file instead of resuming it
    on_chunk : callable, optional, called as ``on_chunk(index)`` after each chunk is on disk
    note : callable, optional, receives a one-line remark on the run (more workers than chunks)

    Returns
    -------
    SweepReport
        Its :meth:`~SweepReport.summary` is the line to show at the end.

    Raises
    ------
    BevelsweepError
        When ``path`` holds another configuration (unless ``overwrite``), or for a bad backend.
    """
    from tqdm import tqdm

    from ..io.parts import final_state, rows_done
    from ..io.resume import prepare_sweep
    from ..io.sweep import finish_sweep, write_points

    path = Path(path)
    plan = plan_sweep(cfg.sweep)

    # --- set-up: the workers, and a new file or the one to resume ---
    with workers(backend, jobs, scheduler) as pool:
        done = prepare_sweep(path, cfg, values=plan.values, direction=plan.direction if plan.both else None,
                             chunk_start=plan.chunk_start, chunk_stop=plan.chunk_stop, overwrite=overwrite)
        todo = [c for c in plan.chunks if not done[c.index]]
        skipped = len(plan.chunks) - len(todo)
        if not todo:
            finish_sweep(path)  # a run stopped between its last chunk and the final sort
            return _report(path, plan, 0, skipped)
        row_done = rows_done(path, plan.rows)

        # where each chunk stands: its first row not on disk, and the state that row continues from
        cursors = []
        for c in todo:
            row = c.start + int(np.argmin(np.append(row_done[c.start:c.stop], False)))
            if row == c.stop:
                continue  # every row on disk already
            state = None if row == c.start else final_state(path, row - 1)
            ok = state is not None and state[0] == Status.OK  # after a failed point: afresh, as run_chunk does
            cursors.append(Cursor(chunk=c, row=row, first=not ok, state=state[1] if ok else None))
        schedule = Schedule(cursors, point_weights(cfg, plan), pool.slots)
        if note is not None and not skipped and pool.slots > len(cursors) and len(plan.chunks) < plan.rows:
            n = len(cursors)
            note(f"{n} chunk{'s' * (n != 1)} keep{'s' * (n == 1)} at most {n} of {pool.slots} workers busy (a chunk "
                 f"runs point after point); a larger [sweep] chunks would use them all")

        # --- the pieces: a chunk's pieces run in order, each continuing from the one before; a piece
        # starts as soon as a worker is free, and goes to disk as soon as it is done ---
        bar = tqdm(total=plan.rows, initial=int(row_done.sum()), unit="pt", desc=path.name, file=sys.stderr,
                   disable=not progress, dynamic_ncols=True, smoothing=0.1)
        # the tables travel with the tasks (built once here, not once per worker) unless the sweep changes them
        tables = None if cfg.sweep.parameter in TABLE_PARAMETERS else model_tables(cfg)
        running = {}  # future -> (cursor, start row, stop row)

        def start_pieces():
            while len(running) < pool.slots and (piece := schedule.next()) is not None:
                cursor, start, stop = piece
                future = pool.submit(_task, cfg, plan.values[start:stop], cursor.state, cursor.first, tables)
                running[future] = piece

        with bar:
            while schedule:
                start_pieces()
                finished, lost = [], None
                for future in pool.wait(list(running)):
                    piece = running.pop(future)
                    try:
                        finished.append((piece, pool.result(future)))
                    except WorkerLost as exc:
                        lost = exc  # the pieces that did finish are written first
                ended = [schedule.finished(cursor, stop, results)
                         for (cursor, _, stop), (results, _) in finished]
                if pool.overlaps and lost is None:
                    start_pieces()  # the workers go on while this process writes
                for ((cursor, start, _), (results, omegas)), end in zip(finished, ended):
                    write_points(path, start, results, omegas)
                    bar.update(len(results))
                    if end and on_chunk is not None:
                        on_chunk(cursor.chunk.index)
                if lost is not None:
                    raise lost
    return _report(path, plan, len(todo), skipped)


__all__ = ["SweepReport", "run_chunk", "run_sweep"]
