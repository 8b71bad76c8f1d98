"""Independent exact (piecewise closed-form) oracle for a 1-DOF gear backlash oscillator.

Dimensionless model (mesh stiffness k = 1)
------------------------------------------
State (x, v), v = dx/dt.  Parameters: mean load F, transmission-error amplitude
eps, mesh damping ratio zeta, half backlash D, forcing frequency omega.

    e(t)  = F + eps*omega**2*cos(omega*t)                 (excitation)
    x'' + Fm(x, v) = e(t)

Memoryless contact rule (no adhesion):

    drive contact  iff  x >  D  and  Ftd = (x - D) + 2 zeta v > 0  ->  Fm = Ftd
    back  contact  iff  x < -D  and  Ftb = (x + D) + 2 zeta v < 0  ->  Fm = Ftb
    otherwise (gap, or a contact that would pull)                  ->  Fm = 0

so there are three linear regimes

    r = +1 (drive):  x'' + 2 zeta x' + x =  D + e(t)
    r = -1 (back) :  x'' + 2 zeta x' + x = -D + e(t)
    r =  0 (free) :  x''                 =      e(t)

each solved in closed form (underdamped homogeneous part + harmonic particular
solution; free flight = quadratic polynomial + cosine).  The solver advances
regime by regime.  The regime can only change at zeros of the four switching
functions

    g0 = x - D,  g1 = x + D,  g2 = Ftd = x - D + 2 zeta v,  g3 = Ftb = x + D + 2 zeta v,

which are located by scanning the closed form on a fine grid, refining every
bracket with brentq (absolute time tolerance ~2e-15), and additionally checking
the local extrema of each switching function inside a grid cell (brentq on its
derivative) so that short tangential (grazing) excursions are not missed.  At a
zero the regime that follows is decided from Taylor signs (g, g', g'') just
after the event along each candidate regime (a candidate r is accepted if the
memoryless rule applied to its own trajectory just after the event gives r).

Events reported: 'impact_drive' (x crosses +D upward, force jumps 0 -> 2 zeta v),
'impact_back' (x crosses -D downward), 'release_drive'/'release_back' (contact
lost with continuous force, Ft = 0), 'recontact_drive'/'recontact_back' (contact
regained through Ft = 0 while |x| > D, no force jump).

Note (consequence of the rule): a drive contact can never be left through x = D:
at x = D+ with v < 0 one has Ftd = 2 zeta v < 0, so contact is always released
earlier through Ftd = 0 at x > D.  The only switches at which the vector field is
discontinuous are therefore the impacts; their saltation matrix is
S = I + (f+ - f-) n^T/(n.f-) = [[1, 0], [-2 zeta, 1]]  (independent of the impact
velocity).  The Ft = 0 switches have a continuous vector field, S = I.

Public API
----------
Params, classify, flow, strobe_map, strobe_map_jac, find_periodic_orbit,
floquet_multipliers, linear_orbit, linear_multipliers, continue_branch,
locate_fold, locate_signature_change, basin_fractions.
"""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

__all__ = [
    "Params", "classify", "flow", "strobe_map", "strobe_map_jac",
    "find_periodic_orbit", "floquet_multipliers", "linear_orbit",
    "linear_multipliers", "linear_grazing_omegas", "continue_branch",
    "locate_fold", "locate_signature_change", "basin_fractions", "signature", "sig_tuple", "solve_at_fixed_x", "fold_by_natural_parameter",
]

XTOL = 2e-15          # brentq absolute tolerance (time)
RTOL = 4 * np.finfo(float).eps
ZTOL = 1e-14          # |g| below this (not at a located root) is treated as "zero" for sign logic
DZTOL = 1e-13         # |g'|, |g''| below this are treated as zero when a Taylor sign is needed
NGRID = 64            # grid cells per scan chunk


@dataclass(frozen=True)
class Params:
    """Parameter container.  T = 2 pi / omega is the forcing period."""
    F: float = 0.1
    eps: float = 0.06
    zeta: float = 0.05
    D: float = 1.0
    omega: float = 1.0

    @property
    def T(self) -> float:
        return 2.0 * math.pi / self.omega

    @property
    def P(self) -> float:
        return self.eps * self.omega ** 2

    def with_omega(self, omega: float) -> "Params":
        return replace(self, omega=float(omega))


def _e(t, p):
    return p.F + p.P * math.cos(p.omega * t)


def _edot(t, p):
    return -p.P * p.omega * math.sin(p.omega * t)


def classify(x, v, p: Params) -> int:
    """Memoryless regime of the state (x, v): +1 drive, -1 back, 0 free."""
    if x > p.D and (x - p.D) + 2 * p.zeta * v > 0:
        return 1
    if x < -p.D and (x + p.D) + 2 * p.zeta * v < 0:
        return -1
    return 0


