"""Branches of periodic orbits: pseudo-arclength continuation in one parameter, with bifurcation location (numpy).

Description
-----------
The unknowns u = (x_0, …, x_{n−1}, λ) solve the multiple-shooting system G(u) = 0 of
:mod:`bevelsweep.analysis.shooting` (n k equations, n k + 1 unknowns): a curve.  From a point u_j
with unit tangent τ_j (the null vector of the Jacobian G_u, oriented along the branch) the next
point is predicted at u_j + Δs τ_j and corrected by Newton's method on the bordered system
(Keller 1977)

    G(u) = 0,    τ_jᵀ (u − u_j) − Δs = 0,

with the Jacobian [G_u; τ_jᵀ].  The new tangent solves [G_u; τ_jᵀ] τ = (0, 1) at the corrected
point, normalised: it keeps the orientation, so the branch goes round folds.  The **step** Δs grows
by 1.5 after a correction in at most 2 Newton steps and shrinks by 0.7 after more than 3; a failed
correction, a corrected point farther than 2Δs from u_j, or a tangent turning by more than
:data:`MAX_TURN` halves it; below ``min_step`` the branch ends (Newton failure, with the reason).

**Stability and bifurcations.**  At every point the Floquet multipliers μ_i are the eigenvalues of
M = M_{n−1} ⋯ M_0.  Between two points of the same impact signature *every* bifurcation whose test
function changes sign is detected (a fold when the λ-component of the tangent does; the multiplier
kinds where the number of multipliers outside the unit circle changes) and *located* on the branch
by the Illinois (regula falsi) method in the arclength σ from the earlier point, each trial point
corrected onto the branch, until the bracket in σ is below ``locate_tolerance`` (so |Δλ| is too,
|dλ/dσ| ≤ 1).  A change of that number which no test function accounts for is located by bisection
on the number itself, and one across a grazing is recorded at the grazing (the map's Jacobian
jumps there).  A point whose bracket stops above ``locate_tolerance`` is kept, ``located = False``,
with the reason in its note.  The test functions:

* fold (saddle-node): τ_λ, the λ-component of the tangent (a real multiplier through +1, λ turns);
* branch point: μ_c − 1, μ_c the real multiplier nearest +1 (it crosses +1 while λ does not turn);
* period doubling (flip): |μ_c| − 1, μ_c the real multiplier nearest −1;
* Neimark–Sacker (torus): |μ_c| − 1, μ_c the complex multiplier nearest the unit circle.

**Grazing.**  The impact signature (p, q) is part of the orbit (COCO's hybrid segments): where it
changes, x_n touches ±D tangentially and the map's Jacobian jumps (the saltation matrix appears
or disappears).  The change is located by bisection in σ to ``locate_tolerance`` and recorded as a
*grazing* point; with ``grazing = "stop"`` (the default) the branch ends there, with ``"continue"``
it goes on with the new signature (the map is continuous there, and Newton converges on either
side).  A change in the clearance crossings c (q_j = ±d touched, where the field is
continuous and the map C¹) is located the same way and recorded as *clearance grazing*; the
branch goes on.

**Period doubling, branch switching.**  At a located flip with eigenvector v (M v = −v) the
doubled orbit starts, on the 2n-section system, from the duplicated period-n orbit displaced along
τ₂ = (v_0, …, v_{n−1}, −v_0, …, −v_{n−1}, 0)/‖·‖, v_{i+1} = M_i v_i, by one step Δs with the
constraint τ₂ᵀ(u − u_PD) = Δs, which the duplicated period-n branch cannot meet (its displacement is
orthogonal to τ₂).

**Never doubling back.**  A period-2m branch ends where it passes through a period-m orbit (its
antisymmetric part x_{0..m−1} − x_{m..2m−1} changes sign, located by the Illinois method): a *period
halving*, where it meets a period doubling of its parent; beyond it, it would retrace its own
orbits relabelled.  A flip where a followed branch ended in a halving starts no branch again (that
branch is its doubled branch), and a branch ends where it runs along a branch followed already
(within :data:`JOINS` of one of its segments, in any cyclic relabelling, tangents parallel).

References
----------
Keller, H. B. (1977). Numerical solution of bifurcation and nonlinear eigenvalue problems. In
    Applications of Bifurcation Theory, ed. P. Rabinowitz, Academic Press, 359-384.
Seydel, R. (2010). Practical Bifurcation and Stability Analysis, 3rd ed., Springer, ch. 4, 5, 7.
Kuznetsov, Yu. A. (2004). Elements of Applied Bifurcation Theory, 3rd ed., Springer, ch. 4, 10.
Dankowicz, H., Schilder, F. (2013). Recipes for Continuation. SIAM (COCO; the ``hspo`` toolbox).
Leine, R. I., Nijmeijer, H. (2004). Dynamics and Bifurcations of Non-Smooth Mechanical Systems. Springer.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..errors import BevelsweepError
from .shooting import ShootingProblem, evaluate, floquet, scale, surfaces
from .trajectory import Trajectory, model_tables

if TYPE_CHECKING:
    from collections.abc import Callable, Hashable, Sequence
    from ..config import Config, ContinuationConfig

MAX_TURN = 0.5          # rad: a larger angle between consecutive tangents rejects the step (another branch)
GROW, SHRINK = 1.5, 0.7  # step factors after an easy (<= 2 Newton steps) and a hard (> 3) correction
LOCATE_ITERATIONS = 60  # bisection / Illinois steps of one location at most
COMPLEX = 1e-7          # |Im μ| above this (relative to |μ|) makes a multiplier complex
UNIT = 1e-9             # |μ| within this of 1 counts as on the unit circle (not outside)
CLOSED = 0.05           # a chord passing within this many steps of the start closes the branch
CLOSED_REASON = "the branch closed on itself (back at its start orbit)"

JOINS = 0.1            # a point within this fraction of a followed branch's segment (tangents parallel) joins it
PARALLEL = 0.9          # |cos| between tangents above which a branch runs along a followed one
HALVING_REASON = "period halving"
JOINED_REASON = "the branch joins one already followed"
STALL = 1e3             # a Newton that came within this factor of its tolerance, and no nearer, met the noise of G

KINDS = ("start", "end", "fold", "branch-point", "period-doubling", "neimark-sacker", "grazing",
         "clearance-grazing", "period-halving")  # the special points, in the order of their codes in files
BIFURCATIONS = ("fold", "branch-point", "period-doubling", "neimark-sacker")
WEIGHT = {"fold": 1, "branch-point": 1, "period-doubling": 1, "neimark-sacker": 2}  # multipliers crossing the circle


def step_too_long(new: np.ndarray, old: np.ndarray, new_tangent: np.ndarray, old_tangent: np.ndarray,
                  ds: float) -> bool:
    """Whether a corrected arclength step of length ``ds`` must be retried shorter: it moved more than twice
    ``ds``, or turned its tangent by more than :data:`MAX_TURN` (it jumped to another branch)."""
    return bool(np.linalg.norm(new - old) > 2.0 * ds + 1e-12 or float(new_tangent @ old_tangent) < math.cos(MAX_TURN))


# --- what a branch holds ------------------------------------------------------------------------------------


@dataclass
class BranchPoint:
    """One periodic orbit on a branch."""

    u: np.ndarray             # (n k + 1,) the unknowns: section points on the active columns, then λ
    sections: np.ndarray      # (n, 14) the section points x_0 .. x_{n−1} (states at t = iT)
    multipliers: np.ndarray   # (k,) complex, eigenvalues of M = M_{n−1} ⋯ M_0, largest modulus first
    tangent: np.ndarray       # (n k + 1,) unit tangent, oriented along the branch
    residual: float           # |G|_∞ / (1 + |x|_∞)
    iterations: int           # Newton steps of its correction
    signature: tuple          # (n, p, q, c)
    surfaces: object          # shooting.Surfaces
    step: float = 0.0         # the arclength step that reached it
    matrices: np.ndarray = None  # (n, k, k) the one-period monodromy matrices M_i

    @property
    def parameter(self) -> float:
        return float(self.u[-1])

    @property
    def modulus(self) -> float:
        return float(np.abs(self.multipliers[0]))

    @property
    def stable(self) -> bool:
        return self.modulus < 1.0

    @property
    def unstable_count(self) -> int:
        """Multipliers outside the unit circle."""
        return int(np.count_nonzero(np.abs(self.multipliers) > 1.0 + UNIT))

    @property
    def label(self) -> str:
        n, p, q, _ = self.signature
        return f"{n}-{p}-{q}"


@dataclass
class SpecialPoint:
    """A located point of a branch: a bifurcation, a grazing, or an end."""

    kind: str                 # one of KINDS
    parameter: float          # λ
    index: int                # the branch point before it in branch order (it lies between index and index + 1)
    point: BranchPoint = None  # the located orbit (for a grazing: the last one of the old signature)
    bracket: float = math.nan  # the arclength bracket reached by the location
    multiplier: complex = complex(math.nan, math.nan)  # the critical multiplier
    note: str = ""            # e.g. the stop reason of an end, the signatures of a grazing
    on_point: bool = False    # the special point is the branch point ``index`` itself (an end, a grazing end)
    located: bool = True      # False: detected between two points but not located to ``locate_tolerance`` (see note)


@dataclass
class Branch:
    """A branch of periodic orbits of period ``period`` in ``parameter``: points in arclength order."""

    parameter: str
    period: int
    points: list = field(default_factory=list)
    special: list = field(default_factory=list)
    stops: dict = field(default_factory=dict)  # direction ("down", "up", or "away") -> why it ended
    origin: str = ""

    def values(self) -> np.ndarray:
        return np.array([p.parameter for p in self.points])


class Failure(Exception):
    """A correction that did not converge; ``reason`` says why."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


