"""Curves of special points in two parameters: folds, period doublings, Neimark–Sacker points, grazings (numpy).

Description
-----------
A special point of a branch in λ₁ (:mod:`bevelsweep.analysis.branch`) is followed in a second
parameter λ₂: a ``[parameters]`` key, or a physical input (``physical.torque_Nm``, in its own units, as a
sweep of it sets it: :meth:`bevelsweep.config.Config.replace_parameter`).  The unknowns are z = (x_0, …, x_{n−1}, λ₁, λ₂), the section points of the
period-n orbit and both parameters, and every point of the curve solves the orbit and its defining
condition together (a minimally augmented system, Govaerts 2000, ch. 4; Kuznetsov 2004, §10.2):

    G_i(x, λ₁, λ₂) = P(x_i; λ₁, λ₂) − x_{(i+1) mod n} = 0,    ψ(x, λ₁, λ₂) = 0,

n k + 1 equations in n k + 2 unknowns: a curve, followed by pseudo-arclength continuation (the
border τ_jᵀ(z − z_j) = Δs, as for a branch).  The condition ψ is smooth where the curve is regular:

* fold: μ − 1, μ the real multiplier of M = M_{n−1} ⋯ M_0 nearest +1 (a simple eigenvalue is an
  analytic function of M);
* period doubling: μ + 1, μ the real multiplier nearest −1;
* Neimark–Sacker: |μ| − 1, μ the complex multiplier (Im μ > 0) nearest the unit circle;
* grazing: x_e − s D, x_e the local extremum of x_n over the orbit nearest the switching surface
  x_n = s D (s = +1 drive side, −1 back side), on the cubic Hermite interpolant of the dense samples
  (``samples_per_period`` per period); it changes sign where the orbit crosses the surface, and the
  orbit of the curve touches it tangentially.

G and its x and λ₁ columns come from :func:`bevelsweep.analysis.shooting.evaluate`, the λ₂ column
by a central difference like the λ₁ one; the row of ψ by central differences of ψ in x_0, λ₁ and λ₂
(ψ of the orbit through x_0: its n-period monodromy matrix, or its dense samples), evaluated once per
correction (a chord Newton on that row; the residuals are exact, so the converged point is).

**Resuming.**  :func:`curve_from` hands each accepted point and the step length after it to a
:class:`CurveJournal` and, given one that holds the steps of an earlier run, goes on from its last step:
what follows a step depends on that point, the step length and the count of points only, so the
resumed curve is the one the earlier run would have followed.

**Ends.**  A curve ends at the box ([continuation] min/max in λ₁, [curve] min/max in λ₂; the last
point is corrected onto the bound), after ``max_points``, when its correction fails below
``min_step``, or at a degenerate point, located by bisection in arclength to ``locate_tolerance``:

* *turn*: the λ₂-component of the tangent changes sign (the curve turns back in λ₂: two special
  points of the λ₁-branch meet, e.g. two folds at a cusp);
* *grazing* (a bifurcation curve): the impact signature of the orbit changes (the bifurcation meets a
  grazing, where the map's Jacobian jumps);
* *another multiplier*: the number of multipliers outside the unit circle, the critical one(s)
  excepted, changes: a second bifurcation meets this one (a grazing meets a fold, a fold meets a
  flip, …), named by the kind of the multiplier that crosses;
* *resonance*: the Neimark–Sacker pair becomes real, or the real critical multiplier of a fold or flip
  meets another and they leave the real axis (a strong resonance at ±1; marked not located, its
  bracket the last step tried).

References
----------
Govaerts, W. (2000). Numerical Methods for Bifurcations of Dynamical Equilibria. SIAM, ch. 4.
Kuznetsov, Yu. A. (2004). Elements of Applied Bifurcation Theory, 3rd ed., Springer, §10.2.
Dankowicz, H., Schilder, F. (2013). Recipes for Continuation. SIAM (grazing as a boundary condition).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

from ..dynamics.layout import IV, IX
from ..dynamics.status import Status
from ..errors import BevelsweepError, ConfigError
from .branch import COMPLEX, GROW, SHRINK, UNIT, Failure, stall_reason, step_too_long
from .floquet import monodromy
from .shooting import ShootingProblem, _extrema, evaluate, floquet, scale, surfaces
from .trajectory import Trajectory, model_tables

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping, Sequence
    from typing import Any
    from ..config import Config, ContinuationConfig

CURVE_KINDS = ("fold", "period-doubling", "neimark-sacker", "grazing")
ENDS = ("box", "turn", "grazing", "multiplier", "resonance", "failure", "points")  # what ends a curve
LOCATE_ITERATIONS = 40
UNDEFINED = "condition is not defined"  # the words of a Failure where the critical multiplier has left its kind


@dataclass(frozen=True)
class CurveConfig:
    """``[curve]``: the second parameter of a curve of special points, its box and its steps.

    The first parameter, its box, the Newton tolerance and steps, the difference step and the dense
    samples are those of ``[continuation]``.
    """

    parameter: str = "F"            # λ₂, a [parameters] key or a physical input (physical.<key>)
    min: float = 0.0                # the box in λ₂
    max: float = 0.5
    direction: str = "both"         # "both", "up" (increasing λ₂ first) or "down"
    step: float = 0.01              # arclength steps in (x, λ₁, λ₂)
    min_step: float = 1e-5
    max_step: float = 0.05
    max_points: int = 200           # points per direction at most
    tolerance: float = 1e-8         # |ψ| at a converged point (the multipliers carry the integration error)
    locate_tolerance: float = 1e-6  # arclength bracket of a located degenerate point
    source: str = None              # the file the section came from (for messages)

    KEYS = ("parameter", "min", "max", "direction", "step", "min_step", "max_step", "max_points", "tolerance",
            "locate_tolerance")

    def __post_init__(self):
        from ..config import PHYSICAL_SWEEPABLE, SWEEPABLE

        def bad(key, reason):
            raise ConfigError(f"curve.{key}", getattr(self, key), reason, source=self.source)

        if self.parameter not in SWEEPABLE + PHYSICAL_SWEEPABLE:
            bad("parameter", "must be a [parameters] key (" + ", ".join(SWEEPABLE) + ") or a physical input ("
                + ", ".join(PHYSICAL_SWEEPABLE) + ")")
        for key in ("min", "max", "step", "min_step", "max_step", "tolerance", "locate_tolerance"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                bad(key, "must be a finite number")
            object.__setattr__(self, key, float(v))
        if not isinstance(self.max_points, int) or isinstance(self.max_points, bool) or self.max_points < 1:
            bad("max_points", "must be an integer >= 1")
        if self.direction not in ("both", "up", "down"):
            bad("direction", 'must be one of "both", "up", "down"')
        if not self.min < self.max:
            bad("max", f"must be > min = {self.min:g}")
        for key in ("step", "min_step", "max_step", "tolerance", "locate_tolerance"):
            if getattr(self, key) <= 0:
                bad(key, "must be > 0")
        if not self.min_step <= self.step <= self.max_step:
            bad("step", f"must lie in [min_step, max_step] = [{self.min_step:g}, {self.max_step:g}]")

    @classmethod
    def from_table(cls, table: Mapping[str, Any], source: str | None = None) -> CurveConfig:
        """From a TOML table ({key: value}); an unknown key is bad input."""
        for key in table:
            if key not in cls.KEYS:
                raise ConfigError(f"curve.{key}", table[key], "is not a key of [curve] (its keys: "
                                  + ", ".join(cls.KEYS) + ")", source=source)
        return cls(**table, source=source)


@dataclass
class CurvePoint:
    """One point of a curve: an orbit on its special point, at (λ₁, λ₂)."""

    z: np.ndarray             # (n k + 2,) the section points on the active columns, λ₁, λ₂
    sections: np.ndarray      # (n, 14)
    multipliers: np.ndarray   # (k,) complex, largest modulus first
    critical: complex         # the multiplier of the condition (NaN for a grazing)
    condition: float          # ψ at the point
    tangent: np.ndarray       # (n k + 2,) unit tangent, oriented along the curve
    residual: float           # |G|_∞ / (1 + |x|_∞)
    iterations: int
    signature: tuple          # (n, p, q, c)
    others: int               # multipliers outside the unit circle, the critical one(s) excepted

    @property
    def p1(self) -> float:
        return float(self.z[-2])

    @property
    def p2(self) -> float:
        return float(self.z[-1])

    @property
    def label(self) -> str:
        n, p, q, _ = self.signature
        return f"{n}-{p}-{q}"


@dataclass
class CurveEnd:
    """Why a curve ended in one direction: ``code`` one of :data:`ENDS`, ``text`` for people."""

    code: str
    text: str
    p1: float = math.nan
    p2: float = math.nan
    bracket: float = math.nan  # the arclength bracket of a located degenerate point
    located: bool = True


@dataclass
class Curve:
    """A curve of special points of ``kind`` in (``first``, ``second``): points in arclength order."""

    kind: str
    first: str
    second: str
    period: int
    surface: int = 0            # grazing: +1 drive side (x_n = D), −1 back side (x_n = −D)
    points: list = field(default_factory=list)
    ends: dict = field(default_factory=dict)  # "down" (the start's first points) / "up" -> CurveEnd
    origin: str = ""

    def values(self) -> np.ndarray:
        """(m, 2) the (λ₁, λ₂) of the points."""
        return np.array([[p.p1, p.p2] for p in self.points])


class CurveJournal(Protocol):
    """Where :func:`curve_from` keeps the finished steps of a curve, and finds those of an earlier run of it
    (:class:`bevelsweep.io.curve.CurveSteps` keeps them in files)."""

    def first(self) -> CurvePoint | None:
        """The start point of an earlier run, or None."""

    def begin(self, start: CurvePoint) -> None:
        """Keep the start point."""

    def direction(self, name: str) -> tuple[list[CurvePoint], float | None, CurveEnd | None]:
        """(points, step length after the last, end or None) of ``name`` ("up", "down") so far."""

    def step(self, name: str, point: CurvePoint, ds: float) -> None:
        """Keep the next accepted point of ``name`` and the step length after it."""

    def end(self, name: str, points: list[CurvePoint], end: CurveEnd) -> None:
        """Keep the end of ``name``: all its points, and why it ended."""


# --- the problem -------------------------------------------------------------------------------------------


class CurveProblem:
    """The augmented system of a curve of ``kind`` of period-n orbits of ``cfg`` in (``first``, ``second``)."""

    def __init__(self, cfg: Config, first: str, second: str, period: int, kind: str, *, surface: int = 0,
                 fd_step: float = 1e-6, samples_per_period: int = 256):
        if kind not in CURVE_KINDS:
            raise BevelsweepError(f"no curve of kind {kind!r} (allowed: {', '.join(CURVE_KINDS)})")
        if kind == "grazing" and surface not in (1, -1):
            raise BevelsweepError("a grazing curve needs its surface: +1 (drive side) or -1 (back side)")
        self.cfg, self.first, self.second, self.period, self.kind = cfg, first, second, int(period), kind
        self.surface, self.fd_step, self.spp = surface, fd_step, samples_per_period
        self.shooting = ShootingProblem(cfg, first, period, fd_step=fd_step, samples_per_period=samples_per_period)
        self.k = self.shooting.k

    def at(self, p2: float) -> ShootingProblem:
        """The λ₁ shooting problem at λ₂."""
        return ShootingProblem(self.cfg.replace_parameter(self.second, float(p2)), self.first, self.period,
                               fd_step=self.fd_step, samples_per_period=self.spp)

    def config(self, z: np.ndarray) -> Config:
        return self.cfg.replace_parameter(self.second, float(z[-1])).replace_parameter(self.first, float(z[-2]))

    def pack(self, sections: np.ndarray, p1: float, p2: float) -> np.ndarray:
        return np.concatenate([self.shooting.pack(sections, p1), [float(p2)]])

    def sections(self, z: np.ndarray, template: np.ndarray) -> np.ndarray:
        return self.shooting.sections(z[:-1], template)

    # -- the system ----------------------------------------------------------------------------------------

    def evaluate(self, z: np.ndarray, template: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(G, [G_x | G_λ₁ | G_λ₂], monodromy matrices) at z."""
        u = z[:-1]
        try:
            ev = evaluate(self.at(z[-1]), u, template)
        except BevelsweepError as exc:
            raise Failure(str(exc)) from None
        if not ev.ok:
            raise Failure(f"integration failed at ({self.first}, {self.second}) = ({z[-2]:.10g}, {z[-1]:.10g}): "
                          f"{ev.message}")
        h = self.fd_step * (1.0 + abs(z[-1]))
        X = self.sections(z, template)
        ends = []
        for p2 in (z[-1] + h, z[-1] - h):
            try:
                cfg = self.config(np.concatenate([z[:-1], [p2]]))
            except BevelsweepError as exc:
                raise Failure(str(exc)) from None
            ends.append(_images(cfg, X, self.shooting.cols))
        column = ((ends[0] - ends[1]) / (2.0 * h)).ravel()
        return ev.residual, np.column_stack([ev.jacobian, column]), ev.matrices

    def condition(self, z: np.ndarray, template: np.ndarray, matrices: np.ndarray | None = None,
                  previous: complex | None = None) -> tuple[float, complex, np.ndarray, int]:
        """(ψ, critical multiplier, multipliers, others) at z; ``matrices`` the one-period M_i when known."""
        if self.kind == "grazing":
            x0 = self.sections(z, template)[0]
            mu = floquet(matrices)[0] if matrices is not None else np.zeros(0, complex)
            return self._distance(self.config(z), x0), complex(math.nan, math.nan), mu, _outside(mu)
        if matrices is None:
            cfg = self.config(z)
            mono = monodromy(cfg, model_tables(cfg), self.sections(z, template)[0], self.period)
            if mono.status != Status.OK:
                raise Failure(f"integration failed at ({z[-2]:.10g}, {z[-1]:.10g})")
            mu = np.linalg.eigvals(mono.matrix)
        else:
            mu = floquet(matrices)[0]
        mu = np.asarray(mu)
        c = critical(mu, self.kind, previous)
        if not np.isfinite(c):
            return math.nan, c, mu, _outside(mu)
        rest = np.delete(mu, _critical_index(mu, c, self.kind))
        psi = (c.real - 1.0 if self.kind == "fold" else c.real + 1.0 if self.kind == "period-doubling"
               else abs(c) - 1.0)
        return float(psi), c, mu, _outside(rest)

    def gradient(self, z: np.ndarray, template: np.ndarray, previous: complex | None = None) -> np.ndarray:
        """∂ψ/∂z by central differences in x_0, λ₁, λ₂ (the other sections: 0)."""
        k = self.k
        g = np.zeros(z.size)
        for j in list(range(k)) + [z.size - 2, z.size - 1]:
            h = self.fd_step * 10.0 * (1.0 + abs(z[j]))
            vals = []
            for sign in (1.0, -1.0):
                w = z.copy()
                w[j] += sign * h
                try:
                    vals.append(self.condition(w, template, previous=previous)[0])
                except BevelsweepError as exc:
                    raise Failure(str(exc)) from None
            g[j] = (vals[0] - vals[1]) / (2.0 * h)
        if not np.all(np.isfinite(g)):
            raise Failure(f"the {self.kind} condition is not defined next to ({z[-2]:.10g}, {z[-1]:.10g})")
        return g

    def _distance(self, cfg, x0):
        """x_e − s D, x_e the local extremum of x_n over the orbit through ``x0`` nearest s D."""
        tr = Trajectory(cfg, np.asarray(x0, dtype=float), model_tables(cfg))
        rec = tr.advance(self.period, record=True, spp=self.spp)
        if tr.status != Status.OK:
            raise Failure("integration failed while measuring the distance to the switching surface")
        t = np.concatenate([[0.0], rec.samples_t])
        y = np.vstack([np.asarray(x0, dtype=float)[None, :], rec.samples_y])
        _, ext = _extrema(t, y[:, IX], y[:, IV])
        level = self.surface * cfg.parameters.D
        if ext.size == 0:
            return math.nan
        return float(ext[np.argmin(np.abs(ext - level))] - level)


