"""One operating point: transient, recording, sections, top Lyapunov exponent, label, status.

No files, no printing: :func:`simulate_point` returns a :class:`PointResult`; the sweeps, the
``orbit`` command and the tests build on it.  The numerics live in the numba kernels of
:mod:`bevelsweep.dynamics`, reached through :class:`~bevelsweep.analysis.trajectory.Trajectory`.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import integrator as ig
from ..dynamics import model as md
from ..dynamics.status import MESSAGES, Status
from ..gear.physical import UM, resolve, scales
from .classify import (  # noqa: F401  (START_*: re-exported)
    CLEARLY, START_INITIAL, START_NAMES, START_PREDECESSOR, START_RESTART, Motion, count_in_last,
    exponent_decides, find_period, label, lag_residuals, motion_class,
)
from .extrema import EXTREMA_SAMPLES, hermite_extremes
from .floquet import orbit_distance, periodic_orbit
from .lyapunov import exponent_uncertainty, tle_from_logs, two_trajectory
from .outputs import engineering_outputs
from .result import PointResult  # noqa: F401  (re-exported: what simulate_point returns)
from .trajectory import (  # noqa: F401  (re-exported: the point's building blocks)
    N_STATE, Recorded, SettleTest, Trajectory, active_columns, add_work, mesh_tables, model_tables, pack_options,
    pack_params, unit_tangent,
)

if TYPE_CHECKING:
    from ..config import Config
    from ..dynamics.kernel_tables import KernelTables

CANDIDATE = 1e-3      # lag residual under which a period n is worth a Newton refinement
NEWTON_TRIES = 4      # candidate periods refined at most per point
NEAR = 1e-3           # relative distance from the refined orbit within which a state is on it (its basin, in practice)
ATTRACTS = 1e-6       # the stability margin 1 − |μ_max| above which an orbit attracts: ten times the multipliers'
                      # accuracy at the default tolerance, so that a neutral orbit (|μ| = 1, an undamped oscillation)
                      # is not taken for an attractor by the sign of a rounding error
LONG_PERIOD_MAX = 256  # the longest period looked for in a record when none <= max_period settled
LONG_SETTLE_PERIOD = 64  # the longest period the settle test of a converged transient looks for (beyond max_period:
                         # a stable orbit of long period, refined by Newton like the others)



# --- periodic orbits: from a settled transient or from a record ------------------------------------------------

def _stable_orbit_near(cfg, tables, x, n):
    """The attracting periodic orbit that P^n fixes near ``x`` (Newton, minimal period, multipliers), or None."""
    orbit = periodic_orbit(cfg, tables, x, n)
    if orbit is None or orbit.margin <= ATTRACTS:
        return None
    if orbit_distance(np.asarray(x, dtype=float)[None, :], orbit, list(active_columns(cfg))) > NEAR:
        return None
    return orbit


def _orbit_of_record(cfg, tables, strobe, tle, tle_error):
    """The settled periodic orbit a record ends on, refined by Newton from its last point, or None.

    Candidate periods are those whose lag residual is below :data:`CANDIDATE`, smallest first (up to
    max_period, then up to :data:`LONG_SETTLE_PERIOD` when the record is long enough); a clearly chaotic
    record with no period at the label tolerance is not refined.
    """
    lab = cfg.label
    cols = active_columns(cfg)
    if strobe.shape[0] < 2:
        return None
    r = lag_residuals(strobe, lab.max_period, cols)
    chaotic = tle is not None and math.isfinite(tle) and tle > lab.chaos_threshold and tle > CLEARLY * (
        tle_error if math.isfinite(tle_error) else 0.0)
    if chaotic and not np.any(r <= lab.tolerance):
        return None
    candidates = list(np.flatnonzero(r <= CANDIDATE) + 1)
    if strobe.shape[0] >= 3 * LONG_SETTLE_PERIOD:  # then the periods beyond max_period
        long = lag_residuals(strobe, LONG_SETTLE_PERIOD, cols)[lab.max_period:]
        candidates += list(np.flatnonzero(long <= CANDIDATE) + lab.max_period + 1)
    for n in candidates[:NEWTON_TRIES]:
        orbit = _stable_orbit_near(cfg, tables, strobe[-1], int(n))
        if orbit is not None:
            return orbit
    return None


def _settled_period(strobe, cfg):
    """A period n of the record at the label tolerance whose residual no longer shrinks (0 if none).

    The fallback where Newton does not converge (a map not smooth at the orbit, such as at grazing):
    the lag-n residual over the last window must be at least half of that over the window before it.
    """
    lab = cfg.label
    cols = active_columns(cfg)
    n = find_period(strobe, lab.max_period, lab.tolerance, cols)
    if n == 0:
        return 0
    window = min(strobe.shape[0], 3 * lab.max_period)
    if strobe.shape[0] < 2 * window:
        return 0
    late = lag_residuals(strobe, lab.max_period, cols)[n - 1]
    early = lag_residuals(strobe[:-window], lab.max_period, cols)[n - 1]
    return n if late >= 0.5 * early else 0


def _longer_record(cfg, tables, final, rec, tle, history, spp):
    """Double the record of ``final`` until its exponent decides the label, up to ``max_record_periods`` (the
    converged mode's rule).

    The exponent decides when it lies more than two uncertainties from the chaos threshold and does not
    drift between the halves of its record (:func:`bevelsweep.analysis.classify.exponent_decides`).
    Returns ``(record, tle, history, undecided)``; the record is the whole, from the first period on, and
    ``undecided`` says that the longest record still left the verdict open.  A record that ends on a stable
    orbit (a lag residual the label tolerance accepts) is not extended: the orbit decides.
    """
    it, lab, lyc = cfg.integration, cfg.label, cfg.lyapunov
    T = md.TWO_PI / cfg.parameters.omega
    while True:
        u = exponent_uncertainty(history)
        if exponent_decides(tle, u.sigma, u.drifts, lab.chaos_threshold):
            return rec, tle, history, False
        if find_period(rec.strobe, lab.max_period, lab.tolerance, active_columns(cfg)):
            return rec, tle, history, False
        more = min(rec.periods, it.max_record_periods - rec.periods)
        if more <= 0 or final.status != Status.OK:
            return rec, tle, history, final.status == Status.OK
        rec = Recorded.joined([rec, final.advance(more, record=True, spp=spp)])
        if final.status != Status.OK:
            return rec, tle, history, False
        tle, history = tle_from_logs(rec.lyap_log, lyc.renormalize_periods, T)


def _x_n_range(dense, start):
    """(max, min) of x_n over a record from its dense samples and the state it started from (NaN without samples)."""
    if dense is None or dense.samples_t.size == 0:
        return math.nan, math.nan
    step = dense.samples_t[1] - dense.samples_t[0] if dense.samples_t.size > 1 else 0.0  # equal steps in a period
    t = np.r_[dense.samples_t[0] - step, dense.samples_t]
    x = np.r_[start[md.IX], dense.samples_y[:, md.IX]]
    v = np.r_[start[md.IV], dense.samples_y[:, md.IV]]
    return hermite_extremes(x, v, t)


# --- the point ---------------------------------------------------------------------------------------------------

def simulate_point(cfg: Config, state: np.ndarray | None = None, *, tables: KernelTables | None = None,
                   transient: int | None = None, record: int | None = None, trajectory: bool = False,
                   t0_period: int = 0) -> PointResult:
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
    transient : int, optional
        Mesh periods of transient: with ``transient_mode = "fixed"`` those integrated (default
        ``transient_periods``), with ``"converged"`` the most (default ``max_transient_periods``).
    record : int, optional
        Mesh periods recorded after a transient that did not settle (default ``record_periods``, and
        ``unsettled_record_periods`` with ``transient_mode = "converged"`` unless ``trajectory``; only this
        default record of the converged mode grows, up to ``max_record_periods``, while the exponent does not
        decide the label, docs/model.md §8).
    trajectory : bool
        Also keep ``[output] trajectory_samples_per_period`` dense samples per recorded period (a
        settled orbit is then recorded for ``record`` periods, not ``settled_record_periods``).
    t0_period : int
        Mesh-period index of the initial time (t0 = 2π t0_period / ω).

    Returns
    -------
    PointResult

    Notes
    -----
    The label follows docs/model.md §8: a period is accepted only for a settled orbit, refined by
    Newton on the n-period map, of minimal period m, with every Floquet multiplier inside the unit
    circle (its exponent ln|μ_max| / (mT) is then the TLE); otherwise the exponent and its
    uncertainty name the motion (:func:`bevelsweep.analysis.classify.motion_class`).
    """
    wall0 = time.perf_counter()
    cfg = resolve(cfg)
    if tables is None:
        tables = model_tables(cfg)
    if state is None:
        state = cfg.initial.state(cfg.parameters)
    state = np.asarray(state, dtype=float)
    it, lab, lyc = cfg.integration, cfg.label, cfg.lyapunov
    converged = it.transient_mode == "converged"
    longer = converged and record is None and not trajectory  # the record may grow until the exponent decides
    if record is None:
        record = it.record_periods if trajectory else it.unsettled_record
    T = md.TWO_PI / cfg.parameters.omega
    # dense samples per period: the trajectory's, else enough for the x_n extremes and the engineering outputs
    spp = (cfg.output.trajectory_samples_per_period if trajectory
           else max(EXTREMA_SAMPLES, cfg.output.engineering_samples_per_period))

    # --- transient: fixed, or until settled on a stable periodic orbit ---
    traj = Trajectory(cfg, state, tables, t0_period=t0_period)
    orbit = None
    if converged:
        budget = it.max_transient_periods if transient is None else transient
        settle = SettleTest(it.settle_tolerance, it.settle_min_periods, it.settle_cycles, LONG_SETTLE_PERIOD)
        done = 0
        while done < budget and traj.status == Status.OK:
            part = traj.advance(budget - done, settle=settle)
            done += part.periods
            if not part.settled:
                break
            orbit = _stable_orbit_near(cfg, tables, traj.state, part.settled)
            if orbit is not None:
                break
        transient_done = done
    else:
        transient_done = it.transient_periods if transient is None else transient
        traj.advance(transient_done)
    start_state = traj.state
    start_period = traj.cycle

    # --- recording ---
    tle, history, tle_error = math.nan, np.zeros(0), math.nan
    undecided = False  # the longest record allowed left the exponent's verdict open
    dense = None  # the dense samples of the record
    final = traj
    final_start = start_state  # the state the record starts from
    if traj.status != Status.OK:
        strobe, imp = Recorded.empty().strobe, Recorded.empty().impacts
    elif orbit is not None:
        m = orbit.period
        periods = record if trajectory else it.settled_record_periods
        start_state = orbit.state
        final = Trajectory(cfg, orbit.state, tables, t0_period=start_period)
        final_start = orbit.state
        rec = final.advance(m * -(-periods // m), record=True, spp=spp)
        strobe, imp, dense = rec.strobe, rec.impacts, rec
        add_work(traj.work, final.work)
    elif lyc.enabled and lyc.method == "two-trajectory":
        pert_state = start_state + lyc.perturbation * unit_tangent(cfg)
        ref = Trajectory(cfg, start_state, tables, t0_period=start_period)
        pert = Trajectory(cfg, pert_state, tables, t0_period=start_period)
        tle, history, strobes, impacts, records = two_trajectory(cfg, ref, pert, record, active_columns(cfg),
                                                                 spp=spp)
        strobe = np.concatenate(strobes) if strobes else np.zeros((0, N_STATE))
        imp = np.concatenate(impacts) if impacts else np.zeros((0, ig.IMPACT_COLS))
        dense = Recorded.joined(records)
        final = ref
        add_work(traj.work, ref.work)
    else:
        tangent = unit_tangent(cfg) if lyc.enabled else None
        final = Trajectory(cfg, start_state, tables, t0_period=start_period, tangent=tangent)
        rec = final.advance(record, record=True, spp=spp)
        if lyc.enabled:
            tle, history = tle_from_logs(rec.lyap_log, lyc.renormalize_periods, T)
            if longer:  # a record the caller fixed, and the fixed mode's, are recorded as asked
                rec, tle, history, undecided = _longer_record(cfg, tables, final, rec, tle, history, spp)
        strobe, imp, dense = rec.strobe, rec.impacts, rec
        add_work(traj.work, final.work)
    status = traj.status if traj.status != Status.OK else final.status
    drive = imp[imp[:, 1] > 0] if imp.size else np.zeros((0, ig.IMPACT_COLS))
    back = imp[imp[:, 1] < 0] if imp.size else np.zeros((0, ig.IMPACT_COLS))

    x_n_max, x_n_min = _x_n_range(dense, final_start) if status == Status.OK else (math.nan, math.nan)

    # --- label ---
    failed = status != Status.OK
    if not failed and lyc.enabled and orbit is None:
        tle_error = exponent_uncertainty(history).sigma
    if not failed and orbit is None:
        orbit = _orbit_of_record(cfg, tables, strobe, tle if lyc.enabled else None, tle_error)
    n, long_period = 0, False
    if orbit is not None:
        n = orbit.period
        p_count, q_count = orbit.impact_counts()
        tle, tle_error = orbit.exponent, 0.0
        long_period = n > lab.max_period
    else:
        n = 0 if failed else _settled_period(strobe, cfg)
        t_end = final.t
        if n > 0:
            p_count = count_in_last(drive[:, 0], t_end, n * T)
            q_count = count_in_last(back[:, 0], t_end, n * T)
        else:
            p_count, q_count = int(drive.shape[0]), int(back.shape[0])
            if not failed:
                longest = min(LONG_PERIOD_MAX, strobe.shape[0] // 3)
                n_long = find_period(strobe, longest, lab.tolerance, active_columns(cfg)) if longest > 0 else 0
                long_period = n_long > lab.max_period
                n = n_long if long_period else 0
    if orbit is not None and long_period:
        mot = Motion.LONG_PERIOD  # a stable orbit, refined, of a period beyond max_period
    elif undecided and orbit is None and n == 0 and not failed:
        mot = Motion.UNDECIDED
    else:
        mot = motion_class(orbit is not None or (n > 0 and not long_period), tle if lyc.enabled or orbit else None,
                           tle_error, lab.chaos_threshold, long_period=long_period,
                           failed=failed and status != Status.DIVERGED, unbounded=status == Status.DIVERGED)
    w = traj.work[0]
    result = PointResult(
        status=int(status), message=MESSAGES[Status(status)],
        strobe=strobe[:, :N_STATE], drive_t=drive[:, 0].copy(), drive=drive[:, 2:].copy(),
        back_t=back[:, 0].copy(), back=back[:, 2:].copy(),
        n=n, p=p_count, q=q_count, label=label(n, p_count, q_count, mot), motion=int(mot),
        tle=tle, tle_history=history, final_state=final.state, final_period=final.cycle,
        tle_error=tle_error, multipliers=orbit.multipliers if orbit is not None else np.zeros(0, dtype=complex),
        orbit=orbit.strobe[:, :N_STATE].copy() if orbit is not None else np.zeros((0, N_STATE)),
        orbit_residual=orbit.residual if orbit is not None else math.nan, transient=transient_done,
        x_n_max=x_n_max, x_n_min=x_n_min,
        steps=int(w["steps"]), rejected=int(w["rejected"]), events=int(w["events"]),
        rhs_evaluations=int(w["rhs"]), wall_time=time.perf_counter() - wall0,
    )
    engineering = cfg.output.engineering_samples_per_period > 0  # 0: no outputs (the x_n extremes still sampled)
    if dense is not None and status == Status.OK and dense.samples_t.size and engineering:
        mesh = tables.mesh if tables.mesh is not None else mesh_tables(cfg)
        result.outputs = engineering_outputs(cfg, mesh, start_state, dense.samples_t, dense.samples_y,
                                             dense.samples_F, dense.samples_contact, imp.shape[0], strobe.shape[0])
    if cfg.physical.given():
        sc = scales(cfg)
        result.scale_length_um = sc.length_m / UM
        result.scale_force_N = sc.force_N
        result.scale_frequency_Hz = sc.natural_frequency_Hz
    if trajectory and dense is not None:
        result.trajectory = {
            "t": dense.samples_t, "state": dense.samples_y, "F_m": dense.samples_F,
            "contact": dense.samples_contact,
        }
    return result


def recheck_transient(cfg: Config, result: PointResult, *, tables: KernelTables | None = None) -> PointResult:
    """The point of ``result`` run again, on from where it ended, with a transient of ``recheck_transient_periods``.

    For a non-periodic point after which the sweep settles on a periodic orbit
    (:func:`bevelsweep.analysis.classify.before_periodic`): such a point is more often a transient not yet over
    than a window of its own.  The rerun starts from ``result``'s final state and period, so its transient
    continues the point's own, and its ``transient`` counts every period before its record (the first transient
    and record too); in the converged mode the settle test ends the longer transient as soon as the motion has
    settled.  ``start`` and ``dimensionless_value`` are those of ``result``.
    """
    again = simulate_point(cfg, result.final_state, tables=tables, transient=cfg.integration.recheck_transient_periods,
                           t0_period=result.final_period)
    again.transient += result.transient + result.strobe.shape[0]
    again.start, again.dimensionless_value = result.start, result.dimensionless_value
    return again


__all__ = ["PointResult", "Recorded", "Trajectory", "Motion", "simulate_point",
           "recheck_transient", "pack_params", "pack_options",
           "mesh_tables", "model_tables", "active_columns", "unit_tangent", "START_INITIAL", "START_PREDECESSOR",
           "START_RESTART", "START_NAMES"]