def _mesh_force(r, x, v, p):
    if r == 1:
        return (x - p.D) + 2 * p.zeta * v
    if r == -1:
        return (x + p.D) + 2 * p.zeta * v
    return 0.0


# ----------------------------------------------------------------------------
# closed-form segments
# ----------------------------------------------------------------------------
class _Segment:
    """Closed-form solution in regime r starting from (x0, v0) at t0."""

    __slots__ = ("p", "r", "t0", "x0", "v0", "c", "X", "Z", "lam", "b", "c0")

    def __init__(self, p: Params, r: int, t0: float, x0: float, v0: float):
        self.p, self.r, self.t0, self.x0, self.v0 = p, r, t0, x0, v0
        w, z = p.omega, p.zeta
        if r == 0:
            # x = c0 + b*tau + F tau^2/2 - eps cos(w t)
            self.b = v0 - p.eps * w * math.sin(w * t0)
            self.c0 = x0 + p.eps * math.cos(w * t0)
        else:
            self.c = r * p.D + p.F
            self.X = p.P / complex(1.0 - w * w, 2.0 * z * w)
            E0 = cmath.exp(1j * w * t0)
            xp0 = self.c + (self.X * E0).real
            vp0 = (1j * w * self.X * E0).real
            wd = math.sqrt(1.0 - z * z)
            self.lam = complex(-z, wd)
            C1 = x0 - xp0
            C2 = (v0 - vp0 + z * C1) / wd
            self.Z = complex(C1, -C2)

    # vectorised: x, v, a
    def eval(self, t):
        p, w = self.p, self.p.omega
        if self.r == 0:
            tau = t - self.t0
            wt = w * t
            x = self.c0 + self.b * tau + 0.5 * p.F * tau * tau - p.eps * np.cos(wt)
            v = self.b + p.F * tau + p.eps * w * np.sin(wt)
            a = p.F + p.P * np.cos(wt)
            return x, v, a
        E = np.exp(1j * w * t)
        H = self.Z * np.exp(self.lam * (t - self.t0))
        XE = self.X * E
        lam = self.lam
        x = self.c + XE.real + H.real
        v = (1j * w * XE).real + (lam * H).real
        a = (-w * w * XE).real + (lam * lam * H).real
        return x, v, a

    # scalar: x, v, a, j
    def eval1(self, t):
        p, w = self.p, self.p.omega
        if self.r == 0:
            tau = t - self.t0
            wt = w * t
            c, s = math.cos(wt), math.sin(wt)
            x = self.c0 + self.b * tau + 0.5 * p.F * tau * tau - p.eps * c
            v = self.b + p.F * tau + p.eps * w * s
            a = p.F + p.P * c
            j = -p.P * w * s
            return x, v, a, j
        XE = self.X * cmath.exp(1j * w * t)
        H = self.Z * cmath.exp(self.lam * (t - self.t0))
        lam = self.lam
        lH = lam * H
        l2H = lam * lH
        x = self.c + XE.real + H.real
        v = -w * XE.imag + lH.real
        a = -w * w * XE.real + l2H.real
        j = w ** 3 * XE.imag + (lam * l2H).real
        return x, v, a, j

    def stm(self, t):
        """State-transition matrix d(x,v)(t)/d(x,v)(t0) inside this regime."""
        tau = t - self.t0
        if self.r == 0:
            return np.array([[1.0, tau], [0.0, 1.0]])
        z = self.p.zeta
        wd = math.sqrt(1 - z * z)
        ex = math.exp(-z * tau)
        c, s = math.cos(wd * tau), math.sin(wd * tau)
        return ex * np.array([[c + z / wd * s, s / wd], [-s / wd, c - z / wd * s]])


# switching functions g_k and derivatives, given x, v, a, j
def _g(k, x, v, p):
    if k == 0:
        return x - p.D
    if k == 1:
        return x + p.D
    if k == 2:
        return x - p.D + 2 * p.zeta * v
    return x + p.D + 2 * p.zeta * v


def _dg(k, v, a, p):
    return v if k < 2 else v + 2 * p.zeta * a


def _d2g(k, a, j, p):
    return a if k < 2 else a + 2 * p.zeta * j


_FUNCS = {1: (0, 2), -1: (1, 3), 0: (0, 1, 2, 3)}


def _tsign(g, dg, d2g, forced=False):
    """Sign of a function just after the current instant, from its Taylor data."""
    if not forced and abs(g) > ZTOL:
        return 1 if g > 0 else -1
    if abs(dg) > DZTOL:
        return 1 if dg > 0 else -1
    if abs(d2g) > DZTOL:
        return 1 if d2g > 0 else -1
    return 0


def _class_from_signs(s):
    # s: signs of g0..g3 just after the instant
    if s[0] > 0 and s[2] > 0:
        return 1
    if s[1] < 0 and s[3] < 0:
        return -1
    return 0


