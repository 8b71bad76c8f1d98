"""Parameter sweeps, planes and basin maps: the run that puts plan, continuation, schedule, workers and file together.

:func:`run_plan` is the one place where the plan (:mod:`.plan`), the chains of points and their repairs
(:mod:`.continuation`), the schedule (:mod:`.schedule`), the workers (:mod:`.workers`), the result file
(:mod:`bevelsweep.io`) and the progress bar meet; :func:`run_sweep` runs the sweep or plane of a config,
:func:`bevelsweep.sweeps.basins.run_basins` its basin map.

Description
-----------
Every chunk runs as consecutive pieces, each continuing from the one before.  With continuation on
and several chunks in a chain, chunk k that does not open its chain runs speculatively from
``[initial]``; when chunk k − 1 is final (validated) and chunk k's speculative run complete, a repair
task re-runs chunk k from chunk k − 1's final state until it rejoins the speculative run
(:func:`bevelsweep.sweeps.continuation.repair`), which validates chunk k.  Repairs go first: they are
on the critical path; the chunks after it that are ready to be repaired go in the same task, each
repaired from the final rows of the one before (:func:`~bevelsweep.sweeps.continuation.repair_chain`),
with the same results as one task per chunk.  A plane's outer rows are chains of their own (their points carry the outer
parameter's value, :func:`~bevelsweep.sweeps.plan.chunk_config`); a basin map's starts are independent
points, each from its own state.

Each finished piece and each repair is written to disk at once (a part file), so memory holds one
piece per worker whatever the number of points, and a stopped run loses only the tasks in flight:
the same call again continues every chunk from its stored final states, repairs what is left to
repair, and ends with the same file as an uninterrupted run.
"""

import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.classify import MOTION_NAMES, START_INITIAL, START_PREDECESSOR, START_RESTART, Motion
from ..analysis.inputs import active_columns, model_tables, pack_params
from ..errors import Status, WorkerLost
from ..gear.physical import resolve
from ..interrupts import checkpoint, received, uninterrupted
from .continuation import TABLE_PARAMETERS, repair_chain, run_points, run_starts, signature, signature_of
from .plan import chunk_config, plan_of, plan_size, swept_omegas
from .schedule import PIECE_POINTS, Cursor, Schedule, point_weights
from .workers import workers


def run_chunk(cfg, values, state=None, *, code=START_INITIAL, tables=None):
    """Consecutive points of the sweep of ``cfg`` (see :func:`bevelsweep.sweeps.continuation.run_points`)."""
    return run_points(cfg, values, state, code, tables=tables)


def _task(cfg, values, state, code, tables):
    """What a worker returns for consecutive points of a chunk: their results, and ω per point."""
    return run_points(cfg, values, state, code, tables=tables), swept_omegas(cfg, values)


def _starts_task(cfg, starts, tables):
    """What a worker returns for consecutive starts of a basin map: their results, and ω per point."""
    return run_starts(cfg, starts, tables=tables), np.full(len(starts), cfg.parameters.omega)


def _repair_task(cfgs, values, state, code, signatures, speculative, tables):
    """What a worker returns for the repair of consecutive chunks of a chain (:func:`repair_chain`): per chunk
    repaired, its re-run points (up to the one that rejoins) and ω per point."""
    chain = repair_chain(cfgs, values, state, code, signatures, speculative, tables=tables, points=PIECE_POINTS)
    return [(results, swept_omegas(cfg, vals[:len(results)])) for cfg, vals, results in zip(cfgs, values, chain)]


def _last_good(status, states, stop, floor=0):
    """(state, code) after rows floor .. stop − 1 of a chain: the last successful row's final state."""
    for row in range(stop - 1, floor - 1, -1):
        if status[row] == Status.OK:
            code = START_PREDECESSOR if row == stop - 1 else START_RESTART
            return states[row], code
    return None, START_INITIAL


