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
M = M_{n−1} ⋯ M_0.  Between two points of the same impact signature a bifurcation is *detected*
when the number of multipliers outside the unit circle changes, or when the λ-component of the
tangent changes sign (a fold), and then *located* on the branch by the Illinois (regula falsi)
method in the arclength σ from the earlier point, each trial point corrected onto the branch, on
the test function of its kind, until the bracket in σ is below ``locate_tolerance`` (so |Δλ| is
too, |dλ/dσ| ≤ 1):

* fold (saddle-node): τ_λ, the λ-component of the tangent (a real multiplier through +1, λ turns);
* branch point: μ_c − 1, μ_c the real multiplier nearest +1 (it crosses +1 while λ does not turn);
* period doubling (flip): |μ_c| − 1, μ_c the multiplier nearest −1;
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

References
----------
Keller, H. B. (1977). Numerical solution of bifurcation and nonlinear eigenvalue problems. In
    Applications of Bifurcation Theory, ed. P. Rabinowitz, Academic Press, 359-384.
Seydel, R. (2010). Practical Bifurcation and Stability Analysis, 3rd ed., Springer, ch. 4, 5, 7.
Kuznetsov, Yu. A. (2004). Elements of Applied Bifurcation Theory, 3rd ed., Springer, ch. 4, 10.
Dankowicz, H., Schilder, F. (2013). Recipes for Continuation. SIAM (COCO; the ``hspo`` toolbox).
Leine, R. I., Nijmeijer, H. (2004). Dynamics and Bifurcations of Non-Smooth Mechanical Systems. Springer.
"""

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import BevelsweepError
from .shooting import ShootingProblem, evaluate, floquet, scale, surfaces
from .trajectory import Trajectory, model_tables

MAX_TURN = 0.5          # rad: a larger angle between consecutive tangents rejects the step (another branch)
GROW, SHRINK = 1.5, 0.7  # step factors after an easy (<= 2 Newton steps) and a hard (> 3) correction
LOCATE_ITERATIONS = 60  # bisection / Illinois steps of one location at most
COMPLEX = 1e-7          # |Im μ| above this (relative to |μ|) makes a multiplier complex
UNIT = 1e-9             # |μ| within this of 1 counts as on the unit circle (not outside)
CLOSED = 0.05           # a chord passing within this many steps of the start closes the branch
CLOSED_REASON = "the branch closed on itself (back at its start orbit)"

KINDS = ("start", "end", "fold", "branch-point", "period-doubling", "neimark-sacker", "grazing",
         "clearance-grazing")  # the special points, in the order of their codes in files
BIFURCATIONS = ("fold", "branch-point", "period-doubling", "neimark-sacker")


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
    def parameter(self):
        return float(self.u[-1])

    @property
    def modulus(self):
        return float(np.abs(self.multipliers[0]))

    @property
    def stable(self):
        return self.modulus < 1.0

    @property
    def unstable_count(self):
        """Multipliers outside the unit circle."""
        return int(np.count_nonzero(np.abs(self.multipliers) > 1.0 + UNIT))

    @property
    def label(self):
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


@dataclass
class Branch:
    """A branch of periodic orbits of period ``period`` in ``parameter``: points in arclength order."""

    parameter: str
    period: int
    points: list = field(default_factory=list)
    special: list = field(default_factory=list)
    stops: dict = field(default_factory=dict)  # direction ("down", "up", or "away") -> why it ended
    origin: str = ""

    def values(self):
        return np.array([p.parameter for p in self.points])


class Failure(Exception):
    """A correction that did not converge; ``reason`` says why."""

    def __init__(self, reason):
        super().__init__(reason)
        self.reason = reason


# --- Newton on the bordered system -------------------------------------------------------------------------


def correct(problem, u0, template, row, target, settings):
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
                raise Failure(f"the Newton residual grew twice in a row ({res:.3g}) at {problem.parameter} = "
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
    raise Failure(f"no convergence in {settings.newton_iterations} Newton steps (residual {best:.3g}) at "
                  f"{problem.parameter} = {u[-1]:.10g}")


def tangent_of(jacobian, row):
    """The unit null vector τ of G_u with row·τ > 0: solves [G_u; row] τ = (0, 1)."""
    A = np.vstack([jacobian, row[None, :]])
    b = np.zeros(A.shape[0])
    b[-1] = 1.0
    t = np.linalg.solve(A, b)
    return t / np.linalg.norm(t)


def make_point(problem, u, ev, template, row, iterations, step=0.0):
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
    """The critical multiplier of a kind of bifurcation, and the test function there."""
    mu = np.asarray(mu)
    complex_ = np.abs(mu.imag) > COMPLEX * np.maximum(np.abs(mu), 1e-300)
    if kind == "period-doubling":
        c = mu[np.argmin(np.abs(mu + 1.0))]
        return c, abs(c) - 1.0
    if kind == "neimark-sacker":
        if not complex_.any():
            return complex(math.nan, math.nan), math.nan
        cand = mu[complex_]
        c = cand[np.argmin(np.abs(np.abs(cand) - 1.0))]
        return c, abs(c) - 1.0
    c = mu[np.argmin(np.abs(mu - 1.0))]  # fold, branch point
    return c, c.real - 1.0


def indicator(point, kind):
    """The test function of ``kind`` at ``point`` (its sign changes at the bifurcation)."""
    if kind == "fold":
        return float(point.tangent[-1])
    return _nearest(point.multipliers, kind)[1]


def detect(a, b):
    """The kind of bifurcation between two points of the same impact signature, or None."""
    if np.sign(a.tangent[-1]) != np.sign(b.tangent[-1]) and a.tangent[-1] != 0.0:
        return "fold"
    if a.unstable_count == b.unstable_count:
        return None
    best, kind = math.inf, None
    for name in ("period-doubling", "neimark-sacker", "branch-point"):
        fa, fb = indicator(a, name), indicator(b, name)
        if math.isfinite(fa) and math.isfinite(fb) and fa * fb <= 0.0:
            d = min(abs(fa), abs(fb))
            if d < best:
                best, kind = d, name
    return kind


def locate_bifurcation(problem, a, b, kind, template, settings):
    """Locate a bifurcation of ``kind`` between ``a`` and ``b`` by the Illinois method in arclength.

    Returns
    -------
    (BranchPoint at the located value, bracket width in σ)
    """
    lo, hi = 0.0, float(a.tangent @ (b.u - a.u))
    flo, fhi = indicator(a, kind), indicator(b, kind)
    best, side = (b if abs(fhi) < abs(flo) else a), 0
    for _ in range(LOCATE_ITERATIONS):
        if hi - lo <= settings.locate_tolerance:
            break
        s = hi - fhi * (hi - lo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        try:
            pt = _arc_point(problem, a, s, template, settings)
        except Failure:
            break
        f = indicator(pt, kind)
        best = pt
        if f == 0.0:
            lo = hi = s
            break
        if (f > 0) == (fhi > 0):
            hi, fhi = s, f
            if side == 1:
                flo *= 0.5  # Illinois: halve the stale end
            side = 1
        else:
            lo, flo = s, f
            if side == -1:
                fhi *= 0.5
            side = -1
    return best, hi - lo


def locate_change(problem, a, b, key, template, settings):
    """Bisection in arclength for the change of ``key(point)`` between ``a`` and ``b``.

    Returns
    -------
    (last point with a's key, first point with b's key, bracket width in σ)
    """
    lo, hi = 0.0, float(a.tangent @ (b.u - a.u))
    before, after, old = a, b, key(a)
    for _ in range(LOCATE_ITERATIONS):
        if hi - lo <= settings.locate_tolerance:
            break
        s = 0.5 * (lo + hi)
        try:
            pt = _arc_point(problem, a, s, template, settings)
        except Failure:
            break
        if key(pt) == old:
            lo, before = s, pt
        else:
            hi, after = s, pt
    return before, after, hi - lo


# --- following a branch in one direction -------------------------------------------------------------------


def _passes(target, a, b, ds):
    """Whether the chord from a to b passes within CLOSED ds of ``target`` (a closed branch returning to its start)."""
    d = b - a
    t = min(max(float((target - a) @ d) / max(float(d @ d), 1e-300), 0.0), 1.0)
    return float(np.linalg.norm(a + t * d - target)) < CLOSED * ds


def _shifts(problem, point):
    """u of ``point`` with its sections relabelled x_m, …, x_{m−1}: the same orbit, for every m."""
    n, k = problem.period, problem.k
    x = point.u[:-1].reshape(n, k)
    return [np.concatenate([np.roll(x, -m, axis=0).ravel(), point.u[-1:]]) for m in range(n)]


def _impacts(point):
    return point.signature[:3]


def follow(problem, start, template, settings, note=None):
    """Continue from ``start`` along its tangent until a stop condition.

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
                far = np.linalg.norm(new.u - cur.u) > 2.0 * ds + 1e-12
                turned = float(new.tangent @ cur.tangent) < math.cos(MAX_TURN)
                if not (far or turned):
                    break
                reason = "the corrected point left the branch (step too long)"
            except Failure as exc:
                reason = exc.reason
            ds *= 0.5
            if ds < settings.min_step:
                return points, special, f"Newton failure: {reason}"
        if len(points) >= 3 and any(_passes(t, cur.u, new.u, ds) for t in _shifts(problem, start)):
            return points, special, CLOSED_REASON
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
        if _impacts(new) != _impacts(cur):
            before, after, width = locate_change(problem, cur, new, _impacts, template, settings)
            g = SpecialPoint("grazing", 0.5 * (before.parameter + after.parameter), index, before, width,
                             note=f"{before.label} -> {after.label}")
            if note:
                note(f"grazing at {problem.parameter} = {g.parameter:.10g} ({g.note})")
            if settings.grazing == "stop":
                if before is not cur:
                    points.append(before)
                    g.index = index + 1
                g.on_point = True
                special.append(g)
                return points, special, f"grazing: the impact signature changes ({g.note})"
            special.append(g)
        elif new.signature[3] != cur.signature[3]:
            before, after, width = locate_change(problem, cur, new, lambda p: p.signature[3], template, settings)
            special.append(SpecialPoint("clearance-grazing", 0.5 * (before.parameter + after.parameter), index,
                                        before, width, note=f"c = {before.signature[3]} -> {after.signature[3]}"))
        else:
            kind = detect(cur, new)
            if kind is not None:
                pt, width = locate_bifurcation(problem, cur, new, kind, template, settings)
                mu = _nearest(pt.multipliers, "fold" if kind == "fold" else kind)[0]
                sp = SpecialPoint(kind, pt.parameter, index, pt, width, complex(mu))
                special.append(sp)
                if note:
                    note(f"{kind} at {problem.parameter} = {sp.parameter:.10g} (multiplier {mu:.6g})")
        points.append(new)
        cur = new
        if new.iterations <= 2:
            ds = min(ds * GROW, settings.max_step)
        elif new.iterations > 3:
            ds = max(ds * SHRINK, settings.min_step)
    return points, special, f"maximum number of steps ({settings.max_steps}) reached"


