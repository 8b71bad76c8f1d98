"""The state of a run, and what runs next: chunks, their pieces, their repairs, and which rows are final.

:class:`Schedule` is the one place that knows where every chunk stands (no numerics, no process, no I/O).  A chunk's
speculative run goes in consecutive pieces, each from the final state of the one before; a chunk that does not open
its chain is then *repaired* from the final rows before it (:func:`bevelsweep.sweeps.chains.repair_chain`, which also
repairs the ready chunks after it).  A chunk is *final* once its speculative run is complete and it opens its chain or
is repaired.  Every start comes from final rows only, so the results depend neither on the order tasks finish in nor
on the workers or an interruption.  Repairs go first (the critical path); pieces come from the chunk with the most
estimated work left (:func:`point_weights`), sized by guided self-scheduling.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.classify import START_INITIAL, START_PREDECESSOR, START_RESTART
from ..errors import Status
from .plan import Chunk, plan_omegas

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence
    from typing import Any

    from ..analysis.attractors import Signature
    from ..config import Config
    from .plan import SweepPlan

PIECE_POINTS = 64  # most points in one task (a chunk runs as consecutive pieces; never changes the results)


def point_weights(cfg: Config, plan: SweepPlan) -> np.ndarray:
    """The estimated relative cost of each row of ``plan``, its mesh periods / ω (the step size is bounded by
    ω-independent time scales); only the schedule uses it, never the results."""
    it, sw = cfg.integration, cfg.sweep
    periods = np.full(plan.rows, float(it.transient_periods + it.record_periods))
    if plan.chained:
        periods[plan.chunk_start] = sw.chunk_transient_periods + it.record_periods
    return periods / np.abs(plan_omegas(cfg, plan))


def piece_stop(weights: np.ndarray, row: int, stop: int, target: float, limit: int) -> int:
    """The row after the next piece of a chunk: the fewest points from ``row`` whose weight reaches
    ``target``, at least one, at most ``limit``, and not past ``stop``."""
    cum = np.cumsum(weights[row:min(stop, row + limit)])
    return row + min(int(np.searchsorted(cum, target)) + 1, cum.size)


def last_good(status: Sequence[int], states: Sequence[np.ndarray], stop: int,
              floor: int = 0) -> tuple[np.ndarray | None, int]:
    """(state, code) after rows ``floor`` .. ``stop − 1`` of a chain: the last successful row's final state."""
    for row in range(stop - 1, floor - 1, -1):
        if status[row] == Status.OK:
            return states[row], START_PREDECESSOR if row == stop - 1 else START_RESTART
    return None, START_INITIAL


@dataclass(eq=False)
class Piece:
    """A task: rows ``start`` .. ``stop − 1`` of ``chunk``'s speculative run, from (``state``, ``code``)."""

    chunk: Chunk
    start: int
    stop: int
    state: np.ndarray
    code: int


@dataclass(eq=False)
class Repair:
    """A task: re-run ``chunks`` (consecutive, of one chain) from (``state``, ``code``), the final rows before."""

    chunks: list
    state: np.ndarray
    code: int


@dataclass(frozen=True)
class Rows:
    """Where each row's results go: ``start`` and the results of a piece, or of a repaired chunk (``repair``)."""

    start: int
    results: list
    repair: bool