class _Rows:
    """What the run knows of every row: speculative and final status and final state, speculative signatures."""

    def __init__(self, rows):
        self.spec_status = np.full(rows, -1, dtype=np.int64)
        self.spec_state = np.full((rows, 14), np.nan)
        self.final_status = np.full(rows, -1, dtype=np.int64)
        self.final_state = np.full((rows, 14), np.nan)
        self.signatures = {}

    def speculative(self, start, results, cfg, chunk_validated):
        for row, r in enumerate(results, start):
            self.spec_status[row], self.spec_state[row] = r.status, r.final_state
            if chunk_validated:
                self.final_status[row], self.final_state[row] = r.status, r.final_state
            else:
                self.signatures[row] = signature(r, cfg)

    def repaired(self, chunk, results):
        for row, r in enumerate(results, chunk.start):
            self.final_status[row], self.final_state[row] = r.status, r.final_state
        rest = slice(chunk.start + len(results), chunk.stop)
        self.final_status[rest], self.final_state[rest] = self.spec_status[rest], self.spec_state[rest]

    @classmethod
    def from_disk(cls, path, plan, cfg, valid):
        from ..io.parts import row_records

        out = cls(plan.rows)
        strobe = not all(valid)  # the Γn of speculative rows, for the signatures of the chunks still to repair
        spec = row_records(path, plan.rows, "rows", strobe=strobe)
        rep = row_records(path, plan.rows, "repair", strobe=False)
        out.spec_status[:], out.spec_state[:] = spec.status, spec.final_state
        cols = active_columns(cfg)
        for c in plan.chunks:
            rows = slice(c.start, c.stop)
            if valid[c.index]:
                repaired = rep.status[rows] >= 0
                out.final_status[rows] = np.where(repaired, rep.status[rows], spec.status[rows])
                out.final_state[rows] = np.where(repaired[:, None], rep.final_state[rows], spec.final_state[rows])
            else:
                for row in range(c.start, c.stop):
                    if spec.status[row] >= 0:
                        out.signatures[row] = signature_of(spec.status[row], spec.motion[row], spec.label[row],
                                                           spec.n[row], spec.strobe[row], cols)
        return out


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

    def as_dict(self):
        """The report as plain data (``run --json``)."""
        return {"file": str(self.path), "points": self.points, "done": self.done, "complete": self.done == self.points,
                "chunks": self.chunks, "chunks_run": self.chunks_run, "chunks_skipped": self.chunks_skipped,
                "motion": dict(self.motion), "failed": dict(self.status)}


def _report(path, plan, ran, skipped):
    from ..io.read import row_codes

    on_disk, motion, status = row_codes(path, what=plan.kind)
    motion = Counter(int(m) for m in motion[on_disk])
    status = Counter(int(s) for s in status[on_disk] if s != Status.OK)
    known = {int(s): s.name.lower() for s in Status}
    motions = {MOTION_NAMES[m]: motion.get(int(m), 0) for m in Motion}
    motions["invalid"] = sum(n for m, n in motion.items() if m not in set(map(int, Motion)))  # a damaged file
    statuses = Counter()
    for s, n in sorted(status.items()):
        statuses[known.get(s, "invalid")] += n
    return SweepReport(
        path=Path(path), points=plan.rows, done=int(on_disk.sum()), chunks=len(plan.chunks), chunks_run=ran,
        chunks_skipped=skipped, motion=motions, status=dict(statuses),
    )


def run_sweep(cfg, *, path, **kw):
    """Run the sweep of ``cfg`` (a plane when ``[plane] parameter`` is set) into the HDF5 file ``path``.

    The keywords are those of :func:`run_plan`; an existing file of the same configuration is resumed.
    """
    return run_plan(cfg, plan_of(cfg), path=path, **kw)


def _tables(cfg, plan):
    """The tables every point shares (built once here, they travel with the tasks), or None when the points
    change them (a swept friction coefficient: each point builds its own, cached by content)."""
    swept = () if plan.basins is not None else (cfg.sweep.parameter,) + (
        (plan.plane.outer_parameter,) if plan.plane is not None else ())
    return None if any(name in TABLE_PARAMETERS for name in swept) else model_tables(cfg)