# --- Newton on the bordered system -------------------------------------------------------------------------


def correct(problem: ShootingProblem, u0: np.ndarray, template: np.ndarray, row: np.ndarray, target: float,
            settings: ContinuationConfig) -> tuple[np.ndarray, object, int]:
    """Newton's method on G(u) = 0, row·u = target, from u0.

    Returns
    -------
    (u, evaluation at u, Newton steps)

    Raises
    ------
    Failure
        With the reason: an integration failed, the residual grew twice in a row, the Jacobian was
        singular, or no convergence in ``newton_iterations`` steps.
    """
    u = np.array(u0, dtype=float)
    best, worse = math.inf, 0
    for it in range(settings.newton_iterations + 1):
        try:
            ev = evaluate(problem, u, template)
        except BevelsweepError as exc:  # the parameter left its range
            raise Failure(str(exc)) from None
        if not ev.ok:
            raise Failure(f"integration failed at {problem.parameter} = {u[-1]:.10g}: {ev.message}")
        res = float(np.max(np.abs(ev.residual))) / scale(u)
        if res <= settings.tolerance:
            return u, ev, it
        if res >= best:
            worse += 1
            if worse >= 2:
                raise Failure(stall_reason(best, settings.tolerance, problem.cfg, f"{problem.parameter} = {u[-1]:.10g}")
                              or f"the Newton residual grew twice in a row ({res:.3g}) at {problem.parameter} = "
                                 f"{u[-1]:.10g}")
        else:
            worse = 0
        best = min(best, res)
        if it == settings.newton_iterations:
            break
        A = np.vstack([ev.jacobian, row[None, :]])
        b = -np.concatenate([ev.residual, [row @ u - target]])
        try:
            du = np.linalg.solve(A, b)
        except np.linalg.LinAlgError:
            raise Failure(f"singular Jacobian at {problem.parameter} = {u[-1]:.10g}") from None
        if not np.all(np.isfinite(du)):
            raise Failure(f"singular Jacobian at {problem.parameter} = {u[-1]:.10g}")
        u = u + du
    raise Failure(stall_reason(best, settings.tolerance, problem.cfg, f"{problem.parameter} = {u[-1]:.10g}")
                  or f"no convergence in {settings.newton_iterations} Newton steps (residual {best:.3g}) at "
                     f"{problem.parameter} = {u[-1]:.10g}")


