"""Attractors along a parameter (numpy): the starts, the attractors of each value, and one identity per attractor.

Description
-----------
At every value of the parameter the same starts run (:func:`start_box`: a Halton sequence or a product grid over
a box of chosen state variables).  The attractors of one value are those of a basin map
(:func:`bevelsweep.analysis.attractors.identify`, the rules of docs/model.md §12), numbered by decreasing basin;
:class:`ValueAttractors` holds them and adds those that a *seed* reaches: a start on an attractor of a
neighbouring value (its last stroboscopic point), so that a motion whose basin no sample hit is still found, as
Attractors.jl's seeding from the previous parameter's attractors does.  Seeds never count in a basin fraction.

Across values (:func:`identities`) each attractor of value k is matched with one of value k − 1 by the distance of
their stroboscopic points (:func:`set_distance`, the Hausdorff distance on the model's active variables), not by
their labels: a motion keeps its identity through a grazing, where its label changes, and two motions sharing a
label are told apart by where they are.  The pairs are taken in order of increasing distance, each attractor at
most once (the greedy matching of Attractors.jl's ``MatchBySSSetDistance``), up to a distance limit; an attractor
left unmatched is a new identity.  Starts that diverge or fail are classes of their own, matched only with the
same class.

The basin fraction of an attractor is a binomial estimate from the S sampled starts: its standard error
sqrt(f (1 − f) / S) and the 95 % Wilson interval (:func:`binomial`), which stays informative for f = 0 (an
attractor found only by a seed) and f = 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics.integrator import IMPACT_COLS
from ..dynamics.status import Status
from .attractors import FAILED, UNBOUNDED, Attractor, AttractorMapper, Signature, identify, signature_of_result
from .classify import Motion
from .floquet import PeriodicOrbit, orbit_distance
from .point import LONG_SETTLE_PERIOD, NEAR
from .trajectory import SettleTest, Trajectory, active_columns

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..config import AttractorsConfig, Config
    from ..dynamics.kernel_tables import KernelTables
    from .result import PointResult

PRIMES = (2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43)  # the Halton bases, one per state variable
REPRESENTATIVE_POINTS = 128  # Γn points kept per attractor of a value: a periodic orbit's n, else the record's last
WILSON_Z = 1.959963984540054  # the 95 % two-sided normal quantile
SAMPLED = 0  # the round of an attractor a sampled start reached (seed rounds count from 1)


def halton(count: int, dims: int) -> np.ndarray:
    """The first ``count`` points (from index 1) of the Halton sequence in [0, 1)^dims, (count, dims).

    The radical inverse of the index in the first ``dims`` primes: a low-discrepancy sample, the same for every
    run, so that every value of the parameter runs the same starts (basin fractions then vary smoothly).
    """
    if dims > len(PRIMES):
        raise ValueError(f"at most {len(PRIMES)} dimensions")
    out = np.zeros((count, dims))
    for d, base in enumerate(PRIMES[:dims]):
        for i in range(count):
            k, f, x = i + 1, 1.0, 0.0
            while k:
                f /= base
                x += f * (k % base)
                k //= base
            out[i, d] = x
    return out


def start_box(a: AttractorsConfig) -> np.ndarray:
    """The starts of ``[attractors]`` in its box, (S, len(variables)): Halton points, or the product grid (the first
    variable varying slowest)."""
    low, high = np.asarray(a.low, dtype=float), np.asarray(a.high, dtype=float)
    if a.sampling == "grid":
        axes = [np.linspace(low[i], high[i], a.grid_points[i]) for i in range(len(a.variables))]
        return np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    return low + (high - low) * halton(a.starts, len(a.variables))


def binomial(count: np.ndarray, total: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(fraction, standard error, Wilson low, Wilson high) of ``count`` successes out of ``total`` trials (95 %)."""
    count = np.asarray(count, dtype=float)
    n = max(int(total), 1)
    f = count / n
    se = np.sqrt(f * (1.0 - f) / n)
    z2 = WILSON_Z ** 2
    centre = (f + z2 / (2 * n)) / (1 + z2 / n)
    half = WILSON_Z * np.sqrt(f * (1 - f) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    low = np.where(count <= 0, 0.0, np.clip(centre - half, 0.0, 1.0))  # the ends exact where f is
    high = np.where(count >= n, 1.0, np.clip(centre + half, 0.0, 1.0))
    return f, se, low, high


@dataclass
class StartRecord:
    """What one start (sampled or seed) reached, as kept by the main process: small, whatever the record length."""

    status: int
    motion: int
    label: str
    n: int
    p: int
    q: int
    tle: float
    impacts: tuple          # (drive-side impacts, back-side impacts) in the record
    outputs: dict           # the engineering outputs (bevelsweep.analysis.outputs.NAMES), dimensionless
    signature: Signature
    points: np.ndarray      # (k, 14) representative Γn points: the refined orbit, else the record's last ones
    whole: bool = True      # False: run without the engineering outputs (outputs NaN), all else as a whole run


def record_of(result: PointResult, columns: Sequence[int], whole: bool = True) -> StartRecord:
    """The :class:`StartRecord` of a start's :class:`~bevelsweep.analysis.result.PointResult` (``whole``: run
    with its engineering outputs)."""
    periodic = result.motion == Motion.PERIODIC and result.orbit.shape[0] > 0
    points = result.orbit if periodic else result.strobe[-REPRESENTATIVE_POINTS:]
    return StartRecord(status=int(result.status), motion=int(result.motion), label=str(result.label), n=int(result.n),
                       p=int(result.p), q=int(result.q), tle=float(result.tle),
                       impacts=(result.drive.shape[0] > 0, result.back.shape[0] > 0),
                       outputs={k: float(v) for k, v in result.outputs.items()},
                       signature=signature_of_result(result, columns), points=np.array(points, dtype=float),
                       whole=whole)


@dataclass(frozen=True)
class KnownOrbit:
    """A stable periodic orbit an earlier start of the same task reached, and that start's record."""

    orbit: PeriodicOrbit
    record: StartRecord

    @classmethod
    def of(cls, result: PointResult, record: StartRecord, omega: float) -> KnownOrbit | None:
        """The orbit of a start (at mesh frequency ``omega``) that ended on a Newton-refined, hence stable,
        periodic orbit; None for any other end."""
        if result.status != Status.OK or result.orbit.shape[0] == 0:
            return None
        strobe = np.array(result.orbit, dtype=float)
        orbit = PeriodicOrbit(state=strobe[-1].copy(), period=strobe.shape[0], multipliers=result.multipliers,
                              residual=result.orbit_residual, iterations=0, strobe=strobe,
                              impacts=np.zeros((0, IMPACT_COLS)), omega=omega)
        return cls(orbit=orbit, record=record)


def settles_on(cfg: Config, tables: KernelTables, state: np.ndarray, known: Sequence[KnownOrbit]) -> int:
    """The index in ``known`` of the orbit on which the converged transient from ``state`` settles, or −1.

    The transient is the one :func:`bevelsweep.analysis.point.simulate_point` runs (from t = 0, the settle
    test of ``[integration]``, at most ``max_transient_periods``) up to its first settling, with period n.  It
    is on a known orbit when that orbit's period divides n and the settled state lies within ``NEAR`` of it:
    where simulate_point would refine the orbit by Newton and accept it.  A state whose stroboscopic sequence
    has converged (the settle test) that close to a stable orbit is converging onto it, so the start ends on
    that attractor; Newton would only reproduce the orbit.  −1 (settled elsewhere, later, or never) leaves the
    start to simulate_point.
    """
    it = cfg.integration
    traj = Trajectory(cfg, state, tables, t0_period=0)
    settle = SettleTest(it.settle_tolerance, it.settle_min_periods, it.settle_cycles, LONG_SETTLE_PERIOD)
    part = traj.advance(it.max_transient_periods, settle=settle)
    if traj.status != Status.OK or not part.settled:
        return -1
    x, cols = traj.state[None, :], list(active_columns(cfg))
    for i, k in enumerate(known):
        if part.settled % k.orbit.period == 0 and orbit_distance(x, k.orbit, cols) <= NEAR:
            return i
    return -1


@dataclass
class Found:
    """An attractor of one value: how it is recognised, what its first start recorded, and how it was found."""

    attractor: Attractor    # its signature (as identify compares), first sampled start (−1: a seed), count
    record: StartRecord     # the run that stands for it: its first sampled start, or the seed that found it
    round: int = SAMPLED    # 0: reached by a sampled start; r: found by a seed of round r
    source: tuple = (-1, -1)  # a seed's (value index, attractor index) it started from

    @property
    def label(self) -> str:
        return self.attractor.label

    @property
    def outcome(self) -> str | None:
        return self.attractor.outcome

    def seed_state(self) -> np.ndarray | None:
        """Where a seed on this attractor starts at a neighbouring value: its last Γn point (None: no attractor)."""
        if self.outcome is not None or self.record.points.shape[0] == 0:
            return None
        return self.record.points[-1].copy()


@dataclass
class ValueAttractors:
    """The attractors of one parameter value: those of its sampled starts (by decreasing basin), then the seeds'."""

    found: list = field(default_factory=list)   # Found, by local index
    ids: np.ndarray = None                      # (S,) local index of each sampled start
    impacts: np.ndarray = None                  # (S, 2) bool: drive-side, back-side impacts in each start's record
    tolerance: float = 1e-4
    overlap: float = 0.5

    @classmethod
    def of_starts(cls, records: Sequence[StartRecord], *, tolerance: float, overlap: float) -> ValueAttractors:
        """The attractors of the sampled starts, identified in start order (as a basin map's)."""
        ids, atts = identify((r.signature for r in records), tolerance=tolerance, overlap=overlap)
        found = [Found(attractor=a, record=records[a.first]) for a in atts]
        impacts = np.array([r.impacts for r in records], dtype=bool).reshape(-1, 2)
        return cls(found=found, ids=ids, impacts=impacts, tolerance=tolerance, overlap=overlap)

    def mapper(self) -> AttractorMapper:
        return AttractorMapper(tolerance=self.tolerance, overlap=self.overlap,
                               attractors=[f.attractor for f in self.found])

    def add_seed(self, record: StartRecord, round_: int, source: tuple) -> int:
        """The local index of the attractor a seed reached; a new one (count 0) when it is none of them; −1 for a
        seed that diverged or failed (no attractor)."""
        if record.signature.outcome is not None:
            return -1
        i = self.mapper().match(record.signature)
        if i >= 0:
            return i
        self.found.append(Found(attractor=Attractor(signature=record.signature, first=-1, count=0),
                                record=record, round=round_, source=tuple(source)))
        return len(self.found) - 1

    @property
    def counts(self) -> np.ndarray:
        return np.array([f.attractor.count for f in self.found], dtype=np.int64)


def _points_of(f: Found, columns: Sequence[int]) -> np.ndarray:
    return f.record.points[:, list(columns)]


def set_distance(a: np.ndarray, b: np.ndarray) -> float:
    """The Hausdorff distance between two sets of points (rows), Euclidean: the farthest any point of either set
    lies from the other set."""
    d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2))
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def attractor_distance(a: Found, b: Found, columns: Sequence[int]) -> float:
    """:func:`set_distance` of two attractors' Γn points on ``columns``; 0 for two of the same outcome class
    (unbounded, failed), inf between an outcome class and anything else."""
    if a.outcome is not None or b.outcome is not None:
        return 0.0 if a.outcome == b.outcome else math.inf
    pa, pb = _points_of(a, columns), _points_of(b, columns)
    if pa.shape[0] == 0 or pb.shape[0] == 0:
        return math.inf
    return set_distance(pa, pb)


