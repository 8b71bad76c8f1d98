"""The plan of a sweep: its grid, its directions and its contiguous chunks.

Description
-----------
The grid is ``[sweep] values``, or ``linspace(start, stop, points)``; ``direction = "down"``
reverses it and ``"both"`` runs the grid up and then down, stored side by side (the down rows
follow the up rows, ``/sweep/direction`` = +1 / -1), so that coexisting motions show as
hysteresis.  Each direction is cut into ``min([sweep] chunks, points)`` contiguous blocks by
``np.array_split``; blocks run in parallel and the cut never depends on the number of workers,
so the result file is the same for any ``jobs``.
"""

from dataclasses import dataclass

import numpy as np

UP, DOWN = 1, -1  # /sweep/direction values
DIRECTION_NAMES = {UP: "up", DOWN: "down"}


@dataclass(frozen=True, eq=False)
class Chunk:
    """A contiguous block of rows of the sweep, run as one task (continuation inside it)."""

    index: int            # row of /chunks
    start: int            # first row in /sweep
    values: np.ndarray    # the swept values, in run order
    direction: int        # UP or DOWN

    @property
    def stop(self):
        return self.start + self.values.size


@dataclass(frozen=True, eq=False)
class SweepPlan:
    """The rows of a sweep and their chunks."""

    values: np.ndarray          # (rows,) the swept value of each row
    direction: np.ndarray       # (rows,) int8, UP or DOWN
    both: bool                  # both directions are run
    chunks: tuple               # Chunk, in row order

    @property
    def rows(self):
        return self.values.size

    @property
    def chunk_start(self):
        return np.array([c.start for c in self.chunks], dtype=np.int64)

    @property
    def chunk_stop(self):
        return np.array([c.stop for c in self.chunks], dtype=np.int64)


def plan_sweep(sweep):
    """The rows and chunks of ``[sweep]``.

    Parameters
    ----------
    sweep : SweepConfig

    Returns
    -------
    SweepPlan
        Up rows (grid order) and/or down rows (reversed grid); each direction cut into
        ``min(sweep.chunks, len(grid))`` contiguous chunks with ``np.array_split``.
    """
    grid = np.asarray(sweep.grid(), dtype=np.float64)
    runs = {"up": [UP], "down": [DOWN], "both": [UP, DOWN]}[sweep.direction]
    n_chunks = min(sweep.chunks, grid.size)
    values, direction, chunks = [], [], []
    start = 0
    for sign in runs:
        run = grid if sign == UP else grid[::-1].copy()
        for block in np.array_split(run, n_chunks):
            chunks.append(Chunk(index=len(chunks), start=start, values=block, direction=sign))
            start += block.size
        values.append(run)
        direction.append(np.full(run.size, sign, dtype=np.int8))
    return SweepPlan(values=np.concatenate(values), direction=np.concatenate(direction),
                     both=len(runs) == 2, chunks=tuple(chunks))


def swept_omegas(cfg, values):
    """ω at each of the swept ``values`` (the value itself in a sweep of ω)."""
    if cfg.sweep.parameter == "omega":
        return np.asarray(values, dtype=np.float64)
    return np.full(len(values), cfg.parameters.omega)


__all__ = ["Chunk", "SweepPlan", "plan_sweep", "swept_omegas", "UP", "DOWN", "DIRECTION_NAMES"]
