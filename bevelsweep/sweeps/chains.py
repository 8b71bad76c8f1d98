"""Chains of points along a sweep, each from its predecessor, and the repair that joins a chain's chunks.

With ``[sweep] continuation = true`` a sweep is one chain in run order (the up rows, then the down rows): every
point starts from the final state of the last successful point before it (``START_PREDECESSOR``, or
``START_RESTART`` after a failed one); only the chain's first point starts from ``[initial]``.  To run in
parallel the chain is cut into chunks; chunk k > 0 first runs speculatively from ``[initial]`` and is then
*repaired*: re-run from the final state of chunk k − 1 until a point reaches the same settled periodic orbit as
its speculative twin (:func:`rejoins`), after which the speculative rows stand.  For a given ``chunks`` the
results are bit-identical whatever the number of jobs or the backend (docs/model.md §10).  Pseudo-arclength
continuation is :mod:`bevelsweep.analysis.branch`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..analysis.attractors import Signature, same_attractor, signature_of
from ..analysis.classify import START_GRID, START_INITIAL, START_PREDECESSOR, START_RESTART, Motion
from ..analysis.inputs import active_columns, model_tables
from ..config import dimensionless_axis
from ..gear.physical import resolve
from ..errors import Status

if TYPE_CHECKING:
    from collections.abc import Sequence
    import numpy as np
    from ..analysis.result import PointResult
    from ..config import Config
    from ..dynamics.kernel_tables import KernelTables

TABLE_PARAMETERS = ("mu_d", "mu_k")  # swept parameters that change the mesh tables


def signature(result: PointResult, cfg: Config) -> Signature:
    """The :class:`~bevelsweep.analysis.attractors.Signature` of a :class:`PointResult` (no impact signature)."""
    return signature_of(result.status, result.motion, result.label, result.n, result.strobe, active_columns(cfg))


def rejoins(a: Signature, b: Signature) -> bool:
    """Whether a repaired point has rejoined the speculative run: the same *settled periodic* attractor (on a
    chaotic one the two runs go on from different states, and the next points may settle differently)."""
    return a.motion == Motion.PERIODIC and same_attractor(a, b)


def after(results: Sequence[PointResult], state: np.ndarray | None, code: int) -> tuple[np.ndarray | None, int]:
    """The (state, start code) the point after ``results`` starts from, given the (state, code) they started from."""
    return after_rows([r.status for r in results], [r.final_state for r in results], state, code)


def after_rows(status: Sequence[int], final_states: Sequence[np.ndarray], state: np.ndarray | None,
               code: int) -> tuple[np.ndarray | None, int]:
    """:func:`after` for rows given by their statuses and final states."""
    for s, final in zip(status, final_states):
        if s == Status.OK:
            state, code = final, START_PREDECESSOR
        else:
            code = START_RESTART if state is not None else START_INITIAL
    return state, code


def _transient(cfg, state):
    """The transient argument of ``simulate_point`` for a point starting from ``state`` (None: [initial])."""
    it, sw = cfg.integration, cfg.sweep
    if it.transient_mode == "converged":
        return None  # until settled, at most max_transient_periods
    if state is None and sw.continuation:
        return sw.chunk_transient_periods  # no predecessor to start from
    return it.transient_periods


def _checked(cfg, value, r, following, tables):
    """(``r``, the point after it or None): ``r``, the point at ``value``, run again with a longer transient when
    the chain, continued from it to the value ``following`` (None: none in this chunk), settles there on a periodic
    orbit (docs/model.md §8).  The point after it is returned when it was computed and stands: the chain's next."""
    from ..analysis.classify import before_periodic
    from ..analysis.point import recheck_transient

    if (following is None or not cfg.sweep.continuation or not cfg.integration.recheck_transient_periods
            or r.status != Status.OK or r.motion == Motion.PERIODIC):
        return r, None
    nxt = _point(cfg, following, r.final_state, START_PREDECESSOR, tables)
    if not before_periodic(r.motion, nxt.label if nxt.motion == Motion.PERIODIC else None):
        return r, nxt  # the next point, as the chain runs it
    point = resolve(cfg.replace_parameter(cfg.sweep.parameter, float(value)))
    return recheck_transient(point, r, tables=tables if tables is not None else model_tables(point)), None