def stall_reason(best: float, tolerance: float, cfg: object, where: str) -> str:
    """Why a Newton whose best residual ``best`` came within :data:`STALL` of ``tolerance`` stopped ("" if it
    did not come that near).

    The residual G is exact only to the accuracy of the integration: where the adaptive steps of P change
    with the state (a step accepted or rejected, an event in another step), G jumps by up to about
    ``integration.rtol``, and Newton's iterates wander at that level instead of converging.  The branch
    there is not ended by the dynamics but by the accuracy asked: a smaller ``integration.rtol`` (or a
    larger ``continuation.tolerance``) follows it further.
    """
    if not best <= STALL * tolerance:
        return ""
    return (f"the Newton residual stalls at {best:.2g} at {where}, above the tolerance {tolerance:g}: the map is "
            f"integrated only about that accurately there (integration.rtol = {cfg.integration.rtol:g}); a smaller "
            "integration.rtol follows it further")


def tangent_of(jacobian: np.ndarray, row: np.ndarray) -> np.ndarray:
    """The unit null vector τ of G_u with row·τ > 0: solves [G_u; row] τ = (0, 1)."""
    A = np.vstack([jacobian, row[None, :]])
    b = np.zeros(A.shape[0])
    b[-1] = 1.0
    t = np.linalg.solve(A, b)
    return t / np.linalg.norm(t)


def make_point(problem: ShootingProblem, u: np.ndarray, ev: object, template: np.ndarray, row: np.ndarray,
               iterations: int, step: float = 0.0) -> BranchPoint | None:
    """The BranchPoint at a converged u, its tangent oriented by ``row``; None if the orbit cannot be integrated."""
    sections = problem.sections(u, template)
    mu, _ = floquet(ev.matrices)
    surf = surfaces(problem, sections[0], u[-1])
    if surf is None:
        return None
    try:
        tau = tangent_of(ev.jacobian, row)
    except np.linalg.LinAlgError:
        return None
    res = float(np.max(np.abs(ev.residual))) / scale(u)
    return BranchPoint(u=u, sections=sections, multipliers=mu, tangent=tau, residual=res, iterations=iterations,
                       signature=(problem.period, surf.p, surf.q, surf.c), surfaces=surf, step=step,
                       matrices=ev.matrices)


def _arc_point(problem, a, sigma, template, settings):
    """The branch point at arclength σ from ``a`` along its tangent (predictor a.u + σ τ_a, corrected)."""
    row = a.tangent
    u, ev, its = correct(problem, a.u + sigma * row, template, row, row @ a.u + sigma, settings)
    pt = make_point(problem, u, ev, template, row, its, sigma)
    if pt is None:
        raise Failure(f"the orbit at {problem.parameter} = {u[-1]:.10g} cannot be integrated")
    return pt


# --- detection and location --------------------------------------------------------------------------------


def _nearest(mu, kind):
    """The critical multiplier of a kind of bifurcation, and the test function there.

    A flip and a branch point look at the real multipliers only (a complex pair nearer −1 crossing the
    circle is a Neimark–Sacker point, not a flip); NaN where the kind has no candidate.
    """
    mu = np.asarray(mu)
    complex_ = np.abs(mu.imag) > COMPLEX * np.maximum(np.abs(mu), 1e-300)
    if kind == "neimark-sacker":
        if not complex_.any():
            return complex(math.nan, math.nan), math.nan
        cand = mu[complex_]
        c = cand[np.argmin(np.abs(np.abs(cand) - 1.0))]
        return c, abs(c) - 1.0
    real = mu[~complex_]  # a flip, a fold or a branch point is a real multiplier through -1 or +1
    if kind == "period-doubling":
        if not real.size:
            return complex(math.nan, math.nan), math.nan
        c = real[np.argmin(np.abs(real + 1.0))]
        return c, abs(c) - 1.0
    if kind == "branch-point" and not real.size:
        return complex(math.nan, math.nan), math.nan
    cand = real if real.size else mu
    c = cand[np.argmin(np.abs(cand - 1.0))]  # fold, branch point
    return c, c.real - 1.0


def indicator(point: BranchPoint, kind: str) -> float:
    """The test function of ``kind`` at ``point`` (its sign changes at the bifurcation)."""
    if kind == "fold":
        return float(point.tangent[-1])
    return _nearest(point.multipliers, kind)[1]


