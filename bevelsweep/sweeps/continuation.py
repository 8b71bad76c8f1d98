"""Continuation along a sweep: chains of points, each from its predecessor, and the repair that joins chunks.

Description
-----------
A sweep with ``continuation = true`` is one chain in run order (the up rows, then the down rows for
``direction = "both"``): every point starts from the final state of the last point before it whose
run succeeded (:data:`START_PREDECESSOR`, or :data:`START_RESTART` after a failed point); only the
first point of the chain starts from ``[initial]`` (:data:`START_INITIAL`).

To run the chain in parallel it is cut into chunks that start *speculatively*: chunk k > 0 first
runs from ``[initial]``, as if it had no predecessor.  Once chunk k − 1 is final, chunk k is
*repaired* (:func:`repair`): its points are re-run from the final state of chunk k − 1, one after
the other, until a point reaches the same settled periodic orbit as its speculative twin
(:func:`rejoins`); the re-run points replace the speculative ones, and the rest of the chunk,
continued from a state on that orbit, stands.  Where the chain crosses a chunk boundary on a periodic
orbit the speculative run found (almost everywhere), the repair is one point; through chaotic or
quasi-periodic stretches, and where attractors coexist, it re-runs the chunk until the two runs meet
on a periodic orbit again (on a chaotic attractor the two runs are in different states, and the
next points may settle differently where a periodic orbit coexists with the chaos).

What the results then depend on: the chunks decide which of the points after a repair were continued
from the true predecessor and which from its speculative twin on the same periodic orbit, whose
states agree to :data:`SAME_ORBIT` (relative).  So the points agree with the one-chain run in their
label (but where that 1e-4 decides a basin), periodic points in their stroboscopic points (to the
Newton tolerance of their refined orbits), chaotic and quasi-periodic ones in their class, not their
individual section points.  For a given ``chunks`` the results are bit-identical whatever the number
of jobs or the backend.
"""

from dataclasses import dataclass

import numpy as np

from ..analysis.classify import START_INITIAL, START_PREDECESSOR, START_RESTART, Motion
from ..analysis.point import active_columns, model_tables, simulate_point
from ..errors import Status

SAME_ORBIT = 1e-4  # relative distance under which two periodic orbits of one label are the same attractor
BOX_OVERLAP = 0.5  # least overlap (of the smaller box, per axis) of two Γn clouds of one class on the same attractor

TABLE_PARAMETERS = ("mu_d", "mu_k")  # swept parameters that change the mesh tables


@dataclass(frozen=True)
class Signature:
    """What identifies the attractor a point reached: class, label, and its Γn points or their box."""

    status: int
    motion: int
    label: str
    points: np.ndarray  # periodic: the n distinct stroboscopic points (active columns); else the box (2, k)


def signature_of(status, motion, label, n, strobe, columns):
    """The :class:`Signature` of a point from what a file or a :class:`PointResult` holds."""
    pts = np.asarray(strobe, dtype=float).reshape(-1, 14)[:, list(columns)]
    if motion == Motion.PERIODIC and n > 0 and pts.shape[0] >= n:
        points = pts[-n:]
    elif pts.shape[0]:
        points = np.stack([pts.min(axis=0), pts.max(axis=0)])
    else:
        points = np.zeros((0, len(columns)))
    return Signature(status=int(status), motion=int(motion), label=str(label), points=points)


def signature(result, cfg):
    return signature_of(result.status, result.motion, result.label, result.n, result.strobe, active_columns(cfg))