def _images(cfg, X, cols):
    """P(x_i) on the active columns for each section, under ``cfg``."""
    tables = model_tables(cfg)
    out = []
    for x in X:
        tr = Trajectory(cfg, x, tables)
        tr.advance(1)
        if tr.status != Status.OK:
            raise Failure("integration failed in the difference in the second parameter")
        out.append(tr.state[cols])
    return np.array(out)


def _outside(mu):
    return int(np.count_nonzero(np.abs(np.asarray(mu)) > 1.0 + UNIT))


def _is_complex(mu):
    return np.abs(mu.imag) > COMPLEX * np.maximum(np.abs(mu), 1e-300)


def critical(mu: np.ndarray, kind: str, previous: complex | None = None) -> complex:
    """The critical multiplier of ``kind`` among ``mu`` (NaN when there is none of its type).

    Fold and period doubling: the real multiplier nearest +1 or −1; Neimark–Sacker: the complex one with
    Im μ > 0 nearest ``previous`` when given, else nearest the unit circle.
    """
    mu = np.asarray(mu)
    cplx = _is_complex(mu)
    if kind in ("fold", "period-doubling"):
        real = mu[~cplx]
        if real.size == 0:
            return complex(math.nan, math.nan)
        target = 1.0 if kind == "fold" else -1.0
        return complex(real[np.argmin(np.abs(real.real - target))].real, 0.0)
    cand = mu[cplx & (mu.imag > 0)]
    if cand.size == 0:
        return complex(math.nan, math.nan)
    if previous is not None and np.isfinite(previous):
        return complex(cand[np.argmin(np.abs(cand - previous))])
    return complex(cand[np.argmin(np.abs(np.abs(cand) - 1.0))])