# --- starting a branch -------------------------------------------------------------------------------------


def start_point(problem, state, lam, settings):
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


def continue_branch(problem, state, lam, settings, *, direction="both", note=None, origin="start"):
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


def doubled_branch(problem, branch, special, settings, note=None):
    """The period-2n branch born at the period doubling ``special`` of ``branch`` (one direction, away from it).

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
    run = follow(double, first, template, settings, note)
    origin = f"period doubling of the period-{n} branch at {problem.parameter} = {pd.parameter:.10g}"
    br = _assemble(double, first, None, run, origin)
    br.stops = {"away": br.stops.pop("up")}
    return br


# --- from a config: the start, the branch, the branches switched to ----------------------------------------


def start_value(cfg):
    """The value of the continued parameter at the config's point (the first of an (x, y, z) triple)."""
    value = getattr(cfg.parameters, cfg.continuation.parameter)
    return float(value[0] if isinstance(value, tuple) else value)


def continue_from(cfg, state=None, *, period=0, note=None):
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
            try:
                branches.append(doubled_branch(problem, main, sp, settings, note))
            except Failure as exc:
                if note:
                    note(f"no doubled branch at {settings.parameter} = {sp.parameter:.10g}: {exc.reason}")
    return branches


__all__ = ["Branch", "BranchPoint", "SpecialPoint", "Failure", "KINDS", "BIFURCATIONS", "continue_branch", "continue_from",
           "start_value",
           "doubled_branch", "follow", "start_point", "correct", "detect", "locate_bifurcation", "locate_change",
           "indicator", "ShootingProblem"]
