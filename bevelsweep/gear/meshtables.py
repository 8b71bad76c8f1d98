"""The container of the mesh tables and the Chebyshev series it is made of.

:class:`MeshTables` holds the phase functions of one gear pair over a mesh cycle (k, r_x, r_y, r_z, h
and the load shares) as Chebyshev series between breakpoints, for both contact sides.  Every source of
tables builds one: the micro-element model (:mod:`.tables`), the lumped contact, a user's cycle table
(:mod:`.cycletable`); the kernels read its coefficients (:mod:`bevelsweep.dynamics.kernel_tables`).  The
series helpers live here with it, so that the builders share them without importing one another.
"""

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.polynomial import chebyshev
from numpy.typing import ArrayLike

QUANTITIES = ("k", "r_x", "r_y", "r_z", "h", "L1", "L2", "k1", "k2")  # coef axis 2; dynamics read the first 5


@dataclass(frozen=True)
class MeshTables:
    """Chebyshev tables of the mesh quantities over one mesh cycle, for both contact sides.

    Attributes
    ----------
    breakpoints : ndarray, shape (S + 1,), phases in [0, 1], strictly increasing, 0 and 1 included
    coef : ndarray, shape (2, S, len(QUANTITIES), degree + 1), C-contiguous float64; on segment s
        the series variable is ``x = 2 (phi - bp[s]) / (bp[s+1] - bp[s]) - 1``; side 0 drive, 1 back
    contact_ratio, double_zone_fraction : float
    base_pitch_mm : float, base pitch of the mean slice
    k_mean_N_per_m, k_min_N_per_m, k_max_N_per_m : float, drive-side mesh stiffness
    slices : int
    pitch_phase : tuple of 2 floats, phase of the pitch-point crossing per side (nan if none)
    mu : tuple of 2 floats, friction coefficients used (drive, back)
    friction_signs : str, the reading of the friction signs (:func:`friction_sign_factors`)
    load_at_points : dict, load share of a pair at A, B (entering pair) and C, D (leaving pair)
    component_means : dict, ``{component: (mean stiffness alone N/m, mean deflection share)}``
    source : str, "micro-element", "lumped" or "table" (a user's mesh-cycle table, :mod:`.cycletable`)
    fit_residual : float, a table only: the largest |fit − row| of its stiffness over k_av
    jumps : tuple, a table only: the jump phases kept as breakpoints
    """

    QUANTITIES: ClassVar[tuple] = QUANTITIES
    breakpoints: np.ndarray
    coef: np.ndarray
    contact_ratio: float
    double_zone_fraction: float
    base_pitch_mm: float
    k_mean_N_per_m: float
    k_min_N_per_m: float
    k_max_N_per_m: float
    slices: int
    pitch_phase: tuple
    mu: tuple
    friction_signs: str = "consistent"
    load_at_points: dict = field(default_factory=dict)
    component_means: dict = field(default_factory=dict)
    source: str = "micro-element"
    fit_residual: float = float("nan")
    jumps: tuple = ()

    def segment(self, phi: ArrayLike) -> np.ndarray:
        """Index of the segment holding each phase (phases are taken modulo 1; 1.0 stays 1.0)."""
        phi = np.asarray(phi, float)
        bp = self.breakpoints
        return np.clip(np.searchsorted(bp, phi, side="right") - 1, 0, bp.size - 2)

    def evaluate(self, side: int, phi: ArrayLike) -> dict[str, np.ndarray]:
        """Evaluate every quantity at phases ``phi`` on ``side``: dict of arrays shaped like phi."""
        phi = np.asarray(phi, float)
        flat = phi.ravel()
        flat = np.where((flat < 0.0) | (flat > 1.0), np.mod(flat, 1.0), flat)
        seg = self.segment(flat)
        lo, hi = self.breakpoints[seg], self.breakpoints[seg + 1]
        x = 2.0 * (flat - lo) / (hi - lo) - 1.0
        c = np.moveaxis(self.coef[side, seg], -1, 0).transpose(0, 2, 1)  # (NC, NQ, P)
        vals = chebyshev.chebval(x, c, tensor=False)
        return {q: vals[n].reshape(phi.shape) for n, q in enumerate(QUANTITIES)}


# --- Chebyshev series on a segment ----------------------------------------------------------


def chebyshev_fit(values: np.ndarray) -> np.ndarray:
    """Coefficients from values at the first-kind Chebyshev points (last axis), DCT-II formula."""
    n = values.shape[-1]
    k = np.arange(n)
    basis = np.cos(np.pi * np.outer(k, k + 0.5) / n)  # T_j(x_k)
    c = 2.0 / n * values @ basis.T
    c[..., 0] *= 0.5
    return c


def chebyshev_points(n: int) -> np.ndarray:
    """The n first-kind Chebyshev points cos(pi (k + 1/2) / n), k = 0..n-1, on [-1, 1]."""
    return np.cos(np.pi * (np.arange(n) + 0.5) / n)


def segment_means(coef_k: np.ndarray, widths: np.ndarray) -> float:
    """Integral over [0, 1] of a piecewise Chebyshev series (coef_k: (S, NC))."""
    j = np.arange(coef_k.shape[-1], dtype=float)
    half_int = np.zeros_like(j)  # (1/2) int_{-1}^{1} T_j dx = 1/(1 - j^2) for even j, 0 for odd j
    half_int[::2] = 1.0 / (1.0 - j[::2] ** 2)
    return float(np.sum(widths * (coef_k @ half_int)))


__all__ = ["QUANTITIES", "MeshTables", "chebyshev_fit", "chebyshev_points", "segment_means"]
