"""Attractors along a parameter: the starts of ``[attractors]`` at every value, seeds, identities, one file.

Description
-----------
The run has two stages, both parallel over the workers of :func:`bevelsweep.runtime.pool.workers`:

1. *Sampling.*  Every value runs the same starts (:func:`bevelsweep.analysis.along.start_box`), cut into blocks
   of ``[attractors] block`` starts, one task each (a start that settles on an orbit an earlier start of its task
   reached takes that start's record: :func:`_run_task`); the tasks of all values run together.  When a value's last
   block is in, its attractors are identified in start order (the rules of ``basins``) and the file is written.
2. *Seeding* (``seeding = true``), in rounds: round 1 starts, at every value, one seed on each attractor of each
   neighbouring value (its last stroboscopic point); a seed that reaches none of the value's attractors adds one.
   Round r seeds from the attractors round r − 1 added, until a round adds none, so that a motion is followed as
   far as it exists, whatever its basin.  A round's results are applied when the whole round is in, in the order of
   (value, neighbour, attractor), and the file is written.

Nothing depends on the order in which tasks finish, so the file is the same for any ``jobs`` and backend.  A
stopped run keeps every value (and seed round) written; the same call continues from the file.  Identities are
matched across values by :func:`bevelsweep.analysis.along.identities` each time the file is written.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.along import KnownOrbit, ValueAttractors, record_of, settles_on, start_box
from ..analysis.inputs import active_columns, pack_params
from ..analysis.trajectory import model_tables
from ..config import STATE_NAMES, dimensionless_axis
from ..errors import BevelsweepError
from ..gear.physical import UM, resolve, scales
from ..runtime.pool import workers
from ..runtime.signals import checkpoint, deferred
from .chains import run_starts
from .run import bar_width

if TYPE_CHECKING:
    from collections.abc import Callable
    from ..config import Config
    from ..io.along import Layout

SEED_TASK = 8  # seeds per task
AHEAD = 2  # tasks in flight per worker: one running, one waiting for it
WRITE_EVERY = 10.0  # seconds between two writes of the file while values finish (a stop writes at once)


def _run_task(cfg: Config, states: np.ndarray, columns: tuple, whole: bool = True) -> list:
    """What a worker returns for starts at one value (``cfg`` its point): the compact record of each, in order.

    Without ``whole`` the starts run without their engineering outputs (NaN), which only the start standing for
    an attractor needs (it is run again whole): the dense samples they take are a third of a long record's cost,
    and the integration, the sections, the exponent and the label are the same without them.

    With a converged transient, a start whose transient settles on a stable periodic orbit that an earlier start
    of the task reached (:func:`~bevelsweep.analysis.along.settles_on`) takes that start's record: its Newton
    refinement and its record would only reproduce them.  The rest run from t = 0 as they would alone, so the
    records depend on the task's starts alone.  Once a start of the task ends off any periodic orbit, the others
    skip that look: a transient that never settles would otherwise run twice.
    """
    whole = whole or cfg.output.engineering_samples_per_period == 0
    if not whole:
        cfg = dataclasses.replace(cfg, output=dataclasses.replace(cfg.output, engineering_samples_per_period=0))
    if cfg.integration.transient_mode != "converged":
        return [record_of(r, columns, whole) for r in run_starts(cfg, states)]
    tables = model_tables(cfg)
    known, out, probing = [], [], True
    for state in states:
        i = settles_on(cfg, tables, state, known) if known and probing else -1
        if i >= 0:
            out.append(known[i].record)
            continue
        (result,) = run_starts(cfg, state[None, :], tables=tables)
        out.append(record_of(result, columns, whole))
        orbit = KnownOrbit.of(result, out[-1], cfg.parameters.omega)
        if orbit is None:
            probing = False
        else:
            known.append(orbit)
    return out


@dataclass(frozen=True)
class AlongReport:
    """What a run did, and what the file now holds."""

    path: Path
    values: int
    done: int
    starts: int
    seed_rounds: int
    complete: bool
    identities: list      # (identity, labels, first value, last value)
    coexistence: list     # (from, to, identities)
    resumed: int          # values already in the file when the run started

    def summary(self) -> str:
        """One line: values done, attractor identities and where two or more coexist."""
        co = "; ".join((f"{a:g}" if a == b else f"{a:g}–{b:g}") + f" ({', '.join(map(str, ids))})"
                       for a, b, ids in self.coexistence) or "nowhere"
        resumed = f", {self.resumed} values were already done" if self.resumed else ""
        return (f"{self.path}: {self.done}/{self.values} values x {self.starts} starts, {self.seed_rounds} seed "
                f"round{'s' * (self.seed_rounds != 1)}, {len(self.identities)} attractor"
                f"{'s' * (len(self.identities) != 1)}; two or more coexist at {co}{resumed}")

    def as_dict(self) -> dict:
        """The report as plain data (``attractors --json``)."""
        return {"file": str(self.path), "values": self.values, "done": self.done, "starts": self.starts,
                "complete": self.complete, "seed_rounds": self.seed_rounds, "resumed": self.resumed,
                "identities": [{"identity": i, "labels": lab, "first": a, "last": b}
                               for i, lab, a, b in self.identities],
                "coexistence": [{"from": a, "to": b, "identities": list(ids)} for a, b, ids in self.coexistence]}


def points_of(cfg: Config) -> list[Config]:
    """The resolved configuration at every value of ``[attractors]``; bad input (a value out of range, a
    [parameters] key the physical inputs set, a physical value that does not map) stops here, before any file."""
    a = cfg.attractors
    points = []
    for value in a.grid():
        point = resolve(cfg.replace_parameter(a.parameter, float(value)))
        pack_params(point)
        points.append(point)
    return points


def layout_of(cfg: Config, points: list[Config]) -> Layout:
    """The :class:`~bevelsweep.io.along.Layout` of the run of ``cfg``."""
    from ..io.along import Layout

    a = cfg.attractors
    axis = dimensionless_axis(a.parameter)
    dimensionless = None
    if a.parameter.startswith("physical.") and axis:
        mapped = [getattr(p.parameters, axis) for p in points]
        dimensionless = np.array([float(m[0] if isinstance(m, tuple) else m) for m in mapped])
    length = force = None
    if cfg.physical.given():  # the scales of each value's own inputs (a swept backlash changes b)
        sc = [scales(p) for p in points]
        length = np.array([s.length_m / UM for s in sc])
        force = np.array([s.force_N for s in sc])
    return Layout(parameter=a.parameter, values=np.asarray(a.grid(), dtype=np.float64), variables=tuple(a.variables),
                  box=start_box(a), columns=tuple(active_columns(cfg)), dimensionless=dimensionless,
                  scale_length_um=length, scale_force_N=force)


def start_states(point: Config, variables: tuple, box: np.ndarray) -> np.ndarray:
    """The initial states of the starts at one value: [initial] at that point, the box variables set."""
    states = np.repeat(point.initial.state(point.parameters)[None, :], box.shape[0], axis=0)
    for k, name in enumerate(variables):
        states[:, STATE_NAMES.index(name)] = box[:, k]
    return states


def seeds_of(values: list[ValueAttractors], round_: int) -> list[tuple[int, int, int, np.ndarray]]:
    """The seeds of round ``round_``: (value, neighbour, attractor there, state), in that order: a start at each
    value on every attractor that round ``round_`` − 1 added at a neighbouring value."""
    out = []
    for v in range(len(values)):
        for u in (v - 1, v + 1):
            if 0 <= u < len(values):
                for j, f in enumerate(values[u].found):
                    state = f.seed_state() if f.round == round_ - 1 else None
                    if state is not None:
                        out.append((v, u, j, state))
    return out


def run_along(cfg: Config, *, path: str | Path, jobs: int = -1, backend: str = "loky", scheduler: str | None = None,
              progress: bool = True, overwrite: bool = False, note: Callable[[str], None] | None = None,
              on_value: Callable[[int], None] | None = None) -> AlongReport:
    """Run (or resume) the attractors of ``cfg`` along ``[attractors] parameter`` into the HDF5 file ``path``.

    Parameters
    ----------
    cfg : Config
    path : the result file (layout in docs/hdf5.md)
    jobs, backend, scheduler : the workers (:func:`bevelsweep.runtime.pool.workers`); they do not change the file
    progress : a tqdm bar on stderr (starts done)
    overwrite : replace an existing file instead of resuming it
    note : receives one-line remarks
    on_value : called with a value's index once it is on disk (after its sampled starts; tests stop runs there)

    Returns
    -------
    AlongReport

    Raises
    ------
    BevelsweepError
        For bad input, or a file at ``path`` that is not this run's (unless ``overwrite``), before anything is
        written; FileInUse when another run writes ``path``.
    """
    from ..io.output import RESUME, claim, config_file

    path = Path(path)
    points = points_of(cfg)
    layout = layout_of(cfg, points)
    with claim(path, overwrite=overwrite, resumes=("attractors",), protect=(config_file(cfg),), note=note) as found:
        values, rounds = [None] * layout.values.size, 0
        if found == RESUME:
            values, rounds = _resumed(path, cfg, layout)
        resumed = sum(v is not None for v in values)
        values, rounds = _run(cfg, points, layout, values, rounds, path, jobs=jobs, backend=backend,
                              scheduler=scheduler, progress=progress, note=note, on_value=on_value)
    return _report(path, layout, rounds, resumed)


def _resumed(path, cfg, layout):
    from ..io.along import read_along, value_attractors
    from ..io.kinds import KINDS
    from ..io.resume import config_difference

    af = read_along(path)
    hint = "use --overwrite to replace it, or -o for another file"
    if af.config is None:
        raise BevelsweepError(f"{path}: its configuration does not load ({af.config_error}); {hint}")
    difference = config_difference(af.config, cfg, KINDS["attractors"].unchanged_by)
    if difference:
        raise BevelsweepError(f"{path} holds attractors of a different configuration ({difference}); {hint}")
    if not np.array_equal(af.values, layout.values) or not np.array_equal(af.along["box"], layout.box):
        raise BevelsweepError(f"{path}: its values or starts do not follow from its configuration; {hint}")
    return (value_attractors(af, layout.columns, tolerance=cfg.basins.tolerance, overlap=cfg.basins.box_overlap),
            af.seed_rounds)


def _write(path, cfg, layout, values, rounds, complete):
    from ..io.along import write_along

    with deferred():  # Ctrl-C or SIGTERM waits until the file is whole
        write_along(path, cfg, layout, values, rounds=rounds, complete=complete, limit=cfg.attractors.match_distance)


class _Checkpoints:
    """Writes the file of a run when the first value finishes, then at most every WRITE_EVERY seconds while values
    finish (each write rewrites it whole), at once when asked to, and once more when the run is stopped, so that
    every finished value is kept."""

    def __init__(self, path: Path, cfg: Config, layout: Layout, values: list[ValueAttractors | None]) -> None:
        self.args, self.values = (path, cfg, layout), values
        self.last, self.unwritten, self.rounds = -math.inf, False, 0

    def value_done(self, rounds: int, force: bool) -> None:
        self.rounds, self.unwritten = rounds, True
        if force or time.monotonic() - self.last >= WRITE_EVERY:
            self.write(False)

    def write(self, complete: bool) -> None:
        _write(*self.args, self.values, self.rounds, complete)
        self.last, self.unwritten = time.monotonic(), False


def _run(cfg, points, layout, values, rounds, path, *, jobs, backend, scheduler, progress, note, on_value):
    """Sample the values not done, then the seed rounds not done, writing the file as values and rounds finish."""
    a = cfg.attractors
    S = layout.box.shape[0]
    blocks = [(s, min(s + a.block, S)) for s in range(0, S, a.block)]
    todo = [("block", v, s, e) for v in range(len(values)) if values[v] is None for s, e in blocks]
    if not todo and not _seeds_left(values, rounds, a.seeding):
        _write(path, cfg, layout, values, rounds, True)  # nothing left to run: the file as it ends
        return values, rounds
    saved = _Checkpoints(path, cfg, layout, values)
    saved.rounds = rounds
    try:
        with workers(backend, jobs, scheduler, tasks=max(len(todo), 1), note=note) as pool:
            rounds = _stages(cfg, points, layout, values, rounds, pool, blocks, todo, saved, progress, on_value)
    except BaseException:
        if saved.unwritten:
            saved.write(False)
        raise
    return values, rounds


def _stages(cfg, points, layout, values, rounds, pool, blocks, todo, saved, progress, on_value):
    from tqdm import tqdm

    a, b = cfg.attractors, cfg.basins
    S = layout.box.shape[0]
    path = saved.args[0]
    bar = tqdm(total=len(values) * S, initial=S * sum(v is not None for v in values), unit="start",
               desc=path.name, file=sys.stderr, disable=not progress, smoothing=0.1, **bar_width())
    with bar:
        pending = {v: {} for _, v, _, _ in todo}
        staged, left = {}, {}  # values whose attractors wait for whole runs of the starts standing for them

        def submit(task):
            kind, v, s, e = task
            return pool.submit(_run_task, points[v], start_states(points[v], layout.variables, layout.box[s:e]),
                               layout.columns, kind == "whole")

        def value_done(v, va):
            values[v] = va
            saved.value_done(rounds, force=on_value is not None)
            if on_value is not None:
                on_value(v)

        def finished(task, records):
            kind, v, s, _ = task
            if kind == "whole":  # the start standing for an attractor, with its engineering outputs
                for f in staged[v].found:
                    if f.attractor.first == s:
                        f.record = records[0]
                left[v] -= 1
                if not left[v]:
                    value_done(v, staged.pop(v))
                return
            pending[v][s] = records
            bar.update(len(records))
            if len(pending[v]) == len(blocks):
                done = pending.pop(v)
                va = ValueAttractors.of_starts([r for s_, _ in blocks for r in done[s_]], tolerance=b.tolerance,
                                               overlap=b.box_overlap)
                again = [f.attractor.first for f in va.found if not f.record.whole]
                if not again:
                    return value_done(v, va)
                staged[v], left[v] = va, len(again)
                todo[:0] = [("whole", v, i, i + 1) for i in again]  # next: the value is written once they are in

        _drain(pool, todo, submit, finished)
        while a.seeding and _seeds_left(values, rounds, True):
            seeds = seeds_of(values, rounds + 1)
            results = {}

            def seed_submit(task):
                return pool.submit(_run_task, points[task[0][0]], np.array([s[3] for s in task]), layout.columns)

            def seed_done(task, records):
                for s, r in zip(task, records):
                    results[s[:3]] = r

            _drain(pool, _by_value(seeds), seed_submit, seed_done)
            rounds += 1
            with deferred():  # the round is applied whole, or not at all
                for v, u, j, _ in seeds:
                    values[v].add_seed(results[(v, u, j)], rounds, (u, j))
                saved.rounds = rounds
            if _seeds_left(values, rounds, True):
                saved.write(False)
    saved.write(True)  # every value and round is in
    return rounds


def _by_value(seeds):
    """The seeds cut into tasks of at most SEED_TASK seeds of one value each."""
    out, current = [], []
    for s in seeds:
        if current and (current[0][0] != s[0] or len(current) == SEED_TASK):
            out.append(current)
            current = []
        current.append(s)
    return out + ([current] if current else [])


def _seeds_left(values, rounds, seeding):
    """Whether a seed round is still to run: seeding on, and round ``rounds`` added an attractor (or is round 0)."""
    if not seeding or any(v is None for v in values):
        return False
    return any(f.round == rounds and f.seed_state() is not None for v in values for f in v.found) and (
        rounds < len(values) + 1)


def _drain(pool, tasks, submit, finished):
    """Run the list ``tasks`` on ``pool`` in order, calling ``finished(task, result)`` for each (which may put more
    tasks in the list).

    ``AHEAD`` tasks per slot are submitted at once, so that a worker that finishes one starts the next at once,
    while this process takes the result in (and writes the file): without it the worker would wait for that.
    """
    queue, running = tasks, {}  # ``finished`` may add tasks to the list
    while queue or running:
        checkpoint()
        while queue and len(running) < AHEAD * pool.slots:
            task = queue.pop(0)
            running[submit(task)] = task
        for future in pool.wait(list(running)):
            task = running.pop(future)
            finished(task, pool.result(future))


def _report(path, layout, rounds, resumed):
    from ..io.along import read_along

    af = read_along(path)
    ids = af.identities
    identities = [(int(i), str(ids["labels"][i]), float(ids["first_value"][i]), float(ids["last_value"][i]))
                  for i in ids["identity"] if not ids["outcome"][i]]
    co = [(c["from"], c["to"], tuple(c["identities"])) for c in af.coexistence()]
    return AlongReport(path=path, values=layout.values.size, done=int(af.done.sum()), starts=layout.box.shape[0],
                       seed_rounds=rounds, complete=af.complete, identities=identities, coexistence=co,
                       resumed=resumed)


__all__ = ["AlongReport", "run_along", "points_of", "layout_of", "start_states", "seeds_of"]
