"""One operating point: transient, recording, sections, top Lyapunov exponent, label, status.

No files, no printing: :func:`simulate_point` returns a :class:`PointResult`; the sweeps, the
``orbit`` command and the tests build on it.  The numerics live in the numba kernels of
:mod:`bevelsweep.dynamics`; this module packs the config into their arrays (:func:`pack_params`,
:func:`pack_options`), runs them through a :class:`Trajectory` and interprets what comes back.
"""

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..dynamics import integrator as ig
from ..dynamics import model as md
from ..dynamics.kernel_tables import KernelTables
from ..dynamics.status import BUFFER_FULL, MESSAGES, Status
from ..gear.coupling import coupling_vector
from .classify import Motion, count_in_last, find_period, label, motion_class
from .lyapunov import tle_from_logs, two_trajectory

N_STATE = md.N_STATE
TORSIONAL_COLUMNS = (md.IX, md.IV)
IMPACT_BLOCK = 4096  # initial rows of the impact buffer; grown on demand
EVENT_SAMPLES = 4    # interpolant samples per step for event detection (OPTIONS.nsub)


# --- set-up: config -> kernel arrays -----------------------------------------------------------

@lru_cache(maxsize=8)
def _tables_cached(gear, stiffness, mu_d, mu_k, friction, friction_signs):
    from ..gear import tables

    if stiffness == "micro-element":
        return tables.build_tables(gear, mu_d=mu_d, mu_k=mu_k, friction=friction, friction_signs=friction_signs)
    return tables.lumped_tables(gear)


def _table_key(cfg):
    par, model = cfg.parameters, cfg.model
    return cfg.gear, model.stiffness, par.mu_d, par.mu_k, model.friction, model.friction_signs


def mesh_tables(cfg):
    """The master mesh tables of the model of ``cfg`` (built once per gear pair and cached by content)."""
    return _tables_cached(*_table_key(cfg))


@lru_cache(maxsize=8)
def _kernel_tables_cached(*key):
    return KernelTables.from_mesh(_tables_cached(*key))


def model_tables(cfg):
    """The kernel's tables of the model of ``cfg`` (:class:`KernelTables`, cached by content)."""
    return _kernel_tables_cached(*_table_key(cfg))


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
    p[md.P_ZB:md.P_ZB + md.N_BEARINGS] = tuple(par.zeta_p) + tuple(par.zeta_g)
    p[md.P_KB:md.P_KB + md.N_BEARINGS] = tuple(par.k_p) + tuple(par.k_g)
    p[md.P_C:md.P_C + md.N_BEARINGS] = coupling_vector(cfg.gear, cfg.model.coupling)
    if cfg.model.stiffness == "harmonic":
        p[md.P_KAPPA] = cfg.model.stiffness_amplitude
    p[md.P_TORSIONAL] = 1.0 if cfg.model.dofs == "torsional" else 0.0
    return p


def pack_options(cfg, *, record, spp=0):
    """The kernel's option record (:data:`bevelsweep.dynamics.integrator.OPTIONS`), one element."""
    it = cfg.integration
    o = np.zeros(1, dtype=ig.OPTIONS)
    o["rtol"] = it.rtol
    o["atol"] = it.atol
    o["max_step"] = it.max_step
    o["max_steps"] = it.max_steps_per_period
    o["max_events"] = it.max_events_per_period
    o["event_tol"] = it.event_tolerance
    o["divergence"] = it.divergence
    o["samples_per_period"] = spp
    o["renormalize"] = cfg.lyapunov.renormalize_periods
    o["saltation"] = cfg.lyapunov.saltation
    o["record"] = record
    o["nsub"] = EVENT_SAMPLES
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


def add_work(total, more):
    """Add the work counters of the :data:`~bevelsweep.dynamics.integrator.WORK` record ``more`` to ``total``."""
    for name in ig.WORK.names:
        total[name] += more[name]


# --- the trajectory object ---------------------------------------------------------------------

