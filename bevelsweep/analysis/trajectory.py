"""A state advancing in whole mesh periods: the config packed into the kernel's arrays, and the kernel's tables.

:class:`Trajectory` is the one place that calls the integrator kernel
(:func:`bevelsweep.dynamics.integrator.run_periods`); :func:`pack_options` packs a config into its
option record.  The parameter vector (:func:`pack_params`) and the tables (:func:`mesh_tables`,
:func:`model_tables`, built once per gear pair and cached by content) come from
:mod:`bevelsweep.analysis.inputs`, which needs no numba, and are re-exported here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import integrator as ig
from ..dynamics import model as md
from ..dynamics.status import BUFFER_FULL, SETTLED, Status
from .inputs import (  # noqa: F401  (re-exported: the inputs the trajectory hands to the kernel)
    N_STATE, TORSIONAL_COLUMNS, active_columns, mesh_tables, model_tables, pack_params, unit_tangent,
)

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..config import Config
    from ..dynamics.kernel_tables import KernelTables

IMPACT_BLOCK = 4096  # initial rows of the impact buffer; grown on demand
EVENT_SAMPLES = 4    # interpolant samples per step for event detection (OPTIONS.nsub)


@dataclass(frozen=True)
class SettleTest:
    """When a transient has settled (docs/model.md §8): the stroboscopic state repeats with a period n.

    ``tolerance`` relative, after at least ``min_periods`` periods, for ``cycles`` consecutive cycles of
    the period, for some n <= ``max_period``.
    """

    tolerance: float
    min_periods: int
    cycles: int
    max_period: int


def pack_options(cfg: Config, *, record: int, spp: int = 0, settle: SettleTest | None = None) -> np.ndarray:
    """The kernel's option record (:data:`bevelsweep.dynamics.integrator.OPTIONS`), one element.

    ``settle`` (a :class:`SettleTest`) turns on the settle test of the kernel.
    """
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
    o["tangent_error"] = it.tangent_error
    o["record"] = record
    o["nsub"] = EVENT_SAMPLES
    if settle is not None:
        o["settle_tol"] = settle.tolerance
        o["settle_min"] = settle.min_periods
        o["settle_cycles"] = settle.cycles
        o["max_period"] = min(settle.max_period, ig.MAX_SETTLE_PERIOD)
    return o


def add_work(total: np.ndarray, more: np.ndarray) -> None:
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
    settled: int = 0             # the period n with which the settle test stopped the call (0: it did not)

    @classmethod
    def joined(cls, records: Sequence[Recorded]) -> Recorded:
        """One record of consecutive records (their samples, sections and impacts end to end)."""
        if not records:
            return cls.empty()
        cat = np.concatenate
        return cls(strobe=cat([r.strobe for r in records]), impacts=cat([r.impacts for r in records]),
                   samples_t=cat([r.samples_t for r in records]), samples_y=cat([r.samples_y for r in records]),
                   samples_F=cat([r.samples_F for r in records]),
                   samples_contact=cat([r.samples_contact for r in records]),
                   lyap_log=cat([r.lyap_log for r in records]), periods=sum(r.periods for r in records))

    @classmethod
    def empty(cls) -> Recorded:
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
    tangent : ndarray (14,) or (14, m), optional
        Integrate this tangent vector (variational TLE), or these m column vectors (a fundamental
        matrix: :func:`bevelsweep.analysis.floquet.monodromy`), along with the state.
    """

    def __init__(self, cfg: Config, state: np.ndarray, tables: KernelTables, *, t0_period: int = 0,
                 tangent: np.ndarray | None = None) -> None:
        p = pack_params(cfg)
        self.sys = md.GearSystem(p, tables.breakpoints, tables.coef, tables.kbound)
        self.cfg = cfg
        vectors = 0 if tangent is None else (1 if np.ndim(tangent) == 1 else np.shape(tangent)[1])
        nz = N_STATE * (1 + vectors)
        self.z = np.zeros(nz)
        self.z[:N_STATE] = state
        if tangent is not None:
            self.z[N_STATE:] = np.asarray(tangent, dtype=float).T.ravel()  # vector after vector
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
    def p(self) -> np.ndarray:
        return self.sys.p

    @property
    def t(self) -> float:
        return float(self.clock["t"][0])

    @property
    def cycle(self) -> int:
        """The mesh-period index j of the current time, t in [2πj/ω, 2π(j+1)/ω)."""
        return int(self.clock["cycle"][0])

    @property
    def state(self) -> np.ndarray:
        return self.z[:N_STATE].copy()

    @property
    def tangents(self) -> np.ndarray:
        """The tangent vectors as the columns of a (14, m) array (a copy)."""
        return self.z[N_STATE:].reshape(-1, N_STATE).T.copy()

    def reset_mode(self) -> None:
        """Recompute the mode from the state (after the state was changed from outside)."""
        args = md.field_args(self.sys, self.mode, self.cycle, int(self.clock["seg"][0]), np.zeros(md.TAB_SIZE))
        md.mode_from_state(self.t, self.z, args, self.mode)

    def advance(self, n_periods: int, *, record: bool = False, spp: int = 0,
                settle: SettleTest | None = None) -> Recorded:
        """Integrate ``n_periods`` mesh periods; returns what was recorded (:class:`Recorded`).

        With ``settle`` (a :class:`SettleTest`) the call ends early, after whole periods, when the
        state has settled; ``Recorded.settled`` is then the period it settled with.
        """
        if n_periods <= 0 or self.status != Status.OK:
            return Recorded.empty()
        opts = pack_options(self.cfg, record=record, spp=spp, settle=settle)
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
            if status != Status.OK and status != SETTLED:
                self.status = Status(status)
            break
        tl = self.tally[0]
        nsamp = int(tl["samples"])
        return Recorded(
            strobe=out.strobe[:int(tl["strobe"])].copy() if record else out.strobe[:0],
            impacts=out.impacts[:int(tl["impacts"])].copy(),
            samples_t=out.samples_t[:nsamp].copy(), samples_y=out.samples_y[:nsamp].copy(),
            samples_F=out.samples_F[:nsamp].copy(), samples_contact=out.samples_contact[:nsamp].copy(),
            lyap_log=out.lyap[:int(tl["lyap"])].copy(), periods=n_periods - left, settled=int(tl["settled"]),
        )


__all__ = ["Recorded", "SettleTest", "Trajectory", "mesh_tables", "model_tables", "pack_params", "pack_options", "active_columns",
           "unit_tangent", "add_work", "N_STATE", "IMPACT_BLOCK", "EVENT_SAMPLES"]
