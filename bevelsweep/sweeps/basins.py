"""Basins of attraction: which attractor each start of a grid of initial states reaches.

A basin map is a run of :func:`~bevelsweep.sweeps.run.run_plan` over the starts of ``[basins]``, each a point of its
own at ``[parameters]`` from t = 0; they run in parallel and resume as a sweep's points do.  Once complete the file
identifies the attractors in row order (docs/model.md §12), so the result depends on the configuration alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from .plan import plan_basins
from .run import run_plan

if TYPE_CHECKING:
    from typing import Any
    from ..config import Config


RECHECK_BLOCK = 16  # boundary starts per task of the recheck


@dataclass(frozen=True)
class BasinsReport:
    """What a basin run did, and the attractors the file now holds; with its boundary recheck, ``rechecked``
    starts rerun at ``tighter`` times tighter tolerances, ``changed`` of them on another attractor (None: not
    rechecked, the map not complete or the recheck turned off)."""

    path: Path
    starts: int
    done: int
    chunks_skipped: int
    chunks: int
    attractors: list  # (label, fraction, count) by decreasing basin
    rechecked: int | None = None
    changed: int | None = None
    tighter: float = 100.0

    def summary(self) -> str:
        """One line: starts done, each attractor with its basin fraction, and the boundary starts rerun."""
        found = "; ".join(f"{label} {100 * fraction:.1f} %" for label, fraction, _ in self.attractors) or "none"
        resumed = f", {self.chunks_skipped} of {self.chunks} chunks were already done" if self.chunks_skipped else ""
        line = (f"{self.path}: {self.done}/{self.starts} starts, {len(self.attractors)} "
                f"attractor{'s' * (len(self.attractors) != 1)}: {found}{resumed}")
        if self.rechecked is None:
            return line
        return (f"{line}; {self.rechecked} boundary start{'s' * (self.rechecked != 1)} rerun at {self.tighter:g} "
                f"times tighter tolerances, {self.changed} changed attractor")

    def as_dict(self) -> dict[str, Any]:
        """The report as plain data (``basins --json``)."""
        return {"file": str(self.path), "starts": self.starts, "done": self.done, "complete": self.done == self.starts,
                "chunks": self.chunks, "chunks_skipped": self.chunks_skipped,
                "attractors": [{"label": label, "fraction": fraction, "count": count}
                               for label, fraction, count in self.attractors],
                "rechecked": self.rechecked, "changed": self.changed}


def _rerun(cfg, states):
    """What a worker returns for a block of boundary starts: their results at ``cfg``'s (tighter) tolerances."""
    from .chains import run_starts

    return run_starts(cfg, states)


def _attractors(path):
    from ..io.basins import read_basins

    att = read_basins(path).attractors
    return [(str(att.label[i]), float(att.fraction[i]), int(att.count[i])) for i in range(att.size)]


def _recheck(cfg, path, starts, jobs, backend, scheduler, note):
    """Rerun the boundary starts of the complete map ``path`` at the tighter tolerances and identify the attractors
    again with the reruns in their place; the counts of :func:`bevelsweep.io.basins.basins_rechecked`."""
    from ..analysis.attractors import boundary_starts, recheck_config
    from ..gear.physical import resolve
    from ..io.basins import basins_rechecked, read_basins, recheck_basins
    from ..runtime.pool import workers

    found = basins_rechecked(path)
    if found is not None:  # rechecked before: a resumed run of a finished file
        return found
    b = read_basins(path)
    rows = boundary_starts(b.ids.ravel(), b.grid.shape)
    tight = recheck_config(resolve(cfg))
    states = plan_basins(tight).basins.states(0, starts)[rows]
    reruns = {}
    with workers(backend, jobs, scheduler, tasks=max(-(-rows.size // RECHECK_BLOCK), 1), note=note) as pool:
        futures = {pool.submit(_rerun, tight, states[i:i + RECHECK_BLOCK]): rows[i:i + RECHECK_BLOCK]
                   for i in range(0, rows.size, RECHECK_BLOCK)}
        while futures:
            for future in pool.wait(list(futures)):
                reruns.update(zip(futures.pop(future).tolist(), pool.result(future)))
    recheck_basins(path, reruns, rtol=tight.integration.rtol, atol=tight.integration.atol)
    return basins_rechecked(path)


def run_basins(cfg: Config, *, path: str | Path, recheck: bool = True, jobs: int = -1, backend: str = "loky",
               scheduler: str | None = None, note: Any = None, **kw: Any) -> BasinsReport:
    """Run (or resume) the basin map of ``cfg`` into the HDF5 file ``path``, then recheck its boundary starts;
    ``jobs``, ``backend``, ``scheduler``, ``note`` and ``kw`` as :func:`~bevelsweep.sweeps.run.run_plan`.

    Once the map is complete, every start next to a basin boundary (a grid neighbour reached another attractor),
    the one the integration error most easily moves across it, is run again at tolerances
    :data:`~bevelsweep.analysis.attractors.RECHECK_TIGHTER` times tighter, and the attractors are identified with
    those reruns in their place (:func:`bevelsweep.io.basins.recheck_basins`; docs/model.md §12).  The recheck runs
    once: a resumed run of a rechecked file does nothing more, an interrupted recheck runs again in full.
    ``recheck=False`` leaves the first runs as they are (the recheck costs about 2.5 times a start's steps for
    each boundary start), and a later call with it on still rechecks the file.
    """
    from ..analysis.attractors import RECHECK_TIGHTER

    plan = plan_basins(cfg)
    report = run_plan(cfg, plan, path=path, jobs=jobs, backend=backend, scheduler=scheduler, note=note, **kw)
    found = None
    if recheck and report.done == plan.rows:
        found = _recheck(cfg, path, plan.rows, jobs, backend, scheduler, note)
    return BasinsReport(path=Path(path), starts=plan.rows, done=report.done, chunks_skipped=report.chunks_skipped,
                        chunks=report.chunks, attractors=_attractors(path),
                        rechecked=None if found is None else found["rerun"],
                        changed=None if found is None else found["changed"], tighter=RECHECK_TIGHTER)
