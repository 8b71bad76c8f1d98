"""The plan of a run: its rows (one per point), its chains and its contiguous chunks.

*A sweep* runs ``[sweep]``'s grid up, down (reversed), or up and then down (the down rows after the up rows): one
chain, each direction cut into ``min(chunks, points)`` blocks by ``np.array_split``, a cut that never depends on the
number of workers, so the file is the same for any ``jobs``.  *A plane* (``[plane] parameter``) is such a sweep per
outer value, one chain each, outer row after outer row (row o·D·I + d·I + k for direction d of D and run position k
of I).  *A basin map* (``[basins]``) is a grid of independent starts, the first axis varying slowest (row i·N₂ + j),
cut into ``[basins] chunks`` blocks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..config import Config, PlaneConfig, SweepConfig

UP, DOWN = 1, -1  # /sweep/direction values
START_AXIS = "start"  # the name of the row axis of a basin map's /sweep table (the index of each start)
DIRECTION_NAMES = {UP: "up", DOWN: "down"}


@dataclass(frozen=True, eq=False)
class Chunk:
    """A contiguous block of rows of the sweep, run as consecutive pieces (a chain inside it)."""

    index: int            # row of /chunks
    start: int            # first row in /sweep
    values: np.ndarray    # the swept values, in run order
    direction: int        # UP or DOWN
    chain: int = 0        # the first row of the chain the chunk belongs to
    outer: float = None   # the outer parameter's value (a plane), else None

    @property
    def stop(self) -> int:
        return self.start + self.values.size

    @property
    def opens_chain(self) -> bool:  # no predecessor to agree with
        return self.start == self.chain


@dataclass(frozen=True, eq=False)
class PlaneGrid:
    """Where each point of a plane lies: the outer and inner grids, the directions, and the row of each point."""

    outer_parameter: str
    outer: np.ndarray       # (O,) the outer values, in the order given
    inner: np.ndarray       # (I,) the [sweep] grid, in the order given
    directions: np.ndarray  # (D,) int8: UP, DOWN, or both
    row: np.ndarray         # (D, O, I) int64: the /sweep row of each grid point


@dataclass(frozen=True, eq=False)
class BasinGrid:
    """The starts of a basin map: two state variables on a product grid, the others at a base state."""

    variables: tuple        # the two names of STATE_NAMES
    columns: tuple          # their indices in the state
    axes: tuple             # two ndarrays, the values along each axis
    base: np.ndarray        # (14,) the state of the other variables ([initial])

    @property
    def shape(self) -> tuple[int, int]:
        return (self.axes[0].size, self.axes[1].size)

    def states(self, start: int, stop: int) -> np.ndarray:
        """The initial states of rows ``start`` .. ``stop − 1``, (stop − start, 14)."""
        rows = np.arange(start, stop)
        out = np.repeat(self.base[None, :], rows.size, axis=0)
        out[:, self.columns[0]] = self.axes[0][rows // self.shape[1]]
        out[:, self.columns[1]] = self.axes[1][rows % self.shape[1]]
        return out


@dataclass(frozen=True, eq=False)
class SweepPlan:
    """The rows of a run and their chunks."""

    values: np.ndarray          # (rows,) the swept value of each row (a basin map: the parameter's, every row)
    direction: np.ndarray       # (rows,) int8, UP or DOWN
    both: bool                  # both directions are run
    chunks: tuple               # Chunk, in row order
    parameter: str = "omega"    # what ``values`` are: the swept parameter, or START_AXIS
    chained: bool = True        # each row of a chain starts from the final state of the row before
    plane: PlaneGrid = None     # a plane: its grid
    basins: BasinGrid = None    # a basin map: its starts

    @property
    def rows(self) -> int:
        return self.values.size

    @property
    def chunk_start(self) -> np.ndarray:
        return np.array([c.start for c in self.chunks], dtype=np.int64)

    @property
    def chunk_stop(self) -> np.ndarray:
        return np.array([c.stop for c in self.chunks], dtype=np.int64)

    @property
    def chunk_chain(self) -> np.ndarray:
        return np.array([c.chain for c in self.chunks], dtype=np.int64)

    def following(self, chunk: Chunk, stop: int) -> float | None:
        """The value the chain of ``chunk`` runs after its row ``stop`` − 1: the next row of the chunk, or the first
        of the next chunk when that continues the chain in the same direction; None at the end of a direction's
        run (the turn of ``direction = "both"``, a plane row's end, the sweep's end)."""
        if stop < chunk.stop:
            return float(self.values[stop])
        nxt = self.chunks[chunk.index + 1] if chunk.index + 1 < len(self.chunks) else None
        return float(nxt.values[0]) if nxt and nxt.chain == chunk.chain and nxt.direction == chunk.direction else None

    @property
    def grid(self) -> PlaneGrid | BasinGrid | None:
        """A plane's or basin map's grid (None for a sweep)."""
        return self.plane if self.plane is not None else self.basins

    @property
    def kind(self) -> str:
        """The kind of its file: "sweep", "plane" or "basins"."""
        return "plane" if self.plane is not None else "basins" if self.basins is not None else "sweep"

    @property
    def validate(self) -> bool:
        """Chunks start speculatively and need a repair (chains across chunks)."""
        return self.chained and not all(c.opens_chain for c in self.chunks)


def _chains(grid, runs, n_chunks, start, index, outer=None):
    """The rows (values, direction) and chunks of one chain: the grid run in each direction of ``runs``."""
    values, direction, chunks = [], [], []
    chain = start
    for sign in runs:
        run = grid if sign == UP else grid[::-1].copy()
        for block in np.array_split(run, n_chunks):
            chunks.append(Chunk(index=index + len(chunks), start=start, values=block, direction=sign, chain=chain,
                                outer=outer))
            start += block.size
        values.append(run)
        direction.append(np.full(run.size, sign, dtype=np.int8))
    return values, direction, chunks


RUNS = {"up": (UP,), "down": (DOWN,), "both": (UP, DOWN)}  # the directions of [sweep] direction, in run order


def plan_sweep(sweep: SweepConfig, plane: PlaneConfig | None = None) -> SweepPlan:
    """The rows and chunks of ``[sweep]``, and of every outer row of ``[plane]`` when it is enabled."""
    grid = np.asarray(sweep.grid(), dtype=np.float64)
    runs = RUNS[sweep.direction]
    n_chunks = min(sweep.chunks, grid.size)
    outer = np.asarray(plane.grid(), dtype=np.float64) if plane is not None and plane.enabled else None
    values, direction, chunks = [], [], []
    for o in ([None] if outer is None else outer):
        v, d, c = _chains(grid, runs, n_chunks, sum(x.size for x in values), len(chunks),
                          None if o is None else float(o))
        values += v
        direction += d
        chunks += c
    common = dict(values=np.concatenate(values), direction=np.concatenate(direction), both=len(runs) == 2,
                  chunks=tuple(chunks), parameter=sweep.parameter, chained=sweep.continuation)
    if outer is None:
        return SweepPlan(**common)
    size, dirs = grid.size, len(runs)
    row = np.empty((dirs, outer.size, size), dtype=np.int64)
    for d, sign in enumerate(runs):
        k = np.arange(size) if sign == UP else size - 1 - np.arange(size)  # run position of each grid value
        row[d] = (np.arange(outer.size)[:, None] * dirs + d) * size + k[None, :]
    return SweepPlan(**common, plane=PlaneGrid(outer_parameter=plane.parameter, outer=outer, inner=grid,
                                               directions=np.array(runs, dtype=np.int8), row=row))


def plan_basins(cfg: Config) -> SweepPlan:
    """The starts of ``[basins]`` at the parameter point of ``cfg``, cut into ``[basins] chunks`` blocks.

    ``values`` holds the index of each start (row i·N₂ + j), :data:`START_AXIS` the name of that axis.
    """
    from ..config import STATE_NAMES

    b = cfg.basins
    grid = BasinGrid(variables=tuple(b.variables), columns=tuple(STATE_NAMES.index(v) for v in b.variables),
                     axes=b.axes(), base=cfg.initial.state(cfg.parameters))
    index = np.arange(b.size, dtype=np.float64)
    chunks, start = [], 0
    for block in np.array_split(index, min(b.chunks, b.size)):
        chunks.append(Chunk(index=len(chunks), start=start, values=block, direction=UP, chain=start))
        start += block.size
    return SweepPlan(values=index, direction=np.full(b.size, UP, dtype=np.int8), both=False, chunks=tuple(chunks),
                     parameter=START_AXIS, chained=False, basins=grid)


def plan_of(cfg: Config) -> SweepPlan:
    """The plan of ``bevelsweep run`` for ``cfg``: a sweep, or a plane when ``[plane] parameter`` is set."""
    return plan_sweep(cfg.sweep, cfg.plane)


def chunk_config(cfg: Config, plan: SweepPlan, chunk: Chunk) -> Config:
    """The configuration of the points of ``chunk``: ``cfg`` with the outer parameter of a plane set."""
    if plan.plane is None:
        return cfg
    return cfg.replace_parameter(plan.plane.outer_parameter, chunk.outer)


ROW_MEMORY = 1500  # bytes of the run's memory per row (plan, chunks, bookkeeping, the /sweep table read back)
ROW_FILE = 400     # bytes of the file per row (/sweep)
PERIOD_FILE = 144  # bytes of the file per recorded period of a point (a Γn row: 14 states, row, time; its TLE)


def plan_size(cfg: Config, rows: int, piece_points: int) -> tuple[int, int]:
    """(bytes in memory, bytes on disk) a run of ``rows`` points of ``cfg`` needs, estimated before anything is
    allocated: a Γn row per recorded period of every point, twice at the end (the parts and the rebuilt file);
    the rows' bookkeeping and a piece of ``piece_points`` points in a worker and in this process."""
    periods = cfg.integration.record_periods
    if cfg.integration.transient_mode == "converged":
        periods = min(periods, cfg.integration.settled_record_periods)
    disk = 2 * rows * (ROW_FILE + periods * PERIOD_FILE)
    longest = max(cfg.integration.record_periods, cfg.integration.unsettled_record)
    memory = rows * ROW_MEMORY + 2 * min(rows, piece_points) * longest * PERIOD_FILE
    return memory, disk


def swept_omegas(cfg: Config, values: Sequence[float]) -> np.ndarray:
    """ω at each of the swept ``values`` (the value itself in a sweep of ω; mapped in a sweep of physical inputs)."""
    from ..gear.physical import resolve

    name = cfg.sweep.parameter
    if name == "omega":
        return np.asarray(values, dtype=np.float64)
    if name.startswith("physical."):
        return np.array([resolve(cfg.replace_parameter(name, float(v))).parameters.omega for v in values])
    return np.full(len(values), resolve(cfg).parameters.omega)


def plan_omegas(cfg: Config, plan: SweepPlan) -> np.ndarray:
    """ω at every row of ``plan``."""
    if plan.plane is not None and plan.plane.outer_parameter == "omega":
        return np.repeat(plan.plane.outer, plan.rows // plan.plane.outer.size)
    if plan.basins is not None:
        return np.full(plan.rows, cfg.parameters.omega)
    return swept_omegas(cfg, plan.values)