@dataclass(frozen=True)
class Recorded:
    """What one :meth:`Trajectory.advance` recorded (empty arrays for what it did not record)."""

    strobe: np.ndarray           # (m, 14) the state at the end of each period
    impacts: np.ndarray          # (r, IMPACT_COLS) t, kind (+1 drive, -1 back), state
    samples_t: np.ndarray        # (s,) dense samples: time
    samples_y: np.ndarray        # (s, 14) state
    samples_F: np.ndarray        # (s,) mesh force
    samples_contact: np.ndarray  # (s,) contact state
    lyap_log: np.ndarray         # (l,) log growth of the tangent per renormalisation interval
    periods: int                 # periods integrated

    @classmethod
    def empty(cls):
        return cls(strobe=np.zeros((0, N_STATE)), impacts=np.zeros((0, ig.IMPACT_COLS)), samples_t=np.zeros(0),
                   samples_y=np.zeros((0, N_STATE)), samples_F=np.zeros(0),
                   samples_contact=np.zeros(0, dtype=np.int64), lyap_log=np.zeros(0), periods=0)


class Trajectory:
    """A state advancing in whole mesh periods with its own mode and event location.

    Low-level companion of :func:`simulate_point` (ChaosTools' "low-level, loop-friendly"
    form): the arrays are allocated once and the kernel is called for blocks of periods.

    Parameters
    ----------
    cfg : Config
    state : ndarray (14,), the initial state
    tables : KernelTables, the kernel's tables of the model (:func:`model_tables`)
    t0_period : int, mesh-period index of the initial time (t0 = 2π t0_period / ω)
    tangent : ndarray (14,), optional, integrate this tangent vector along (variational TLE)
    """

    def __init__(self, cfg, state, tables, *, t0_period=0, tangent=None):
        p = pack_params(cfg)
        self.sys = md.GearSystem(p, tables.breakpoints, tables.coef, tables.kbound)
        self.cfg = cfg
        nz = N_STATE if tangent is None else 2 * N_STATE
        self.z = np.zeros(nz)
        self.z[:N_STATE] = state
        if tangent is not None:
            self.z[N_STATE:] = tangent
        self.clock = np.zeros(1, dtype=ig.CLOCK)
        self.clock["cycle"] = t0_period
        self.clock["t"] = md.TWO_PI * t0_period / p[md.P_OMEGA]
        self.tally = np.zeros(1, dtype=ig.TALLY)
        self.work = np.zeros(1, dtype=ig.WORK)
        self.mode = np.zeros(md.N_MODE, dtype=np.int64)
        self.status = Status.OK
        self.ws = ig.workspace(nz)
        self.reset_mode()

    @property
    def p(self):
        return self.sys.p

    @property
    def t(self):
        return float(self.clock["t"][0])

    @property
    def cycle(self):
        """The mesh-period index j of the current time, t in [2πj/ω, 2π(j+1)/ω)."""
        return int(self.clock["cycle"][0])

    @property
    def state(self):
        return self.z[:N_STATE].copy()

    def reset_mode(self):
        """Recompute the mode from the state (after the state was changed from outside)."""
        args = md.field_args(self.sys, self.mode, self.cycle, int(self.clock["seg"][0]), np.zeros(md.TAB_SIZE))
        md.mode_from_state(self.t, self.z, args, self.mode)

    def advance(self, n_periods, *, record=False, spp=0):
        """Integrate ``n_periods`` mesh periods; returns what was recorded (:class:`Recorded`)."""
        if n_periods <= 0 or self.status != Status.OK:
            return Recorded.empty()
        opts = pack_options(self.cfg, record=record, spp=spp)
        cap_strobe = n_periods if record else 1
        # room for one period's worst case plus a block sized to the call (short calls, as the
        # two-trajectory estimate makes every period, stay small); the kernel asks for more if needed
        imp_rows = self.cfg.integration.max_events_per_period + 1 + min(IMPACT_BLOCK, 16 * n_periods)
        ns = max(n_periods * spp if record else 1, 1)
        renorm = self.cfg.lyapunov.renormalize_periods
        out = ig.Recording(
            strobe=np.zeros((cap_strobe, N_STATE)),
            impacts=np.zeros((imp_rows, ig.IMPACT_COLS) if record else (1, ig.IMPACT_COLS)),
            samples_t=np.zeros(ns), samples_y=np.zeros((ns, N_STATE)), samples_F=np.zeros(ns),
            samples_contact=np.zeros(ns, dtype=np.int64),
            lyap=np.zeros(n_periods // renorm + 2 if record else 1))
        for name in ("impacts", "samples", "lyap", "strobe"):  # "periods" carries the renormalisation cadence on
            self.tally[name] = 0
        left = n_periods
        while left > 0:
            status, done = ig.run_periods(self.z, self.mode, self.clock, self.tally, self.work, opts, self.sys, out,
                                          self.ws, left)
            left -= done
            if status == BUFFER_FULL:
                out = out._replace(impacts=np.concatenate([out.impacts, np.zeros_like(out.impacts)]))
                continue
            if status != Status.OK:
                self.status = Status(status)
            break
        tl = self.tally[0]
        nsamp = int(tl["samples"])
        return Recorded(
            strobe=out.strobe[:int(tl["strobe"])].copy() if record else out.strobe[:0],
            impacts=out.impacts[:int(tl["impacts"])].copy(),
            samples_t=out.samples_t[:nsamp].copy(), samples_y=out.samples_y[:nsamp].copy(),
            samples_F=out.samples_F[:nsamp].copy(), samples_contact=out.samples_contact[:nsamp].copy(),
            lyap_log=out.lyap[:int(tl["lyap"])].copy(), periods=n_periods - left,
        )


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
    tables : KernelTables, optional
        The kernel's tables (default: :func:`model_tables` of ``cfg``, built once and cached).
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
        tables = model_tables(cfg)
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
    start_period = traj.cycle

    # --- recording ---
    tle, history = math.nan, np.zeros(0)
    dense = None  # the dense samples, recorded by the variational (or no-TLE) run only
    if traj.status != Status.OK:
        strobe, imp = Recorded.empty().strobe, Recorded.empty().impacts
        final = traj
    elif lyc.enabled and lyc.method == "two-trajectory":
        pert_state = start_state + lyc.perturbation * unit_tangent(cfg)
        ref = Trajectory(cfg, start_state, tables, t0_period=start_period)
        pert = Trajectory(cfg, pert_state, tables, t0_period=start_period)
        tle, history, strobes, impacts = two_trajectory(cfg, ref, pert, record, active_columns(cfg))
        strobe = np.concatenate(strobes) if strobes else np.zeros((0, N_STATE))
        imp = np.concatenate(impacts) if impacts else np.zeros((0, ig.IMPACT_COLS))
        final = ref
        add_work(traj.work, ref.work)
    else:
        tangent = unit_tangent(cfg) if lyc.enabled else None
        final = Trajectory(cfg, start_state, tables, t0_period=start_period, tangent=tangent)
        rec = final.advance(record, record=True, spp=spp)
        if lyc.enabled:
            tle, history = tle_from_logs(rec.lyap_log, lyc.renormalize_periods, T)
        strobe, imp, dense = rec.strobe, rec.impacts, rec
        add_work(traj.work, final.work)

    status = traj.status if traj.status != Status.OK else final.status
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
    w = traj.work[0]
    result = PointResult(
        status=int(status), message=MESSAGES[Status(status)],
        strobe=strobe[:, :N_STATE], drive_t=drive[:, 0].copy(), drive=drive[:, 2:].copy(),
        back_t=back[:, 0].copy(), back=back[:, 2:].copy(),
        n=n, p=p_count, q=q_count, label=label(n, p_count, q_count, mot), motion=int(mot),
        tle=tle, tle_history=history, final_state=final.state, final_period=final.cycle,
        steps=int(w["steps"]), rejected=int(w["rejected"]), events=int(w["events"]),
        rhs_evaluations=int(w["rhs"]), wall_time=time.perf_counter() - wall0,
    )
    if trajectory and dense is not None:
        result.trajectory = {
            "t": dense.samples_t, "state": dense.samples_y, "F_m": dense.samples_F,
            "contact": dense.samples_contact,
        }
    return result


__all__ = ["PointResult", "Recorded", "Trajectory", "Motion", "simulate_point", "pack_params", "pack_options",
           "mesh_tables", "model_tables", "active_columns", "unit_tangent"]