def _post_class(x, v, a, j, p, forced=()):
    s = [_tsign(_g(k, x, v, p), _dg(k, v, a, p), _d2g(k, a, j, p), k in forced)
         for k in range(4)]
    return _class_from_signs(s)


def _regime_accel(r, t, x, v, p):
    """(a, j) at (t, x, v) if the motion follows regime r."""
    Fm = _mesh_force(r, x, v, p)
    a = _e(t, p) - Fm
    if r == 0:
        j = _edot(t, p)
    else:
        j = _edot(t, p) - (v + 2 * p.zeta * a)
    return a, j


def _regime_after(t, x, v, p, forced=(), fallback=None):
    """Regime followed just after time t from the state (x, v) (memoryless rule,
    decided by self-consistency of each candidate regime)."""
    ok = []
    for r in (1, -1, 0):
        a, j = _regime_accel(r, t, x, v, p)
        if _post_class(x, v, a, j, p, forced) == r:
            ok.append(r)
    if len(ok) == 1:
        return ok[0]
    if fallback is not None and (fallback in ok or not ok):
        return fallback
    if ok:
        return ok[0]
    return classify(x, v, p)


def _chunk_length(p):
    wd = math.sqrt(1 - p.zeta ** 2)
    return 2 * math.pi / max(p.omega, wd, 1e-3)


_STATS = {"safety_net": 0}


def _next_event(seg: _Segment, t_end: float, kzero=None):
    """First time in (seg.t0, t_end] at which the regime of the seg trajectory
    changes.  kzero = index of the switching function that vanishes at seg.t0 (the
    one that caused the previous switch).  Returns (t, k, new_regime, (x, v, a)) or None."""
    p, r = seg.p, seg.r
    ks = _FUNCS[r]
    # Taylor signs at the start (just after t0)
    x0, v0, a0, j0 = seg.eval1(seg.t0)
    s_start = {}
    amb_start = {}
    for k in ks:
        g = _g(k, x0, v0, p)
        s_start[k] = _tsign(g, _dg(k, v0, a0, p), _d2g(k, a0, j0, p), forced=(k == kzero))
        amb_start[k] = (k == kzero) or abs(g) <= ZTOL
    L = _chunk_length(p)
    a = seg.t0
    first = True
    while a < t_end:
        b = min(t_end, a + L)
        n = NGRID if b - a > 0.05 * L else max(4, int(NGRID * (b - a) / L) + 1)
        tg = np.linspace(a, b, n + 1)
        x, v, acc = seg.eval(tg)
        cand_cells = []   # (cell index, k, kind) kind: 'sc' sign change, 'ex' extremum
        Gs, dGs = {}, {}
        for k in ks:
            if k == 0:
                G = x - p.D; dG = v
            elif k == 1:
                G = x + p.D; dG = v
            elif k == 2:
                G = x - p.D + 2 * p.zeta * v; dG = v + 2 * p.zeta * acc
            else:
                G = x + p.D + 2 * p.zeta * v; dG = v + 2 * p.zeta * acc
            S = np.sign(G)
            if first:
                S[0] = s_start[k]
            Gs[k], dGs[k] = G, dG
            sc = S[:-1] * S[1:] <= 0
            dS = np.sign(dG)
            ex = (~sc) & (dS[:-1] * dS[1:] < 0)
            if first and amb_start[k]:
                ex[0] = False
            for i in np.nonzero(sc | ex)[0]:
                cand_cells.append((i, k, bool(sc[i])))
        if cand_cells:
            cand_cells.sort()
            cells = sorted(set(c[0] for c in cand_cells))
            for i in cells:
                roots = []
                for (ci, k, issc) in cand_cells:
                    if ci != i:
                        continue
                    roots.extend(_roots_in_cell(seg, k, tg[i], tg[i + 1],
                                                issc, first and i == 0 and amb_start[k],
                                                s_start.get(k, 0)))
                roots.sort()
                for (tr, k) in roots:
                    xr, vr, ar, jr = seg.eval1(tr)
                    c = _post_class(xr, vr, ar, jr, p, forced=(k,))
                    if c != r:
                        rn = _regime_after(tr, xr, vr, p, forced=(k,), fallback=c)
                        if rn != r:
                            return tr, k, rn, (xr, vr, ar)
        # safety net: the memoryless class on the grid must stay r if no event was found
        cls = np.where((x > p.D) & (x - p.D + 2 * p.zeta * v > 0), 1,
                       np.where((x < -p.D) & (x + p.D + 2 * p.zeta * v < 0), -1, 0))
        bad = np.nonzero(cls[1:] != r)[0]
        if bad.size:
            i = bad[0] + 1
            lo, hi = tg[i - 1], tg[i]
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                if mid <= lo or mid >= hi:
                    break
                xm, vm, _, _ = seg.eval1(mid)
                if classify(xm, vm, p) != r:
                    hi = mid
                else:
                    lo = mid
            xr, vr, ar, jr = seg.eval1(hi)
            gk = [abs(_g(kk, xr, vr, p)) for kk in range(4)]
            k = int(np.argmin(gk))
            _STATS["safety_net"] += 1
            rn = _regime_after(hi, xr, vr, p, forced=(k,), fallback=classify(xr, vr, p))
            if rn == r:
                rn = classify(xr, vr, p)
            return hi, k, rn, (xr, vr, ar)
        first = False
        a = b
    return None


