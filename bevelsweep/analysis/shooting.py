"""Multiple shooting for periodic orbits of the stroboscopic map in a parameter λ (numpy).

Description
-----------
An orbit of period n of the stroboscopic map P(·; λ) (one mesh period T = 2π/ω) is written as its
n section points x_0, …, x_{n−1}, the states at t = iT.  They solve the n-section multiple-shooting
system

    G_i(x, λ) = P(x_i; λ) − x_{(i+1) mod n} = 0,      i = 0, …, n − 1,

n k equations in the n k unknowns x (k active state variables, 14 in the full model, 2 in the
torsional one) at fixed λ.  P is autonomous in the section index (the forcing and the mesh tables
have the period T), so every section is advanced from t = 0.  The Jacobian of G has the blocks

    ∂G_i/∂x_i = M_i = ∂P/∂x (x_i),   ∂G_i/∂x_{i+1} = −I,   ∂G_i/∂λ ≈ [P(x_i; λ + h) − P(x_i; λ − h)] / (2h),

M_i the one-period monodromy matrix from the variational equations with the saltation matrix at
every impact (:func:`bevelsweep.analysis.floquet.monodromy`), and ∂P/∂λ a central finite
difference with h = ``fd_step`` (1 + |λ|) (one-sided where λ ± h leaves the parameter's range, e.g.
ε = 0): truncation O(h²), and the integration error (rtol) over 2h, which only slows Newton (the residual G is evaluated exactly) and tilts the predictor.  The
Floquet multipliers of the orbit are the eigenvalues of M = M_{n−1} ⋯ M_1 M_0, the monodromy
matrix of P^n at x_0.  For n = 1 this is single shooting.  Multiple shooting keeps each block
the Jacobian of one period: the product M of an unstable orbit (|μ_max|ⁿ large) is not inverted.

The **signature** of an orbit is (n, p, q, c): its period, its drive-side and back-side impacts in n
periods (x_n crossing ±D from the gap, the only switches where the field jumps, so the map's
Jacobian changes when p or q does), and c, its crossings of the bearing-clearance surfaces
q_j = ±d (sign changes between dense samples, and two for an extremum beyond the surface inside a
sample interval).  The **distances to the switching surfaces** measure how near the orbit is to
changing its signature: the smallest impact velocity |ẋ_n| (0 at a grazing impact), the smallest
|x_n ∓ D| at a local extremum of x_n (a non-impacting approach to ±D) and the smallest ||q_j| − d|
at a local extremum of a bearing coordinate.  The extrema are located on the cubic Hermite
interpolant of dense samples (``samples_per_period`` per period) through (x, ẋ).

References
----------
Seydel, R. (2010). Practical Bifurcation and Stability Analysis, 3rd ed., Springer, §7.3 (multiple shooting).
Leine, R. I., Nijmeijer, H. (2004). Dynamics and Bifurcations of Non-Smooth Mechanical Systems. Springer, §3.5.
Dankowicz, H., Schilder, F. (2013). Recipes for Continuation. SIAM, ch. 15 (hybrid periodic orbits, signatures).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics.layout import IV, IX, N_STATE
from ..dynamics.status import MESSAGES, Status
from .floquet import monodromy, sorted_multipliers
from .trajectory import Trajectory, active_columns, model_tables

if TYPE_CHECKING:
    from ..config import Config

BEARING_COLUMNS = (0, 2, 4, 6, 8, 10)  # q_j = x_p, y_p, z_p, x_g, y_g, z_g; the velocity of each is the next column


# --- the problem: one model, one parameter -------------------------------------------------------------------


class ShootingProblem:
    """The n-section shooting system of the model of ``cfg`` in its ``[parameters]`` key ``parameter``.

    Parameters
    ----------
    cfg : Config, the point (its other parameters stay fixed)
    parameter : str, a key of ``[parameters]`` (for the (x, y, z) keys one value sets all three)
    period : int, n
    fd_step : float, relative step of the central difference in λ: h = fd_step (1 + |λ|)
    samples_per_period : int, dense samples per period for the distances to the switching surfaces
    """

    def __init__(self, cfg: Config, parameter: str, period: int, *, fd_step: float = 1e-6,
                 samples_per_period: int = 256):
        self.cfg, self.parameter, self.period = cfg, parameter, int(period)
        self.fd_step, self.samples_per_period = fd_step, samples_per_period
        self.cols = list(active_columns(cfg))
        self.k = len(self.cols)

    @property
    def size(self) -> int:
        """Unknowns of the shooting system at fixed λ, n k."""
        return self.period * self.k

    def at(self, lam: float) -> Config:
        """The config with the parameter at λ (checked: a value outside its range raises ConfigError)."""
        return self.cfg.replace_parameter(self.parameter, float(lam))

    def pack(self, sections: np.ndarray, lam: float) -> np.ndarray:
        """u = (x_0, …, x_{n−1} on the active columns, λ)."""
        return np.concatenate([np.asarray(sections)[:, self.cols].ravel(), [float(lam)]])

    def sections(self, u: np.ndarray, template: np.ndarray) -> np.ndarray:
        """The (n, 14) section states of u; the inactive columns are those of ``template`` (n, 14)."""
        out = np.array(template, dtype=float, copy=True)
        out[:, self.cols] = np.asarray(u[:-1]).reshape(self.period, self.k)
        return out

    def with_period(self, period: int) -> ShootingProblem:
        return ShootingProblem(self.cfg, self.parameter, period, fd_step=self.fd_step,
                               samples_per_period=self.samples_per_period)


@dataclass(frozen=True)
class Evaluation:
    """G and its Jacobian at one u: the data of one Newton step."""

    residual: np.ndarray   # (n k,) G(x, λ)
    jacobian: np.ndarray   # (n k, n k + 1) [∂G/∂x | ∂G/∂λ]
    matrices: np.ndarray   # (n, k, k) M_i
    images: np.ndarray     # (n, 14) P(x_i)
    impacts: list          # per section: (r, 16) impacts of the period from x_i (times from the section)
    status: int            # Status of the integrations (the first failure)
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.status == Status.OK


def evaluate(problem: ShootingProblem, u: np.ndarray, template: np.ndarray, *, derivative: bool = True) -> Evaluation:
    """G(u) and its Jacobian (the λ column by central differences when ``derivative``).

    Parameters
    ----------
    problem : ShootingProblem
    u : ndarray (n k + 1,)
    template : ndarray (n, 14), the inactive state columns
    derivative : bool, also ∂G/∂λ (2n more periods)

    Returns
    -------
    Evaluation
    """
    n, k, cols = problem.period, problem.k, problem.cols
    lam = float(u[-1])
    X = problem.sections(u, template)
    cfg = problem.at(lam)
    tables = model_tables(cfg)
    G = np.zeros(n * k)
    J = np.zeros((n * k, n * k + 1))
    mats = np.zeros((n, k, k))
    images = np.zeros((n, N_STATE))
    impacts = []
    h = problem.fd_step * (1.0 + abs(lam))
    shifted = [_sides(problem, lam, h)] if derivative else []
    shifted_tables = [(model_tables(a), model_tables(b)) for a, b, _ in shifted]
    for i in range(n):
        mono = monodromy(cfg, tables, X[i], 1)
        if mono.status != Status.OK or not np.all(np.isfinite(mono.state)):
            status = mono.status if mono.status != Status.OK else Status.NONFINITE
            return Evaluation(G, J, mats, images, impacts, int(status), MESSAGES[Status(status)])
        j = (i + 1) % n
        rows = slice(i * k, (i + 1) * k)
        G[rows] = mono.state[cols] - X[j, cols]
        J[rows, i * k:(i + 1) * k] += mono.matrix
        J[rows, j * k:(j + 1) * k] -= np.eye(k)
        mats[i], images[i] = mono.matrix, mono.state
        impacts.append(mono.impacts)
        if derivative:
            (cp, cm, width), (tp, tm) = shifted[0], shifted_tables[0]
            ends = []
            for c, t in ((cp, tp), (cm, tm)):
                tr = Trajectory(c, X[i], t)
                tr.advance(1)
                if tr.status != Status.OK:
                    return Evaluation(G, J, mats, images, impacts, int(tr.status), MESSAGES[Status(tr.status)])
                ends.append(tr.state[cols])
            J[rows, -1] = (ends[0] - ends[1]) / width
    return Evaluation(G, J, mats, images, impacts, int(Status.OK))


def _sides(problem, lam, h):
    """The configs at λ + h and λ − h and their distance 2h; one-sided (λ, λ ± h) at the end of the parameter's range."""
    from ..errors import ConfigError

    try:
        return problem.at(lam + h), problem.at(lam - h), 2.0 * h
    except ConfigError:
        pass
    try:
        return problem.at(lam + h), problem.at(lam), h
    except ConfigError:
        return problem.at(lam), problem.at(lam - h), h


