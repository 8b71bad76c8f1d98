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


ROW_MEMORY = 1500  # bytes of the run's memory per row (plan, chunks, bookkeeping, the /sweep table read back)
ROW_FILE = 400     # bytes of the file per row (/sweep)
PERIOD_FILE = 144  # bytes of the file per recorded period of a point (a Γn row: 14 states, row, time; its TLE)


def rows_of(sweep):
    """The rows of ``[sweep]``, counted without building the grid."""
    points = len(sweep.values) if sweep.values else sweep.points
    return points * (2 if sweep.direction == "both" else 1)


def sweep_size(cfg, piece_points):
    """(bytes in memory, bytes on disk) a sweep of ``cfg`` needs, estimated before anything is allocated.

    The file holds a Γn row per recorded period of every point (fewer for a point that fails or settles
    early), written twice over at the end (the part files and the rebuilt file side by side); memory holds
    the rows' bookkeeping and a piece of ``piece_points`` points in a worker and in this process.
    """
    rows = rows_of(cfg.sweep)
    periods = cfg.integration.record_periods
    if cfg.integration.transient_mode == "converged":
        periods = min(periods, cfg.integration.settled_record_periods)
    disk = 2 * rows * (ROW_FILE + periods * PERIOD_FILE)
    memory = rows * ROW_MEMORY + 2 * min(rows, piece_points) * cfg.integration.record_periods * PERIOD_FILE
    return memory, disk


def swept_omegas(cfg, values):
    """ω at each of the swept ``values`` (the value itself in a sweep of ω)."""
    if cfg.sweep.parameter == "omega":
        return np.asarray(values, dtype=np.float64)
    return np.full(len(values), cfg.parameters.omega)


__all__ = ["Chunk", "SweepPlan", "plan_sweep", "rows_of", "sweep_size", "swept_omegas", "UP", "DOWN",
           "DIRECTION_NAMES"]