def _roots_in_cell(seg, k, ta, tb, issc, amb0, s0):
    """Zeros of g_k in [ta, tb] (at most two, earliest first) as (t, k)."""
    p = seg.p

    def g(t):
        x, v, _, _ = seg.eval1(t)
        return _g(k, x, v, p)

    def dg(t):
        _, v, a, _ = seg.eval1(t)
        return _dg(k, v, a, p)

    out = []
    if issc:
        if amb0:
            # g starts at ~0: find the extremum first to skip the start root
            da, db = dg(ta), dg(tb)
            if da * db < 0:
                tm = brentq(dg, ta, tb, xtol=XTOL, rtol=RTOL)
                gm, gb = g(tm), g(tb)
                if gm * gb <= 0:
                    out.append((brentq(g, tm, tb, xtol=XTOL, rtol=RTOL), k))
            else:
                t1 = ta + 1e-9 * (tb - ta)
                g1, gb = g(t1), g(tb)
                if g1 * gb <= 0:
                    out.append((brentq(g, t1, tb, xtol=XTOL, rtol=RTOL), k))
            return out
        ga, gb = g(ta), g(tb)
        if ga == 0.0:
            out.append((ta, k))
            return out
        if ga * gb > 0:
            # sign of the grid value disagrees with the direct evaluation (round-off); retry
            da, db = dg(ta), dg(tb)
            if da * db < 0:
                tm = brentq(dg, ta, tb, xtol=XTOL, rtol=RTOL)
                gm = g(tm)
                if gm * ga <= 0:
                    out.append((brentq(g, ta, tm, xtol=XTOL, rtol=RTOL), k))
                    out.append((brentq(g, tm, tb, xtol=XTOL, rtol=RTOL), k))
            return out
        out.append((brentq(g, ta, tb, xtol=XTOL, rtol=RTOL), k))
        return out
    # extremum check (tangential / short excursion)
    da, db = dg(ta), dg(tb)
    if da == 0.0:
        tm = ta
    elif db == 0.0:
        tm = tb
    elif da * db > 0:
        return out     # grid sign of g' was round-off; no extremum in the cell
    else:
        tm = brentq(dg, ta, tb, xtol=XTOL, rtol=RTOL)
    ga, gm, gb = g(ta), g(tm), g(tb)
    if gm == 0.0:
        out.append((tm, k))
    elif gm * ga < 0:
        out.append((brentq(g, ta, tm, xtol=XTOL, rtol=RTOL), k))
        if gm * gb < 0:
            out.append((brentq(g, tm, tb, xtol=XTOL, rtol=RTOL), k))
    return out


_KIND = {
    (0, 1, 0): "impact_drive", (0, 1, 2): "recontact_drive",
    (0, -1, 1): "impact_back", (0, -1, 3): "recontact_back",
    (1, 0, 2): "release_drive", (1, 0, 0): "release_drive_x",
    (-1, 0, 3): "release_back", (-1, 0, 1): "release_back_x",
}


def _saltation(k, r_old, r_new, x, v, a_old, t, p):
    a_new = _e(t, p) - _mesh_force(r_new, x, v, p)
    if k < 2:
        n = np.array([1.0, 0.0])
        nf = v
    else:
        n = np.array([1.0, 2 * p.zeta])
        nf = v + 2 * p.zeta * a_old
    da = a_new - a_old
    if k < 2:
        # at x = +-D exactly the contact force is 2 zeta v, so da/v = -2 zeta * (jump into contact)
        ratio = -2 * p.zeta * (int(r_new != 0) - int(r_old != 0))
        return np.array([[1.0, 0.0], [ratio, 1.0]])
    if abs(nf) < 1e-300:
        return np.eye(2)
    return np.eye(2) + np.outer([0.0, da], n) / nf


