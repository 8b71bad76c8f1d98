"""Periodic orbits of the stroboscopic map: monodromy matrices, Newton refinement, Floquet multipliers (numpy).

Description
-----------
The stroboscopic map P advances the state over one mesh period T = 2π/ω.  Its n-th iterate P^n has
the Jacobian (the monodromy matrix of the n-period orbit)

    M_n(x) = ∂P^n/∂x = Φ(nT) ,    dΦ/dt = J(t, y) Φ,   Φ(0) = I,

integrated by the kernel with the state (the 14 columns of Φ as tangent vectors), each column mapped
by the saltation matrix S = I + (f⁺ − f⁻) e_xᵀ / ẋ_n at every impact or release through x_n = ±D
(Müller 1995; Leine & Nijmeijer 2004, §3.5); the continuous switches (trial force, bearing
clearance) and the time breakpoints of the tables need none.  In the torsional model only x_n and
ẋ_n move: the matrices are taken on those two columns.

A periodic orbit of period n is a root of G(x) = P^n(x) − x.  :func:`periodic_orbit` finds it by
Newton's method, x ← x − (M_n − I)⁻¹ G(x), from a state near the orbit.  Its *minimal* period m is
the smallest divisor of n with P^m(x*) = x* (a fixed point of P is one of P^n too), and its
**Floquet multipliers** μ_i are the eigenvalues of M_m(x*).  The orbit is asymptotically stable
when every |μ_i| < 1; its top Lyapunov exponent is exactly ln|μ_max| / (m T), its stability margin
1 − |μ_max|, and the kind of its critical multiplier (real near +1, real near −1, or a complex pair)
names the bifurcation it approaches: fold (saddle-node), period doubling (flip), Neimark–Sacker.

References
----------
Müller, P. C. (1995). Chaos, Solitons & Fractals 5, 1671-1681.
Leine, R. I., Nijmeijer, H. (2004). Dynamics and Bifurcations of Non-Smooth Mechanical Systems. Springer.
Seydel, R. (2010). Practical Bifurcation and Stability Analysis, 3rd ed., Springer, ch. 7 (shooting).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics.layout import IX, N_STATE, TWO_PI
from ..dynamics.status import Status
from .classify import (  # noqa: F401  (re-exported with the orbits they describe)
    KIND_BIFURCATIONS, KIND_COMPLEX, KIND_MINUS, KIND_NAMES, KIND_NONE, KIND_PLUS, multiplier_kind,
)
from .trajectory import Trajectory, active_columns

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..config import Config
    from ..dynamics.kernel_tables import KernelTables

NEWTON_TOLERANCE = 1e-11  # |P^n(x) − x|_∞ / (1 + |x|_∞) at which Newton stops: some hundred ulps of the map
NEWTON_ITERATIONS = 12    # Newton steps before giving up (it converges in 2–5 from a settled state)
SAME_POINT = 1e3         # x* is a point of period m when |P^m(x*) − x*| is below this many rtol (relative), or the
                          # label tolerance if larger: the roots of the computed P^n and P^m differ by the error of
                          # the integration divided by |μ^n − 1| (measured 5e-8 at rtol 1e-8 with |μ^5 − 1| = 0.09)


@dataclass(frozen=True)
class Monodromy:
    """One evaluation of P^n from a state, with its Jacobian."""

    start: np.ndarray    # (14,) x
    state: np.ndarray    # (14,) P^n(x)
    matrix: np.ndarray   # (k, k) ∂P^n/∂x on the active columns
    strobe: np.ndarray   # (n, 14) P^1(x) .. P^n(x)
    impacts: np.ndarray  # (r, 16) t, kind (+1 drive, -1 back), state of every impact in the n periods
    status: int          # Status of the integration


def monodromy(cfg: Config, tables: KernelTables, x: np.ndarray, n_periods: int) -> Monodromy:
    """P^n(x) and its monodromy matrix, from the variational equations with saltation (t0 = 0).

    Parameters
    ----------
    cfg : Config (the point)
    tables : KernelTables
    x : ndarray (14,)
    n_periods : int

    Returns
    -------
    Monodromy
    """
    if not cfg.lyapunov.saltation:  # the monodromy matrix is wrong without it
        cfg = replace(cfg, lyapunov=replace(cfg.lyapunov, saltation=True))
    cols = list(active_columns(cfg))
    basis = np.eye(N_STATE)[:, cols]
    tr = Trajectory(cfg, np.asarray(x, dtype=float), tables, tangent=basis)
    rec = tr.advance(n_periods, record=True)
    matrix = tr.tangents[cols, :]
    return Monodromy(start=np.array(x, dtype=float), state=tr.state, matrix=matrix, strobe=rec.strobe,
                     impacts=rec.impacts, status=int(tr.status))


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit of the stroboscopic map, refined by Newton, with its Floquet multipliers."""

    state: np.ndarray        # (14,) x*, a point of the orbit at a stroboscopic time
    period: int              # m, the minimal period (mesh periods)
    multipliers: np.ndarray  # (k,) complex, eigenvalues of M_m(x*), largest modulus first
    residual: float          # |P^m(x*) − x*|_∞ / (1 + |x*|_∞)
    iterations: int          # Newton steps taken
    strobe: np.ndarray       # (m, 14) the orbit's stroboscopic points P^1(x*) .. P^m(x*) = x*
    impacts: np.ndarray      # (r, 16) the impacts of one period of the orbit (times from x*'s time, t = 0)
    omega: float

    @property
    def modulus(self) -> float:
        """|μ_max|."""
        return float(abs(self.multipliers[0]))

    @property
    def stable(self) -> bool:
        return self.modulus < 1.0

    @property
    def margin(self) -> float:
        """The stability margin 1 − |μ_max| (negative for an unstable orbit)."""
        return 1.0 - self.modulus

    @property
    def exponent(self) -> float:
        """The top Lyapunov exponent ln|μ_max| / (m T), per unit dimensionless time."""
        return math.log(self.modulus) / (self.period * TWO_PI / self.omega) if self.modulus > 0 else -math.inf

    @property
    def kind(self) -> int:
        """The kind of the critical multiplier: KIND_PLUS, KIND_MINUS or KIND_COMPLEX."""
        return multiplier_kind(self.multipliers[0])

    def impact_counts(self) -> tuple[int, int]:
        """(p, q): drive-side and back-side impacts in one period of the orbit."""
        kinds = self.impacts[:, 1] if self.impacts.size else np.zeros(0)
        return int(np.count_nonzero(kinds > 0)), int(np.count_nonzero(kinds < 0))