def run_plan(cfg, plan, *, path, jobs=-1, backend="loky", scheduler=None, progress=True, overwrite=False,
             on_chunk=None, note=None):
    """Run ``plan`` (:mod:`bevelsweep.sweeps.plan`) for ``cfg`` into the HDF5 file ``path``, resuming it if it exists.

    Parameters
    ----------
    cfg : Config
    plan : SweepPlan, a sweep or plane (:func:`~bevelsweep.sweeps.plan.plan_of`) or a basin map
        (:func:`~bevelsweep.sweeps.plan.plan_basins`)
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
        When ``path`` holds another configuration (unless ``overwrite``), is not a bevelsweep file (even with
        ``overwrite``), is the configuration file, or for a bad backend; all before anything is written.
    FileInUse
        When another run writes ``path`` (:func:`bevelsweep.io.output.claim`: one writer per file).
    """
    from ..io.output import RESUME, claim, config_file
    from ..io.sweep import discard_unstarted

    path = Path(path)
    cfg = resolve(cfg)
    _check_values(cfg, plan)
    what = {"basins": "a basin map", "plane": "a plane"}.get(plan.kind, "a sweep")
    room = (*plan_size(cfg, plan.rows, PIECE_POINTS), f"{what} of {plan.rows} rows")  # checked before allocating
    with claim(path, overwrite=overwrite, resumes=(plan.kind,), protect=(config_file(cfg),), note=note,
               room=room) as found:
        try:
            return _run_sweep(cfg, plan, path, jobs=jobs, backend=backend, scheduler=scheduler, progress=progress,
                              overwrite=overwrite, on_chunk=on_chunk, note=note)
        except BaseException:
            if found != RESUME:  # a run that stopped before its first point leaves no file behind
                discard_unstarted(path)
            raise


def _check_values(cfg, plan):
    """Bad input (a [parameters] key the physical inputs set, a bad table, a physical value that does not map)
    stops here, before the file is touched, not in a worker."""
    if not plan.rows:
        return
    if plan.basins is not None:
        pack_params(cfg)
        return
    first = chunk_config(cfg, plan, plan.chunks[0]) if plan.chunks else cfg
    pack_params(first.replace_parameter(plan.parameter, float(plan.values[0])))
    if plan.parameter.startswith("physical."):  # every value must map (a zero backlash as the length unit)
        for value in np.unique(plan.values):
            resolve(cfg.replace_parameter(plan.parameter, float(value)))