def flow(state, t0, t1, p: Params, events=False, jac=False, regime0=None):
    """Exact flow of the piecewise-linear oscillator from t0 to t1 (t1 >= t0).

    Returns state(t1) as a numpy array; with events=True also the list of
    (time, kind) switching events; with jac=True also the 2x2 monodromy /
    state-transition matrix d state(t1) / d state(t0) (closed-form STM in each
    regime, saltation matrix at each switch)."""
    x, v = float(state[0]), float(state[1])
    t = float(t0)
    r = regime0 if regime0 is not None else _regime_after(t, x, v, p, fallback=classify(x, v, p))
    ev = []
    M = np.eye(2) if jac else None
    nmax = 100000
    kzero = None
    for _ in range(nmax):
        seg = _Segment(p, r, t, x, v)
        if t >= t1:
            break
        if t1 - t <= 8e-15 * (1.0 + abs(t1)):
            res = None       # remaining interval below the event-time resolution
        else:
            res = _next_event(seg, t1, kzero)
        if res is None:
            xe, ve, _, _ = seg.eval1(t1)
            if jac:
                M = seg.stm(t1) @ M
            x, v, t = xe, ve, t1
            break
        te, k, rn, (xe, ve, ae) = res
        if jac:
            M = _saltation(k, r, rn, xe, ve, ae, te, p) @ (seg.stm(te) @ M)
        if events:
            ev.append((te, _KIND.get((r, rn, k), f"switch_{r}->{rn}_g{k}")))
        x, v, t, r, kzero = xe, ve, te, rn, k
    else:
        raise RuntimeError("too many switching events (chattering?)")
    out = [np.array([x, v])]
    if events:
        out.append(ev)
    if jac:
        out.append(M)
    return out[0] if len(out) == 1 else tuple(out)


def strobe_map(state, p: Params, n=1, events=False):
    """Stroboscopic (Poincare) map over n forcing periods, starting at t = 0 mod T."""
    s = np.asarray(state, float)
    allev = []
    for i in range(n):
        if events:
            s, ev = flow(s, 0.0, p.T, p, events=True)
            allev.extend((te + i * p.T, kd) for te, kd in ev)
        else:
            s = flow(s, 0.0, p.T, p)
    return (s, allev) if events else s


def strobe_map_jac(state, p: Params, n=1, method="analytic", h=1e-7):
    """(P^n(state), dP^n/dstate).  method 'analytic' (STM + saltation) or 'fd'
    (central finite differences of the exact map)."""
    s = np.asarray(state, float)
    if method == "fd":
        J = np.zeros((2, 2))
        for j in range(2):
            dp = np.zeros(2); dp[j] = h
            J[:, j] = (strobe_map(s + dp, p, n) - strobe_map(s - dp, p, n)) / (2 * h)
        return strobe_map(s, p, n), J
    M = np.eye(2)
    for _ in range(n):
        s, Mi = flow(s, 0.0, p.T, p, jac=True)
        M = Mi @ M
    return s, M


def signature(state, p: Params, n=1):
    """Event counts over n periods of the orbit through state at t = 0."""
    _, ev = strobe_map(state, p, n, events=True)
    kinds = [k for _, k in ev]
    return {"impact_drive": kinds.count("impact_drive"),
            "impact_back": kinds.count("impact_back"),
            "release_drive": kinds.count("release_drive"),
            "release_back": kinds.count("release_back"),
            "recontact_drive": kinds.count("recontact_drive"),
            "recontact_back": kinds.count("recontact_back")}


def sig_tuple(state, p, n=1):
    """(drive impacts, back impacts, drive releases, back releases, drive recontacts,
    back recontacts) per n periods."""
    s = signature(state, p, n)
    return (s["impact_drive"], s["impact_back"], s["release_drive"], s["release_back"],
            s["recontact_drive"], s["recontact_back"])


# ----------------------------------------------------------------------------
# periodic orbits
# ----------------------------------------------------------------------------
def find_periodic_orbit(x0, p: Params, n=1, tol=1e-12, maxit=50, method="analytic", verbose=False):
    """Newton on P^n(x) - x = 0.  Returns (x*, monodromy J, converged flag)."""
    x = np.asarray(x0, float).copy()
    ok = False
    for it in range(maxit):
        Px, J = strobe_map_jac(x, p, n, method=method)
        G = Px - x
        dx = np.linalg.solve(J - np.eye(2), -G)
        # damped step if residual grows
        lam = 1.0
        for _ in range(20):
            xn = x + lam * dx
            Gn = strobe_map(xn, p, n) - xn
            if np.linalg.norm(Gn) < np.linalg.norm(G) or np.linalg.norm(G) < 1e-13:
                break
            lam *= 0.5
        x = xn
        if verbose:
            print(it, np.linalg.norm(G), lam)
        if np.linalg.norm(lam * dx) < tol * (1 + np.linalg.norm(x)) and np.linalg.norm(Gn) < 1e-10:
            ok = True
            break
    Px, J = strobe_map_jac(x, p, n, method=method)
    return x, J, ok


def floquet_multipliers(x, p: Params, n=1, method="analytic"):
    """Eigenvalues of the monodromy matrix of the period-n map at x."""
    _, J = strobe_map_jac(x, p, n, method=method)
    return np.linalg.eigvals(J)


