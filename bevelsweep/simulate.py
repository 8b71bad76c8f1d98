"""One operating point: transient, recording, sections, top Lyapunov exponent, label, status.

No files, no printing: :func:`simulate_point` returns a :class:`PointResult`; the sweep, the
``orbit`` command and the tests build on it.  The numerics live in the numba kernels of
:mod:`bevelsweep.dynamics`; this module packs the config into their arrays, manages the
output buffers and interprets what comes back.
"""

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from .classify import Motion, count_in_last, find_period, label, motion_class
from .dynamics import integrator as ig
from .dynamics import model as md
from .errors import MESSAGES, Status
from .gear import geometry

N_STATE = md.N_STATE
TORSIONAL_COLUMNS = (md.IX, md.IV)
IMPACT_BLOCK = 4096  # initial rows of the impact buffer; grown on demand


# --- set-up: config -> kernel arrays -----------------------------------------------------------

def coupling_vector(gear, reading):
    """Kinematic coupling c on q = (x_p, y_p, z_p, x_g, y_g, z_g) (docs/model.md §5).

    ``"consistent"``: x_n is the projection of the motion on the line of action along which
    F_m acts, c = (−a_x, a_y, −a_z, a_x, −a_y, a_z), a = (sin α cos δ_g, sin α sin δ_g, cos α).
    ``"as-printed"``: paper Eq. 1 with its printed a1..a6, c = (a1, a3, −a5, −a2, −a4, a6).
    """
    alpha = math.radians(gear.pressure_angle_deg)
    dp, dg = geometry.pitch_angles(gear.teeth, math.radians(gear.shaft_angle_deg))
    sa, ca = math.sin(alpha), math.cos(alpha)
    if reading == "consistent":
        ax, ay, az = sa * math.cos(dg), sa * math.sin(dg), ca
        return np.array([-ax, ay, -az, ax, -ay, az])
    if reading == "as-printed":
        a1, a2 = math.cos(dp) * sa, math.cos(dg) * sa
        a3, a4 = math.sin(dp) * sa, math.sin(dg) * sa
        a5, a6 = math.cos(dp) * sa, math.cos(dg) * sa
        return np.array([a1, a3, -a5, -a2, -a4, a6])
    raise ValueError(f"unknown coupling reading {reading!r}")


@lru_cache(maxsize=8)
def _tables_cached(gear, stiffness, mu_d, mu_k, friction, friction_signs):
    from .gear import tables

    if stiffness == "micro-element":
        return tables.build_tables(gear, mu_d=mu_d, mu_k=mu_k, friction=friction, friction_signs=friction_signs)
    return tables.lumped_tables(gear)


_KERNEL_TABLES = {}


def _kernel_tables_cached(tables):
    """(coef, stiffness bounds) of the kernel for ``tables``, computed once per table object."""
    key = id(tables)
    hit = _KERNEL_TABLES.get(key)
    if hit is None or hit[0] is not tables:
        if len(_KERNEL_TABLES) > 16:
            _KERNEL_TABLES.clear()
        coef = kernel_tables(tables)
        hit = _KERNEL_TABLES[key] = (tables, coef, stiffness_bounds(np.asarray(tables.breakpoints, float), coef))
    return hit[1], hit[2]


def mesh_tables(cfg):
    """The mesh tables the model of ``cfg`` reads (built once per gear pair and cached)."""
    par = cfg.parameters
    model = cfg.model
    return _tables_cached(cfg.gear, model.stiffness, par.mu_d, par.mu_k, model.friction, model.friction_signs)


KERNEL_PIECES = 64  # pieces per table segment in the kernel's copy of the tables
KERNEL_DEGREE = 5   # Chebyshev degree on each piece (max deviation from the master tables ~2e-13)