def _critical_index(mu, c, kind):
    """The indices of the critical multiplier(s) in ``mu`` (a complex pair for Neimark–Sacker)."""
    i = int(np.argmin(np.abs(mu - c)))
    if kind != "neimark-sacker":
        return [i]
    j = int(np.argmin(np.abs(mu - np.conj(c)) + (np.arange(mu.size) == i) * 1e300))
    return [i, j]


# --- Newton on the augmented, bordered system --------------------------------------------------------------


def correct(cp: CurveProblem, z0: np.ndarray, template: np.ndarray, row: np.ndarray, target: float,
            settings: ContinuationConfig, curve_settings: CurveConfig, previous: complex | None = None) -> tuple:
    """Newton's method (the ψ row a chord) on G = 0, ψ = 0, row·z = target from z0.

    Returns
    -------
    (z, G Jacobian, ψ row, (ψ, critical, multipliers, others), matrices, steps)
    """
    z = np.array(z0, dtype=float)
    grad, best, worse = None, math.inf, 0
    tol, ctol = settings.tolerance, curve_settings.tolerance
    for it in range(settings.newton_iterations + 1):
        G, J, mats = cp.evaluate(z, template)
        cond = cp.condition(z, template, mats, previous)
        psi = cond[0]
        if not math.isfinite(psi):
            raise Failure(f"the {cp.kind} condition is not defined at ({z[-2]:.10g}, {z[-1]:.10g})")
        res = float(np.max(np.abs(G))) / scale(z[:-1])
        if res <= tol and abs(psi) <= ctol:
            if grad is None:
                grad = cp.gradient(z, template, cond[1])
            cp.last_residual = res
            return z, J, grad, cond, mats, it
        total = max(res / tol, abs(psi) / ctol)
        if total >= best:
            worse += 1
            if worse >= 2:
                where = f"({z[-2]:.10g}, {z[-1]:.10g})"
                raise Failure(stall_reason(best * tol, tol, cp.cfg, where)
                              or f"the Newton residual grew twice in a row at {where}")
        else:
            worse = 0
        if grad is None or total > 0.25 * best:
            grad = cp.gradient(z, template, cond[1])
        best = min(best, total)
        if it == settings.newton_iterations:
            break
        A = np.vstack([J, grad[None, :], row[None, :]])
        b = -np.concatenate([G, [psi, row @ z - target]])
        try:
            dz = np.linalg.solve(A, b)
        except np.linalg.LinAlgError:
            raise Failure(f"singular Jacobian at ({z[-2]:.10g}, {z[-1]:.10g})") from None
        if not np.all(np.isfinite(dz)):
            raise Failure(f"singular Jacobian at ({z[-2]:.10g}, {z[-1]:.10g})")
        z = z + dz
    raise Failure(f"no convergence in {settings.newton_iterations} Newton steps at ({z[-2]:.10g}, {z[-1]:.10g})")