def linear_orbit(p: Params, side=1):
    """Exact non-impacting forced response in drive (side=+1) or back (-1) contact:
    x(t) = side*D + F + Re(X e^{i w t}),  X = eps w^2 / (1 - w^2 + 2 i zeta w).
    Returns (state at t=0, amplitude |X|, min of (x - D), min of Ftd)."""
    w, z = p.omega, p.zeta
    X = p.P / complex(1 - w * w, 2 * z * w)
    A = abs(X)
    st = np.array([side * p.D + p.F + X.real, -w * X.imag])
    return st, A, p.F - A, p.F - A * math.sqrt(1 + 4 * z * z * w * w)


def linear_multipliers(p: Params):
    """exp((-zeta +- i sqrt(1 - zeta^2)) T)."""
    z = p.zeta
    lam = complex(-z, math.sqrt(1 - z * z))
    return np.array([cmath.exp(lam * p.T), cmath.exp(lam.conjugate() * p.T)])


def linear_grazing_omegas(p: Params, criterion="Ft"):
    """omegas where the drive-side linear response reaches the contact boundary.
    criterion 'Ft': min Ftd = 0  <=> A sqrt(1 + 4 zeta^2 w^2) = F  (true end of the
    linear orbit under the memoryless rule: the force vanishes before x reaches D);
    criterion 'x': min x = D  <=> A = F (naive geometric grazing).
    A = eps w^2/sqrt((1-w^2)^2 + 4 zeta^2 w^2).  Returns the sorted roots in (0, inf)."""
    F, eps, z = p.F, p.eps, p.zeta
    # square: eps^2 w^4 c(w) = F^2 ((1-w^2)^2 + 4 z^2 w^2), c = 1 + 4 z^2 w^2 (Ft) or 1 (x); u = w^2
    if criterion == "Ft":
        # 4 z^2 eps^2 u^3 + (eps^2 - F^2) u^2 + F^2 (2 - 4 z^2) u - F^2 = 0
        coeff = [4 * z * z * eps * eps, eps * eps - F * F, F * F * (2 - 4 * z * z), -F * F]
    else:
        coeff = [eps * eps - F * F, F * F * (2 - 4 * z * z), -F * F]
    u = np.roots(coeff)
    u = np.sort(u[(abs(u.imag) < 1e-12) & (u.real > 0)].real)
    w = np.sqrt(u)
    # polish with brentq on the unsquared relation
    def f(w):
        A = eps * w * w / math.hypot(1 - w * w, 2 * z * w)
        c = math.sqrt(1 + 4 * z * z * w * w) if criterion == "Ft" else 1.0
        return A * c - F
    out = []
    for w0 in w:
        a, b = w0 * (1 - 1e-6), w0 * (1 + 1e-6)
        out.append(brentq(f, a, b, xtol=1e-16, rtol=RTOL) if f(a) * f(b) < 0 else w0)
    return np.array(out)


# ----------------------------------------------------------------------------
# pseudo-arclength continuation in omega
# ----------------------------------------------------------------------------
def _G(y, p, n):
    q = p.with_omega(y[2])
    return strobe_map(y[:2], q, n) - y[:2]


def _GJ(y, p, n, hw=1e-7):
    q = p.with_omega(y[2])
    Px, J = strobe_map_jac(y[:2], q, n)
    Gp = strobe_map(y[:2], p.with_omega(y[2] + hw), n)
    Gm = strobe_map(y[:2], p.with_omega(y[2] - hw), n)
    A = np.zeros((2, 3))
    A[:, :2] = J - np.eye(2)
    A[:, 2] = (Gp - Gm) / (2 * hw)
    return Px - y[:2], A, J


def _tangent(A, prev=None):
    # null vector of the 2x3 matrix A
    t = np.cross(A[0], A[1])
    t /= np.linalg.norm(t)
    if prev is not None and np.dot(t, prev) < 0:
        t = -t
    return t


def _correct(y_pred, t_pred, p, n, tol=1e-11, maxit=12):
    y = y_pred.copy()
    for it in range(maxit):
        G, A, J = _GJ(y, p, n)
        R = np.concatenate([G, [np.dot(t_pred, y - y_pred)]])
        Jx = np.vstack([A, t_pred])
        dy = np.linalg.solve(Jx, -R)
        y = y + dy
        if np.linalg.norm(dy) < tol and np.linalg.norm(G) < 1e-10:
            G, A, J = _GJ(y, p, n)
            return y, A, J, True, it + 1
    return y, A, J, False, maxit