def _point(cfg, value, state, code, tables):
    from ..analysis.point import simulate_point  # in the process that runs the point: the main one never loads numba

    point = resolve(cfg.replace_parameter(cfg.sweep.parameter, float(value)))
    r = simulate_point(point, state, tables=tables if tables is not None else model_tables(point),
                       transient=_transient(cfg, state), t0_period=0)
    r.start = code
    axis = dimensionless_axis(cfg.sweep.parameter)
    if axis:
        mapped = getattr(point.parameters, axis)
        r.dimensionless_value = float(mapped[0] if isinstance(mapped, tuple) else mapped)
    return r


def run_points(cfg: Config, values: np.ndarray, state: np.ndarray | None = None, code: int = START_INITIAL, *,
               tables: KernelTables | None = None, following: float | None = None) -> list[PointResult]:
    """The points of ``values`` (of ``[sweep] parameter``, in run order) from (``state``, ``code``), each from its
    predecessor when ``[sweep] continuation`` is on; ``tables``: those of every point, None to build each's;
    ``following``: the value after ``values`` in their direction's run (None: they end it), for the recheck of a
    non-periodic point after which the chain settles (:func:`_checked`)."""
    results, ahead = [], None
    for k, value in enumerate(values):
        if not cfg.sweep.continuation:
            state, code = None, START_INITIAL
        r = ahead if ahead is not None else _point(cfg, value, state, code, tables)
        r, ahead = _checked(cfg, value, r, values[k + 1] if k + 1 < len(values) else following, tables)
        results.append(r)
        state, code = after([r], state, code)
    return results


def repair(cfg: Config, values: np.ndarray, state: np.ndarray | None, code: int, signatures: Sequence[Signature], *,
           tables: KernelTables | None = None, following: float | None = None) -> list[PointResult]:
    """Re-run a speculative chunk's ``values`` from (``state``, ``code``) up to the first point that
    :func:`rejoins` its twin (``signatures``, one per value): the re-run points, all of them if none rejoins.
    ``following``: the value after the chunk in its direction (:meth:`~bevelsweep.sweeps.plan.SweepPlan.following`),
    for :func:`_checked`."""
    results, ahead = [], None
    for k, (value, twin) in enumerate(zip(values, signatures)):
        r = ahead if ahead is not None else _point(cfg, value, state, code, tables)
        if not rejoins(signature(r, cfg), twin):
            r, ahead = _checked(cfg, value, r, values[k + 1] if k + 1 < len(values) else following, tables)
        results.append(r)
        state, code = after([r], state, code)
        if rejoins(signature(r, cfg), twin):
            break
    return results


def repair_chain(cfgs: Sequence[Config], values: Sequence[np.ndarray], state: np.ndarray | None, code: int,
                 signatures: Sequence[Sequence[Signature]], speculative: Sequence[tuple[np.ndarray, np.ndarray]], *,
                 tables: KernelTables | None = None, points: int | None = None,
                 following: Sequence[float | None] | None = None) -> list[list[PointResult]]:
    """:func:`repair` consecutive chunks of one chain, each from the final rows of the one before: its re-run
    points, then the speculative ones that stand (``speculative[i]``: statuses and final states of chunk i;
    ``following[i]``: the value after chunk i in its direction, None or omitted for none).

    The results are those of repairing the chunks one at a time; with ``points`` no further chunk starts once that
    many points were re-run (the memory of a task).  Returns the re-run points of each chunk repaired.
    """
    out, ran = [], 0
    for cfg, vals, sigs, (status, finals), nxt in zip(cfgs, values, signatures, speculative,
                                                      following or [None] * len(cfgs)):
        if out and points is not None and ran >= points:
            break
        results = repair(cfg, vals, state, code, sigs, tables=tables, following=nxt)
        out.append(results)
        ran += len(results)
        state, code = after_rows(status[len(results):], finals[len(results):], *after(results, state, code))
    return out


def run_starts(cfg: Config, starts: np.ndarray, *, tables: KernelTables | None = None) -> list[PointResult]:
    """Independent points at the parameter point of ``cfg``, one from each state of ``starts`` (k, 14): a basin
    map's (``start`` = START_GRID)."""
    from ..analysis.point import simulate_point  # as in _point

    tables = tables if tables is not None else model_tables(cfg)
    results = []
    for state in starts:
        results.append(simulate_point(cfg, state, tables=tables, transient=_transient(cfg, state), t0_period=0))
        results[-1].start = START_GRID
    return results