def _point(cp, z, J, grad, cond, template, row, its):
    A = np.vstack([J, grad[None, :], row[None, :]])
    b = np.zeros(A.shape[0])
    b[-1] = 1.0
    try:
        t = np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        raise Failure(f"no tangent at ({z[-2]:.10g}, {z[-1]:.10g})") from None
    sections = cp.sections(z, template)
    surf = surfaces(cp.at(z[-1]), sections[0], z[-2])
    if surf is None:
        raise Failure(f"the orbit at ({z[-2]:.10g}, {z[-1]:.10g}) cannot be integrated")
    psi, c, mu, others = cond
    res = getattr(cp, "last_residual", math.nan)
    return CurvePoint(z=z, sections=sections, multipliers=np.asarray(mu), critical=c, condition=psi,
                      tangent=t / np.linalg.norm(t), residual=res, iterations=its,
                      signature=(cp.period, surf.p, surf.q, surf.c), others=others)


def _arc(cp, a, sigma, template, settings, cs):
    row = a.tangent
    z, J, grad, cond, mats, its = correct(cp, a.z + sigma * row, template, row, row @ a.z + sigma, settings, cs,
                                          a.critical)
    return _point(cp, z, J, grad, cond, template, row, its)


def _on_bound(cp, a, b, index, bound, template, settings, cs):
    """The curve point between a and b on λ (index −2: λ₁, −1: λ₂) = bound."""
    row = np.zeros_like(a.z)
    row[index] = 1.0
    frac = (bound - a.z[index]) / (b.z[index] - a.z[index])
    z, J, grad, cond, mats, its = correct(cp, a.z + frac * (b.z - a.z), template, row, bound, settings, cs,
                                          a.critical)
    return _point(cp, z, J, grad, cond, template, a.tangent, its)