def kernel_tables(tables):
    """The kernel's copy of the tables: each segment cut into pieces of short Chebyshev series.

    The master tables (:class:`bevelsweep.gear.tables.MeshTables`) hold one series of degree
    ``table_degree`` per segment.  The kernel evaluates five of them at every right-hand side, so
    it reads an equivalent piecewise form instead: ``KERNEL_PIECES`` equal pieces per segment,
    each a series of degree ``KERNEL_DEGREE`` interpolating the master series at its Chebyshev
    points.  The pieces join to ~1e-13 (they are not breakpoints: the functions are analytic
    there) and cost four times fewer operations to evaluate (6 terms against 25); 64 pieces of
    degree 5 measured faster than 8 of degree 10 and 32 of degree 6, at the same accuracy.

    Returns
    -------
    ndarray, shape (2, S, KERNEL_PIECES, 5, KERNEL_DEGREE + 1), C-contiguous
    """
    from numpy.polynomial import chebyshev

    from .gear.tables import chebyshev_fit, chebyshev_points

    master = np.asarray(tables.coef[:, :, :md.NQ_KERNEL, :], dtype=float)  # (2, S, 5, NC)
    m = KERNEL_PIECES
    u = chebyshev_points(KERNEL_DEGREE + 1)
    edges = np.linspace(-1.0, 1.0, m + 1)
    x = edges[:-1, None] + 0.5 * (u[None, :] + 1.0) * (edges[1:] - edges[:-1])[:, None]  # (m, n)
    values = chebyshev.chebval(x, np.moveaxis(master, -1, 0), tensor=True)  # (2, S, 5, m, n)
    return np.ascontiguousarray(np.moveaxis(chebyshev_fit(values), 3, 2))


def stiffness_bounds(bp, coef):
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


def pack_params(cfg):
    """The kernel's parameter vector (layout in :mod:`bevelsweep.dynamics.model`)."""
    par = cfg.parameters
    p = np.zeros(md.N_PARAMS)
    p[md.P_OMEGA] = par.omega
    p[md.P_F] = par.F
    p[md.P_EPS] = par.epsilon
    p[md.P_ZETA] = par.zeta
    p[md.P_D] = par.D
    p[md.P_DB] = par.d
    p[md.P_ZB:md.P_ZB + 6] = tuple(par.zeta_p) + tuple(par.zeta_g)
    p[md.P_KB:md.P_KB + 6] = tuple(par.k_p) + tuple(par.k_g)
    p[md.P_C:md.P_C + 6] = coupling_vector(cfg.gear, cfg.model.coupling)
    if cfg.model.stiffness == "harmonic":
        p[md.P_KAPPA] = cfg.model.stiffness_amplitude
    p[md.P_TORSIONAL] = 1.0 if cfg.model.dofs == "torsional" else 0.0
    return p


def pack_options(cfg, *, record, spp=0):
    """The kernel's option vector (layout in :mod:`bevelsweep.dynamics.integrator`)."""
    it = cfg.integration
    o = np.zeros(ig.N_OPTS)
    o[ig.O_RTOL] = it.rtol
    o[ig.O_ATOL] = it.atol
    o[ig.O_MAXSTEP] = it.max_step
    o[ig.O_MAXSTEPS] = it.max_steps_per_period
    o[ig.O_MAXEVENTS] = it.max_events_per_period
    o[ig.O_EVTOL] = it.event_tolerance
    o[ig.O_DIVERGE] = it.divergence
    o[ig.O_SPP] = spp
    o[ig.O_RENORM] = cfg.lyapunov.renormalize_periods
    o[ig.O_SALTATION] = 1.0 if cfg.lyapunov.saltation else 0.0
    o[ig.O_RECORD] = 1.0 if record else 0.0
    o[ig.O_NSUB] = 4
    return o


def active_columns(cfg):
    """State variables that move in the model of ``cfg``."""
    if cfg.model.dofs == "torsional":
        return TORSIONAL_COLUMNS
    return tuple(range(N_STATE))


def unit_tangent(cfg):
    """The initial tangent vector: equal weights on the active state variables, unit length."""
    v = np.zeros(N_STATE)
    cols = list(active_columns(cfg))
    v[cols] = 1.0 / math.sqrt(len(cols))
    return v


# --- the trajectory object ---------------------------------------------------------------------