def continue_branch(y0, p: Params, n=1, ds=0.01, ds_min=1e-6, ds_max=0.05,
                    omega_range=(0.3, 2.0), max_steps=5000, direction=1.0,
                    verbose=False, locate=True):
    """Pseudo-arclength continuation of period-n orbits of the stroboscopic map in
    omega.  y0 = (x, v, omega) near a periodic point.  Returns a dict with the
    list of points (y, multipliers, signature, tangent), detected folds (sign
    change of the omega component of the tangent; located with locate_fold) and
    signature changes (located with locate_signature_change)."""
    y0 = np.asarray(y0, float)
    x, J, ok = find_periodic_orbit(y0[:2], p.with_omega(y0[2]), n)
    if not ok:
        raise RuntimeError("initial Newton failed")
    y = np.array([x[0], x[1], y0[2]])
    G, A, J = _GJ(y, p, n)
    t = _tangent(A)
    if np.sign(t[2]) != np.sign(direction):
        t = -t
    pts = [dict(y=y.copy(), mult=np.linalg.eigvals(J), sig=sig_tuple(y[:2], p.with_omega(y[2]), n),
                t=t.copy(), detGx=np.linalg.det(J - np.eye(2)))]
    folds, sigchanges = [], []
    h = ds
    steps = 0
    while steps < max_steps:
        steps += 1
        y_pred = y + h * t
        yn, A, Jn, ok, nit = _correct(y_pred, t, p, n)
        if not ok or np.linalg.norm(yn - y) > 3 * abs(h) + 1e-12:
            h *= 0.5
            if abs(h) < ds_min:
                if verbose:
                    print("step too small at", y)
                break
            continue
        tn = _tangent(A, t)
        sig = sig_tuple(yn[:2], p.with_omega(yn[2]), n)
        pt = dict(y=yn.copy(), mult=np.linalg.eigvals(Jn), sig=sig, t=tn.copy(),
                  detGx=np.linalg.det(Jn - np.eye(2)))
        prev = pts[-1]
        if sig != prev["sig"]:
            if locate:
                # locate every change between the two points (there may be several)
                ya, sa = prev["y"], prev["sig"]
                for _rep in range(10):
                    info = dict(between=(ya.copy(), yn.copy()), sig_before=sa)
                    info.update(locate_signature_change(ya, yn, sa, p, n))
                    info["sig_after"] = info["sig_hi"]
                    sigchanges.append(info)
                    if info["sig_hi"] == sig or info["omega_err"] > 1e-6:
                        break
                    ya, sa = info["y_hi"], info["sig_hi"]
            else:
                sigchanges.append(dict(between=(prev["y"].copy(), yn.copy()),
                                       sig_before=prev["sig"], sig_after=sig))
        if np.sign(tn[2]) != np.sign(t[2]):
            info = dict(between=(prev["y"].copy(), yn.copy()))
            if locate and sig == prev["sig"]:
                try:
                    info.update(locate_fold(0.5 * (prev["y"] + yn), p, n))
                except Exception as exc:  # pragma: no cover
                    info["error"] = repr(exc)
            else:
                info["nonsmooth"] = True
            folds.append(info)
        pts.append(pt)
        if verbose:
            print(f"{steps:4d} w={yn[2]:.8f} x={yn[0]:+.6f} v={yn[1]:+.6f} |mu|={np.abs(pt['mult'])} sig={sig} h={h:.2e} nit={nit}")
        y, t = yn, tn
        if nit <= 3:
            h = min(h * 1.5, ds_max)
        elif nit > 6:
            h = max(h * 0.5, ds_min)
        if not (omega_range[0] <= y[2] <= omega_range[1]):
            break
    return dict(points=pts, folds=folds, sigchanges=sigchanges)


def locate_fold(y_guess, p: Params, n=1, tol=1e-12, maxit=30, h=1e-6):
    """Smooth fold: solve P^n(x; w) - x = 0, det(dP^n/dx - I) = 0 for (x, v, w) by
    Newton with a finite-difference Jacobian of the 3-vector residual."""
    def R(y):
        q = p.with_omega(y[2])
        Px, J = strobe_map_jac(y[:2], q, n)
        return np.concatenate([Px - y[:2], [np.linalg.det(J - np.eye(2))]])
    y = np.asarray(y_guess, float).copy()
    for it in range(maxit):
        r0 = R(y)
        Jr = np.zeros((3, 3))
        for j in range(3):
            e = np.zeros(3); e[j] = h
            Jr[:, j] = (R(y + e) - R(y - e)) / (2 * h)
        dy = np.linalg.solve(Jr, -r0)
        y = y + dy
        if np.linalg.norm(dy) < tol:
            break
    q = p.with_omega(y[2])
    mult = floquet_multipliers(y[:2], q, n)
    return dict(y=y, omega=y[2], residual=np.linalg.norm(R(y)), mult=mult, newton_step=np.linalg.norm(dy),
                sig=sig_tuple(y[:2], q, n))


