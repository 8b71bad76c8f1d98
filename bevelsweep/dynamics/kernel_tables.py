"""The kernel's copy of the mesh tables, and the stiffness bounds of the event scan (numpy).

The master tables (:class:`bevelsweep.gear.tables.MeshTables`) hold one Chebyshev series of degree
``table_degree`` per segment between breakpoints.  The kernel evaluates five of them at every
right-hand side, so it reads an equivalent piecewise form instead (:func:`kernel_tables`), together
with bounds on |k| and |dk/dφ| per segment (:func:`stiffness_bounds`) that let the event scan skip
the trial-force test where the force cannot change sign.  :class:`KernelTables` holds the three
arrays the kernel reads; build it once per gear pair with :meth:`KernelTables.from_mesh`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.polynomial import chebyshev

from ..gear.tables import chebyshev_fit, chebyshev_points
from .layout import NQ_KERNEL

if TYPE_CHECKING:
    from ..gear.meshtables import MeshTables

KERNEL_PIECES = 64  # pieces per table segment in the kernel's copy of the tables
KERNEL_DEGREE = 5   # Chebyshev degree on each piece (max deviation from the master tables ~2e-13)


def kernel_tables(tables: MeshTables) -> np.ndarray:
    """The kernel's copy of the tables: each segment cut into pieces of short Chebyshev series.

    ``KERNEL_PIECES`` equal pieces per segment, each a series of degree ``KERNEL_DEGREE``
    interpolating the master series at its Chebyshev points.  The pieces join to ~1e-13 (they are
    not breakpoints: the functions are analytic there) and cost four times fewer operations to
    evaluate (6 terms against 25): many short series evaluate faster than few long ones of the same
    accuracy.

    Parameters
    ----------
    tables : MeshTables

    Returns
    -------
    ndarray, shape (2, S, KERNEL_PIECES, 5, KERNEL_DEGREE + 1), C-contiguous
    """
    master = np.asarray(tables.coef[:, :, :NQ_KERNEL, :], dtype=float)  # (2, S, 5, NC)
    m = KERNEL_PIECES
    u = chebyshev_points(KERNEL_DEGREE + 1)
    edges = np.linspace(-1.0, 1.0, m + 1)
    x = edges[:-1, None] + 0.5 * (u[None, :] + 1.0) * (edges[1:] - edges[:-1])[:, None]  # (m, n)
    values = chebyshev.chebval(x, np.moveaxis(master, -1, 0), tensor=True)  # (2, S, 5, m, n)
    return np.ascontiguousarray(np.moveaxis(chebyshev_fit(values), 3, 2))


def stiffness_bounds(bp: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """Per side and segment: a bound on |k| and on |dk/dφ| (rigorous for the kernel's series).

    On a piece of width Δφ a Chebyshev series Σ c_n T_n(x) has |f| <= Σ |c_n| and, by Markov's
    inequality |T_n'| <= n², |df/dφ| <= (2 / Δφ) Σ n² |c_n|.  The event scan uses them to skip the
    trial-force test in steps where the force cannot change sign.

    Returns
    -------
    ndarray, shape (2, S, 2): [..., 0] the bound on |k|, [..., 1] the bound on |dk/dφ|
    """
    c = np.abs(coef[:, :, :, 0, :])  # (2, S, M, n): the stiffness
    n2 = np.arange(c.shape[-1], dtype=float) ** 2
    width = np.diff(bp)[None, :, None] / coef.shape[2]
    k = c.sum(axis=-1).max(axis=2)
    dk = ((c * n2).sum(axis=-1) * 2.0 / width).max(axis=2)
    return np.ascontiguousarray(np.stack([k, dk], axis=-1))


@dataclass(frozen=True, eq=False)
class KernelTables:
    """The arrays of one gear pair's tables that the kernel reads.

    breakpoints : float64 (S + 1,), phases of the segment ends (0 and 1 included)
    coef : float64 (2, S, KERNEL_PIECES, 5, KERNEL_DEGREE + 1), :func:`kernel_tables`
    kbound : float64 (2, S, 2), :func:`stiffness_bounds`
    mesh : the master MeshTables they were made from (the engineering outputs read them), or None; they
        travel with the kernel's tables to a worker, which then does not build them again
    """

    breakpoints: np.ndarray
    coef: np.ndarray
    kbound: np.ndarray
    mesh: object = field(default=None, repr=False)

    @classmethod
    def from_mesh(cls, tables: MeshTables) -> KernelTables:
        """The kernel's tables of the master :class:`~bevelsweep.gear.tables.MeshTables` ``tables``."""
        bp = np.ascontiguousarray(tables.breakpoints, dtype=float)
        coef = kernel_tables(tables)
        return cls(breakpoints=bp, coef=coef, kbound=stiffness_bounds(np.asarray(tables.breakpoints, float), coef),
                   mesh=tables)
