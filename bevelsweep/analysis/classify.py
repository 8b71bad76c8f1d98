"""n-p-q labels and motion classes from section points (numpy only).

Description
-----------
The period n is the smallest n <= ``max_period`` for which every stroboscopic point of the
recorded window repeats after n mesh periods:

    max_i ||Γn_{i+n} − Γn_i||_∞  <=  tolerance · (1 + max_i ||Γn_i||_∞),

the maximum taken over the last ``3·max_period`` points (or the whole window if shorter)
and the norm over the state variables of the model (the two torsional variables in the
torsional model).  p and q are the numbers of drive-side impacts (x_n crossing D upward) and
back-side impacts (x_n crossing −D downward) in the last n mesh periods.  When no period is
found, n = 0, p and q are the impact counts of the whole recorded window, and the motion is
chaotic if the top Lyapunov exponent exceeds ``chaos_threshold``, quasi-periodic if it does
not, aperiodic if no exponent was computed.
"""

from enum import IntEnum

import numpy as np


class Motion(IntEnum):
    """Motion class of a point (stored as ``/sweep/motion``)."""

    PERIODIC = 0
    QUASIPERIODIC = 1
    CHAOTIC = 2
    UNBOUNDED = 3
    FAILED = 4
    APERIODIC = 5


MOTION_NAMES = {
    Motion.PERIODIC: "periodic",
    Motion.QUASIPERIODIC: "quasi-periodic",
    Motion.CHAOTIC: "chaotic",
    Motion.UNBOUNDED: "unbounded",
    Motion.FAILED: "failed",
    Motion.APERIODIC: "aperiodic",
}


def find_period(strobe, max_period, tolerance, columns=None):
    """Smallest period n of the stroboscopic sequence ``strobe`` (rows in time order), or 0.

    Parameters
    ----------
    strobe : ndarray, shape (m, n_state)
        Stroboscopic points, one per mesh period.
    max_period : int
        Largest period looked for.
    tolerance : float
        Relative tolerance on the distance between points (see the module description).
    columns : sequence of int, optional
        State variables compared (default: all).
    """
    pts = np.asarray(strobe, dtype=float)
    if columns is not None:
        pts = pts[:, list(columns)]
    m = pts.shape[0]
    if m < 2 or not np.all(np.isfinite(pts)):
        return 0
    window = min(m, 3 * max_period)
    w = pts[m - window:]
    scale = 1.0 + np.max(np.abs(w))
    for n in range(1, max_period + 1):
        if window - n < max(n, 1):
            break
        if np.max(np.abs(w[n:] - w[:-n])) <= tolerance * scale:
            return n
    return 0


def count_in_last(times, t_end, span):
    """Number of event times in the half-open window (t_end − span, t_end]."""
    times = np.asarray(times)
    eps = 1e-9 * max(1.0, abs(t_end))
    return int(np.count_nonzero((times > t_end - span + eps) & (times <= t_end + eps)))


def label_runs(labels, done):
    """Runs of consecutive rows with equal label and equal ``done``, in the order given.

    Parameters
    ----------
    labels : sequence of str
    done : sequence of bool, the row is computed (rows not computed form runs of their own)

    Returns
    -------
    list of (start, stop) index pairs, covering every row
    """
    lab = np.asarray(labels, dtype=object)
    dn = np.asarray(done, dtype=bool)
    if lab.size == 0:
        return []
    lab = np.where(dn, lab, "")
    change = (lab[1:] != lab[:-1]) | (dn[1:] != dn[:-1])
    starts = np.r_[0, np.flatnonzero(change) + 1]
    stops = np.r_[starts[1:], lab.size]
    return [(int(a), int(b)) for a, b in zip(starts, stops)]


def label(n, p, q, motion):
    """Human-readable label: "1-1-0", or the motion class name when no period was found."""
    if n > 0:
        return f"{n}-{p}-{q}"
    return MOTION_NAMES[Motion(motion)]


def motion_class(n, tle, chaos_threshold, failed=False, unbounded=False):
    """Motion class from the period, the TLE and the run status."""
    if unbounded:
        return Motion.UNBOUNDED
    if failed:
        return Motion.FAILED
    if n > 0:
        return Motion.PERIODIC
    if tle is None or not np.isfinite(tle):
        return Motion.APERIODIC
    return Motion.CHAOTIC if tle > chaos_threshold else Motion.QUASIPERIODIC