# --- degenerate points -------------------------------------------------------------------------------------


def _impacts(cp, p):
    """The part of the signature that the curve keeps: (p, q) for a bifurcation, the other side for a grazing."""
    n, pp, q, _ = p.signature
    if cp.kind != "grazing":
        return (pp, q)
    return (q,) if cp.surface > 0 else (pp,)


def _degenerate(cp, a, b):
    """(code, text, key) of the first degenerate point between a and b, or None."""
    if np.sign(a.tangent[-1]) != np.sign(b.tangent[-1]) and a.tangent[-1] != 0.0:
        return "turn", f"the curve turns back in {cp.second}", lambda p: bool(p.tangent[-1] > 0)
    if _impacts(cp, a) != _impacts(cp, b):
        return ("grazing", f"the {cp.kind} meets a grazing ({a.label} -> {b.label})",
                lambda p: _impacts(cp, p))
    if a.others != b.others:
        return "multiplier", f"the {cp.kind} meets another bifurcation", lambda p: p.others
    if cp.kind == "neimark-sacker" and abs(b.critical.imag) < 1e-3:
        return "resonance", "the Neimark-Sacker pair becomes real (a strong resonance)", None
    return None


def _locate(cp, a, b, key, template, settings, cs):
    """Bisection in arclength for the change of ``key`` between a and b: (last point with a's key, bracket, why)."""
    lo, hi = 0.0, float(a.tangent @ (b.z - a.z))
    before, old, why = a, key(a), ""
    for _ in range(LOCATE_ITERATIONS):
        if hi - lo <= cs.locate_tolerance:
            break
        s = 0.5 * (lo + hi)
        try:
            pt = _arc(cp, a, s, template, settings, cs)
        except Failure as exc:
            why = exc.reason
            break
        if key(pt) == old:
            lo, before = s, pt
        else:
            hi = s
    return before, hi - lo, why


