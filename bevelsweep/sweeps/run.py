"""Parameter sweeps, planes and basin maps: the run that puts plan, schedule, workers and file together.

:func:`run_plan` is where the plan (:mod:`.plan`), the schedule (:mod:`.schedule`), the chains (:mod:`.chains`), the
workers (:mod:`bevelsweep.runtime.pool`), the result file and the progress bar meet.  Each finished task is written
at once to a part file, so memory holds one piece per worker and a stopped run loses only the tasks in flight: the
same call again resumes, and ends with the same file as an uninterrupted run.
"""

from __future__ import annotations

import os
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.attractors import signature_of
from ..analysis.classify import MOTION_NAMES, Motion
from ..analysis.inputs import active_columns, model_tables, pack_params
from ..errors import Status, WorkerLost
from ..gear.physical import resolve
from ..runtime.pool import workers
from ..runtime.signals import checkpoint, deferred
from .chains import TABLE_PARAMETERS, repair_chain, run_points, run_starts, signature
from .plan import chunk_config, plan_of, plan_size, swept_omegas
from .schedule import PIECE_POINTS, Piece, Schedule, point_weights

if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any
    from ..config import Config
    from .plan import SweepPlan

FALLBACK_COLUMNS = 80  # the progress bar's width in a terminal that reports 0 columns


def _piece_task(cfg, values, state, code, tables, following=None):
    """What a worker returns for a piece of a chunk (``following``: the value after it in its direction, or None):
    its results, [their ω]."""
    return run_points(cfg, values, state, code, tables=tables, following=following), [swept_omegas(cfg, values)]


def _starts_task(cfg, starts, tables):
    """What a worker returns for consecutive starts of a basin map: their results, [their ω]."""
    return run_starts(cfg, starts, tables=tables), [np.full(len(starts), cfg.parameters.omega)]


def _repair_task(cfgs, values, state, code, signatures, speculative, tables, following):
    """What a worker returns for a repair (:func:`repair_chain`; ``following``: the value after each chunk in its
    direction, or None): the re-run points of each chunk, [their ω]."""
    chain = repair_chain(cfgs, values, state, code, signatures, speculative, tables=tables, points=PIECE_POINTS,
                         following=following)
    return chain, [swept_omegas(cfg, vals[:len(results)]) for cfg, vals, results in zip(cfgs, values, chain)]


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
    def failures(self) -> int:
        return sum(self.status.values())

    def summary(self) -> str:
        """One line: counts per motion class and failures."""
        classes = ", ".join(f"{n} {name}" for name, n in self.motion.items() if n) or "no points"
        failed = (f"{self.failures} failed (" + ", ".join(f"{n} {s}" for s, n in self.status.items()) + ")"
                  if self.failures else "no failures")
        resumed = f", {self.chunks_skipped} of {self.chunks} chunks were already done" if self.chunks_skipped else ""
        return f"{self.path}: {self.done}/{self.points} points: {classes}; {failed}{resumed}"

    def as_dict(self) -> dict:
        """The report as plain data (``run --json``)."""
        return {"file": str(self.path), "points": self.points, "done": self.done, "complete": self.done == self.points,
                "chunks": self.chunks, "chunks_run": self.chunks_run, "chunks_skipped": self.chunks_skipped,
                "motion": dict(self.motion), "failed": dict(self.status)}


def bar_width() -> dict:
    """tqdm's width: follow the terminal, or 80 columns where it reports none (as ``script`` does: a bar that
    followed it would be 0 wide)."""
    try:
        columns = os.get_terminal_size(sys.stderr.fileno()).columns
    except (OSError, ValueError, AttributeError):  # not a terminal: tqdm's own default
        return {"dynamic_ncols": True}
    return {"dynamic_ncols": True} if columns > 0 else {"ncols": FALLBACK_COLUMNS}


def _report(path, plan, ran, skipped):
    from ..io.read import row_codes

    on_disk, motion, status = row_codes(path, what=plan.kind)
    motion = Counter(int(m) for m in motion[on_disk])
    motions = {MOTION_NAMES[m]: motion.pop(int(m), 0) for m in Motion}
    motions["invalid"] = sum(motion.values())  # a damaged file
    known = {int(s): s.name.lower() for s in Status}
    statuses = Counter()
    for s in sorted(int(s) for s in status[on_disk] if s != Status.OK):
        statuses[known.get(s, "invalid")] += 1
    return SweepReport(path=Path(path), points=plan.rows, done=int(on_disk.sum()), chunks=len(plan.chunks),
                       chunks_run=ran, chunks_skipped=skipped, motion=motions, status=dict(statuses))


def run_sweep(cfg: Config, *, path: str | Path, **kw: Any) -> SweepReport:
    """Run the sweep of ``cfg`` (a plane when ``[plane] parameter`` is set) into ``path``; ``kw`` as :func:`run_plan`."""
    return run_plan(cfg, plan_of(cfg), path=path, **kw)


def _tables(cfg, plan):
    """The tables every point shares (built once, they travel with the tasks), or None when the points change them
    (a swept friction coefficient: each point builds its own, cached by content)."""
    swept = () if plan.basins is not None else (cfg.sweep.parameter,) + (
        (plan.plane.outer_parameter,) if plan.plane is not None else ())
    return None if any(name in TABLE_PARAMETERS for name in swept) else model_tables(cfg)