def scale(u: np.ndarray) -> float:
    """1 + |x|_∞ of the state part of u: the scale of the relative residual."""
    return 1.0 + float(np.max(np.abs(u[:-1]))) if u.size > 1 else 1.0


def floquet(matrices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The multipliers of M = M_{n−1} ⋯ M_0 (largest modulus first) and M."""
    M = np.eye(matrices.shape[1])
    for Mi in matrices:
        M = Mi @ M
    return sorted_multipliers(M), M


# --- the orbit at a solution: signature and distances to the switching surfaces ----------------------------


@dataclass(frozen=True)
class Surfaces:
    """The signature of an orbit and its distances to the switching surfaces (NaN: none of that kind)."""

    p: int                     # drive-side impacts in n periods
    q: int                     # back-side impacts in n periods
    c: int                     # crossings of the clearance surfaces q_j = ±d in n periods (0 in the torsional model)
    impact_velocity: float     # smallest |ẋ_n| at an impact
    approach_drive: float      # smallest |x_n − D| at a local extremum of x_n
    approach_back: float       # smallest |x_n + D| at a local extremum of x_n
    approach_clearance: float  # smallest ||q_j| − d| at a local extremum of a bearing coordinate q_j


def _extrema(t, x, v):
    """(sample interval, value of x) at the zeros of v between samples, on the cubic Hermite interpolant through (x, v)."""
    where, out = [], []
    s = np.sign(v)
    for a in np.flatnonzero(s[:-1] * s[1:] < 0):
        h = t[a + 1] - t[a]
        x0, x1, d0, d1 = x[a], x[a + 1], h * v[a], h * v[a + 1]
        # p(θ) = x0 + d0 θ + (3Δ − 2d0 − d1) θ² + (d0 + d1 − 2Δ) θ³, Δ = x1 − x0; solve p'(θ) = 0 in (0, 1)
        c2, c3 = 3 * (x1 - x0) - 2 * d0 - d1, d0 + d1 - 2 * (x1 - x0)
        roots = np.roots([3 * c3, 2 * c2, d0]) if abs(c3) + abs(c2) > 0 else np.zeros(0)
        real = [r.real for r in np.atleast_1d(roots) if abs(r.imag) < 1e-12 and -1e-9 <= r.real <= 1 + 1e-9]
        th = min(real, key=lambda r: abs(r - 0.5)) if real else (0.0 if abs(v[a]) < abs(v[a + 1]) else 1.0)
        where.append(a)
        out.append(x0 + th * (d0 + th * (c2 + th * c3)))
    return np.asarray(where, dtype=np.int64), np.asarray(out)


def _crossings(x, where, values, level):
    """Crossings of x = level: sign changes between samples, and two for each extremum beyond it inside an interval."""
    g = x - level
    count = int(np.count_nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0))
    for a, e in zip(where, values):
        if np.sign(g[a]) == np.sign(g[a + 1]) and np.sign(e - level) != np.sign(g[a]):
            count += 2
    return count


def surfaces(problem: ShootingProblem, x0: np.ndarray, lam: float) -> Surfaces | None:
    """The signature (p, q, c) and the distances to the switching surfaces of the orbit through ``x0``.

    One integration of n periods from ``x0`` with ``samples_per_period`` dense samples per period.

    Returns
    -------
    Surfaces, or None when the integration failed
    """
    cfg = problem.at(lam)
    par = cfg.parameters
    tr = Trajectory(cfg, np.asarray(x0, dtype=float), model_tables(cfg))
    rec = tr.advance(problem.period, record=True, spp=problem.samples_per_period)
    if tr.status != Status.OK:
        return None
    t = np.concatenate([[0.0], rec.samples_t])
    y = np.vstack([np.asarray(x0, dtype=float)[None, :], rec.samples_y])
    kinds = rec.impacts[:, 1] if rec.impacts.size else np.zeros(0)
    speeds = np.abs(rec.impacts[:, 2 + IV]) if rec.impacts.size else np.zeros(0)
    _, ext = _extrema(t, y[:, IX], y[:, IV])
    approach_drive = float(np.min(np.abs(ext - par.D))) if ext.size else math.nan
    approach_back = float(np.min(np.abs(ext + par.D))) if ext.size else math.nan
    c, clearance = 0, math.nan
    if problem.cols != [IX, IV] and par.d > 0:
        values = []
        for j in BEARING_COLUMNS:
            where, ej = _extrema(t, y[:, j], y[:, j + 1])
            c += _crossings(y[:, j], where, ej, par.d) + _crossings(y[:, j], where, ej, -par.d)
            values.append(ej)
        values = np.concatenate(values)
        if values.size:
            clearance = float(np.min(np.abs(np.abs(values) - par.d)))
    return Surfaces(p=int(np.count_nonzero(kinds > 0)), q=int(np.count_nonzero(kinds < 0)), c=c,
                    impact_velocity=float(speeds.min()) if speeds.size else math.nan,
                    approach_drive=approach_drive, approach_back=approach_back, approach_clearance=clearance)


__all__ = ["ShootingProblem", "Evaluation", "Surfaces", "evaluate", "floquet", "scale", "surfaces",
           "BEARING_COLUMNS"]