def _run_sweep(cfg, plan, path, *, jobs, backend, scheduler, progress, overwrite, on_chunk, note):
    """The body of :func:`run_plan`, run while it holds the output file."""
    from tqdm import tqdm

    from ..io.parts import rows_done, validated
    from ..io.resume import prepare_sweep
    from ..io.sweep import Rebuild, finish_sweep, write_points

    chunks = plan.chunks

    # --- set-up: the workers, and a new file or the one to resume ---
    with workers(backend, jobs, scheduler, tasks=len(chunks), note=note) as pool:  # a chunk is one task at a time
        done = prepare_sweep(path, cfg, plan, overwrite=overwrite)
        skipped = int(done.sum())
        if done.all():
            finish_sweep(path)  # a run stopped between its last chunk and the final sort
            return _report(path, plan, 0, skipped)
        spec_done = rows_done(path, plan.rows, "rows")
        valid = validated(path, plan.chunk_start) if plan.validate else np.ones(len(chunks), dtype=bool)
        valid[[c.index for c in chunks if c.opens_chain]] = True  # no predecessor to agree with
        rows = _Rows.from_disk(path, plan, cfg, valid)

        # where each chunk's speculative run stands: its first row not on disk, and the state that row continues from
        cursors = []
        for c in chunks:
            row = c.start + int(np.argmin(np.append(spec_done[c.start:c.stop], False)))
            if row < c.stop:
                state, code = _last_good(rows.spec_status, rows.spec_state, row, c.start)
                cursors.append(Cursor(chunk=c, row=row, first=state is None, state=state, code=code))
        spec_complete = {c.index for c in chunks if np.all(spec_done[c.start:c.stop])}
        schedule = Schedule(cursors, point_weights(cfg, plan), pool.slots)
        if note is not None and not skipped and pool.asked > len(cursors) and len(chunks) < plan.rows:
            n = len(cursors)
            note(f"{n} chunk{'s' * (n != 1)} keep{'s' * (n == 1)} at most {n} of the {pool.asked} workers asked for "
                 f"busy (a chunk runs point after point): {pool.slots} started; a larger [sweep] chunks would use "
                 "them all")

        bar = tqdm(total=plan.rows, initial=int(spec_done.sum()), unit="pt", desc=path.name, file=sys.stderr,
                   disable=not progress, dynamic_ncols=True, smoothing=0.1)
        tables = _tables(cfg, plan)
        running = {}  # future -> ("piece", cursor, start, stop) or ("repair", [chunk, ...], (state, code) used)
        repairing = set()
        held = {}  # first chunk of a repair that landed -> ((state, code) it started from, [(chunk, results), ...])

        def chunk_final(c):
            return valid[c.index] and c.index in spec_complete

        reported = {c.index for c in chunks if chunk_final(c)}

        def repairable(c):
            return not valid[c.index] and c.index not in repairing and c.index in spec_complete

        def start_of(c):
            """(state, code) chunk c starts from: after the final rows before it, or, where a chunk before it is
            not validated yet, after that chunk's speculative rows (a guess, checked when the repair lands)."""
            status, states = rows.final_status, rows.final_state
            k = c.index - 1
            if not valid[k]:
                status, states = status.copy(), states.copy()
                while k >= 0 and chunks[k].chain == c.chain and not valid[k]:
                    b = chunks[k]
                    status[b.start:b.stop], states[b.start:b.stop] = rows.spec_status[b.start:b.stop], \
                        rows.spec_state[b.start:b.stop]
                    k -= 1
            return _last_good(status, states, c.start, c.chain)

        def accept_repairs():
            """The held repairs whose chunk's predecessor is final now: kept if they started from its final
            state (bit for bit), else dropped, to be run again from it.  Returns what is to be written."""
            out, again = [], True
            while again:
                again = False
                for first in sorted(held):
                    c = chunks[first]
                    if not chunk_final(chunks[first - 1]):
                        continue
                    (state, code), repaired = held.pop(first)
                    true_state, true_code = _last_good(rows.final_status, rows.final_state, c.start, c.chain)
                    repairing.difference_update(b.index for b, _ in repaired)
                    if code != true_code or (state is None) != (true_state is None) or (
                            state is not None and not np.array_equal(state, true_state)):
                        continue  # a guess that the predecessor's repair proved wrong: repaired again
                    for b, (results, omegas) in repaired:
                        rows.repaired(b, results)
                        valid[b.index] = True
                        out.append((("repair", b), results, omegas))
                    again = True
            return out

        def start_tasks():
            """Start pieces and repairs while workers are free; returns how many started."""
            started = len(running)
            # repairs first: each is on the chain's critical path; the chunks after one that are ready to be
            # repaired go in the same task, each from the one before (one round trip instead of one per chunk).
            # A repair need not wait for the chunk before it to be validated: it starts from that chunk's
            # speculative rows, and is kept only if the validated rows end in the same state
            for c in chunks:
                if len(running) >= pool.slots:
                    return len(running) - started
                previous = chunks[c.index - 1] if c.index else None
                if repairable(c) and previous is not None and previous.index in spec_complete:
                    batch = [c]
                    while (batch[-1].index + 1 < len(chunks) and chunks[batch[-1].index + 1].chain == c.chain
                           and repairable(chunks[batch[-1].index + 1])):
                        batch.append(chunks[batch[-1].index + 1])
                    state, code = start_of(c)
                    future = pool.submit(
                        _repair_task, [chunk_config(cfg, plan, b) for b in batch], [b.values for b in batch], state,
                        code, [[rows.signatures[r] for r in range(b.start, b.stop)] for b in batch],
                        [(rows.spec_status[b.start:b.stop], rows.spec_state[b.start:b.stop]) for b in batch], tables)
                    running[future] = ("repair", batch, (state, code))
                    repairing.update(b.index for b in batch)
            while len(running) < pool.slots and (piece := schedule.next()) is not None:
                cursor, start, stop = piece
                if plan.basins is not None:
                    future = pool.submit(_starts_task, cfg, plan.basins.states(start, stop), tables)
                else:
                    future = pool.submit(_task, chunk_config(cfg, plan, cursor.chunk), plan.values[start:stop],
                                         cursor.state, cursor.code, tables)
                running[future] = ("piece", cursor, start, stop)
            return len(running) - started

        def collect(done):
            """The bookkeeping of the finished futures ``done``, first, so that the workers go on at once: one entry
            per piece, and per chunk a repair task repaired, to be written, (task, results, ω per point); and a
            WorkerLost for a worker that died (the tasks that did finish are written first), or None."""
            finished, lost, written = [], None, []
            for future in done:
                task = running.pop(future)
                try:
                    finished.append((task, pool.result(future)))
                except WorkerLost as exc:
                    lost = exc
            for task, result in finished:
                if task[0] == "piece":
                    _, cursor, start, stop = task
                    schedule.finished(cursor, stop, result[0])
                    rows.speculative(start, result[0], cfg, valid[cursor.chunk.index])
                    if stop == cursor.chunk.stop:
                        spec_complete.add(cursor.chunk.index)
                    written.append((task, *result))
                else:
                    _, batch, used = task
                    held[batch[0].index] = (used, list(zip(batch, result)))
                    repairing.difference_update(c.index for c in batch[len(result):])  # not reached: again
            return written + accept_repairs(), lost

        def go_on():
            """Start what can start now, while this process writes, and let the pool hand it to the workers."""
            if start_tasks():
                pool.hand_on()

        with bar, Rebuild(path) as rebuild:  # the file is rebuilt as its rows become final
            while schedule or not all(valid):
                checkpoint()  # a Ctrl-C or SIGTERM that some code swallowed: it would have left this loop
                start_tasks()
                if not running:
                    raise RuntimeError("the sweep has chunks to repair but nothing can run")  # a bug, not bad input
                done = pool.wait(list(running))
                with uninterrupted():  # Ctrl-C or SIGTERM waits until what finished is on disk
                    written, lost = collect(done)
                    overlap = pool.overlaps and lost is None
                    if overlap:
                        go_on()  # the workers go on while this process writes
                    k = 0
                    while k < len(written):
                        task, results, omegas = written[k]
                        k += 1
                        if task[0] == "piece":
                            _, cursor, start, _ = task
                            write_points(path, start, results, omegas, rebuild=rebuild)
                            bar.update(len(results))
                            c = cursor.chunk
                        else:
                            c = task[1]
                            write_points(path, c.start, results, omegas, repair=True, rebuild=rebuild)
                        if on_chunk is not None:
                            for j in (c.index, c.index + 1):  # a repair or a last piece can make a chunk final
                                if j < len(chunks) and chunk_final(chunks[j]) and j not in reported:
                                    reported.add(j)
                                    on_chunk(j)
                        # a worker that finished meanwhile goes on before the next write, not after all of them
                        # (unless the command is stopping: then what is collected is written, and the block ends)
                        if overlap and received() is None and (more := pool.done(list(running))):
                            more_written, lost = collect(more)
                            written += more_written
                            overlap = lost is None
                            if overlap:
                                go_on()
                if lost is not None:
                    raise lost
    return _report(path, plan, len(chunks) - skipped, skipped)


__all__ = ["SweepReport", "run_chunk", "run_sweep", "run_plan"]