def _meeting(a, b, kind):
    """The kind of the multiplier that crosses between a and b (outside at the one with more outside)."""
    from .branch import BranchPoint, crossing_kind

    def stub(p):
        return BranchPoint(u=p.z[:-1], sections=p.sections, multipliers=p.multipliers, tangent=p.tangent[:-1],
                           residual=p.residual, iterations=p.iterations, signature=p.signature, surfaces=None)

    name, mu = crossing_kind(stub(a), stub(b))
    if kind == "fold" and name == "branch-point":
        name = "fold"
    return name, mu


# --- following a curve ---------------------------------------------------------------------------------------


def follow_curve(cp: CurveProblem, start: CurvePoint, template: np.ndarray, settings: ContinuationConfig,
                 cs: CurveConfig, note: Callable[[str], None] | None = None, *, done: Sequence[CurvePoint] = (),
                 ds: float | None = None, record: Callable[[CurvePoint, float], None] | None = None
                 ) -> tuple[list[CurvePoint], CurveEnd]:
    """Continue the curve from ``start`` along its tangent.

    ``done`` are the points of an earlier run of the same curve and ``ds`` the step length after the last of
    them: the curve goes on from there exactly as that run would have.  ``record(point, ds)`` receives each
    accepted point and the step length that follows it (what a resumed run needs).

    Returns
    -------
    (points after start, CurveEnd)
    """
    points = list(done)
    cur, ds = (points[-1] if points else start), (cs.step if ds is None else ds)
    box = ((-2, settings.min, settings.max, cp.first), (-1, cs.min, cs.max, cp.second))
    for _ in range(cs.max_points - len(points)):
        while True:
            try:
                new = _arc(cp, cur, ds, template, settings, cs)
                if not step_too_long(new.z, cur.z, new.tangent, cur.tangent, ds):
                    break
                reason = "the corrected point left the curve (step too long)"
            except Failure as exc:
                reason = exc.reason
            ds *= 0.5
            if ds < cs.min_step:
                if UNDEFINED in reason and cp.kind != "grazing":  # the critical multiplier leaves its kind
                    side = {"fold": "+1 (1:1", "period-doubling": "-1 (1:2", "neimark-sacker": "+1 or -1 (1:1 or 1:2"}
                    return points, CurveEnd("resonance", f"the critical multiplier meets another one at "
                                            f"{side[cp.kind]} resonance): {reason}", cur.p1, cur.p2, 2.0 * ds,
                                            False)
                return points, CurveEnd("failure", f"the correction failed: {reason}", cur.p1, cur.p2)
        for index, lo, hi, name in box:
            v = new.z[index]
            if not lo <= v <= hi:
                bound = hi if v > hi else lo
                try:
                    last = _on_bound(cp, cur, new, index, bound, template, settings, cs)
                    points.append(last)
                except Failure:
                    last = cur
                return points, CurveEnd("box", f"the box: {name} = {bound:g} reached", last.p1, last.p2)
        found = _degenerate(cp, cur, new)
        if found is not None:
            code, text, key = found
            if key is None:
                points.append(new)
                return points, CurveEnd(code, text, new.p1, new.p2, located=False)
            before, width, why = _locate(cp, cur, new, key, template, settings, cs)
            if code == "multiplier":
                name, mu = _meeting(before, new, cp.kind)
                text = f"the {cp.kind} meets a {name} (multiplier {mu:.6g})"
            if before is not cur:
                points.append(before)
            end = CurveEnd(code, text, before.p1, before.p2, width, width <= cs.locate_tolerance)
            if not end.located:
                end.text += f"; not located to {cs.locate_tolerance:g}: {why or 'the bracket stopped shrinking'}"
            return points, end
        points.append(new)
        if note:
            note(f"  {cp.first} = {new.p1:.8g}, {cp.second} = {new.p2:.8g}")
        cur = new
        if new.iterations <= 2:
            ds = min(ds * GROW, cs.max_step)
        elif new.iterations > 3:
            ds = max(ds * SHRINK, cs.min_step)
        if record is not None:
            record(new, ds)
    return points, CurveEnd("points", f"maximum number of points ({cs.max_points}) reached", cur.p1, cur.p2)