def sorted_multipliers(matrix: np.ndarray) -> np.ndarray:
    """The eigenvalues of ``matrix``, largest modulus first (ties: the one with the larger imaginary part)."""
    mu = np.linalg.eigvals(matrix).astype(complex)
    return mu[np.lexsort((-mu.imag, -np.abs(mu)))]


def _scale(x, cols):
    return 1.0 + float(np.max(np.abs(x[cols])))


def newton(cfg: Config, tables: KernelTables, x0: np.ndarray, n: int, *, tolerance: float = NEWTON_TOLERANCE,
           iterations: int = NEWTON_ITERATIONS) -> tuple[Monodromy, float, int]:
    """Newton's method on P^n(x) − x = 0 from ``x0``.

    Returns ``(monodromy at the last iterate, residual, iterations)``; the residual is the relative
    one of the last evaluation, ``inf`` when an integration failed or a Newton step did not shrink the
    residual twice in a row (no convergence from this start).
    """
    cols = list(active_columns(cfg))
    x = np.array(x0, dtype=float)
    best, worse = math.inf, 0
    for it in range(iterations + 1):
        mono = monodromy(cfg, tables, x, n)
        if mono.status != Status.OK or not np.all(np.isfinite(mono.state)):
            return mono, math.inf, it
        g = mono.state[cols] - x[cols]
        res = float(np.max(np.abs(g))) / _scale(x, cols)
        if res <= tolerance:
            return mono, res, it
        if res >= best:
            worse += 1
            if worse >= 2:
                return mono, math.inf, it
        else:
            worse = 0
        best = min(best, res)
        if it == iterations:
            break
        jac = mono.matrix - np.eye(len(cols))
        try:
            step = np.linalg.solve(jac, -g)
        except np.linalg.LinAlgError:
            step = np.linalg.lstsq(jac, -g, rcond=None)[0]
        if not np.all(np.isfinite(step)):
            return mono, math.inf, it
        x[cols] = x[cols] + step
    return mono, math.inf, iterations


def same_point_tolerance(cfg: Config) -> float:
    """The relative distance under which two stroboscopic states of an orbit are the same point."""
    return max(cfg.label.tolerance, SAME_POINT * cfg.integration.rtol)


def minimal_period(strobe: np.ndarray, x: np.ndarray, n: int, cols: Sequence[int], same: float) -> int:
    """The smallest divisor m of n with P^m(x) = x (relative tolerance ``same``), from ``strobe`` = P^1(x) .. P^n(x)."""
    scale = _scale(x, cols)
    for m in range(1, n):
        if n % m == 0 and np.max(np.abs(strobe[m - 1, cols] - x[cols])) <= same * scale:
            return m
    return n


def periodic_orbit(cfg: Config, tables: KernelTables, x0: np.ndarray, n: int) -> PeriodicOrbit | None:
    """The periodic orbit through the neighbourhood of ``x0`` that P^n fixes, or None.

    Newton on P^n (:func:`newton`) from ``x0``; then the minimal period m of the root, and the
    multipliers of M_m at it (one more evaluation when m < n).

    Returns
    -------
    PeriodicOrbit, or None when Newton does not converge
    """
    cols = list(active_columns(cfg))
    mono, res, its = newton(cfg, tables, x0, n)
    if not math.isfinite(res):
        return None
    x = mono.start
    m = minimal_period(mono.strobe, x, n, cols, same_point_tolerance(cfg))
    if m < n:  # a root of P^m too: refine it as such (the two roots differ by the integration error)
        mono, res, more = newton(cfg, tables, x, m)
        if not math.isfinite(res):
            return None
        x, its = mono.start, its + more
    return PeriodicOrbit(state=x, period=m, multipliers=sorted_multipliers(mono.matrix), residual=res,
                         iterations=its, strobe=mono.strobe, impacts=mono.impacts, omega=cfg.parameters.omega)


def orbit_distance(points: np.ndarray, orbit: PeriodicOrbit, cols: Sequence[int]) -> float:
    """Largest distance (∞-norm, relative to 1 + |x*|) of stroboscopic ``points`` from the nearest point of ``orbit``."""
    if points.shape[0] == 0:
        return math.inf
    pts = orbit.strobe[:, cols]
    d = np.abs(points[:, None, cols] - pts[None, :, :]).max(axis=2).min(axis=1)
    return float(d.max()) / _scale(orbit.state, cols)


__all__ = ["Monodromy", "PeriodicOrbit", "monodromy", "newton", "periodic_orbit", "minimal_period", "same_point_tolerance",
           "multiplier_kind", "sorted_multipliers", "orbit_distance", "KIND_NAMES", "KIND_BIFURCATIONS",
           "KIND_NONE", "KIND_PLUS", "KIND_MINUS", "KIND_COMPLEX", "IX"]