def match(previous: Sequence[Found], current: Sequence[Found], columns: Sequence[int],
          limit: float = 0.0) -> list[int]:
    """For each attractor of ``current``, the index of the one of ``previous`` it continues (−1: none).

    Greedy in increasing distance (ties: the lower current index, then the lower previous index), each attractor
    used once; a pair farther apart than ``limit`` (0: no limit) is not matched.
    """
    pairs = []
    for j, b in enumerate(current):
        for i, a in enumerate(previous):
            d = attractor_distance(a, b, columns)
            if math.isfinite(d) and (limit <= 0 or d <= limit):
                pairs.append((d, j, i))
    pairs.sort()
    out, used = [-1] * len(current), set()
    for _, j, i in pairs:
        if out[j] < 0 and i not in used:
            out[j] = i
            used.add(i)
    return out


def identities(values: Sequence[ValueAttractors | None], columns: Sequence[int],
               limit: float = 0.0) -> list[np.ndarray]:
    """The identity of every attractor of every value: (attractors,) int arrays, numbered in order of first
    appearance along the values; a value not computed (None) has none and breaks the matching there."""
    out, previous, next_id = [], None, 0
    for v in values:
        if v is None:
            out.append(np.zeros(0, dtype=np.int64))
            previous = None
            continue
        ids = np.empty(len(v.found), dtype=np.int64)
        links = match(previous[0].found, v.found, columns, limit) if previous is not None else [-1] * len(v.found)
        for j, i in enumerate(links):
            if i >= 0:
                ids[j] = previous[1][i]
            else:
                ids[j] = next_id
                next_id += 1
        out.append(ids)
        previous = (v, ids)
    return out


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The (first, last) indices of each run of True in a 1-d mask."""
    mask = np.asarray(mask, dtype=bool)
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def coexistence(exists: np.ndarray, real: np.ndarray) -> list[tuple[int, int, tuple]]:
    """The stretches of values where two or more attractors exist: (first, last, identities) for each maximal run
    of values with the same set of two or more; ``exists`` (values, identities) bool, ``real`` (identities,) bool
    (False for the unbounded and failed classes, which do not count)."""
    out = []
    sets = [tuple(int(i) for i in np.flatnonzero(row & real)) for row in np.asarray(exists, dtype=bool)]
    k = 0
    while k < len(sets):
        j = k
        while j + 1 < len(sets) and sets[j + 1] == sets[k]:
            j += 1
        if len(sets[k]) >= 2:
            out.append((k, j, sets[k]))
        k = j + 1
    return out


__all__ = ["halton", "start_box", "binomial", "StartRecord", "record_of", "Found", "ValueAttractors", "set_distance",
           "attractor_distance", "match", "identities", "runs", "coexistence", "REPRESENTATIVE_POINTS", "SAMPLED",
           "UNBOUNDED", "FAILED"]