def start_curve(cp: CurveProblem, sections: np.ndarray, p1: float, p2: float, template: np.ndarray,
                settings: ContinuationConfig, cs: CurveConfig) -> CurvePoint:
    """The curve point at λ₂ = p2 nearest (sections, p1): Newton with λ₂ fixed; its tangent has τ_λ₂ > 0."""
    row = np.zeros(cp.shooting.size + 2)
    row[-1] = 1.0
    z0 = cp.pack(sections, p1, p2)
    z, J, grad, cond, mats, its = correct(cp, z0, template, row, float(p2), settings, cs)
    return _point(cp, z, J, grad, cond, template, row, its)


def curve_from(cfg: Config, kind: str, sections: np.ndarray, p1: float, settings: ContinuationConfig, cs: CurveConfig,
               *, surface: int = 0, note: Callable[[str], None] | None = None, origin: str = "",
               steps: CurveJournal | None = None) -> Curve:
    """The curve of ``kind`` through the special point (``sections``, λ₁ = ``p1``) of ``cfg``, both ways in λ₂.

    Parameters
    ----------
    cfg : Config at the point (λ₂ its value of ``cs.parameter``)
    kind : one of :data:`CURVE_KINDS`
    sections : (n, 14) the orbit at the special point
    settings : ContinuationConfig (the λ₁ box, tolerance, Newton steps, fd_step)
    cs : CurveConfig
    surface : +1 / −1, the switching surface of a grazing
    steps : CurveJournal, optional: where the finished steps are kept, and read back to resume

    Returns
    -------
    Curve

    Raises
    ------
    Failure
        When the start does not converge onto the curve.
    """
    first = settings.parameter
    p2 = _value(cfg, cs.parameter)
    sections = np.asarray(sections, dtype=float)
    cp = CurveProblem(cfg, first, cs.parameter, sections.shape[0], kind, surface=surface,
                      fd_step=settings.fd_step, samples_per_period=settings.samples_per_period)
    template = sections.copy()
    start = steps.first() if steps is not None else None
    if start is None:
        start = start_curve(cp, sections, p1, p2, template, settings, cs)
        if steps is not None:
            steps.begin(start)
    curve = Curve(kind=kind, first=first, second=cs.parameter, period=cp.period, surface=surface, origin=origin)
    runs = {}
    for name, sign in (("up", 1.0), ("down", -1.0)):
        if cs.direction not in (name, "both"):
            continue
        s = _oriented(start, sign)
        done, ds, end = steps.direction(name) if steps is not None else ([], None, None)
        if end is not None:
            runs[name] = (done, end)
            continue
        record = None if steps is None else (lambda p, d, name=name: steps.step(name, p, d))
        points, end = follow_curve(cp, s, template, settings, cs, note, done=done, ds=ds, record=record)
        if steps is not None:
            steps.end(name, points, end)
        runs[name] = (points, end)
    down = runs.get("down", ([], None))
    for p in down[0]:
        p.tangent = -p.tangent
    curve.points = list(reversed(down[0])) + [start] + list(runs.get("up", ([], None))[0])
    curve.ends = {name: run[1] for name, run in runs.items()}
    return curve