def run_plan(cfg: Config, plan: SweepPlan, *, path: str | Path, jobs: int = -1, backend: str = "loky",
             scheduler: str | None = None, progress: bool = True, overwrite: bool = False,
             on_chunk: Callable[[int], None] | None = None, note: Callable[[str], None] | None = None) -> SweepReport:
    """Run ``plan`` (a sweep, plane or basin map of :mod:`.plan`) for ``cfg`` into the HDF5 file ``path``, resuming
    it if it exists, and return its :class:`SweepReport`.

    ``jobs`` counts as joblib does and never changes the file; ``backend`` is "loky" or "dask" (at ``scheduler``,
    or a local cluster); ``progress`` shows a bar on stderr; ``overwrite`` replaces the file instead of resuming it;
    ``on_chunk(index)`` is called after each chunk is final on disk; ``note`` receives one-line remarks.  Bad input,
    another configuration in ``path`` (without ``overwrite``) and a file another run writes
    (:func:`bevelsweep.io.output.claim`) raise before anything is written.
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


def _resumed(path, cfg, plan, slots):
    """The :class:`Schedule` of ``plan`` from what the part files of ``path`` hold (nothing, for a new file)."""
    from ..io.parts import row_records, validated

    valid = validated(path, plan.chunk_start) if plan.validate else np.ones(len(plan.chunks), dtype=bool)
    spec = row_records(path, plan.rows, "rows", strobe=not all(valid))  # Γn: the signatures of the rows to repair
    repaired = row_records(path, plan.rows, "repair", strobe=False)
    cols = active_columns(cfg)
    signatures = {row: signature_of(spec.status[row], spec.motion[row], spec.label[row], spec.n[row],
                                    spec.strobe[row], cols)
                  for c in plan.chunks if not valid[c.index] for row in range(c.start, c.stop) if spec.status[row] >= 0}
    return Schedule(plan, point_weights(cfg, plan), slots, lambda r: signature(r, cfg),
                    (spec.status, spec.final_state), (repaired.status, repaired.final_state), valid, signatures)


def _submit(pool, cfg, plan, schedule, task, tables):
    if isinstance(task, Piece) and plan.basins is not None:
        return pool.submit(_starts_task, cfg, plan.basins.states(task.start, task.stop), tables)
    if isinstance(task, Piece):
        return pool.submit(_piece_task, chunk_config(cfg, plan, task.chunk), plan.values[task.start:task.stop],
                           task.state, task.code, tables, plan.following(task.chunk, task.stop))
    return pool.submit(_repair_task, [chunk_config(cfg, plan, c) for c in task.chunks], [c.values for c in task.chunks],
                       task.state, task.code, *schedule.repair_inputs(task), tables,
                       [plan.following(c, c.stop) for c in task.chunks])


def _run_sweep(cfg, plan, path, *, jobs, backend, scheduler, progress, overwrite, on_chunk, note):
    """The body of :func:`run_plan`, run while it holds the output file: submit, wait, record, write."""
    from tqdm import tqdm

    from ..io.resume import prepare_sweep
    from ..io.sweep import Rebuild, finish_sweep

    with workers(backend, jobs, scheduler, tasks=len(plan.chunks), note=note) as pool:
        skipped = int(prepare_sweep(path, cfg, plan, overwrite=overwrite).sum())
        schedule = _resumed(path, cfg, plan, pool.slots)
        if schedule.done:
            finish_sweep(path)  # a run stopped between its last chunk and the final sort
            return _report(path, plan, 0, skipped)
        _note_idle_workers(note, plan, schedule, pool, skipped)
        tables, running, unwritten, lost = _tables(cfg, plan), {}, [], None

        def fill():  # start what can start, while a worker is free
            while lost is None and len(running) < pool.slots and (task := schedule.next_task()) is not None:
                running[_submit(pool, cfg, plan, schedule, task, tables)] = task

        bar = tqdm(total=plan.rows, initial=int((schedule.spec_status >= 0).sum()), unit="pt", desc=path.name,
                   file=sys.stderr, disable=not progress, smoothing=0.1, **bar_width())
        writer = Rebuild(path)
        with bar:
            while not schedule.done or unwritten:
                checkpoint()  # a Ctrl-C or SIGTERM that some code swallowed: it would have left this loop
                fill()
                if not running and not unwritten:
                    raise lost or RuntimeError("the sweep has chunks to repair but nothing can run")  # lost: a bug
                # a finished task goes on at once; the results wait, written one task's at a time meanwhile
                done = pool.done(list(running)) if unwritten or lost else pool.wait(list(running))
                with deferred():  # Ctrl-C or SIGTERM waits until what finished is on disk
                    for future in done:
                        task = running.pop(future)
                        try:
                            results, omegas = pool.result(future)
                        except WorkerLost as exc:
                            lost = exc
                            continue
                        unwritten += zip(schedule.record(task, results), omegas)
                    fill()  # on, while this writes
                    if unwritten:
                        rows, omegas = unwritten.pop(0)
                        writer.write(rows.start, rows.results, omegas, repair=rows.repair)
                        bar.update(0 if rows.repair else len(rows.results))
                    if schedule.done and not unwritten:
                        writer.finish()
                    for index in schedule.newly_final() if on_chunk is not None and not unwritten else ():
                        on_chunk(index)
                if lost is not None and not unwritten:
                    raise lost
    return _report(path, plan, len(plan.chunks) - skipped, skipped)


def _note_idle_workers(note, plan, schedule, pool, skipped):
    n = len(schedule.next_row)
    if note is not None and not skipped and pool.asked > n and len(plan.chunks) < plan.rows:
        note(f"{n} chunk{'s' * (n != 1)} keep{'s' * (n == 1)} at most {n} of the {pool.asked} workers asked for "
             f"busy (a chunk runs point after point): {pool.slots} started; a larger [sweep] chunks would use them all")