class Trajectory:
    """A state advancing in whole mesh periods with its own mode and event location.

    Low-level companion of :func:`simulate_point` (ChaosTools' "low-level, loop-friendly"
    form): the arrays are allocated once and the kernel is called for blocks of periods.
    """

    def __init__(self, cfg, state, tables, *, t0_period=0, tangent=None):
        self.p = pack_params(cfg)
        self.bp = np.ascontiguousarray(tables.breakpoints, dtype=float)
        self.coef, self.kbound = _kernel_tables_cached(tables)
        self.cfg = cfg
        nz = N_STATE if tangent is None else 2 * N_STATE
        self.z = np.zeros(nz)
        self.z[:N_STATE] = state
        if tangent is not None:
            self.z[N_STATE:] = tangent
        self.ist = np.zeros(ig.N_IST, dtype=np.int64)
        self.ist[ig.I_J] = t0_period
        self.fst = np.zeros(ig.N_FST)
        self.fst[ig.F_T] = md.TWO_PI * t0_period / self.p[md.P_OMEGA]
        self.mode = np.zeros(md.N_MODE, dtype=np.int64)
        self.counters = np.zeros(ig.N_COUNTERS, dtype=np.int64)
        self.status = Status.OK
        self.reset_mode()

    @property
    def t(self):
        return float(self.fst[ig.F_T])

    @property
    def state(self):
        return self.z[:N_STATE].copy()

    def reset_mode(self):
        """Recompute the mode from the state (after the state was changed from outside)."""
        tab = np.zeros(16)
        md.mode_from_state(self.t, self.z, int(self.ist[ig.I_J]), int(self.ist[ig.I_SEG]),
                           self.p, self.bp, self.coef, tab, self.mode)

    def advance(self, n_periods, *, record=False, spp=0):
        """Integrate ``n_periods`` mesh periods; returns a dict of what was recorded."""
        if n_periods <= 0 or self.status != Status.OK:
            return _empty_record()
        opts = pack_options(self.cfg, record=record, spp=spp)
        cap_strobe = n_periods if record else 1
        strobe = np.zeros((cap_strobe, N_STATE))
        # room for one period's worst case plus a block sized to the call (short calls, as the
        # two-trajectory estimate makes every period, stay small); the kernel asks for more if needed
        imp_rows = self.cfg.integration.max_events_per_period + 1 + min(IMPACT_BLOCK, 16 * n_periods)
        imp = np.zeros((imp_rows, ig.IMPACT_COLS) if record else (1, ig.IMPACT_COLS))
        ns = n_periods * spp if record else 1
        samp_t = np.zeros(max(ns, 1))
        samp_y = np.zeros((max(ns, 1), N_STATE))
        samp_F = np.zeros(max(ns, 1))
        samp_c = np.zeros(max(ns, 1), dtype=np.int64)
        renorm = self.cfg.lyapunov.renormalize_periods
        lyap = np.zeros(n_periods // renorm + 2 if record else 1)
        for key in (ig.I_NIMP, ig.I_NSAMP, ig.I_NLYAP, ig.I_NSTROBE):
            self.ist[key] = 0
        left = n_periods
        while left > 0:
            status, done = ig.run_periods(
                self.z, self.z.size, self.mode, self.ist, self.fst, self.p, self.bp, self.coef, self.kbound,
                opts, left, strobe, imp, samp_t, samp_y, samp_F, samp_c, lyap, self.counters)
            left -= done
            if status == ig.ST_BUFFER_FULL:
                imp = np.concatenate([imp, np.zeros_like(imp)])
                continue
            if status != ig.ST_OK:
                self.status = Status(status)
            break
        nimp = int(self.ist[ig.I_NIMP])
        nsamp = int(self.ist[ig.I_NSAMP])
        return {
            "strobe": strobe[: int(self.ist[ig.I_NSTROBE])].copy() if record else strobe[:0],
            "impacts": imp[:nimp].copy(),
            "samples_t": samp_t[:nsamp].copy(),
            "samples_y": samp_y[:nsamp].copy(),
            "samples_F": samp_F[:nsamp].copy(),
            "samples_contact": samp_c[:nsamp].copy(),
            "lyap_log": lyap[: int(self.ist[ig.I_NLYAP])].copy(),
            "periods": n_periods - left,
        }


def _empty_record():
    return {
        "strobe": np.zeros((0, N_STATE)), "impacts": np.zeros((0, ig.IMPACT_COLS)),
        "samples_t": np.zeros(0), "samples_y": np.zeros((0, N_STATE)), "samples_F": np.zeros(0),
        "samples_contact": np.zeros(0, dtype=np.int64), "lyap_log": np.zeros(0), "periods": 0,
    }


# --- results -----------------------------------------------------------------------------------

@dataclass
class PointResult:
    """Everything recorded at one operating point."""

    status: int
    message: str
    strobe: np.ndarray              # (m, 14): Γn, the state at t = 2πj/ω
    drive_t: np.ndarray             # (a,): times of drive-side impacts (x_n crossing D upward)
    drive: np.ndarray               # (a, 14): Γp
    back_t: np.ndarray              # (b,)
    back: np.ndarray                # (b, 14): Γq
    n: int
    p: int
    q: int
    label: str
    motion: int
    tle: float
    tle_history: np.ndarray         # running TLE estimate after each renormalisation
    final_state: np.ndarray         # (14,): state at the end of the recording
    final_period: int               # mesh-period index at the end
    steps: int = 0
    rejected: int = 0
    events: int = 0
    rhs_evaluations: int = 0
    wall_time: float = 0.0
    trajectory: dict = field(default_factory=dict)


def _tle_from_logs(logs, periods_per_log, T):
    if logs.size == 0:
        return math.nan, np.zeros(0)
    cum = np.cumsum(logs)
    elapsed = periods_per_log * T * np.arange(1, logs.size + 1)
    history = cum / elapsed
    return float(history[-1]), history


def _two_trajectory(cfg, ref, pert, n_periods):
    """Benettin's two-trajectory estimate; advances both; returns (tle, history)."""
    lyc = cfg.lyapunov
    T = md.TWO_PI / cfg.parameters.omega
    d0 = lyc.perturbation
    cols = list(active_columns(cfg))
    logs = []
    rec = {"strobe": [], "impacts": []}
    block = lyc.renormalize_periods
    left = n_periods
    while left > 0 and ref.status == Status.OK and pert.status == Status.OK:
        nb = min(block, left)
        r = ref.advance(nb, record=True)
        pert.advance(nb, record=False)
        rec["strobe"].append(r["strobe"])
        rec["impacts"].append(r["impacts"])
        left -= nb
        if pert.status != Status.OK:
            break
        dz = pert.z[:N_STATE] - ref.z[:N_STATE]
        dist = float(np.sqrt(np.sum(dz[cols] ** 2)))
        if not dist > 0.0 or not math.isfinite(dist):
            break
        if nb == block:  # a final partial block is not used in the estimate
            logs.append(math.log(dist / d0))
        pert.z[:N_STATE] = ref.z[:N_STATE] + dz * (d0 / dist)
        pert.reset_mode()
    tle, hist = _tle_from_logs(np.array(logs), block, T)
    return tle, hist, rec


def simulate_point(cfg, state=None, *, tables=None, transient=None, record=None,
                   trajectory=False, t0_period=0):
    """Simulate one operating point of ``cfg``.

    Parameters
    ----------
    cfg : Config
        The resolved configuration (its ``[parameters]`` are the point).
    state : ndarray, shape (14,), optional
        Initial state (default ``cfg.initial``); sweeps with continuation pass the final state
        of the previous point.
    tables : MeshTables, optional
        Mesh tables (default: built from ``cfg`` once and cached).
    transient, record : int, optional
        Mesh periods discarded and recorded (default ``[integration]``).
    trajectory : bool
        Also keep ``[output] trajectory_samples_per_period`` dense samples per recorded period.
    t0_period : int
        Mesh-period index of the initial time (t0 = 2π t0_period / ω).

    Returns
    -------
    PointResult
    """
    wall0 = time.perf_counter()
    if tables is None:
        tables = mesh_tables(cfg)
    if state is None:
        state = cfg.initial.state(cfg.parameters)
    state = np.asarray(state, dtype=float)
    it = cfg.integration
    transient = it.transient_periods if transient is None else transient
    record = it.record_periods if record is None else record
    lyc = cfg.lyapunov
    T = md.TWO_PI / cfg.parameters.omega
    spp = cfg.output.trajectory_samples_per_period if trajectory else 0

    # --- transient ---
    traj = Trajectory(cfg, state, tables, t0_period=t0_period)
    traj.advance(transient)
    start_state = traj.state
    start_period = int(traj.ist[ig.I_J])

    # --- recording ---
    tle, history = math.nan, np.zeros(0)
    extra = {}  # the dense samples, recorded by the variational (or no-TLE) run only
    if traj.status != Status.OK:
        rec = _empty_record()
        final = traj
    elif lyc.enabled and lyc.method == "two-trajectory":
        pert_state = start_state + lyc.perturbation * unit_tangent(cfg)
        ref = Trajectory(cfg, start_state, tables, t0_period=start_period)
        pert = Trajectory(cfg, pert_state, tables, t0_period=start_period)
        tle, history, parts = _two_trajectory(cfg, ref, pert, record)
        rec = {"strobe": np.concatenate(parts["strobe"]) if parts["strobe"] else np.zeros((0, N_STATE)),
               "impacts": np.concatenate(parts["impacts"]) if parts["impacts"] else np.zeros((0, ig.IMPACT_COLS))}
        final = ref
        traj.counters += ref.counters
    else:
        tangent = unit_tangent(cfg) if lyc.enabled else None
        final = Trajectory(cfg, start_state, tables, t0_period=start_period, tangent=tangent)
        rec = final.advance(record, record=True, spp=spp)
        if lyc.enabled:
            tle, history = _tle_from_logs(rec["lyap_log"], lyc.renormalize_periods, T)
        extra = rec
        traj.counters += final.counters

    status = traj.status if traj.status != Status.OK else final.status
    strobe = rec["strobe"]
    imp = rec["impacts"]
    drive = imp[imp[:, 1] > 0] if imp.size else np.zeros((0, ig.IMPACT_COLS))
    back = imp[imp[:, 1] < 0] if imp.size else np.zeros((0, ig.IMPACT_COLS))

    # --- label ---
    lab = cfg.label
    failed = status != Status.OK
    n = 0 if failed else find_period(strobe, lab.max_period, lab.tolerance, active_columns(cfg))
    t_end = final.t
    if n > 0:
        p_count = count_in_last(drive[:, 0], t_end, n * T)
        q_count = count_in_last(back[:, 0], t_end, n * T)
    else:
        p_count, q_count = int(drive.shape[0]), int(back.shape[0])
    mot = motion_class(n, None if not lyc.enabled else tle, lab.chaos_threshold,
                       failed=failed and status != Status.DIVERGED,
                       unbounded=status == Status.DIVERGED)
    c = traj.counters
    result = PointResult(
        status=int(status), message=MESSAGES[Status(status)],
        strobe=strobe[:, :N_STATE], drive_t=drive[:, 0].copy(), drive=drive[:, 2:].copy(),
        back_t=back[:, 0].copy(), back=back[:, 2:].copy(),
        n=n, p=p_count, q=q_count, label=label(n, p_count, q_count, mot), motion=int(mot),
        tle=tle, tle_history=history, final_state=final.state, final_period=int(final.ist[ig.I_J]),
        steps=int(c[ig.C_STEPS]), rejected=int(c[ig.C_REJECTED]), events=int(c[ig.C_EVENTS]),
        rhs_evaluations=int(c[ig.C_RHS]), wall_time=time.perf_counter() - wall0,
    )
    if trajectory and extra:
        result.trajectory = {
            "t": extra["samples_t"], "state": extra["samples_y"], "F_m": extra["samples_F"],
            "contact": extra["samples_contact"],
        }
    return result


__all__ = ["PointResult", "Trajectory", "Motion", "simulate_point", "pack_params", "mesh_tables",
           "coupling_vector"]