def _oriented(point, sign):
    import copy

    p = copy.copy(point)
    if np.sign(p.tangent[-1]) != sign:
        p.tangent = -p.tangent
    return p


def _value(cfg, key):
    """The value of ``key`` in ``cfg``: a [parameters] key, or a physical input (which must be given)."""
    section, _, name = key.rpartition(".")
    value = getattr(cfg.physical if section == "physical" else cfg.parameters, name)
    if value is None:
        raise ConfigError(key, None, "is not given: a curve in a physical input starts at its value in [physical]")
    return float(value[0] if isinstance(value, tuple) else value)


def grazing_surface(note: str) -> int:
    """+1 (drive side) or −1 (back side) from a grazing note "n-p-q -> n-p-q" (the count that changes)."""
    m = re.match(r"\s*(\d+)-(\d+)-(\d+)\s*->\s*(\d+)-(\d+)-(\d+)", note or "")
    if m is None:
        raise BevelsweepError(f"cannot tell the switching surface of the grazing from {note!r}")
    a = [int(v) for v in m.groups()]
    if a[1] != a[4]:
        return 1
    if a[2] != a[5]:
        return -1
    raise BevelsweepError(f"the grazing {note!r} changes neither the drive nor the back impacts")


__all__ = ["CURVE_KINDS", "ENDS", "Curve", "CurveConfig", "CurveEnd", "CurvePoint", "CurveProblem", "critical", "curve_from",
           "follow_curve", "grazing_surface", "start_curve"]