def same_attractor(a, b):
    """Whether two points of the same parameter value reached the same attractor.

    Same status, class and label; periodic: every point of one orbit within :data:`SAME_ORBIT` of a
    point of the other (relative to 1 + max |x|); other classes: Γn boxes that overlap by at least
    :data:`BOX_OVERLAP` of the smaller one along every axis.
    """
    if (a.status, a.motion, a.label) != (b.status, b.motion, b.label):
        return False
    if a.status != Status.OK or a.points.shape[0] == 0 or b.points.shape[0] == 0:
        return a.points.shape == b.points.shape
    if a.motion == Motion.PERIODIC:
        if a.points.shape != b.points.shape:
            return False
        scale = 1.0 + max(float(np.max(np.abs(a.points))), float(np.max(np.abs(b.points))))
        d = np.abs(a.points[:, None, :] - b.points[None, :, :]).max(axis=2)
        return bool(d.min(axis=1).max() <= SAME_ORBIT * scale and d.min(axis=0).max() <= SAME_ORBIT * scale)
    lo = np.maximum(a.points[0], b.points[0])
    hi = np.minimum(a.points[1], b.points[1])
    width = np.minimum(a.points[1] - a.points[0], b.points[1] - b.points[0])
    return bool(np.all(hi - lo >= BOX_OVERLAP * width - 1e-12 * (1.0 + np.abs(hi))))


def rejoins(a, b):
    """Whether a repaired point has rejoined the speculative run: the same *settled periodic* attractor.

    A match on a chaotic or quasi-periodic attractor is not enough: the two runs then continue from
    different states on it, and where a periodic orbit coexists with the chaos the next points can
    settle on either; only on a periodic orbit are the two states the same (to :data:`SAME_ORBIT`).
    """
    return a.motion == Motion.PERIODIC and same_attractor(a, b)


def after(results, state, code):
    """The (state, start code) the point after ``results`` starts from, given the (state, code) they started from.

    The final state of the last point that ran without failure; START_RESTART after a failed point,
    START_INITIAL (state None) when none has succeeded yet.
    """
    for r in results:
        if r.status == Status.OK:
            state, code = r.final_state, START_PREDECESSOR
        else:
            code = START_RESTART if state is not None else START_INITIAL
    return state, code


def _transient(cfg, state):
    """The transient argument of :func:`simulate_point` for a point starting from ``state`` (None: [initial])."""
    it, sw = cfg.integration, cfg.sweep
    if it.transient_mode == "converged":
        return None  # until settled, at most max_transient_periods
    if state is None and sw.continuation:
        return sw.chunk_transient_periods  # no predecessor to start from
    return it.transient_periods


def _point(cfg, value, state, code, tables):
    point = cfg.replace_parameter(cfg.sweep.parameter, float(value))
    r = simulate_point(point, state, tables=tables if tables is not None else model_tables(point),
                       transient=_transient(cfg, state), t0_period=0)
    r.start = code
    return r


def run_points(cfg, values, state=None, code=START_INITIAL, *, tables=None):
    """Consecutive points of the sweep of ``cfg``, each from its predecessor (``[sweep] continuation``).

    Parameters
    ----------
    cfg : Config
    values : ndarray, the values of ``[sweep] parameter`` in run order
    state : ndarray (14,), optional, the state the first point starts from (None: ``[initial]``)
    code : int, where that state came from (START_*), stored with the first point
    tables : KernelTables, optional, the tables of every point (when the swept parameter does not
        change them); default: those of each point

    Returns
    -------
    list of PointResult, one per value, ``start`` set
    """
    results = []
    for value in values:
        if not cfg.sweep.continuation:
            state, code = None, START_INITIAL
        r = _point(cfg, value, state, code, tables)
        results.append(r)
        state, code = after([r], state, code)
    return results


def repair(cfg, values, state, code, signatures, *, tables=None):
    """Re-run the points of a speculative chunk from its predecessor's state until one rejoins the chunk.

    Runs ``values`` in order from (``state``, ``code``), as :func:`run_points` does, and stops after the
    first point that reaches the same settled periodic orbit as its speculative twin (:func:`rejoins`;
    ``signatures``, one per value).

    Returns
    -------
    list of PointResult: the re-run points, the matching one last (all of them if none matches)
    """
    results = []
    for value, twin in zip(values, signatures):
        r = _point(cfg, value, state, code, tables)
        results.append(r)
        state, code = after([r], state, code)
        if rejoins(signature(r, cfg), twin):
            break
    return results


__all__ = ["Signature", "signature", "signature_of", "same_attractor", "rejoins", "after", "run_points", "repair",
           "SAME_ORBIT", "TABLE_PARAMETERS", "START_INITIAL", "START_PREDECESSOR", "START_RESTART"]
