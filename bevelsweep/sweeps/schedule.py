"""How a sweep's chunks are cut into pieces and which piece runs next (no numerics, no I/O).

A chunk runs as consecutive pieces, each continuing from the final state of the one before (the
same results as the whole chunk, wherever the cuts fall).  A piece starts as soon as a worker is
free, taken from the chunk with the most estimated work left and sized by guided self-scheduling
(:class:`Schedule`); the estimate of a point's cost is :func:`point_weights`.
"""

from dataclasses import dataclass

import numpy as np

from .continuation import after
from .plan import Chunk, plan_omegas

PIECE_POINTS = 64  # most points in one task (a chunk runs as consecutive pieces; never changes the results)


def point_weights(cfg, plan):
    """The estimated relative cost of each row of ``plan``: its mesh periods / ω.

    The step size is bounded by the system's own, ω-independent, time scales, so the steps of a
    point grow with the time it integrates (a chunk's first point has ``chunk_transient_periods``
    of transient when continuation is on).  Only the schedule uses this, never the results.
    """
    it, sw = cfg.integration, cfg.sweep
    periods = np.full(plan.rows, float(it.transient_periods + it.record_periods))
    if plan.continuation:
        periods[plan.chunk_start] = sw.chunk_transient_periods + it.record_periods
    return periods / np.abs(plan_omegas(cfg, plan))


def piece_stop(weights, row, stop, target, limit):
    """The row after the next piece of a chunk: the fewest points from ``row`` whose weight reaches
    ``target``, at least one, at most ``limit``, and not past ``stop``."""
    cum = np.cumsum(weights[row:min(stop, row + limit)])
    return row + min(int(np.searchsorted(cum, target)) + 1, cum.size)


@dataclass(eq=False)
class Cursor:
    """Where a chunk is: its next row, and the state that row continues from."""

    chunk: Chunk
    row: int
    first: bool               # the next row starts from [initial] (no row of the chunk has succeeded yet)
    state: np.ndarray = None  # final state of the last successful row before (None: start afresh)
    code: int = 0             # where that state came from (START_* of bevelsweep.analysis.classify)
    rate: float = None        # seconds per unit of weight, measured on the chunk's last piece
    busy: bool = False        # a piece of it is running


class Schedule:
    """Which piece runs next: the chunk with the most estimated work left, cut by guided self-scheduling.

    A chunk's pieces run one after another (each continues from the one before), so the chunk
    with the most work left is on the critical path and goes first.  A piece is the fraction
    ``1 / (GUIDE * slots)`` of the work not yet started, so pieces shrink as the sweep nears its end
    and the workers finish together; a piece is never estimated at less than ``MIN_TASK_S`` (a task
    and its part file cost some milliseconds) nor longer than ``PIECE_POINTS`` points (the memory of
    a piece), and once no more chunks are left than workers, each takes the rest of its chunk.  Where
    the pieces are cut never changes the results.

    Parameters
    ----------
    cursors : list of Cursor, the chunks still to run
    weights : ndarray (rows,), :func:`point_weights`
    slots : int, how many pieces run at once
    """

    GUIDE = 2
    MIN_TASK_S = 0.25

    def __init__(self, cursors, weights, slots):
        self.cursors = {c.chunk.index: c for c in cursors}
        self.weights = np.asarray(weights, dtype=np.float64)
        self.slots = slots
        self._seconds = self._weight = 0.0  # over every finished piece

    def _left(self, cursor):
        return float(self.weights[cursor.row:cursor.chunk.stop].sum())

    def _cost_left(self, cursor):
        rate = cursor.rate if cursor.rate is not None else (
            self._seconds / self._weight if self._seconds > 0 else 1.0)
        return rate * self._left(cursor)

    def next(self):
        """(chunk, start row, stop row) of the next piece to start; None when every chunk is busy or done."""
        idle = [c for c in self.cursors.values() if not c.busy]
        if not idle:
            return None
        cursor = max(idle, key=lambda c: (self._cost_left(c), -c.chunk.index))
        if len(self.cursors) <= self.slots:
            target = np.inf  # a chunk per worker at most: cutting the rest would only add tasks
        else:
            target = sum(self._left(c) for c in idle) / (self.GUIDE * self.slots)
        if self._seconds > 0:
            target = max(target, self.MIN_TASK_S * self._weight / self._seconds)
        stop = piece_stop(self.weights, cursor.row, cursor.chunk.stop, target, PIECE_POINTS)
        cursor.busy = True
        return cursor, cursor.row, stop

    def finished(self, cursor, stop, results):
        """Record the piece of ``cursor`` that ends at ``stop``; True when it was its chunk's last."""
        seconds = float(sum(r.wall_time for r in results))
        weight = float(self.weights[cursor.row:stop].sum())
        self._seconds += seconds
        self._weight += weight
        cursor.rate = seconds / weight if seconds > 0 else None
        cursor.state, cursor.code = after(results, cursor.state, cursor.code)
        cursor.row, cursor.first, cursor.busy = stop, cursor.state is None, False
        if stop == cursor.chunk.stop:
            del self.cursors[cursor.chunk.index]
            return True
        return False

    def __bool__(self):
        return bool(self.cursors)


__all__ = ["Cursor", "Schedule", "point_weights", "piece_stop", "PIECE_POINTS"]