class Schedule:
    """Where every chunk of a run stands, and what runs next.

    ``weights``: :func:`point_weights`; ``slots``: how many tasks run at once; ``sign(result)``: its
    :class:`~bevelsweep.analysis.attractors.Signature`; ``spec`` and ``repaired``: (status, final state) of every
    speculative and repaired row so far (status < 0: none); ``valid``: per chunk, repaired already;
    ``signatures``: {row: Signature} of the speculative rows of the chunks not yet valid.  A resumed run passes
    what its part files hold, a new one rows not run.
    """

    GUIDE = 2
    MIN_TASK_S = 0.25

    def __init__(self, plan: SweepPlan, weights: Sequence[float], slots: int, sign: Callable[[Any], Signature],
                 spec: tuple[Sequence[int], Sequence[np.ndarray]], repaired: tuple[Sequence[int], Sequence[np.ndarray]],
                 valid: Sequence[bool], signatures: dict[int, Signature]) -> None:
        self.plan, self.slots, self.sign = plan, slots, sign
        self.weights = np.asarray(weights, dtype=np.float64)
        self.chunks = plan.chunks
        self.spec_status, self.spec_state = np.array(spec[0], dtype=np.int64), np.array(spec[1], dtype=np.float64)
        self.valid = np.array(valid, dtype=bool) | [c.opens_chain or not plan.validate for c in self.chunks]
        self.signatures = dict(signatures)
        valid_row = self.valid[np.repeat(np.arange(len(self.chunks)), [c.values.size for c in self.chunks])]
        self.final_status = np.where(valid_row, self.spec_status, -1)
        self.final_state = self.spec_state.copy()
        rep_status, rep_state = np.asarray(repaired[0]), np.asarray(repaired[1])
        redone = (rep_status >= 0) & valid_row
        self.final_status[redone], self.final_state[redone] = rep_status[redone], rep_state[redone]
        self.next_row = {}  # chunk index -> its next speculative row (chunks whose speculative run is incomplete)
        self.rate = {}      # chunk index -> seconds per unit of weight, measured on its last piece
        for c in self.chunks:
            left = np.flatnonzero(self.spec_status[c.start:c.stop] < 0)
            if left.size:
                self.next_row[c.index] = c.start + int(left[0])
        self.busy = set()   # chunks with a task running
        self._seconds = self._weight = 0.0  # over every finished piece
        self._reported = {c.index for c in self.chunks if self.is_final(c)}

    # --- what the run knows ---

    def is_final(self, chunk: Chunk) -> bool:
        return bool(self.valid[chunk.index]) and chunk.index not in self.next_row

    @property
    def done(self) -> bool:
        return all(self.is_final(c) for c in self.chunks)

    @property
    def final_row(self) -> int:
        """The rows before it are final: every chunk up to it is."""
        for c in self.chunks:
            if not self.is_final(c):
                return c.start
        return self.plan.rows

    def newly_final(self) -> list[int]:
        """The indices of the chunks that became final since the last call."""
        new = [c.index for c in self.chunks if c.index not in self._reported and self.is_final(c)]
        self._reported.update(new)
        return new

    # --- what runs next ---

    def _repairable(self, c):
        return not self.valid[c.index] and c.index not in self.next_row and c.index not in self.busy

    def next_task(self) -> Repair | Piece | None:
        """The next task to start (a :class:`Repair` first, else a :class:`Piece`); None when none can start."""
        for c in self.chunks:
            if self._repairable(c) and self.is_final(self.chunks[c.index - 1]):
                batch = [c]
                while (batch[-1].index + 1 < len(self.chunks) and self.chunks[batch[-1].index + 1].chain == c.chain
                       and self._repairable(self.chunks[batch[-1].index + 1])):
                    batch.append(self.chunks[batch[-1].index + 1])
                self.busy.update(b.index for b in batch)
                return Repair(batch, *last_good(self.final_status, self.final_state, c.start, c.chain))
        return self._next_piece()

    def _left(self, index):
        return float(self.weights[self.next_row[index]:self.chunks[index].stop].sum())

    def _cost_left(self, index):
        rate = self.rate.get(index) or (self._seconds / self._weight if self._seconds > 0 else 1.0)
        return rate * self._left(index)

    def _next_piece(self):
        """A piece is ``1 / (GUIDE * slots)`` of the work not yet started (pieces shrink and the workers finish
        together), at least ``MIN_TASK_S`` (a task costs milliseconds), at most ``PIECE_POINTS`` points (its
        memory); once no more chunks are left than workers, each takes the rest of its chunk."""
        idle = [i for i in self.next_row if i not in self.busy]
        if not idle:
            return None
        index = max(idle, key=lambda i: (self._cost_left(i), -i))
        if len(self.next_row) <= self.slots:
            target = np.inf
        else:
            target = sum(self._left(i) for i in idle) / (self.GUIDE * self.slots)
        if self._seconds > 0:
            target = max(target, self.MIN_TASK_S * self._weight / self._seconds)
        c, row = self.chunks[index], self.next_row[index]
        self.busy.add(index)
        return Piece(c, row, piece_stop(self.weights, row, c.stop, target, PIECE_POINTS),
                     *last_good(self.spec_status, self.spec_state, row, c.start))

    # --- what finished ---

    def record(self, task: Piece | Repair, results: list) -> list[Rows]:
        """Take the results of a finished task (a piece's PointResults, or a repair's per chunk repaired: the
        first of its chunks, the others are repaired by a later task); returns the :class:`Rows` to write."""
        if isinstance(task, Piece):
            return [self._piece(task, results)]
        self.busy.difference_update(c.index for c in task.chunks)
        out = []
        for c, redone in zip(task.chunks, results):
            rows = slice(c.start, c.stop)
            self.final_status[rows], self.final_state[rows] = self.spec_status[rows], self.spec_state[rows]
            for row, r in enumerate(redone, c.start):
                self.final_status[row], self.final_state[row] = r.status, r.final_state
            self.valid[c.index] = True
            out.append(Rows(c.start, redone, repair=True))
        return out

    def _piece(self, piece, results):
        c = piece.chunk
        seconds = float(sum(r.wall_time for r in results))
        weight = float(self.weights[piece.start:piece.stop].sum())
        self._seconds += seconds
        self._weight += weight
        self.rate[c.index] = seconds / weight if seconds > 0 else None
        for row, r in enumerate(results, piece.start):
            self.spec_status[row], self.spec_state[row] = r.status, r.final_state
            if self.valid[c.index]:
                self.final_status[row], self.final_state[row] = r.status, r.final_state
            else:
                self.signatures[row] = self.sign(r)
        self.busy.discard(c.index)
        if piece.stop == c.stop:
            del self.next_row[c.index]
        else:
            self.next_row[c.index] = piece.stop
        return Rows(piece.start, results, repair=False)

    def repair_inputs(self, task: Repair) -> tuple[list, list]:
        """The signatures and (status, final states) of a repair's speculative rows, for ``repair_chain``."""
        return ([[self.signatures[r] for r in range(c.start, c.stop)] for c in task.chunks],
                [(self.spec_status[c.start:c.stop], self.spec_state[c.start:c.stop]) for c in task.chunks])
