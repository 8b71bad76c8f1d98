"""Which attractor a motion is on: signatures of motions, when two are the same, and the attractors of a grid (numpy).

Description
-----------
The *signature* of a point's motion (:class:`Signature`) is what identifies its attractor: its status,
its motion class and n-p-q label, its impact signature (drive-side and back-side impacts present or
not) and its stroboscopic points Γn on the model's active variables — for a periodic motion the n
points of its Newton-refined orbit (a record that ends while still converging onto the orbit can lie
1e-3 from it), for any other motion the bounding box of its Γn points.

Two motions of the same parameter point are on the same attractor (:func:`same_attractor`) when they
have the same status, class, label and impact signature, and

- periodic: every point of either orbit lies within ``tolerance`` of a point of the other, in the
  max norm relative to 1 + max |x| (the two n-point sets match, whatever the phase);
- any other class (quasi-periodic, chaotic, long period, not settled): their boxes overlap, along every
  variable, by at least ``overlap`` of the smaller box's width;
- unbounded (diverged) or failed: always (a class of its own each).

An :class:`AttractorMapper` turns signatures into attractor ids and remembers the attractors it found,
as the mappers of Attractors.jl do: a signature matching none of them starts a new one.  For a
non-periodic attractor the box it is compared with is the union of the boxes of its members so far.
:func:`identify` maps a whole grid in its row order, so the result depends on the signatures alone,
and numbers the attractors by decreasing basin size (ties: the first row reached).  Basin fractions
(:func:`basin_fractions`) are the share of starts of each id.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics.status import Status
from .classify import Motion

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping, Sequence

    from ..config import Config
    from .point import PointResult

SAME_ORBIT = 1e-4  # relative distance under which two periodic orbits of one label are the same attractor
BOX_OVERLAP = 0.5  # least overlap (of the smaller box, per axis) of two Γn clouds of one class on the same attractor

UNBOUNDED, FAILED = "unbounded", "failed"  # the classes of starts that reach no attractor


@dataclass(frozen=True)
class Signature:
    """What identifies the attractor a point reached: class, label, impacts, and its Γn points or their box."""

    status: int
    motion: int
    label: str
    points: np.ndarray   # periodic: the n distinct stroboscopic points (active columns); else the box (2, k)
    impacts: tuple = ()  # (drive-side impacts, back-side impacts) present; () when not compared

    @property
    def outcome(self) -> str | None:
        """UNBOUNDED, FAILED, or None for a motion that ran to the end."""
        if self.status == Status.OK:
            return None
        return UNBOUNDED if self.status == Status.DIVERGED else FAILED


def signature_of(status: int, motion: int, label: str, n: int, strobe: np.ndarray, columns: Sequence[int],
                 impacts: Sequence[bool] = ()) -> Signature:
    """The :class:`Signature` of a point from what a file or a :class:`PointResult` holds.

    Parameters
    ----------
    status, motion, label, n : the point's status, motion class, label and period (0: none)
    strobe : ndarray (m, 14), its stroboscopic points in time order
    columns : sequence of int, the model's active state variables
    impacts : (bool, bool), optional, drive-side and back-side impacts present (not compared if omitted)
    """
    pts = np.asarray(strobe, dtype=float).reshape(-1, 14)[:, list(columns)]
    if motion == Motion.PERIODIC and n > 0 and pts.shape[0] >= n:
        points = pts[-n:]
    elif pts.shape[0]:
        points = np.stack([pts.min(axis=0), pts.max(axis=0)])
    else:
        points = np.zeros((0, len(columns)))
    return Signature(status=int(status), motion=int(motion), label=str(label), points=points,
                     impacts=tuple(bool(i) for i in impacts))


def signature_of_result(result: PointResult, columns: Sequence[int]) -> Signature | None:
    """The :class:`Signature` a basin map gives a :class:`~bevelsweep.analysis.point.PointResult`: a periodic motion by
    the points of its Newton-refined orbit (``result.orbit``), any other by its Γn box; with its impact signature."""
    periodic = result.motion == Motion.PERIODIC and result.orbit.shape[0] > 0
    return signature_of(result.status, result.motion, result.label, result.n,
                        result.orbit if periodic else result.strobe, columns,
                        impacts=(result.drive.shape[0] > 0, result.back.shape[0] > 0))


def same_attractor(a: Signature, b: Signature, *, tolerance: float = SAME_ORBIT, overlap: float = BOX_OVERLAP) -> bool:
    """Whether two points of the same parameter value reached the same attractor (see the module description).

    Same status, class, label (and impact signature when both carry one); periodic: every point of one
    orbit within ``tolerance`` of a point of the other (relative to 1 + max |x|); other classes: Γn boxes
    that overlap by at least ``overlap`` of the smaller one along every axis.
    """
    if (a.status, a.motion, a.label) != (b.status, b.motion, b.label):
        return False
    if a.impacts and b.impacts and a.impacts != b.impacts:
        return False
    if a.status != Status.OK or a.points.shape[0] == 0 or b.points.shape[0] == 0:
        return a.points.shape == b.points.shape
    if a.motion == Motion.PERIODIC:
        if a.points.shape != b.points.shape:
            return False
        scale = 1.0 + max(float(np.max(np.abs(a.points))), float(np.max(np.abs(b.points))))
        d = np.abs(a.points[:, None, :] - b.points[None, :, :]).max(axis=2)
        return bool(d.min(axis=1).max() <= tolerance * scale and d.min(axis=0).max() <= tolerance * scale)
    lo = np.maximum(a.points[0], b.points[0])
    hi = np.minimum(a.points[1], b.points[1])
    width = np.minimum(a.points[1] - a.points[0], b.points[1] - b.points[0])
    return bool(np.all(hi - lo >= overlap * width - 1e-12 * (1.0 + np.abs(hi))))


@dataclass
class Attractor:
    """An attractor found by a mapper: the signature it is compared with, its first start, its starts."""

    signature: Signature  # periodic: the first start's orbit; else the union of its members' boxes
    first: int            # the first row (start) that reached it
    count: int = 0        # starts that reached it
    outcome: str = None   # UNBOUNDED or FAILED for those classes, None for an attractor

    @property
    def label(self) -> str:
        return self.outcome or self.signature.label


@dataclass
class AttractorMapper:
    """Turns the signature of a start's motion into an attractor id, remembering the attractors it found.

    Parameters
    ----------
    tolerance : float, the periodic-orbit tolerance of :func:`same_attractor`
    overlap : float, the box overlap of :func:`same_attractor`
    """

    tolerance: float = SAME_ORBIT
    overlap: float = BOX_OVERLAP
    attractors: list = field(default_factory=list)

    def match(self, sig: Signature) -> int:
        """The id of the attractor ``sig`` is on, or -1 if it is on none found so far (nothing is recorded)."""
        outcome = sig.outcome
        for i, att in enumerate(self.attractors):
            if outcome is not None or att.outcome is not None:
                if outcome == att.outcome:
                    return i
                continue
            if same_attractor(sig, att.signature, tolerance=self.tolerance, overlap=self.overlap):
                return i
        return -1

    def __call__(self, sig: Signature, row: int) -> int:
        """The id of the attractor of ``sig``, the start of row ``row``; a new attractor if none matches."""
        i = self.match(sig)
        if i < 0:
            self.attractors.append(Attractor(signature=sig, first=row, outcome=sig.outcome))
            i = len(self.attractors) - 1
        att = self.attractors[i]
        att.count += 1
        if att.outcome is None and att.signature.motion != Motion.PERIODIC and sig.points.shape[0] == 2:
            box = att.signature.points
            union = np.stack([np.minimum(box[0], sig.points[0]), np.maximum(box[1], sig.points[1])])
            att.signature = Signature(status=att.signature.status, motion=att.signature.motion,
                                      label=att.signature.label, points=union, impacts=att.signature.impacts)
        return i


def identify(signatures: Iterable[Signature | None], *, tolerance: float = SAME_ORBIT,
             overlap: float = BOX_OVERLAP) -> tuple[np.ndarray, list[Attractor]]:
    """The attractor of every start of a grid, in row order, numbered by decreasing basin size.

    Parameters
    ----------
    signatures : iterable of Signature or None, one per row (None: a start not computed, id −1); read once, in
        order (a generator keeps the memory flat)
    tolerance, overlap : as :func:`same_attractor`

    Returns
    -------
    ids : ndarray (rows,) of int, the attractor of each row (−1 where not computed)
    attractors : list of Attractor, indexed by id
    """
    mapper = AttractorMapper(tolerance=tolerance, overlap=overlap)
    ids = np.fromiter((-1 if sig is None else mapper(sig, row) for row, sig in enumerate(signatures)), dtype=np.int64)
    found = mapper.attractors
    order = sorted(range(len(found)), key=lambda i: (-found[i].count, found[i].first))
    renumber = np.empty(len(order) + 1, dtype=np.int64)
    renumber[np.array(order, dtype=np.int64)] = np.arange(len(order))
    renumber[-1] = -1
    return renumber[ids], [found[i] for i in order]


RECHECK_TIGHTER = 100.0  # a start next to a basin boundary is run again at tolerances this much tighter


def boundary_starts(ids: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The rows of a grid of starts next to a basin boundary: a grid neighbour (up, down, left, right) reached
    another attractor.

    ``ids`` holds the attractor of each start in row order (row i·N₂ + j for the grid ``shape`` = (N₁, N₂);
    −1: not computed, never a boundary).  Returns the sorted row indices.  The attractor of such a start is the
    one most sensitive to the integration error (the issue's (0.75, 2.0) at ω = 0.8 is 1-1-0 at rtol 1e-8 and
    3-2-0 at 1e-10 and 1e-12), so the basin map runs them again at :func:`recheck_config`'s tolerances
    (:func:`bevelsweep.sweeps.basins.run_basins`).
    """
    g = np.asarray(ids).reshape(shape)
    edge = np.zeros(g.shape, dtype=bool)
    down = (g[1:, :] != g[:-1, :]) & (g[1:, :] >= 0) & (g[:-1, :] >= 0)
    edge[1:, :] |= down
    edge[:-1, :] |= down
    across = (g[:, 1:] != g[:, :-1]) & (g[:, 1:] >= 0) & (g[:, :-1] >= 0)
    edge[:, 1:] |= across
    edge[:, :-1] |= across
    return np.flatnonzero(edge.ravel())


def recheck_config(cfg: Config) -> Config:
    """``cfg`` with ``rtol`` and ``atol`` RECHECK_TIGHTER times smaller (rtol not below 1e-14, the config's bound)."""
    from dataclasses import replace

    it = cfg.integration
    tighter = replace(it, rtol=max(it.rtol / RECHECK_TIGHTER, 1e-14), atol=it.atol / RECHECK_TIGHTER)
    return replace(cfg, integration=tighter)


def basin_fractions(ids: np.ndarray, count: int | None = None) -> np.ndarray:
    """Share of the computed starts (id >= 0) that reach each attractor id 0 .. count − 1."""
    ids = np.asarray(ids).ravel()
    ids = ids[ids >= 0]
    count = int(ids.max()) + 1 if count is None and ids.size else (count or 0)
    if ids.size == 0:
        return np.zeros(count)
    return np.bincount(ids, minlength=count)[:count] / ids.size


__all__ = ["Signature", "signature_of", "signature_of_result", "same_attractor", "Attractor", "AttractorMapper", "identify",
           "basin_fractions", "boundary_starts", "recheck_config", "SAME_ORBIT", "BOX_OVERLAP",
           "UNBOUNDED", "FAILED", "RECHECK_TIGHTER"]