def locate_signature_change(ya, yb, sig_a, p: Params, n=1, tol=1e-12, maxit=80):
    """Bisection along the branch between two continuation points ya, yb whose
    event signatures differ.  Each trial point is corrected onto the branch with a
    pseudo-arclength corrector orthogonal to the secant.  Returns the bracketing
    points and the omega of the change (precision = final bracket width)."""
    ya, yb = np.asarray(ya, float).copy(), np.asarray(yb, float).copy()
    sec = (yb - ya) / np.linalg.norm(yb - ya)
    lo, hi = ya, yb
    for it in range(maxit):
        ym = 0.5 * (lo + hi)
        y, A, J, ok, nit = _correct(ym, sec, p, n, tol=1e-13)
        if not ok:
            break
        s = sig_tuple(y[:2], p.with_omega(y[2]), n)
        if s == sig_a:
            lo = y
        else:
            hi = y
        if np.linalg.norm(hi - lo) < tol:
            break
    q = p.with_omega(0.5 * (lo[2] + hi[2]))
    return dict(omega=0.5 * (lo[2] + hi[2]), omega_err=abs(hi[2] - lo[2]), y_lo=lo, y_hi=hi,
                mult_lo=floquet_multipliers(lo[:2], p.with_omega(lo[2]), n),
                mult_hi=floquet_multipliers(hi[:2], p.with_omega(hi[2]), n),
                sig_hi=sig_tuple(hi[:2], p.with_omega(hi[2]), n))


# ----------------------------------------------------------------------------
# basins of attraction
# ----------------------------------------------------------------------------
def basin_fractions(p: Params, attractors, nx=41, nv=41, box=(-3, 3, -3, 3),
                    tol=1e-6, max_periods=400, return_map=False):
    """Iterate the stroboscopic map from a grid of starts (x, v) at t = 0 and
    label each start by the attractor (stroboscopic fixed point, list
    `attractors`) it reaches within `tol` (checked after every period; a start is
    accepted once it has stayed within tol of the same attractor for 3 consecutive
    periods).  Label -1 = none reached within max_periods."""
    xs = np.linspace(box[0], box[1], nx)
    vs = np.linspace(box[2], box[3], nv)
    att = [np.asarray(a, float) for a in attractors]
    lab = np.full((nv, nx), -1, int)
    nper = np.zeros((nv, nx), int)
    finals = {}
    for iv, v0 in enumerate(vs):
        for ix, x0 in enumerate(xs):
            s = np.array([x0, v0])
            hit, cnt = -1, 0
            for k in range(max_periods):
                s = strobe_map(s, p)
                d = [np.linalg.norm(s - a) for a in att]
                j = int(np.argmin(d))
                if d[j] < tol:
                    if j == hit:
                        cnt += 1
                    else:
                        hit, cnt = j, 1
                    if cnt >= 3:
                        break
                else:
                    hit, cnt = -1, 0
            lab[iv, ix] = hit if cnt >= 3 else -1
            nper[iv, ix] = k + 1
            if lab[iv, ix] == -1:
                finals[(x0, v0)] = s
    frac = {j: float(np.mean(lab == j)) for j in list(range(len(att))) + [-1]}
    out = dict(fractions=frac, other=finals, periods_mean=float(nper.mean()), periods_max=int(nper.max()))
    if return_map:
        out.update(labels=lab, xs=xs, vs=vs)
    return out


# ----------------------------------------------------------------------------
# second, independent fold location: natural parameterisation by x(0)
# ----------------------------------------------------------------------------
def solve_at_fixed_x(x0, vw_guess, p: Params, n=1, tol=1e-13, maxit=40, hw=1e-7):
    """Solve P^n((x0, v); w) = (x0, v) for (v, w) with x0 fixed (Newton, analytic
    d/dv, central finite difference d/dw).  Near a fold in w this is regular."""
    v, w = float(vw_guess[0]), float(vw_guess[1])
    for it in range(maxit):
        q = p.with_omega(w)
        Px, J = strobe_map_jac([x0, v], q, n)
        G = Px - np.array([x0, v])
        Gw = (strobe_map([x0, v], p.with_omega(w + hw), n)
              - strobe_map([x0, v], p.with_omega(w - hw), n)) / (2 * hw)
        A = np.column_stack([J[:, 1] - np.array([0.0, 1.0]), Gw])
        d = np.linalg.solve(A, -G)
        v, w = v + d[0], w + d[1]
        if np.linalg.norm(d) < tol:
            break
    return v, w


def fold_by_natural_parameter(x_bracket, vw_guess, p: Params, n=1, kind="max", xtol=1e-9):
    """Fold omega as the extremum of w(x0) along the branch parameterised by the
    stroboscopic position x0 (Brent's bounded scalar minimisation)."""
    from scipy.optimize import minimize_scalar
    guess = list(vw_guess)
    sgn = -1.0 if kind == "max" else 1.0

    def f(x0):
        v, w = solve_at_fixed_x(x0, guess, p, n)
        guess[0], guess[1] = v, w
        return sgn * w

    r = minimize_scalar(f, bounds=x_bracket, method="bounded", options=dict(xatol=xtol))
    v, w = solve_at_fixed_x(r.x, guess, p, n)
    return dict(x=r.x, v=v, omega=w, nfev=r.nfev)