def detect_all(a: BranchPoint, b: BranchPoint) -> list[str]:
    """Every kind of bifurcation whose test function changes sign between two points of the same signature.

    A fold is a sign change of τ_λ; the multiplier kinds are tested only where the number of multipliers
    outside the unit circle changes (their test functions, the multiplier *nearest* a value, may
    change sign by switching multipliers elsewhere), and a branch point only without a fold (both are a
    real multiplier through +1).
    """
    kinds = []
    if np.sign(a.tangent[-1]) != np.sign(b.tangent[-1]) and a.tangent[-1] != 0.0:
        kinds.append("fold")
    if a.unstable_count == b.unstable_count:
        return kinds
    for name in ("period-doubling", "neimark-sacker", "branch-point"):
        if name == "branch-point" and kinds:
            continue
        fa, fb = indicator(a, name), indicator(b, name)
        if math.isfinite(fa) and math.isfinite(fb) and fa * fb <= 0.0:
            kinds.append(name)
    return kinds


def detect(a: BranchPoint, b: BranchPoint) -> str | None:
    """The first kind of :func:`detect_all` between ``a`` and ``b``, or None."""
    kinds = detect_all(a, b)
    return kinds[0] if kinds else None


def _illinois(problem, a, b, f, template, settings):
    """A zero of ``f(point)`` between ``a`` and ``b`` by the Illinois method in arclength from ``a``.

    Returns
    -------
    (the last point tried, its bracket width in σ, why the bracket stopped above ``locate_tolerance`` or "")
    """
    lo, hi = 0.0, float(a.tangent @ (b.u - a.u))
    flo, fhi = f(a), f(b)
    best, side, why = (b if abs(fhi) < abs(flo) else a), 0, ""
    for _ in range(LOCATE_ITERATIONS):
        if hi - lo <= settings.locate_tolerance:
            break
        s = hi - fhi * (hi - lo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        try:
            pt = _arc_point(problem, a, s, template, settings)
        except Failure as exc:
            why = f"the correction failed inside the bracket ({exc.reason})"
            break
        value = f(pt)
        if not math.isfinite(value):
            why = "the test function is not defined inside the bracket"
            break
        best = pt
        if value == 0.0:
            lo = hi = s
            break
        if (value > 0) == (fhi > 0):
            hi, fhi = s, value
            if side == 1:
                flo *= 0.5  # Illinois: halve the stale end
            side = 1
        else:
            lo, flo = s, value
            if side == -1:
                fhi *= 0.5
            side = -1
    else:
        why = f"no bracket below {settings.locate_tolerance:g} in {LOCATE_ITERATIONS} steps"
    if hi - lo > settings.locate_tolerance and not why:
        why = "the bracket stopped shrinking"
    return best, hi - lo, why


def locate_bifurcation(problem: ShootingProblem, a: BranchPoint, b: BranchPoint, kind: str, template: np.ndarray,
                       settings: ContinuationConfig) -> tuple[BranchPoint, float]:
    """Locate a bifurcation of ``kind`` between ``a`` and ``b`` by the Illinois method in arclength.

    Returns
    -------
    (BranchPoint at the located value, bracket width in σ)
    """
    best, width, _ = _illinois(problem, a, b, lambda p: indicator(p, kind), template, settings)
    return best, width


def locate_change(problem: ShootingProblem, a: BranchPoint, b: BranchPoint, key: Callable[[BranchPoint], Hashable],
                  template: np.ndarray, settings: ContinuationConfig) -> tuple[BranchPoint, BranchPoint, float]:
    """Bisection in arclength for the change of ``key(point)`` between ``a`` and ``b``.

    Returns
    -------
    (last point with a's key, first point with b's key, bracket width in σ)
    """
    before, after, width, _ = _bisect(problem, a, b, key, template, settings)
    return before, after, width


def _bisect(problem, a, b, key, template, settings):
    """:func:`locate_change`, and why the bracket stopped above ``locate_tolerance`` ("" when it did not)."""
    lo, hi = 0.0, float(a.tangent @ (b.u - a.u))
    before, after, old, why = a, b, key(a), ""
    for _ in range(LOCATE_ITERATIONS):
        if hi - lo <= settings.locate_tolerance:
            break
        s = 0.5 * (lo + hi)
        try:
            pt = _arc_point(problem, a, s, template, settings)
        except Failure as exc:
            why = f"the correction failed inside the bracket ({exc.reason})"
            break
        if key(pt) == old:
            lo, before = s, pt
        else:
            hi, after = s, pt
    return before, after, hi - lo, why


def _unlocated(sp, why, settings):
    """Mark ``sp`` as detected but not located to ``locate_tolerance``, with the reason in its note."""
    sp.located = False
    text = f"not located to {settings.locate_tolerance:g}: {why}"
    sp.note = f"{sp.note}; {text}" if sp.note else text
    return sp


def crossing_kind(before: BranchPoint, after: BranchPoint) -> tuple[str, complex]:
    """The kind of the multiplier that crosses the unit circle between two points (by its value outside)."""
    outside = before if before.unstable_count > after.unstable_count else after
    mu = np.asarray(outside.multipliers)
    out = mu[np.abs(mu) > 1.0 + UNIT]
    c = out[np.argmin(np.abs(out)) if out.size else 0] if out.size else complex(math.nan, math.nan)
    if abs(c.imag) > COMPLEX * abs(c):
        return "neimark-sacker", c
    return ("period-doubling" if c.real < 0 else "branch-point"), c


def bifurcations(problem: ShootingProblem, a: BranchPoint, b: BranchPoint, index: int, template: np.ndarray,
                 settings: ContinuationConfig) -> list[SpecialPoint]:
    """Every bifurcation between two consecutive points of the same signature, each located or marked as not.

    Each kind whose test function changes sign is located by :func:`_illinois`; a change of the
    number of multipliers outside the unit circle larger than these account for (with the weights of
    :data:`WEIGHT`) is located by bisection on that number itself.
    A point is *located* only when its bracket reached ``locate_tolerance``.
    """
    out = []
    kinds = detect_all(a, b)
    for kind in kinds:
        pt, width, why = _illinois(problem, a, b, lambda p, k=kind: indicator(p, k), template, settings)
        mu = _nearest(pt.multipliers, kind)[0]
        sp = SpecialPoint(kind, pt.parameter, index, pt, width, complex(mu))
        out.append(_unlocated(sp, why, settings) if width > settings.locate_tolerance else sp)
    delta = abs(b.unstable_count - a.unstable_count)
    if delta > sum(WEIGHT[k] for k in kinds):  # a crossing that no test function brackets
        before, after, width, why = _bisect(problem, a, b, lambda p: p.unstable_count, template, settings)
        if before.unstable_count == after.unstable_count:
            before, after, width, why = a, b, float(a.tangent @ (b.u - a.u)), ("the number of unstable multipliers "
                                                                               "is not monotone inside the step")
        kind, mu = crossing_kind(before, after)
        sp = SpecialPoint(kind, 0.5 * (before.parameter + after.parameter), index, before, width, complex(mu),
                          note=f"unstable multipliers {before.unstable_count} -> {after.unstable_count}, no test "
                               "function changes sign")
        out.append(_unlocated(sp, why or "the bracket stopped shrinking", settings)
                   if width > settings.locate_tolerance else sp)
    return sorted(out, key=lambda sp: float(a.tangent @ (sp.point.u - a.u)))


def antisymmetric(problem: ShootingProblem, u: np.ndarray) -> np.ndarray:
    """x_{0..m−1} − x_{m..2m−1} of a period-2m orbit u: zero where it is a period-m orbit written twice."""
    m = problem.period // 2
    x = np.asarray(u[:-1]).reshape(problem.period, problem.k)
    return (x[:m] - x[m:]).ravel()


def _halving(problem, a, b):
    """Whether a period-2m branch passes through a period-m orbit between ``a`` and ``b`` (its antisymmetric part
    changes sign): it meets a period doubling of its period-m parent there."""
    if problem.period % 2:
        return False
    da, db = antisymmetric(problem, a.u), antisymmetric(problem, b.u)
    return float(da @ db) < 0.0


def locate_halving(problem: ShootingProblem, a: BranchPoint, b: BranchPoint, template: np.ndarray,
                   settings: ContinuationConfig) -> SpecialPoint:
    """The period-m orbit where a period-2m branch meets its parent between ``a`` and ``b``.

    Returns
    -------
    (SpecialPoint of kind "period-halving", index unset)
    """
    w = antisymmetric(problem, a.u)
    w = w / max(float(np.linalg.norm(w)), 1e-300)
    pt, width, why = _illinois(problem, a, b, lambda p: float(antisymmetric(problem, p.u) @ w), template, settings)
    mu = _nearest(pt.multipliers, "fold")[0]  # the parent's −1 is the doubled map's +1
    sp = SpecialPoint("period-halving", pt.parameter, 0, pt, width, complex(mu),
                      note=f"meets the period doubling of the period-{problem.period // 2} branch")
    return _unlocated(sp, why, settings) if width > settings.locate_tolerance else sp


def _along(u, tangent, known):
    """The index of a followed branch that u lies on, its tangent parallel (None: on none).

    ``known`` is a list of (branch index, (m, nk + 1) points in arclength order, (m, nk + 1) tangents).
    """
    for index, points, tangents in known:
        if points.shape[0] < 2 or points.shape[1] != u.size:
            continue
        a, d = points[:-1], np.diff(points, axis=0)
        length = np.linalg.norm(d, axis=1)
        t = np.clip(np.einsum("ij,ij->i", u - a, d) / np.maximum(length**2, 1e-300), 0.0, 1.0)
        dist = np.linalg.norm(a + t[:, None] * d - u, axis=1)
        near = np.flatnonzero(dist < JOINS * np.maximum(length, 1e-12))
        if any(abs(float(tangents[j] @ tangent)) > PARALLEL for j in near):
            return index
    return None


def known_branches(problem: ShootingProblem, branches: Sequence[Branch]) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """The followed branches of ``problem``'s period as :func:`_along` reads them, every cyclic relabelling."""
    out = []
    for i, br in enumerate(branches):
        if br.period != problem.period or len(br.points) < 2:
            continue
        for m in range(problem.period):
            u = np.array([_roll(problem, p.u, m) for p in br.points])
            t = np.array([_roll(problem, p.tangent, m) for p in br.points])
            out.append((i, u, t))
    return out


# --- following a branch in one direction -------------------------------------------------------------------


def _passes(target, a, b, ds):
    """Whether the chord from a to b passes within CLOSED ds of ``target`` (a closed branch returning to its start)."""
    d = b - a
    t = min(max(float((target - a) @ d) / max(float(d @ d), 1e-300), 0.0), 1.0)
    return float(np.linalg.norm(a + t * d - target)) < CLOSED * ds


def _roll(problem, v, m):
    """The vector v = (x_0, …, x_{n−1}, λ) with its sections relabelled x_m, …, x_{m−1}."""
    x = np.asarray(v[:-1]).reshape(problem.period, problem.k)
    return np.concatenate([np.roll(x, -m, axis=0).ravel(), np.asarray(v[-1:])])


def _shifts(problem, point):
    """u of ``point`` with its sections relabelled x_m, …, x_{m−1}: the same orbit, for every m."""
    return [_roll(problem, point.u, m) for m in range(problem.period)]


def _impacts(point):
    return point.signature[:3]


def _announce(found, problem, note):
    for sp in found if note else ():
        note(f"{sp.kind} at {problem.parameter} = {sp.parameter:.10g} (multiplier {sp.multiplier:.6g})"
             + ("" if sp.located else f" ({sp.note})"))


def follow(problem: ShootingProblem, start: BranchPoint, template: np.ndarray, settings: ContinuationConfig,
           note: str | None = None,
           known: Sequence[tuple[int, np.ndarray, np.ndarray]] = ()
           ) -> tuple[list[BranchPoint], list[SpecialPoint], str]:
    """Continue from ``start`` along its tangent until a stop condition.

    Besides the range, the steps, a Newton failure, a grazing (``grazing = "stop"``) and a closed branch,
    a period-2m branch ends where it passes through a period-m orbit (a *period halving*: it meets a
    period doubling of its parent, beyond which it would retrace its own orbits relabelled), and any
    branch ends where it runs along one of ``known`` (:func:`known_branches`), which was followed already.

    Returns
    -------
    (points after start, special points with ``index`` counted from start = 0, stop reason)
    """
    points, special = [], []
    cur, ds = start, settings.step
    lo, hi = settings.min, settings.max
    for bound, outward in ((lo, -1.0), (hi, 1.0)):  # a start on a bound, its tangent pointing out: done
        if cur.parameter == bound and np.sign(cur.tangent[-1]) == outward:
            return points, special, f"parameter range: {problem.parameter} = {bound:g} reached"
    for _ in range(settings.max_steps):
        while True:  # one accepted step, or the end
            try:
                new = _arc_point(problem, cur, ds, template, settings)
                if not step_too_long(new.u, cur.u, new.tangent, cur.tangent, ds):
                    break
                reason = "the corrected point left the branch (step too long)"
            except Failure as exc:
                reason = exc.reason
            ds *= 0.5
            if ds < settings.min_step:
                return points, special, f"Newton failure: {reason}"
        if len(points) >= 3 and any(_passes(t, cur.u, new.u, ds) for t in _shifts(problem, start)):
            return points, special, CLOSED_REASON
        joined = _along(new.u, new.tangent, known)
        if joined is not None:
            return points, special, (f"{JOINED_REASON} (branch {joined}) at {problem.parameter} = "
                                     f"{new.parameter:.10g}")
        lam = new.parameter
        if not lo <= lam <= hi:  # the end of the range: the orbit at the bound itself
            bound = hi if lam > hi else lo
            row = np.zeros_like(cur.u)
            row[-1] = 1.0
            try:
                frac = (bound - cur.parameter) / (lam - cur.parameter)
                u, ev, its = correct(problem, cur.u + frac * (new.u - cur.u), template, row, bound, settings)
                last = make_point(problem, u, ev, template, cur.tangent, its, float(np.linalg.norm(u - cur.u)))
            except Failure:
                last = None
            if last is not None and _impacts(last) == _impacts(cur):
                points.append(last)
            return points, special, f"parameter range: {problem.parameter} = {bound:g} reached"
        index = len(points)  # the index of cur, counted from start = 0
        if _halving(problem, cur, new):
            h = locate_halving(problem, cur, new, template, settings)
            h.index, h.on_point = index + 1, True
            points.append(h.point)
            special.append(h)
            if note:
                note(f"period halving at {problem.parameter} = {h.parameter:.10g} ({h.note})")
            return points, special, (f"{HALVING_REASON}: the orbit becomes one of period {problem.period // 2} at "
                                     f"{problem.parameter} = {h.parameter:.10g} ({h.note})")
        if _impacts(new) != _impacts(cur):
            before, after, width, why = _bisect(problem, cur, new, _impacts, template, settings)
            g = SpecialPoint("grazing", 0.5 * (before.parameter + after.parameter), index, before, width,
                             note=f"{before.label} -> {after.label}")
            if width > settings.locate_tolerance:
                _unlocated(g, why or "the bracket stopped shrinking", settings)
            found = bifurcations(problem, cur, before, index, template, settings) if before is not cur else []
            if note:
                note(f"grazing at {problem.parameter} = {g.parameter:.10g} ({g.note})")
            if settings.grazing == "stop":  # the other side is not followed
                _announce(found, problem, note)
                special += found
                if before is not cur:
                    points.append(before)
                    g.index = index + 1
                g.on_point = True
                special.append(g)
                return points, special, f"grazing: the impact signature changes ({g.note})"
            if before.unstable_count != after.unstable_count:  # the Jacobian of the map jumps at the grazing
                kind, mu = crossing_kind(before, after)
                found.append(SpecialPoint(kind, g.parameter, index, before, width, complex(mu),
                                          note=f"unstable multipliers {before.unstable_count} -> "
                                               f"{after.unstable_count} across the grazing ({g.note}), where the "
                                               "map's Jacobian jumps", located=g.located))
            if after is not new:
                found += bifurcations(problem, after, new, index, template, settings)
            _announce(found, problem, note)
            special += [g] + found
        else:
            if new.signature[3] != cur.signature[3]:  # the map is C¹ there: its multipliers change continuously
                before, after, width, why = _bisect(problem, cur, new, lambda p: p.signature[3], template, settings)
                c = SpecialPoint("clearance-grazing", 0.5 * (before.parameter + after.parameter), index, before,
                                 width, note=f"c = {before.signature[3]} -> {after.signature[3]}")
                special.append(_unlocated(c, why or "the bracket stopped shrinking", settings)
                               if width > settings.locate_tolerance else c)
            found = bifurcations(problem, cur, new, index, template, settings)
            _announce(found, problem, note)
            special += found
        points.append(new)
        cur = new
        if new.iterations <= 2:
            ds = min(ds * GROW, settings.max_step)
        elif new.iterations > 3:
            ds = max(ds * SHRINK, settings.min_step)
    return points, special, f"maximum number of steps ({settings.max_steps}) reached"


# --- starting a branch -------------------------------------------------------------------------------------


def start_point(problem: ShootingProblem, state: np.ndarray, lam: float,
                settings: ContinuationConfig) -> tuple[BranchPoint, np.ndarray]:
    """The periodic orbit of period n near ``state`` at λ (Newton at fixed λ), with its tangent.

    The n section guesses are ``state`` and its images P^i(state).  The tangent points to
    increasing λ.

    Raises
    ------
    Failure
        When Newton does not converge (the reason says why).
    """
    cfg = problem.at(lam)
    tr = Trajectory(cfg, np.asarray(state, dtype=float), model_tables(cfg))
    rec = tr.advance(problem.period - 1, record=True) if problem.period > 1 else None
    template = np.vstack([np.asarray(state, dtype=float)[None, :]] + ([rec.strobe] if rec is not None else []))
    if template.shape[0] != problem.period:
        raise Failure(f"the start state cannot be integrated over {problem.period} periods")
    row = np.zeros(problem.size + 1)
    row[-1] = 1.0
    u, ev, its = correct(problem, problem.pack(template, lam), template, row, float(lam), settings)
    pt = make_point(problem, u, ev, template, row, its)
    if pt is None:
        raise Failure("the start orbit cannot be integrated")
    return pt, template


def _assemble(problem, start, down, up, origin):
    """One Branch from the start and the two directions (the down points reversed before the start)."""
    br = Branch(parameter=problem.parameter, period=problem.period, origin=origin)
    d_points, d_special, d_stop = down if down is not None else ([], [], None)
    u_points, u_special, u_stop = up if up is not None else ([], [], None)
    for p in d_points:  # tangents along the branch order (increasing arclength from the down end)
        p.tangent = -p.tangent
    br.points = list(reversed(d_points)) + [start] + list(u_points)
    offset = len(d_points)
    flipped = {id(p) for p in d_points}
    for sp in d_special:  # position i of the down run (start = 0) is point offset - i in branch order
        sp.index = offset - sp.index - (0 if sp.on_point else 1)
        if sp.point is not None and id(sp.point) not in flipped:
            sp.point.tangent = -sp.point.tangent
            flipped.add(id(sp.point))
    for sp in u_special:
        sp.index = offset + sp.index
    br.special = [SpecialPoint("start", start.parameter, offset, start, on_point=True)]
    br.special += sorted(d_special, key=lambda s: s.index) + sorted(u_special, key=lambda s: s.index)
    if d_stop is not None:
        br.stops["down"] = d_stop
        br.special.insert(0, SpecialPoint("end", br.points[0].parameter, 0, br.points[0], note=d_stop, on_point=True))
    if u_stop is not None:
        br.stops["up"] = u_stop
        br.special.append(SpecialPoint("end", br.points[-1].parameter, len(br.points) - 1, br.points[-1],
                                       note=u_stop, on_point=True))
    return br


def continue_branch(problem: ShootingProblem, state: np.ndarray, lam: float, settings: ContinuationConfig, *,
                    direction: str = "both", note: str | None = None, origin: str = "start") -> Branch:
    """Follow the branch of period-n orbits through (``state``, λ) in one or both directions.

    Parameters
    ----------
    problem : ShootingProblem
    state : ndarray (14,), a state near a point of the orbit at λ
    lam : float, the start value
    settings : ContinuationConfig
    direction : "both", "up" (increasing λ first) or "down"
    note : callable, optional, receives a line for each special point found

    Returns
    -------
    Branch
    """
    start, template = start_point(problem, state, lam, settings)
    runs = {}
    for name, sign in (("up", 1.0), ("down", -1.0)):
        closed = any(run[2].startswith(CLOSED_REASON) for run in runs.values())
        if direction in (name, "both") and not closed:  # a closed branch is whole from one direction
            runs[name] = follow(problem, _oriented(start, sign), template, settings, note)
    return _assemble(problem, start, runs.get("down"), runs.get("up"), origin)


def _oriented(point, sign):
    """A copy of ``point`` whose tangent has a λ-component of the sign of ``sign``."""
    p = copy.copy(point)
    if np.sign(p.tangent[-1]) != sign:
        p.tangent = -p.tangent
    return p


def doubled_branch(problem: ShootingProblem, branch: Branch, special: SpecialPoint, settings: ContinuationConfig,
                   note: str | None = None, followed: Sequence[Branch] = ()) -> Branch:
    """The period-2n branch born at the period doubling ``special`` of ``branch`` (one direction, away from it).

    It ends, besides the stops of :func:`follow`, where it meets another period doubling of its parent
    (a period halving), or where it runs along one of the branches ``followed`` already.

    Raises
    ------
    Failure
        When no doubled orbit is found next to the flip.
    """
    pd = special.point
    n, k = problem.period, problem.k
    _, M = floquet(pd.matrices)
    w, vecs = np.linalg.eig(M)
    v = np.real(vecs[:, np.argmin(np.abs(w + 1.0))])
    vs = [v]
    for i in range(n - 1):
        vs.append(pd.matrices[i] @ vs[-1])
    vs = np.array(vs)
    double = problem.with_period(2 * n)
    template = np.vstack([pd.sections, pd.sections])
    u_pd = double.pack(template, pd.parameter)
    tau = np.concatenate([vs.ravel(), -vs.ravel(), [0.0]])
    tau /= np.linalg.norm(tau)
    a = settings.step
    u, ev, its = correct(double, u_pd + a * tau, template, tau, tau @ u_pd + a, settings)
    first = make_point(double, u, ev, template, tau, its, a)
    if first is None:
        raise Failure("the doubled orbit next to the flip cannot be integrated")
    run = follow(double, first, template, settings, note, known=known_branches(double, followed))
    origin = f"period doubling of the period-{n} branch at {problem.parameter} = {pd.parameter:.10g}"
    br = _assemble(double, first, None, run, origin)
    br.stops = {"away": br.stops.pop("up")}
    return br


# --- from a config: the start, the branch, the branches switched to ----------------------------------------


def start_value(cfg: Config) -> float:
    """The value of the continued parameter at the config's point (the first of an (x, y, z) triple)."""
    value = getattr(cfg.parameters, cfg.continuation.parameter)
    return float(value[0] if isinstance(value, tuple) else value)


def continue_from(cfg: Config, state: np.ndarray | None = None, *, period: int = 0,
                  note: str | None = None) -> list[Branch]:
    """The branches of ``cfg``'s ``[continuation]``: the one through the start, then those switched to.

    Parameters
    ----------
    cfg : Config; the start is its point ([parameters])
    state : ndarray (14,), optional
        A state on (or near) the start orbit; default: ``[initial]`` settled by the transient of
        :func:`bevelsweep.analysis.point.simulate_point`, whose label also gives the period.
    period : int, the period when ``[continuation] period`` is 0 and ``state`` is given (a sweep row's n)
    note : callable, optional, receives a line for each special point found

    Returns
    -------
    list of Branch

    Raises
    ------
    ConfigError
        When the start lies outside [min, max].
    BevelsweepError
        When no periodic orbit is found at the start.
    """
    from ..errors import ConfigError
    from .point import simulate_point

    settings = cfg.continuation
    lam = start_value(cfg)
    if not settings.min <= lam <= settings.max:
        raise ConfigError(f"parameters.{settings.parameter}", lam, "the start of the continuation must lie in "
                          f"[continuation] [min, max] = [{settings.min:g}, {settings.max:g}]", source=cfg.source)
    n, label = settings.period or period, "given"
    if state is None:
        result = simulate_point(cfg)
        state, label = result.final_state, result.label
        n = n or result.n
    if n == 0:
        raise BevelsweepError(f"the start ({settings.parameter} = {lam:g}, {label}) has no period: set "
                              "[continuation] period, or start from a periodic point")
    problem = ShootingProblem(cfg, settings.parameter, n, fd_step=settings.fd_step,
                              samples_per_period=settings.samples_per_period)
    try:
        main = continue_branch(problem, state, lam, settings, direction=settings.direction, note=note,
                               origin=f"start at {settings.parameter} = {lam:g} ({label})")
    except Failure as exc:
        raise BevelsweepError(f"no periodic orbit of period {n} at the start ({settings.parameter} = {lam:g}): "
                              f"{exc.reason}") from None
    branches = [main]
    if settings.switch_period_doubling:
        for sp in [s for s in main.special if s.kind == "period-doubling"]:
            if not sp.located:
                if note:
                    note(f"no doubled branch at {settings.parameter} = {sp.parameter:.10g}: the flip is not located")
                continue
            reached = _halved_at(branches, sp)
            if reached is not None:  # its doubled branch is followed already: it ended at this flip
                if note:
                    note(f"no doubled branch at {settings.parameter} = {sp.parameter:.10g}: branch {reached} ends "
                         "there (period halving), so its doubled branch is that one")
                continue
            try:
                branches.append(doubled_branch(problem, main, sp, settings, note, followed=branches))
            except Failure as exc:
                if note:
                    note(f"no doubled branch at {settings.parameter} = {sp.parameter:.10g}: {exc.reason}")
    return branches


def _halved_at(branches, flip):
    """The index of a branch that ends in a period halving at the period doubling ``flip``, or None.

    The same flip: λ within 1e-6 (1 + |λ|) and the halving orbit's first section within 1e-5 (1 + |x|)
    of one of the flip orbit's sections.
    """
    lam, x = flip.parameter, flip.point.sections
    for i, br in enumerate(branches):
        for sp in br.special:
            if sp.kind != "period-halving" or sp.point is None or abs(sp.parameter - lam) > 1e-6 * (1 + abs(lam)):
                continue
            d = np.min(np.max(np.abs(x - sp.point.sections[0][None, :]), axis=1))
            if d <= 1e-5 * (1.0 + float(np.max(np.abs(x)))):
                return i
    return None


__all__ = ["Branch", "BranchPoint", "SpecialPoint", "Failure", "KINDS", "BIFURCATIONS", "continue_branch", "continue_from",
           "start_value", "bifurcations", "crossing_kind", "detect_all", "antisymmetric", "locate_halving",
           "known_branches",
           "doubled_branch", "follow", "start_point", "correct", "detect", "locate_bifurcation", "locate_change",
           "indicator", "ShootingProblem"]
